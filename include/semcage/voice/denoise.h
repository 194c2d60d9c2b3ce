#pragma once
// Stationary-noise suppression for what the decoder hears: a short-time spectral Wiener filter
// with the decision-directed a-priori SNR of Y. Ephraim and D. Malah, "Speech enhancement using a
// minimum mean-square error short-time spectral amplitude estimator" (IEEE TASSP 32(6), 1984),
// and the noise spectrum tracked by minimum statistics, R. Martin, "Noise power spectral density
// estimation based on optimal smoothing and minimum statistics" (IEEE TSAP 9(5), 2001), reduced
// to a sliding minimum of the smoothed periodogram with a fixed bias correction. The acoustic
// model was trained on quiet speech; a fan or a room's hiss (the suite's white noise at +6 dB)
// otherwise fills every band the weak consonants live in. docs/voice.md has the measurements.
//
// Input with no noise (digital silence between words) passes unchanged: the noise estimate is
// zero and every gain is 1.

#include <complex>
#include <cstdint>
#include <deque>
#include <vector>

namespace semcage::voice {

/// The denoiser's settings; the defaults are the measured ones (docs/voice.md).
struct DenoiseOptions {
  int frame = 512;         ///< samples per analysis frame (32 ms at 16 kHz), a power of 2
  double smoothing = 0.8;  ///< periodogram smoothing before the minimum
  int window_frames = 96;  ///< minimum over this many hops (1.5 s at 16 ms)
  double bias = 2.0;       ///< minimum of the smoothed periodogram -> noise mean (measured, tests)
  /// The noise estimate is multiplied by this before the gain. Under 1 subtracts less than the
  /// noise: the acoustic model copes better with some noise left than with a distorted spectrum
  /// (development set: 0.5 recognised 70 % under +6 dB noise, 1.0 62 %, 2.0 47 %; docs/voice.md).
  double over_subtraction = 0.5;
  double decision_directed = 0.98;  ///< Ephraim-Malah's alpha
  double min_gain = 0.1;            ///< gain floor (-20 dB): less "musical noise", less distortion
};

/// Feed any number of samples; the output is the input delayed by latency() samples.
class Denoiser {
public:
  explicit Denoiser(DenoiseOptions options = {});
  /// Appends the enhanced samples that `n` more input samples complete to `out`.
  void process(const std::int16_t* in, std::size_t n, std::vector<std::int16_t>& out);
  /// Appends what is still held, so that the output is as long as the input plus latency().
  void flush(std::vector<std::int16_t>& out);
  /// Forgets the noise estimate and the samples held (a new stream).
  void reset();
  /// Output sample i is input sample i - latency() (silence before the first).
  int latency() const { return options_.frame / 2; }
  /// The noise power estimate per bin (frame/2 + 1), in int16 units squared, for tests.
  const std::vector<double>& noise_power() const { return noise_; }
  const DenoiseOptions& options() const { return options_; }

private:
  void frame(std::vector<std::int16_t>& out);

  DenoiseOptions options_;
  int hop_;
  std::vector<double> window_;   ///< sqrt-Hann, analysis and synthesis
  std::vector<float> input_;     ///< the last `frame` input samples, oldest first
  int pending_ = 0;              ///< input samples since the last frame
  std::vector<double> overlap_;  ///< synthesis tail carried to the next hop
  std::vector<std::complex<double>> spectrum_;
  std::vector<double> smoothed_, noise_, last_gain2_snr_;
  std::deque<std::vector<double>> minima_;  ///< per sub-window minima of smoothed_
  std::vector<double> current_min_;
  int sub_count_ = 0, frames_ = 0;
  bool primed_ = false;  ///< the first full frame seen
};

}  // namespace semcage::voice
