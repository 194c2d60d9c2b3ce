#pragma once
// Enrolment while the user reads (adaptation.h has the method): the sentences are shown one at a
// time, each is cut from the microphone (or a recording) as it is read, and when the last is in,
// the model is adapted on a thread of its own. For a front end's panel, polled once a frame;
// nothing here blocks the caller.
//
//   voice::LiveEnrolment enrol({.out_dir = state_dir + "/voice-enrolment"});
//   // each frame:
//   const auto st = enrol.status();
//   show(st.read + 1, st.total, st.prompt, st.message);     // "3/30  The ship sailed ..."
//   if (st.stage == voice::LiveEnrolment::Stage::Done) voice_options.adaptation = st.out_dir;
//
// A sentence is what the recogniser's VAD hears between pauses; pieces less than 0.4 s apart are
// one sentence (as in enrolment_utterances), and one much shorter than its words need (a cough,
// half a sentence) is asked for again. A misreading is mended by starting over.

#include <memory>
#include <string>
#include <vector>

namespace semcage::voice {

/// Where the sentences are heard and where the enrolment goes.
struct LiveEnrolmentOptions {
  bool microphone = true;  ///< false: read the sentences from `wav_path`, as fast as it is decoded
  std::string wav_path;
  int device = -1;                   ///< microphone: PortAudio device index, -1 the default input
  std::string model_dir;             ///< PocketSphinx models; empty: the one found at build time
  std::string out_dir;               ///< where the enrolment goes (replaced only when the new one is complete)
  std::vector<std::string> prompts;  ///< empty: enrolment_prompts()
};

/// One enrolment, from the first sentence read to the adapted model (see the top of this file).
class LiveEnrolment {
public:
  /// Starts listening. Never throws: a missing model, microphone or WAV is stage Failed, with
  /// the message.
  explicit LiveEnrolment(LiveEnrolmentOptions options);
  ~LiveEnrolment();  ///< stops listening and waits for an adaptation in progress
  LiveEnrolment(const LiveEnrolment&) = delete;
  LiveEnrolment& operator=(const LiveEnrolment&) = delete;

  /// Where the enrolment stands.
  enum class Stage {
    Reading,     ///< waiting for sentence `read` + 1
    Estimating,  ///< all read; the model is being adapted (a few seconds)
    Done,        ///< `out_dir` holds the enrolment
    Failed,      ///< `message` says why; an earlier enrolment in `out_dir` is unchanged
  };
  /// What a front end's panel shows.
  struct Status {
    Stage stage = Stage::Reading;
    std::size_t read = 0, total = 0;  ///< sentences taken, of how many
    std::size_t again = 0;            ///< readings too short for their sentence, asked for again
    std::string prompt;               ///< the sentence to read now (Reading)
    std::string message;              ///< feedback on the last sentence, the result, or the error
    std::string source;               ///< the microphone's name, or the WAV's path
    double level_db = -200.0;         ///< dBFS RMS of the latest 20 ms of input
    bool hearing = false;             ///< an utterance is open
    std::string out_dir;
  };
  /// The state now (a copy taken under a lock: poll it once a frame).
  Status status() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semcage::voice
