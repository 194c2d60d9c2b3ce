#pragma once
// Offline recognition of the command language with PocketSphinx (CMU, 5prealpha API), fed a
// 16 kHz mono int16 stream, split into utterances by the VAD, with a rejection model so that
// speech that is not a command does nothing.
//
// Rejection: the search graph is the command grammar in parallel with a garbage model, an
// unconstrained loop of the acoustic model's phones (R. C. Rose and D. B. Paul, "A hidden
// Markov model based keyword recognition system", ICASSP 1990; J. G. Wilpon et al.,
// "Automatic recognition of keywords in unconstrained speech using hidden Markov models",
// IEEE TASSP 38(11), 1990). Every utterance is explained either as one complete command or as
// a free phone sequence (or the first words of an unfinished command followed by one); the
// loop pays `garbage_phone_penalty` per phone, so a command wins only when its words fit the
// sound better than any phone string does by that margin. This is
// the likelihood-ratio test of utterance verification (Jiang, "Confidence measures for speech
// recognition: a survey", Speech Communication 45, 2005, §3) computed inside one search pass,
// so it costs no second decode after the endpoint. The penalty follows the speech-to-noise ratio
// of the recent utterances (two searches, one chosen at each utterance's start), and the decoder
// hears the stream through a noise suppressor (denoise.h). docs/voice.md has the measurements.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "semcage/voice/command_queue.h"
#include "semcage/voice/denoise.h"
#include "semcage/voice/grammar.h"
#include "semcage/voice/vad.h"
#include "semcage/voice/wav.h"

