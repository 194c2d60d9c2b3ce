#pragma once
// Voice commands for a front end, in one object: the recogniser, its command queue and an audio
// source (the microphone, or a WAV file fed at real-time pace), on threads of their own. The UI
// thread polls accepted commands as parse_command text once a frame and reads the level meter,
// the "listening" light and the last phrase heard; nothing here blocks it.
//
//   voice::VoiceInput voice({.source = voice::VoiceInputOptions::Source::Microphone});
//   if (!voice.ok()) status_line(voice.error());               // the editor goes on without voice
//   voice.set_model(&project.parts, output_path);              // after each model load
//   // each frame:
//   while (auto text = voice.poll()) run_command(*text);       // `select part "Index finger"`
//   voice.set_push_to_talk(key_held);                          // in push-to-talk mode
//
// The header names no PocketSphinx or PortAudio type (the implementation is behind a pointer),
// so including it costs a front end nothing but the standard library.

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace semcage {
struct PartHierarchy;
}

namespace semcage::voice {

/// Where voice input listens, and what it loads.
struct VoiceInputOptions {
  enum class Source {
    Microphone,  ///< the default input device (or `device`), through PortAudio
    WavFile,     ///< `wav_path`, fed in 20 ms blocks at real-time pace (the editor's --voice-wav)
  };
  Source source = Source::Microphone;
  std::string wav_path;
  /// WavFile only: false feeds the file as fast as the recogniser takes it (tests).
  bool realtime = true;
  /// false: always listening, the VAD finds the utterances. true: audio is heard only while
  /// set_push_to_talk(true) is in force; releasing the key ends the utterance at once.
  bool push_to_talk = false;
  int device = -1;                       ///< microphone: PortAudio device index, -1 the default input
  std::string model_dir;                 ///< PocketSphinx models; empty: the one found at build time
  std::string adaptation;                ///< the user's enrolment (semcage-voice --enrol); empty: none
  std::string save_path = "edited.obj";  ///< what the spoken "save" writes (see set_model)
  /// The model's parts, for the grammar from the first block of audio on (set_model() later
  /// replaces it; a WAV fed faster than real time could otherwise start before it). Not owned;
  /// used only in the constructor.
  const PartHierarchy* parts = nullptr;
  bool earcon = true;  ///< the acknowledgement chirp, where there is a sound output
};

/// Voice commands for one front end (see the top of this file).
class VoiceInput {
public:
  /// Starts listening. Never throws for a missing piece (no model directory, no microphone, an
  /// unreadable WAV): ok() is false and error() says what is missing and how to get it.
  explicit VoiceInput(VoiceInputOptions options = {});
  ~VoiceInput();
  VoiceInput(const VoiceInput&) = delete;
  VoiceInput& operator=(const VoiceInput&) = delete;

  /// False when voice could not start, or stopped (the microphone was unplugged).
  bool ok() const;
  /// One message saying why not ok() (empty while ok), e.g. "no microphone: PortAudio finds no
  /// input device ..." or "take.wav: cannot open ...".
  std::string error() const;
  /// What is being listened to: "#3 USB mic (ALSA) at 48000 Hz" or the WAV's path.
  std::string source_name() const;

  /// Rebuilds the grammar for a newly loaded model: the fixed vocabulary plus the part names of
  /// `parts` (nullptr: none), and "save" writing `save_path`. Callable from any thread; the
  /// recogniser takes the new grammar before its next block of audio. Returns one line per part
  /// name that cannot be said (not in the pronouncing dictionary) and per guess made.
  std::vector<std::string> set_model(const PartHierarchy* parts, const std::string& save_path);

  /// The next accepted command as parse_command text (`hide cage`, `select part "Thumb"`), or
  /// nullopt when there is none now. For the UI thread, once a frame.
  std::optional<std::string> poll();

  /// Push-to-talk: the key is down (audio is heard) or up (the utterance ends now). Ignored
  /// while always listening.
  void set_push_to_talk(bool held);
  /// Switches between push-to-talk (true) and always listening (false).
  void set_push_to_talk_mode(bool push_to_talk);
  bool push_to_talk_mode() const;

  /// dBFS RMS of the latest 20 ms of input, heard or not: the level meter.
  double input_level_db() const;
  /// True while an utterance is open (the "listening" light).
  bool in_speech() const;
  /// The last utterance: the phrase recognised ("hide cage"), or why it was not a command
  /// ("(not a command)", "(incomplete: select part)"). Empty before the first.
  std::string last_phrase() const;

  /// WavFile: the whole file has been heard and decoded. Always false for the microphone.
  bool finished() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semcage::voice
