#pragma once
// Microphone input and earcon output through PortAudio (Debian: portaudio19-dev). PortAudio
// was chosen over raw ALSA or PulseAudio because one API reaches ALSA, PulseAudio (through its
// ALSA plug-in), JACK and, on other systems, CoreAudio and WASAPI -- the VR front end may run
// where there is no ALSA -- and because it enumerates devices and reports "no device" as a
// value instead of a failed open.
//
// Threads: the microphone is read by its own thread with the blocking API (no work in the
// real-time callback); samples are handed over in ~20 ms blocks at 16 kHz, resampled when the
// device will not open at 16 kHz.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "semcage/voice/wav.h"

namespace semcage::voice {

/// What the audio system can reach, for messages ("no microphone: ...").
struct AudioDevices {
  bool ok = false;            ///< PortAudio started
  std::string error;          ///< why not, when !ok
  std::string default_input;  ///< empty when there is none
  std::string default_output;
  std::vector<std::string> inputs;  ///< every device with input channels
};
/// Asks PortAudio what it reaches; never throws (`ok` and `error` say when it cannot start).
AudioDevices list_audio_devices();

/// Which microphone, and in what blocks it delivers.
struct MicrophoneOptions {
  int device = -1;          ///< PortAudio device index; -1 the default input
  std::size_t block = 320;  ///< samples per callback at 16 kHz (20 ms)
};

/// Listens until destroyed or stop(). Throws VoiceError("no microphone: ...") when there is no
/// input device or it cannot be opened.
class Microphone {
public:
  using Sink = std::function<void(const std::int16_t* samples, std::size_t n)>;
  /// Opens the device and starts reading: `sink` gets every block (16 kHz mono) on the reading thread.
  Microphone(Sink sink, MicrophoneOptions options = {});
  ~Microphone();
  Microphone(const Microphone&) = delete;
  Microphone& operator=(const Microphone&) = delete;

  /// Stops reading, joins the thread and closes the device; callable more than once.
  void stop();
  bool running() const { return running_; }
  int device_rate() const { return device_rate_; }  ///< Hz the device opened at (resampled to 16 kHz)
  const std::string& device_name() const { return device_name_; }
  /// Set when the reading thread stopped on an error (e.g. the device was unplugged).
  std::string error() const;

private:
  void run();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Sink sink_;
  MicrophoneOptions options_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  int device_rate_ = kSampleRate;
  std::string device_name_;
};

/// Plays short sounds on the default output without blocking the caller. When there is no
/// output device, available() is false, why() says so and play() does nothing.
class SoundPlayer {
public:
  /// Opens the default output; never throws (see available()).
  SoundPlayer();
  ~SoundPlayer();
  SoundPlayer(const SoundPlayer&) = delete;
  SoundPlayer& operator=(const SoundPlayer&) = delete;
  bool available() const { return available_; }
  const std::string& why() const { return why_; }
  /// Queues `sound` for the player's thread and returns at once.
  void play(const Pcm& sound);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool available_ = false;
  std::string why_;
};

}  // namespace semcage::voice