namespace semcage::voice {

/// The voice stack cannot run (no model, no microphone, a PocketSphinx call failed). The
/// message says what is missing and how to get it; the rest of the program carries on.
class VoiceError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// How speech that is not a command is turned away (see the top of this file).
enum class Rejection {
  None,         ///< plain grammar: every utterance becomes some command (the issue's baseline)
  GarbageLoop,  ///< grammar in parallel with a phone loop (the default)
};

/// Every setting of the recogniser; the defaults are the measured ones (docs/voice.md).
struct RecognizerOptions {
  /// The directory holding en-us/ (Debian: /usr/share/pocketsphinx/model, pkg-config's
  /// `modeldir` of pocketsphinx). Empty: the directory found at build time, or the
  /// SEMCAGE_POCKETSPHINX_MODELDIR environment variable when set.
  std::string model_dir;
  Rejection rejection = Rejection::GarbageLoop;
  /// Natural-log penalty per phone of the garbage loop, and for entering it, before the
  /// language weight. Higher accepts more. 1.0 was chosen on a development set of voices and
  /// sentences the test suite does not use (docs/voice.md has the trade-off measured).
  double garbage_phone_penalty = 1.0;
  double garbage_entry_penalty = 0.0;
  /// Extra natural-log cost (before the language weight) for leaving the command tree
  /// part-way: after the first words of an unfinished command the rest of the utterance may be
  /// explained by the phone loop instead, so "previously" is weighed as "previous" + a free
  /// phone string against "previous level", the mismatch judged on the words that differ.
  /// Never after a complete command (a trailing breath would take real commands). 8 was chosen
  /// on the development set (docs/voice.md: 0 rejects most but costs a quarter of the
  /// commands; 10 and above change nothing). NaN: the loop explains whole utterances only.
  double garbage_escape_penalty = 8.0;
  /// The penalty for an utterance when the speech so far stands at least quiet_snr_db over the
  /// VAD's noise floor (the previous utterances' peak level against the floor; the first
  /// utterance of a stream gets garbage_phone_penalty). In quiet, commands keep their acoustic
  /// scores and a cheaper loop rejects more near misses; under noise the same cheap loop would
  /// take real commands too. Development set: 0.5 in quiet rejected 70 % of out-of-grammar
  /// speech at 96 % recognised, against 63 % at 1.0 (docs/voice.md). NaN: one penalty always.
  double quiet_garbage_phone_penalty = 0.5;
  double quiet_snr_db = 25.0;
  /// The grammar-aware endpoint: while the VAD hears quiet, the best path so far is looked at,
  /// and when it is a whole command that no other command extends ("hide cage", "level five";
  /// not "select", which "select part ..." extends) the utterance ends after this many quiet
  /// frames (10 ms each) instead of the VAD's 300 ms. In quiet only (the speech at least
  /// quiet_snr_db over the floor): under noise the weak end of a word sinks under the VAD's
  /// threshold with the pause, and "saves" ended as "save". 0: the VAD's hangover always.
  int complete_hangover_frames = 12;
  /// ... and while the best path is the start of a command that is not a command yet ("select
  /// part"), in quiet or not, the VAD waits this many quiet frames for the rest: people pause
  /// before a part's name (measured: with 450 ms before the name 85 % of part commands are
  /// one right command, 0 % without; docs/voice.md has what it costs). 0: the VAD's hangover.
  int prefix_hangover_frames = 60;
  /// A breath/noise filler may come before and after a command (never inside the garbage loop).
  bool edge_noise_filler = true;
  /// An accepted command is rejected when more of the VAD's utterance than this (seconds, its
  /// preroll included) lies outside its words. The silence and noise fillers around a command
  /// have no length limit of their own, and on long human sentences (pocketsphinx-testdata's
  /// LibriVox readings) one of them absorbed seconds of speech around a short command that
  /// fitted the last words: "... to do for them" was "undo". Pauses between a command's words
  /// and a breath before or after it stay well under this (development set: at most 0.34 s).
  /// NaN: no limit.
  double max_speech_outside_command_s = 1.2;
  /// ... and when more than this (seconds) of the VAD's speech follows its last word: "stop it
  /// now" is no "stop". The development set's commands had at most 0.13 s after their words.
  /// NaN: no limit.
  double max_speech_after_command_s = 0.3;
  VadOptions vad;
  /// White noise at this RMS level (dBFS) is added to what the decoder hears (not to what
  /// the VAD measures). The acoustic model was trained on recordings with a noise floor;
  /// digitally silent pauses -- synthetic speech, a headset's noise suppression, a muted
  /// mixer -- otherwise wreck its noise and mean estimates (measured: "select" between exact
  /// zeros is rejected, at -55 dBFS of added noise it is recognised). NaN turns it off.
  double noise_floor_dbfs = -55.0;
  /// Stationary noise is suppressed in what the decoder hears (denoise.h; the VAD measures the
  /// input as it is). Costs denoise.latency() samples (16 ms) of the utterance's last quiet.
  bool denoise = true;
  DenoiseOptions denoise_options;
  /// The user's enrolment: the directory of the acoustic model adapted to their voice and room
  /// (adaptation.h writes it), loaded instead of the stock one. Empty: the model as trained. One
  /// that does not fit the model is refused, naming the file (VoiceError).
  std::string adaptation;
  /// The garbage penalties (in quiet and under noise) that replace the two above with an
  /// enrolment: the adapted model fits commands so much better that a cheaper loop keeps them
  /// and rejects more. Development set, enrolled: -0.5 recognised 93.9 % and rejected 75.0 %,
  /// against 96.2 / 69.0 % with the stock penalties and 87.5 / 74.5 % not enrolled
  /// (docs/voice.md). NaN: the stock penalties.
  double enrolled_garbage_phone_penalty = -0.5;
  double enrolled_quiet_garbage_phone_penalty = -0.5;
  /// Extra PocketSphinx arguments ("-beam", "1e-60"), applied last (for tuning).
  std::vector<std::pair<std::string, std::string>> decoder_args;
  /// Decode each utterance whole at its endpoint (batch cepstral mean normalisation) instead
  /// of while it is spoken: more latency.
  bool whole_utterance = false;
  /// Decode a stream's first utterance again at its endpoint, against its own cepstral mean
  /// (see Recognizer::feed). Off only to measure what it gains.
  bool first_utterance_second_pass = true;
  /// Keep each utterance's samples in Recognition::audio (for --dump-utterances, tests).
  bool keep_audio = false;
  /// PocketSphinx's own log; empty silences it.
  std::string decoder_log;
};

/// One utterance, recognised or not.
struct Recognition {
  bool accepted = false;
  std::string phrase;                             ///< the grammar words heard (accepted), or what was heard instead
  std::string command_text;                       ///< parse_command text when accepted
  std::string reason;                             ///< why it was rejected
  std::int64_t start_sample = 0, end_sample = 0;  ///< in the fed stream (16 kHz)
  double decode_ms = 0.0;                         ///< from the endpoint (the VAD closing the utterance) to this result
  int score = 0;                                  ///< PocketSphinx path score (log base 1.0001, scaled)
  double snr_db = 0.0;                 ///< the speech-to-noise estimate that chose the penalty (NaN: none yet)
  double garbage_phone_penalty = 0.0;  ///< the penalty this utterance was decoded with
  std::vector<std::int16_t> audio;     ///< what the decoder was given, when keep_audio
  /// The stream's first utterance: heard while it was spoken against the acoustic model's
  /// initial cepstral mean, then decoded again against its own (see Recognizer::feed).
  bool second_pass = false;
  /// A command's words against the VAD's speech (seconds; NaN for a clip, or when no command
  /// was heard): the speech they leave to the fillers around and between them, and after them.
  double speech_outside_words_s = std::numeric_limits<double>::quiet_NaN();
  double speech_after_words_s = std::numeric_limits<double>::quiet_NaN();
};

/// The default model directory: $SEMCAGE_POCKETSPHINX_MODELDIR, else the one found at build time.
std::string default_model_dir();

/// Command recognition on one 16 kHz stream (see the top of this file), fed by one thread.
class Recognizer {
public:
  /// Loads the acoustic model and the pronouncing dictionary (the model's cmudict unless one is
  /// given). Throws VoiceError when the model directory or its files are missing.
  explicit Recognizer(RecognizerOptions options = {},
                      std::shared_ptr<const PronouncingDictionary> dictionary = nullptr);
  ~Recognizer();
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  /// The dictionary grammars for this recogniser must be built with.
  const PronouncingDictionary& dictionary() const { return *dictionary_; }
  std::shared_ptr<const PronouncingDictionary> shared_dictionary() const { return dictionary_; }

