#include "semcage/voice/live_enrolment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "semcage/core/error.h"
#include "semcage/voice/adaptation.h"
#include "semcage/voice/audio_source.h"
#include "semcage/voice/grammar.h"
#include "semcage/voice/recognizer.h"

namespace semcage::voice {

namespace {

// A sentence takes about a third of a second a word; much less is a cough or half of it.
constexpr double kMinSecondsPerWord = 0.12;
constexpr auto kJoinSamples = static_cast<std::int64_t>(kEnrolmentJoinSeconds * kSampleRate);

std::size_t words(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), ' ')) + 1; }

}  // namespace

struct LiveEnrolment::Impl {
  LiveEnrolmentOptions options;
  std::unique_ptr<Recognizer> recognizer;  // used on the source's thread only
  std::unique_ptr<AudioSource> source;
  std::thread estimator;
  std::int64_t fed = 0;  // samples fed to the recogniser (source thread)
  std::atomic<bool> hearing{false};

  mutable std::mutex mutex;  // guards the members below
  Stage stage = Stage::Reading;
  std::vector<EnrolmentUtterance> taken;
  Recognition pending;  // pieces of the sentence being read
  bool have_pending = false;
  std::size_t again = 0;
  std::string message, source_name;

  void fail(const std::string& why) {
    std::lock_guard lock(mutex);
    stage = Stage::Failed;
    message = why;
  }

  // Caller holds the mutex.
  void take_pending() {
    if (!have_pending) return;
    have_pending = false;
    const std::string& prompt = options.prompts[taken.size()];
    const double seconds = double(pending.audio.size()) / kSampleRate;
    if (seconds < kMinSecondsPerWord * double(words(prompt))) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "that was %.1f s, too short for the sentence: again, please", seconds);
      message = buf;
      ++again;
      return;
    }
    taken.push_back({prompt, std::move(pending.audio)});
    message = "sentence " + std::to_string(taken.size()) + " taken";
    if (taken.size() == options.prompts.size()) {
      stage = Stage::Estimating;
      message = "adapting the model to your voice ...";
      estimator = std::thread([this] { estimate(); });
    }
  }

  void estimate() {
    if (source) source->stop();  // from this thread: the source's own is joined
    std::vector<EnrolmentUtterance> utts;
    {
      std::lock_guard lock(mutex);
      utts = taken;
    }
    try {
      const EnrolmentReport r = estimate_adaptation(utts, options.out_dir, options.model_dir);
      char buf[256];
      std::snprintf(buf, sizeof buf, "enrolled: the model is adapted to %d sentences (%.1f s of speech)", r.utterances,
                    r.seconds);
      std::lock_guard lock(mutex);
      stage = Stage::Done;
      message = buf;
      for (const auto& s : r.skipped) message += "; skipped: " + s;
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }

  void block(const std::int16_t* s, std::size_t n) {
    {
      std::lock_guard lock(mutex);
      if (stage != Stage::Reading) return;
    }
    recognizer->feed(s, n);  // may call on_result, which takes the mutex
    fed += static_cast<std::int64_t>(n);
    hearing = recognizer->in_speech();
    std::lock_guard lock(mutex);
    if (stage == Stage::Reading && have_pending && !hearing && fed - pending.end_sample >= kJoinSamples) take_pending();
  }

  void piece(const Recognition& r) {
    std::lock_guard lock(mutex);
    if (stage != Stage::Reading) return;
    if (have_pending && r.start_sample - pending.end_sample < kJoinSamples) {
      pending.audio.insert(pending.audio.end(), r.audio.begin(), r.audio.end());
      pending.end_sample = r.end_sample;
    } else {
      take_pending();
      if (stage != Stage::Reading) return;
      pending = r;
      have_pending = true;
    }
  }

  void end_of_recording() {
    recognizer->flush();
    hearing = false;
    std::lock_guard lock(mutex);
    if (stage != Stage::Reading) return;
    take_pending();
    if (stage != Stage::Reading) return;
    stage = Stage::Failed;
    message = options.wav_path + ": the recording ended after " + std::to_string(taken.size()) + " of " +
              std::to_string(options.prompts.size()) + " sentences; " + options.out_dir + " is unchanged";
  }
};

LiveEnrolment::LiveEnrolment(LiveEnrolmentOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  if (m.options.prompts.empty()) m.options.prompts = enrolment_prompts();
  try {
    if (m.options.out_dir.empty()) throw VoiceError("enrolment: no directory to write it to");
    AudioSourceOptions so;
    so.microphone = m.options.microphone;
    so.wav_path = m.options.wav_path;
    so.realtime = false;  // a recording is read as fast as it is decoded: nothing waits for it
    so.device = m.options.device;
    if (!so.microphone) so.wav = read_wav_16k(so.wav_path);  // before the model loads
    RecognizerOptions ropt;
    ropt.model_dir = m.options.model_dir;
    m.recognizer = std::make_unique<Recognizer>(enrolment_options(ropt));
    m.recognizer->set_grammar(build_grammar(m.recognizer->dictionary(), nullptr));
    m.recognizer->on_result = [&m](const Recognition& r) { m.piece(r); };
    m.source = std::make_unique<AudioSource>(
        std::move(so), [&m](const std::int16_t* s, std::size_t n) { m.block(s, n); }, [&m] { m.end_of_recording(); });
    std::lock_guard lock(m.mutex);
    m.source_name = m.source->name();
    m.message = "read each sentence aloud where you will work, then pause";
  } catch (const std::exception& e) {
    m.source.reset();
    m.fail(e.what());
  }
}

LiveEnrolment::~LiveEnrolment() {
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.mutex);
    if (m.stage == Stage::Reading) m.stage = Stage::Failed;  // no more sentences taken
  }
  if (m.source) m.source->stop();
  if (m.estimator.joinable()) m.estimator.join();
}

LiveEnrolment::Status LiveEnrolment::status() const {
  const Impl& m = *impl_;
  Status s;
  s.level_db = m.source ? m.source->level_db() : -200.0;
  s.hearing = m.hearing;
  s.out_dir = m.options.out_dir;
  s.total = m.options.prompts.size();
  std::lock_guard lock(m.mutex);
  s.stage = m.stage;
  s.read = m.taken.size();
  s.again = m.again;
  if (s.stage == Stage::Reading && s.read < s.total) s.prompt = m.options.prompts[s.read];
  s.message = m.message;
  if (s.stage == Stage::Reading && m.source && !m.source->error().empty()) {  // the microphone went away
    s.stage = Stage::Failed;
    s.message = m.source->error() + "; " + m.options.out_dir + " is unchanged";
  }
  s.source = m.source_name;
  return s;
}

}  // namespace semcage::voice
