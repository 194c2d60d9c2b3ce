#pragma once
// Voice activity detection: splits a 16 kHz stream into utterances.
//
// Energy detector with an adaptive noise floor and hysteresis, the classic endpointer of
// L. R. Rabiner and M. R. Sambur, "An algorithm for determining the endpoints of isolated
// utterances" (Bell Syst. Tech. J. 54(2), 1975), with the floor tracked as the minimum of the
// smoothed frame energy over a sliding window (R. Martin, "Noise power spectral density
// estimation based on optimal smoothing and minimum statistics", IEEE TSAP 9(5), 2001,
// reduced to one band). Energy is measured after a 200-3500 Hz band-pass, where speech
// carries most of its power and white noise only a fraction of its own, which buys a few dB
// at low SNR.

#include <cstdint>
#include <deque>
#include <vector>

namespace semcage::voice {

/// The detector's thresholds: frames of 10 ms, levels in dB.
struct VadOptions {
  int frame_samples = 160;  ///< 10 ms at 16 kHz
  double onset_db = 6.0;    ///< a frame is loud when this far above the noise floor
  double offset_db = 3.0;   ///< ... and quiet again when below floor + offset_db
  int onset_frames = 4;     ///< loud frames (of the last onset_window) that open speech
  int onset_window = 6;
  int hangover_frames = 30;  ///< quiet frames that close an utterance (the endpoint delay)
  /// ... while the utterance's peak stands less than noisy_snr_db over the floor: under noise a
  /// stop closure and the weak consonants around it sink under floor + offset_db together, and
  /// 300 ms of them split "select | part index finger" (measured on the development set).
  int noisy_hangover_frames = 45;
  double noisy_snr_db = 25.0;
  int preroll_frames = 25;        ///< frames before the onset handed over with it (weak onsets)
  int min_speech_frames = 15;     ///< shorter bursts (clicks, coughs) are dropped
  int max_speech_frames = 800;    ///< an utterance is closed after this long, whatever follows
  int floor_window_frames = 150;  ///< minimum-statistics window for the noise floor
  double floor_min_dbfs = -70.0;  ///< floor never assumed below this (digital silence)
};

/// What one call to VoiceActivityDetector::process found, in stream order.
struct VadEvent {
  enum Kind { Start, Audio, End, Dropped } kind = Audio;
  /// Start: the preroll and onset frames; Audio: more speech (including the hangover);
  /// End and Dropped: empty.
  std::vector<std::int16_t> samples;
  std::int64_t start_sample = 0;  ///< Start/End/Dropped: stream position where speech began
  std::int64_t end_sample = 0;    ///< End/Dropped: stream position where the last loud frame ended
  double peak_db = -200.0;        ///< End/Dropped: the loudest smoothed frame energy in it (dBFS, band)
};

/// Feed any number of samples at a time; events come out frame-synchronously. The hot path
/// allocates only the events' sample vectors.
class VoiceActivityDetector {
public:
  explicit VoiceActivityDetector(VadOptions options = {});
  /// Appends the events caused by `n` more samples to `events`.
  void process(const std::int16_t* samples, std::size_t n, std::vector<VadEvent>& events);
  /// Ends the stream: an open utterance is closed (End) or dropped.
  void flush(std::vector<VadEvent>& events);
  /// Forgets everything (a new stream): the noise floor, an open utterance, the stream position.
  void reset();

  bool in_speech() const { return state_ == State::Speech; }  ///< an utterance is open
  double noise_floor_db() const { return floor_db_; }         ///< dBFS, in the detector's band
  double last_frame_db() const { return last_db_; }           ///< the input level meter
  /// Quiet frames since the open utterance's last loud one (0 while loud, or outside speech).
  int quiet_frames() const { return state_ == State::Speech ? quiet_run_ : 0; }
  /// The open utterance closes after this many quiet frames instead of the hangover its level
  /// gives (the recogniser's grammar-aware endpoint); 0 gives the default back. Each utterance
  /// starts with the default.
  void set_hangover(int frames) { hangover_override_ = frames; }
  /// Muted, the detector goes on learning the noise floor but starts no utterance (push-to-talk
  /// with the key up: the room is heard, nothing said is taken). Unmuting forgets the frames
  /// heard muted, so an utterance starts only from what follows. Call outside speech.
  void set_muted(bool muted);
  bool muted() const { return muted_; }
  const VadOptions& options() const { return options_; }

private:
  enum class State { Silence, Speech };
  double frame_energy_db(const std::int16_t* frame);
  void frame(const std::int16_t* frame, std::vector<VadEvent>& events);
  void close(std::vector<VadEvent>& events);

  VadOptions options_;
  State state_ = State::Silence;
  std::vector<std::int16_t> partial_;  ///< samples of an incomplete frame
  std::deque<std::vector<std::int16_t>> preroll_;
  std::deque<double> history_db_;  ///< smoothed frame energies for the minimum
  std::deque<bool> recent_loud_;
  double smooth_db_ = -200.0;
  double peak_db_ = -200.0;  ///< of the open utterance
  double floor_db_ = -200.0;
  double last_db_ = -200.0;
  std::int64_t position_ = 0;  ///< stream samples consumed, frame-aligned
  std::int64_t speech_start_ = 0, last_loud_end_ = 0;
  int quiet_run_ = 0, speech_frames_ = 0, loud_frames_ = 0;
  int hangover_override_ = 0;
  bool muted_ = false;
  // Band-pass state: a 2nd-order high-pass at 200 Hz and low-pass at 3500 Hz (RBJ biquads).
  double hp_[4] = {0, 0, 0, 0}, lp_[4] = {0, 0, 0, 0};
  double hb_[5], lb_[5];
};

}  // namespace semcage::voice