  /// Makes `grammar` the language (call again when another model is loaded). An utterance in
  /// progress is abandoned. Throws VoiceError when PocketSphinx refuses the search graph.
  void set_grammar(const Grammar& grammar);
  const Grammar& grammar() const { return grammar_; }

  /// Feeds samples (16 kHz mono); every utterance they complete is reported to `on_result`
  /// and, when accepted and a queue is attached, pushed there. Returns how many were completed.
  ///
  /// The decoder normalises each utterance by the cepstral mean of the utterances before it
  /// (it decodes while the user speaks, before the utterance's own mean is known). The first
  /// utterance of a stream has none before it and would be heard against the model's training
  /// mean -- measured: lone commands in a fresh stream were rejected for 16 of 24 espeak-ng
  /// voices and speeds ("undo" 23 of 24). So that one is decoded a second time, at its
  /// endpoint, against its own mean (Recognition::second_pass); the ones after it are not. Throws
  /// VoiceError when set_grammar was not called (at the first speech).
  int feed(const std::int16_t* samples, std::size_t n);
  /// Ends the utterance now (the end of a file, a push-to-talk key released): one still open is
  /// decoded at once. More audio may follow.
  int flush();
  /// Not listening (push-to-talk with the key up), the recogniser is still fed: the VAD's noise
  /// floor and the denoiser's noise estimate follow the room, but no utterance starts, so
  /// speech that begins the moment the key goes down is heard against the room (a stream that
  /// starts with speech has nothing to learn it from: "hide cage" from the first sample is
  /// rejected). Call between utterances (after flush()).
  void set_listening(bool listening) { vad_.set_muted(!listening); }
  bool listening() const { return !vad_.muted(); }
  /// Starts a new stream: sample positions count from 0 again, the noise floor and the
  /// cepstral mean are relearnt, an utterance in progress is abandoned.
  void reset_stream();

  /// Called on the feeding thread with every utterance's result, accepted or not (unset: not called).
  std::function<void(const Recognition&)> on_result;
  /// Accepted commands are pushed to `queue` too (not owned; nullptr: none).
  void attach_queue(CommandQueue* queue) { queue_ = queue; }

  bool in_speech() const { return vad_.in_speech(); }              ///< an utterance is open
  double input_level_db() const { return input_db_; }              ///< dBFS RMS of the last block fed
  double noise_floor_db() const { return vad_.noise_floor_db(); }  ///< the VAD's, dBFS
  std::int64_t samples_fed() const { return fed_; }                ///< since the stream began
  const RecognizerOptions& options() const { return options_; }

  /// Decodes one whole utterance (no VAD), for tests and replay of pre-cut clips. Throws VoiceError
  /// when set_grammar was not called.
  Recognition recognize_utterance(const std::int16_t* samples, std::size_t n);

private:
  struct Impl;
  int handle(std::vector<VadEvent>& events, double call_start_ms);
  /// `measured`: [start, end) is the VAD's speech (not a clip given whole).
  Recognition finish(std::int64_t start, std::int64_t end, bool measured);
  struct SpeechSpan {
    double frames = std::numeric_limits<double>::quiet_NaN();  ///< the VAD's speech, 10 ms frames
    double hangover_frames = 0.0;                              ///< quiet decoded after it
  };
  void read_hypothesis(Recognition& r, SpeechSpan speech);
  void steer_endpoint();

  RecognizerOptions options_;
  std::shared_ptr<const PronouncingDictionary> dictionary_;
  std::unique_ptr<Impl> impl_;
  Grammar grammar_;
  VoiceActivityDetector vad_;
  CommandQueue* queue_ = nullptr;
  std::int64_t fed_ = 0;
  bool in_utterance_ = false;
  std::uint32_t noise_state_ = 2463534242u;  ///< xorshift32, reset with the stream
  std::vector<std::int16_t> noisy_;          ///< scratch: samples with the noise floor added
  std::vector<std::int16_t> kept_;           ///< the open utterance's samples, as decoded
  // What the decoder hears: the stream, denoised (or as it is), kept from a little before the
  // VAD's preroll so that an utterance's samples can be taken from it by stream position. The
  // VAD measures the input itself: on the denoiser's output, whose residual noise fluctuates,
  // it could not find the ends of utterances (measured: consecutive commands merged).
  Denoiser denoiser_;
  std::vector<std::int16_t> heard_;
  std::int64_t heard_start_ = 0;    ///< stream position of heard_[0]
  std::int64_t utterance_end_ = 0;  ///< stream position after the VAD's last utterance sample
  std::int64_t decoded_to_ = 0;     ///< stream position after the last sample decoded
  double input_db_ = -200.0;        ///< the last block's level
  double speech_level_db_ = std::numeric_limits<double>::quiet_NaN();  ///< recent utterances' peak (VAD band)
  double snr_db_ = 0.0, penalty_ = 0.0;                                ///< the open utterance's
  void hear(const std::int16_t* samples, std::size_t n);
  void decode_heard();
  void decode(const std::int16_t* samples, std::size_t n);
};

}  // namespace semcage::voice
