#pragma once
// Reading and writing WAV files (RIFF/WAVE), and bringing any PCM to what the recogniser eats:
// 16 kHz, mono, int16.
//
// Accepted: format 1 (integer PCM, 8/16/24/32 bits), 3 (IEEE float, 32/64 bits) and 0xFFFE
// (WAVE_FORMAT_EXTENSIBLE with one of those sub-formats), any channel count (averaged to mono)
// and any sample rate (resampled). Compressed encodings (mu-law, ADPCM, MP3 in WAV...) are
// refused with a message that says how to convert them.

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace semcage::voice {

/// The rate every stage after the audio input works at: the en-us acoustic model's.
inline constexpr int kSampleRate = 16000;

/// Mono 16-bit PCM at `sample_rate` Hz.
struct Pcm {
  int sample_rate = kSampleRate;
  std::vector<std::int16_t> samples;
  double seconds() const { return sample_rate > 0 ? double(samples.size()) / sample_rate : 0.0; }
};

/// What the file held before conversion, for messages and tests.
struct WavInfo {
  int format = 0;  ///< 1 PCM, 3 float (after resolving WAVE_FORMAT_EXTENSIBLE)
  int channels = 0;
  int sample_rate = 0;
  int bits_per_sample = 0;
  std::size_t frames = 0;  ///< samples per channel
};

/// Reads a WAV as mono at the file's own rate. Throws InputError(source, ...) naming what is
/// wrong: not RIFF/WAVE, missing or truncated 'fmt '/'data' chunks, an unsupported encoding,
/// zero channels or rate. A data chunk that is cut short (a recording that was interrupted) is
/// read up to where it ends, and `info->frames` says how much that was.
Pcm read_wav(std::istream& in, const std::string& source = "<wav>", WavInfo* info = nullptr);
/// The same from a file; an unreadable file is an InputError naming it.
Pcm read_wav(const std::string& path, WavInfo* info = nullptr);

/// Reads a WAV and converts it to 16 kHz mono (see resample()).
Pcm read_wav_16k(const std::string& path, WavInfo* info = nullptr);

/// Raw headerless little-endian int16 mono samples (e.g. `arecord -t raw -f S16_LE -r 16000`), read to the
/// end of `in`; an odd last byte is dropped.
Pcm read_raw_s16le(std::istream& in, int sample_rate = kSampleRate);

/// Writes mono 16-bit PCM. Throws std::runtime_error naming the path when it cannot be written.
void write_wav(const std::string& path, const Pcm& pcm);
void write_wav(std::ostream& out, const Pcm& pcm);  ///< to a stream; `out`'s state tells of failure

/// Band-limited resampling by a windowed sinc (Kaiser window, beta 8, 16 zero crossings on each
/// side at the lower of the two rates), after J. O. Smith, "Digital Audio Resampling Home Page"
/// (CCRMA, 2002). Used once per file or per microphone block; quality over speed. Equal rates give
/// a copy; different ones must both be positive (std::invalid_argument otherwise).
Pcm resample(const Pcm& in, int target_rate);

/// The same for a stream (the microphone when the device will not open at 16 kHz): keeps the
/// tail of the previous block so block boundaries make no clicks.
class StreamResampler {
public:
  /// Throws std::invalid_argument unless both rates are positive.
  StreamResampler(int from_rate, int to_rate);
  /// Appends the resampled output of `n` more input samples to `out`.
  void process(const std::int16_t* in, std::size_t n, std::vector<std::int16_t>& out);
  int from_rate() const { return from_; }
  int to_rate() const { return to_; }

private:
  int from_, to_;
  std::vector<float> history_;  ///< input not yet fully consumed, starting at input index base_
  double base_ = 0.0;           ///< input position of history_[0]
  double next_ = 0.0;           ///< input position of the next output sample
  std::vector<float> table_;    ///< Kaiser window, sampled finely
  double cutoff_ = 1.0;         ///< relative to the input Nyquist
  int half_ = 16;               ///< half-width of the kernel, in input samples
};

}  // namespace semcage::voice
