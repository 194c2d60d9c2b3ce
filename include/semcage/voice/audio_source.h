#pragma once
// Where a voice front end's audio comes from: the microphone, or a WAV file fed in 20 ms blocks
// (at its own pace, or as fast as it is taken) by a thread of its own. VoiceInput (commands) and
// LiveEnrolment (reading the enrolment sentences) listen through it.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "semcage/voice/wav.h"

namespace semcage::voice {

class Microphone;

/// Where the audio comes from, and at what pace.
struct AudioSourceOptions {
  bool microphone = true;  ///< false: `wav_path`
  std::string wav_path;
  Pcm wav;               ///< the WAV's samples when already read (16 kHz mono); else wav_path is read
  bool realtime = true;  ///< WAV: each block when it would have been spoken; false: at once
  int device = -1;       ///< microphone: PortAudio device index, -1 the default input
};

/// One source of 16 kHz mono audio blocks, on a thread of its own.
class AudioSource {
public:
  using Sink = std::function<void(const std::int16_t* samples, std::size_t n)>;
  /// Reads the WAV (16 kHz mono, converted) or opens the microphone, then delivers its blocks to
  /// `sink` on the source's own thread, and calls `on_end` after a WAV's last block. Throws
  /// InputError for an unreadable WAV and VoiceError when there is no microphone.
  AudioSource(AudioSourceOptions options, Sink sink, std::function<void()> on_end = {});
  ~AudioSource();
  AudioSource(const AudioSource&) = delete;
  AudioSource& operator=(const AudioSource&) = delete;

  /// No call of the sink begins after this returns. Callable from any thread but the sink's,
  /// more than once, from several threads at once.
  void stop();
  /// "#3 USB mic (ALSA) at 48000 Hz", or the WAV's path.
  const std::string& name() const { return name_; }
  /// Why the microphone stopped (unplugged); empty while it runs, and for a WAV.
  std::string error() const;
  /// dBFS RMS of the latest block delivered: the level meter.
  double level_db() const { return level_; }

private:
  std::unique_ptr<Microphone> microphone_;
  Pcm wav_;
  std::string name_;
  std::atomic<bool> stopping_{false};
  std::atomic<double> level_{-200.0};
  std::mutex stop_mutex_;  // one stop() at a time joins
  std::thread feeder_;
};

}  // namespace semcage::voice
