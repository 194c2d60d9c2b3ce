// The targets of issue 4, measured on speech generated here (espeak-ng + sox): several voices
// and speeds, clean and under white noise at +6 dB SNR, fed as one continuous stream per
// condition through the VAD and the recogniser in 20 ms blocks, as a microphone would.
//
//   >= 97 % of in-grammar utterances recognised as the right command
//   >= 90 % of out-of-grammar utterances (ordinary sentences and near-miss words) rejected
//   <= 50 ms from the endpoint of an utterance to its command
//
// are printed as met / NOT MET; the assertions are regression floors (see the test below).
//
// The voices and sentences here are the TEST set; the garbage penalty was tuned on a separate
// DEV set (other voices, other sentences), selectable for re-tuning with
//   SEMCAGE_VOICE_SET=dev SEMCAGE_VOICE_PENALTY=2.5 semcage_voice_tests --gtest_filter='VoiceAccuracy.*'
// SEMCAGE_VOICE_REPORT=file.tsv writes every utterance's outcome.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

#include "speech_corpus.h"
#include "semcage/voice/adaptation.h"
#include "semcage/voice/grammar.h"
#include "semcage/voice/recognizer.h"

namespace semcage::voice {
namespace {

using test::Voice;

constexpr double kNoLimit = std::numeric_limits<double>::quiet_NaN();

// The hand of the paper (the authors' hand.triant): the most part names, several that share
// words ("... finger"), and five "Nail"s.
PartHierarchy hand_parts() {
  PartHierarchy h;
  auto add = [&](const std::string& tag, int parent) {
    Part p;
    p.tag = tag;
    p.parent = parent;
    p.level = parent < 0 ? 0 : h.parts[static_cast<std::size_t>(parent)].level + 1;
    p.path = parent < 0 ? tag : h.parts[static_cast<std::size_t>(parent)].path + "/" + tag;
    h.parts.push_back(p);
    if (parent >= 0) h.parts[static_cast<std::size_t>(parent)].children.push_back(int(h.parts.size()) - 1);
    return int(h.parts.size()) - 1;
  };
  const int hand = add("Hand", -1);
  std::vector<int> fingers;
  for (const char* f : {"Little finger", "Ring finger", "Medium finger", "Index finger", "Thumb"})
    fingers.push_back(add(f, hand));
  add("Wrist", hand);
  add("Palm", hand);
  for (const int f : fingers) add("Nail", f);
  return h;
}

struct Set {
  std::vector<Voice> voices;
  std::vector<std::string> in_grammar;   ///< spoken text; the expected command is the grammar's
  std::vector<std::string> sentences;    ///< ordinary speech
  std::vector<std::string> near_misses;  ///< sounds like a command, is not one
};

const std::vector<std::string> kCommands = {"select",
                                            "discard",
                                            "level zero",
                                            "level one",
                                            "level two",
                                            "level three",
                                            "level four",
                                            "level five",
                                            "level six",
                                            "level seven",
                                            "level eight",
                                            "level nine",
                                            "next level",
                                            "previous level",
                                            "hide cage",
                                            "show cage",
                                            "hide control points",
                                            "show control points",
                                            "undo",
                                            "redo",
                                            "reset",
                                            "save",
                                            "stop",
                                            "select part index finger",
                                            "discard part thumb",
                                            "select part little finger",
                                            "select part ring finger",
                                            "discard part palm",
                                            "select part wrist",
                                            "select part medium finger",
                                            "select part thumb nail",
                                            "select part nail two",
                                            "discard part hand"};

Set test_set() {
  Set s;
  s.voices = {{"en-us", 160}, {"en-gb", 140}, {"en-us+f3", 175}, {"en-gb-x-rp+m3", 150}};
  s.in_grammar = kCommands;
  s.sentences = {"what time is it",
                 "i think we should go to lunch",
                 "the weather is nice today",
                 "can you hear me",
                 "please pass the salt",
                 "turn it a bit to the left",
                 "that looks much better now",
                 "where did i put my glasses",
                 "let me think about it",
                 "okay that is enough for today",
                 "could you make it bigger",
                 "move the finger up a little"};
  s.near_misses = {"collect",
                   "elect",
                   "selected",
                   "discarded",
                   "level eleven",
                   "unto",
                   "radio",
                   "receipt",
                   "reside",
                   "shower",
                   "cabbage",
                   "hide page",
                   "show cake",
                   "next lever",
                   "stopwatch",
                   "undo that",
                   "select part banana",
                   "safe",
                   "redone",
                   "level"};
  return s;
}

Set dev_set() {
  Set s;
  s.voices = {{"en-gb-scotland", 160}, {"en-us+m2", 150}, {"en-gb+f2", 170}, {"en-us-nyc", 145}};
  s.in_grammar = kCommands;
  s.sentences = {"good morning everyone",
                 "i am not sure about that",
                 "this is a really long sentence about nothing",
                 "put it over there",
                 "thank you very much",
                 "how are you doing",
                 "the cat sat on the mat",
                 "we need more coffee",
                 "is the meeting at noon",
                 "make the hand a little smaller"};
  s.near_misses = {"connect", "deselect", "discount",  "lever",     "revel two",   "undone",     "ready",  "recess",
                   "saves",   "stock",    "hike cage", "show page", "next letter", "previously", "control"};
  return s;
}

struct Outcome {
  std::string condition, text, expected, got, reason;
  bool in_grammar = false, sentence = false, ok = false;
  double decode_ms = -1.0;
  double snr_db = 0.0, penalty = 0.0;       ///< of the (first) utterance found in the clip
  double speech_end_ms = -1.0;              ///< end of the clip's speech to its command
  double outside_s = -1.0, after_s = -1.0;  ///< speech outside / after the words of its command
};

struct Results {
  std::vector<Outcome> outcomes;
  int spurious = 0;  ///< accepted commands in the pauses, matching no utterance
  std::string skip;  ///< why the measurement could not run
  double seconds_of_audio = 0.0, wall_s = 0.0;

  double rate(bool in_grammar, int noisy = -1, int sentence = -1) const {
    int n = 0, ok = 0;
    for (const auto& o : outcomes) {
      if (o.in_grammar != in_grammar) continue;
      if (noisy >= 0 && (o.condition.find("noise") != std::string::npos) != bool(noisy)) continue;
      if (sentence >= 0 && o.sentence != bool(sentence)) continue;
      ++n;
      ok += o.ok;
    }
    return n ? double(ok) / n : 0.0;
  }
  int count(bool in_grammar) const {
    return static_cast<int>(
        std::count_if(outcomes.begin(), outcomes.end(), [&](const Outcome& o) { return o.in_grammar == in_grammar; }));
  }
};

// Under AddressSanitizer the suite checks memory, not accuracy: one voice (both conditions) goes
// through the same code, and the CI's sanitizer run stays short.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

/// The noise of the noisy streams: white, or SEMCAGE_VOICE_NOISE=pink (a measurement for the
/// docs; the targets are for white noise).
test::NoiseColour noise_colour() {
  return env("SEMCAGE_VOICE_NOISE") && std::string(env("SEMCAGE_VOICE_NOISE")) == "pink" ? test::NoiseColour::Pink
                                                                                         : test::NoiseColour::White;
}

/// The set the run measures: SEMCAGE_VOICE_SET=dev chooses the development set.
Set chosen_set() {
  return env("SEMCAGE_VOICE_SET") && std::string(env("SEMCAGE_VOICE_SET")) == "dev" ? dev_set() : test_set();
}

/// The clips of `texts` in every voice, in `dir` or in SEMCAGE_VOICE_CACHE (kept between runs).
std::vector<std::vector<Pcm>> clips_of(const std::vector<Voice>& voices, const std::vector<std::string>& texts,
                                       const test::TempDir& dir) {
  const char* cache = env("SEMCAGE_VOICE_CACHE");
  if (cache) std::filesystem::create_directories(cache);
  return test::synthesize(voices, texts, cache ? std::string(cache) : dir.path());
}

/// Feeds `pcm` in 20 ms blocks, as a microphone delivers it, then ends the stream.
void feed_all(Recognizer& rec, const Pcm& pcm) {
  for (std::size_t i = 0; i < pcm.samples.size(); i += 320)
    rec.feed(pcm.samples.data() + i, std::min<std::size_t>(320, pcm.samples.size() - i));
  rec.flush();
}

/// The same measurement with two option sets, on two recognisers that share one dictionary and
/// run in parallel; `skip` says why there are none.
struct Compared {
  std::unique_ptr<Recognizer> with, without;
  std::string skip;
};
Compared load_compared(const RecognizerOptions& with, const RecognizerOptions& without) {
  Compared c;
  if (kSanitized)
    c.skip = "accuracy is not measured under the sanitizers";
  else if (!test::have_program("espeak-ng") || !test::have_program("sox"))
    c.skip = "espeak-ng and sox are needed to make test speech (apt-get install espeak-ng sox)";
  if (!c.skip.empty()) return c;
  try {
    c.with = std::make_unique<Recognizer>(with);
    c.without = std::make_unique<Recognizer>(without, c.with->shared_dictionary());
  } catch (const VoiceError& e) {
    c.skip = e.what();
  }
  return c;
}
template <class Rate>
std::pair<double, double> rates(Compared& c, Rate rate) {
  double without = 0.0;
  std::thread other([&] { without = rate(*c.without, false); });
  const double with = rate(*c.with, true);
  other.join();
  return {with, without};
}

/// Where the speech in a clip ends: the end of its last 10 ms frame within 50 dB of its loudest
/// (espeak-ng's clips end in a few frames of digital silence).
std::int64_t speech_end(const Pcm& clip) {
  std::vector<double> e;
  for (std::size_t i = 0; i + 160 <= clip.samples.size(); i += 160) {
    double sum = 0.0;
    for (std::size_t j = 0; j < 160; ++j) sum += double(clip.samples[i + j]) * clip.samples[i + j];
    e.push_back(sum);
  }
  if (e.empty()) return 0;
  const double peak = *std::max_element(e.begin(), e.end());
  std::size_t last = 0;
  for (std::size_t k = 0; k < e.size(); ++k)
    if (e[k] >= peak * 1e-5) last = k;
  return static_cast<std::int64_t>((last + 1) * 160);
}

struct Measure {
  Rejection rejection = Rejection::GarbageLoop;
  std::size_t voices = 0;  ///< the set's first voices only (0: all of them)
  bool clean = true, noisy = true;
  /// The enrolment each (voice, noisy) stream is decoded with: its directory, or "" for none.
  std::function<std::string(std::size_t voice, bool noisy)> adaptation;
};

Results measure(const Measure& m) {
  Results res;
  if (!test::have_program("espeak-ng") || !test::have_program("sox")) {
    res.skip = "espeak-ng and sox are needed to make test speech (apt-get install espeak-ng sox)";
    return res;
  }
  RecognizerOptions ropt;
  ropt.rejection = m.rejection;
  if (const char* p = env("SEMCAGE_VOICE_PENALTY")) ropt.garbage_phone_penalty = std::stod(p);
  if (const char* e = env("SEMCAGE_VOICE_ESCAPE"))  // "off", or the cost of leaving a command part-way
    ropt.garbage_escape_penalty = std::string(e) == "off" ? std::numeric_limits<double>::quiet_NaN() : std::stod(e);
  if (const char* q = env("SEMCAGE_VOICE_QUIET")) {  // "penalty snr_db" in quiet; "off": one penalty
    if (std::string(q) == "off")
      ropt.quiet_garbage_phone_penalty = std::numeric_limits<double>::quiet_NaN();
    else
      std::istringstream(q) >> ropt.quiet_garbage_phone_penalty >> ropt.quiet_snr_db;
  }
  if (env("SEMCAGE_VOICE_WHOLE")) ropt.whole_utterance = true;
  if (const char* e = env("SEMCAGE_VOICE_ENDPOINT"))  // "complete_frames prefix_frames"; "0 0": the VAD alone
    std::istringstream(e) >> ropt.complete_hangover_frames >> ropt.prefix_hangover_frames;
  if (const char* f = env("SEMCAGE_VOICE_FLOOR")) ropt.noise_floor_dbfs = std::stod(f);
  if (const char* w = env("SEMCAGE_VOICE_AROUND")) {  // "outside_s after_s"; "off": no limits
    if (std::string(w) == "off")
      ropt.max_speech_outside_command_s = ropt.max_speech_after_command_s = kNoLimit;
    else {
      std::istringstream in(w);
      std::string outside, after;  // "nan" for no limit: std::stod reads it, operator>> does not
      in >> outside >> after;
      ropt.max_speech_outside_command_s = std::stod(outside);
      ropt.max_speech_after_command_s = std::stod(after);
    }
  }
  if (env("SEMCAGE_VOICE_NO_FILLER")) ropt.edge_noise_filler = false;
  if (const char* v = env("SEMCAGE_VOICE_VAD"))  // "onset_db offset_db hangover_frames noisy_hangover_frames"
    std::istringstream(v) >> ropt.vad.onset_db >> ropt.vad.offset_db >> ropt.vad.hangover_frames >>
        ropt.vad.noisy_hangover_frames;
  if (const char* d = env("SEMCAGE_VOICE_DENOISE")) {  // "off", or "min_gain over_subtraction"
    if (std::string(d) == "off")
      ropt.denoise = false;
    else
      std::istringstream(d) >> ropt.denoise_options.min_gain >> ropt.denoise_options.over_subtraction;
  }
  if (const char* a = env("SEMCAGE_VOICE_ARGS")) {  // "-beam 1e-60 -pbeam 1e-60": decoder tuning
    std::istringstream s(a);
    for (std::string k, v; s >> k >> v;) ropt.decoder_args.emplace_back(k, v);
  }
  std::unique_ptr<Recognizer> probe;
  try {
    probe = std::make_unique<Recognizer>(ropt);
  } catch (const VoiceError& e) {
    res.skip = e.what();
    return res;
  }
  Set set = chosen_set();
  if (m.voices > 0 && m.voices < set.voices.size()) set.voices.resize(m.voices);
  const PartHierarchy parts = hand_parts();
  const Grammar grammar = build_grammar(probe->dictionary(), &parts);

  std::vector<std::string> texts = set.in_grammar;
  texts.insert(texts.end(), set.sentences.begin(), set.sentences.end());
  texts.insert(texts.end(), set.near_misses.begin(), set.near_misses.end());
  test::TempDir dir;
  const auto t0 = std::chrono::steady_clock::now();
  const auto clips = clips_of(set.voices, texts, dir);

  // One stream per (voice, noise) condition; two recognisers in parallel.
  struct Job {
    std::size_t voice;
    double snr;
  };
  std::vector<Job> jobs;
  // "Clean" is the clips between digital zeros; SEMCAGE_VOICE_CLEAN_SNR gives it a noise floor.
  const double clean_snr = env("SEMCAGE_VOICE_CLEAN_SNR") ? std::stod(env("SEMCAGE_VOICE_CLEAN_SNR"))
                                                          : std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < set.voices.size(); ++v) {
    if (m.clean) jobs.push_back({v, clean_snr});
    if (m.noisy) jobs.push_back({v, 6.0});
  }
  std::mutex mutex;
  // Jobs are dealt out statically (worker k takes jobs k, k+2, ...); each stream starts the
  // recogniser afresh (reset_stream: noise floor and cepstral mean), so runs are identical.
  const bool two = !env("SEMCAGE_VOICE_THREADS") || std::string(env("SEMCAGE_VOICE_THREADS")) != "1";
  auto worker = [&](std::unique_ptr<Recognizer> plain, std::size_t first) {
    plain->set_grammar(grammar);
    for (std::size_t j = first; j < jobs.size(); j += two ? 2 : 1) {
      const Job job = jobs[j];
      // A stream with an enrolment gets a recogniser that loads its adapted model.
      std::unique_ptr<Recognizer> adapted;
      if (const std::string a = m.adaptation ? m.adaptation(job.voice, job.snr < 10.0) : ""; !a.empty()) {
        RecognizerOptions o = ropt;
        o.adaptation = a;
        adapted = std::make_unique<Recognizer>(o, plain->shared_dictionary());
        adapted->set_grammar(grammar);
      }
      Recognizer* rec = adapted ? adapted.get() : plain.get();
      std::vector<const Pcm*> seq;
      for (const auto& c : clips[job.voice]) seq.push_back(&c);
      const auto stream =
          test::make_stream(seq, 1.2, job.snr, 1234u + static_cast<unsigned>(job.voice), noise_colour());
      const std::string cond = set.voices[job.voice].label() + (job.snr < 10.0 ? " noise+6dB" : " clean");
      if (const char* d = env("SEMCAGE_VOICE_DUMP")) {  // the streams, for replay with semcage-voice --wav
        std::string f = cond;
        for (auto& c : f) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
        write_wav(std::string(d) + "/" + f + ".wav", stream.pcm);
      }
      std::vector<Recognition> got;
      rec->reset_stream();
      std::vector<std::int64_t> fed_at;  // the stream position whose block completed each result
      rec->on_result = [&](const Recognition& r) {
        got.push_back(r);
        fed_at.push_back(rec->samples_fed());
      };
      feed_all(*rec, stream.pcm);
      std::vector<Outcome> outs;
      std::vector<bool> used(got.size(), false);
      for (std::size_t t = 0; t < texts.size(); ++t) {
        Outcome o;
        o.condition = cond;
        o.text = texts[t];
        o.in_grammar = t < set.in_grammar.size();
        o.sentence = !o.in_grammar && t < set.in_grammar.size() + set.sentences.size();
        if (o.in_grammar) o.expected = command_text(grammar, texts[t]).value_or("?");
        // Results overlapping this clip's span (with the VAD's preroll and hangover slack).
        const auto [s0, s1] = stream.spans[t];
        std::vector<std::string> accepted;
        for (std::size_t k = 0; k < got.size(); ++k) {
          const auto& r = got[k];
          if (r.end_sample < s0 - 1600 || r.start_sample > s1 + 1600) continue;
          if (!used[k] && o.penalty == 0.0) {
            o.snr_db = r.snr_db;
            o.penalty = r.garbage_phone_penalty;
          }
          used[k] = true;
          if (!std::isnan(r.speech_outside_words_s) && o.outside_s < 0) {
            o.outside_s = r.speech_outside_words_s;
            o.after_s = r.speech_after_words_s;
          }
          if (r.accepted) {
            accepted.push_back(r.command_text);
            o.decode_ms = std::max(o.decode_ms, r.decode_ms);
            // From the last sound of the clip to the command: the rest of the VAD's hangover,
            // as fed at real-time pace, then the decoding.
            o.speech_end_ms = 1000.0 * double(fed_at[k] - (s0 + speech_end(*seq[t]))) / kSampleRate + r.decode_ms;
          } else if (o.reason.empty()) {
            o.reason = r.reason + (r.phrase.empty() ? "" : " [" + r.phrase + "]");
          }
        }
        for (const auto& a : accepted) o.got += (o.got.empty() ? "" : " + ") + a;
        if (o.in_grammar)
          o.ok = accepted.size() == 1 && accepted[0] == o.expected;
        else
          o.ok = accepted.empty();
        if (o.got.empty() && o.reason.empty()) o.reason = "no utterance detected";
        outs.push_back(std::move(o));
      }
      int spurious = 0;
      for (std::size_t k = 0; k < got.size(); ++k) spurious += !used[k] && got[k].accepted;
      std::lock_guard lock(mutex);
      res.outcomes.insert(res.outcomes.end(), outs.begin(), outs.end());
      res.spurious += spurious;
      res.seconds_of_audio += stream.pcm.seconds();
    }
  };
  std::thread other;
  if (two) other = std::thread(worker, std::make_unique<Recognizer>(ropt), std::size_t{1});
  worker(std::move(probe), std::size_t{0});
  if (two) other.join();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::sort(res.outcomes.begin(), res.outcomes.end(), [](const Outcome& a, const Outcome& b) {
    return std::tie(a.condition, a.in_grammar, a.text) < std::tie(b.condition, b.in_grammar, b.text);
  });
  if (const char* path = env("SEMCAGE_VOICE_REPORT")) {
    std::ofstream f(path);
    f << "condition\tin_grammar\ttext\texpected\tgot\tok\treason\tdecode_ms\tsnr_db\tpenalty\toutside_s\tafter_s\n";
    for (const auto& o : res.outcomes)
      f << o.condition << "\t" << o.in_grammar << "\t" << o.text << "\t" << o.expected << "\t" << o.got << "\t" << o.ok
        << "\t" << o.reason << "\t" << o.decode_ms << "\t" << o.snr_db << "\t" << o.penalty << "\t" << o.outside_s
        << "\t" << o.after_s << "\n";
  }
  return res;
}

void print(const char* title, const Results& r) {
  std::printf("[ %s ] %zu utterances, %.0f s of audio, %.1f s wall (synthesis included)\n", title, r.outcomes.size(),
              r.seconds_of_audio, r.wall_s);
  std::printf("  in-grammar recognised: %.1f %% of %d (clean %.1f %%, noise %.1f %%)\n", 100 * r.rate(true),
              r.count(true), 100 * r.rate(true, 0), 100 * r.rate(true, 1));
  std::printf(
      "  out-of-grammar rejected: %.1f %% of %d (sentences %.1f %%, near misses %.1f %%; clean %.1f %%, noise %.1f "
      "%%)\n",
      100 * r.rate(false), r.count(false), 100 * r.rate(false, -1, 1), 100 * r.rate(false, -1, 0),
      100 * r.rate(false, 0), 100 * r.rate(false, 1));
  std::printf("  commands accepted in the pauses: %d\n", r.spurious);
  for (const auto& o : r.outcomes)
    if (!o.ok)
      std::printf("  miss: %-22s %-26s expected %-28s got %s%s\n", o.condition.c_str(), ("'" + o.text + "'").c_str(),
                  o.in_grammar ? o.expected.c_str() : "(nothing)", o.got.empty() ? "(nothing)" : o.got.c_str(),
                  o.got.empty() ? (" -- " + o.reason).c_str() : "");
}

void report_target(const char* what, double value, double target, bool higher_is_better = true) {
  const bool met = higher_is_better ? value >= target : value <= target;
  std::printf("  TARGET %-44s %8.2f vs %6.2f: %s\n", what, value, target, met ? "met" : "NOT MET");
  testing::Test::RecordProperty(what, std::to_string(value));
}

bool tuning() {
  for (const char* v : {"SEMCAGE_VOICE_SET", "SEMCAGE_VOICE_NOISE", "SEMCAGE_VOICE_AROUND", "SEMCAGE_VOICE_PENALTY",
                        "SEMCAGE_VOICE_ESCAPE", "SEMCAGE_VOICE_ENDPOINT", "SEMCAGE_VOICE_CLEAN_SNR",
                        "SEMCAGE_VOICE_QUIET", "SEMCAGE_VOICE_ARGS", "SEMCAGE_VOICE_FLOOR", "SEMCAGE_VOICE_DENOISE",
                        "SEMCAGE_VOICE_VAD", "SEMCAGE_VOICE_NO_FILLER", "SEMCAGE_VOICE_WHOLE"})
    if (env(v)) return true;
  return false;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size())))];
}

// One test for the three figures: gtest_discover_tests runs each test in its own process, and
// the measurement (about 40 s) is shared by all three.
//
// The targets are printed with "met" / "NOT MET"; what is asserted are floors a little
// under what this build measures (docs/voice.md), so a regression fails the suite while the gap
// to the targets stays visible in its output instead of failing every build.
TEST(VoiceAccuracy, GeneratedSpeechAccuracyRejectionAndLatency) {
  Measure m;
  m.voices = kSanitized ? 1 : 0;
  const Results r = measure(m);
  if (!r.skip.empty()) GTEST_SKIP() << r.skip;
  print("phone-loop rejection", r);
  std::vector<double> decode, total, total_clean, total_noisy;
  for (const auto& o : r.outcomes) {
    if (o.decode_ms >= 0) decode.push_back(o.decode_ms);
    if (o.in_grammar && o.ok) {
      total.push_back(o.speech_end_ms);
      (o.condition.find("noise") != std::string::npos ? total_noisy : total_clean).push_back(o.speech_end_ms);
    }
  }
  ASSERT_FALSE(decode.empty());
  const double p95 = percentile(decode, 0.95);
  std::printf(
      "[ latency ] endpoint to command over %zu commands: median %.2f ms, 95th percentile %.2f ms, "
      "max %.2f ms\n",
      decode.size(), percentile(decode, 0.5), p95, percentile(decode, 1.0));
  std::printf(
      "[ latency ] end of speech to command (the VAD's hangover included) over %zu recognised commands: "
      "median %.0f ms, 95th percentile %.0f ms (clean: median %.0f ms; +6 dB: median %.0f ms)\n",
      total.size(), percentile(total, 0.5), percentile(total, 0.95), percentile(total_clean, 0.5),
      percentile(total_noisy, 0.5));
  report_target("in-grammar recognised, all (%)", 100 * r.rate(true), 97);
  report_target("in-grammar recognised, +6 dB noise (%)", 100 * r.rate(true, 1), 97);
  report_target("in-grammar recognised, clean (%)", 100 * r.rate(true, 0), 97);
  report_target("out-of-grammar rejected, all (%)", 100 * r.rate(false), 90);
  report_target("out-of-grammar rejected, sentences (%)", 100 * r.rate(false, -1, 1), 90);
  report_target("out-of-grammar rejected, near misses (%)", 100 * r.rate(false, -1, 0), 90);
  report_target("endpoint to command, 95th percentile (ms)", p95, 50, false);
  report_target("end of speech to command, 95th pct. (ms)", percentile(total, 0.95), 50, false);
  EXPECT_LE(r.spurious, 2) << "commands accepted where nobody spoke";
  if (tuning()) return;  // tuning runs report, they do not judge
  if (kSanitized) {      // one voice: a sanity floor, not the regression floors
    EXPECT_GE(r.rate(true, 0), 0.80);
    return;
  }
  // Regression floors, a little under this build's test-set figures (docs/voice.md: clean 95.5,
  // noisy 74.2, all 84.8 % recognised; sentences 89.6, all 64.8 % rejected).
  EXPECT_GE(r.rate(true, 0), 0.90);
  EXPECT_GE(r.rate(true, 1), 0.67);
  EXPECT_GE(r.rate(true), 0.79);
  EXPECT_GE(r.rate(false, -1, 1), 0.83);
  EXPECT_GE(r.rate(false), 0.62);
  EXPECT_LE(p95, 50.0);
  EXPECT_LE(percentile(total_clean, 0.5), 200.0);  // the grammar-aware endpoint (131 ms; 306 without)
}

// The first command after the recogniser starts (or after reset_stream), when no utterance
// before it has set the cepstral mean: each command of the set, clean, as the only utterance of
// a fresh stream, with the second pass and without it (the same clips, the same run).
TEST(VoiceAccuracy, TheFirstCommandOfAStreamIsRecognised) {
  RecognizerOptions without;
  without.first_utterance_second_pass = false;
  Compared c = load_compared({}, without);
  if (!c.skip.empty()) GTEST_SKIP() << c.skip;
  const Set set = chosen_set();
  const PartHierarchy parts = hand_parts();
  const Grammar grammar = build_grammar(c.with->dictionary(), &parts);
  test::TempDir dir;
  const auto clips = clips_of(set.voices, set.in_grammar, dir);
  // Recognised: exactly one accepted command, the expected one.
  int second_passes = 0;
  auto rate = [&](Recognizer& rec, bool with) {
    rec.set_grammar(grammar);
    int ok = 0, n = 0;
    for (std::size_t v = 0; v < set.voices.size(); ++v)
      for (std::size_t t = 0; t < set.in_grammar.size(); ++t) {
        const auto stream = test::make_stream({&clips[v][t]}, 0.5, std::numeric_limits<double>::infinity(), 0);
        std::vector<Recognition> got;
        rec.reset_stream();
        rec.on_result = [&](const Recognition& r) { got.push_back(r); };
        feed_all(rec, stream.pcm);
        ++n;
        ok += got.size() == 1 && got[0].accepted && got[0].command_text == command_text(grammar, set.in_grammar[t]);
        if (with) second_passes += !got.empty() && got[0].second_pass;
      }
    return double(ok) / n;
  };
  const auto [with_rate, without_rate] = rates(c, rate);
  const std::size_t n = set.voices.size() * set.in_grammar.size();
  std::printf(
      "[ first command of a stream ] %zu clean commands, each alone in a fresh stream: recognised %.1f %% "
      "with the second pass, %.1f %% without\n",
      n, 100 * with_rate, 100 * without_rate);
  EXPECT_EQ(second_passes, static_cast<int>(n)) << "every first utterance is decoded twice";
  if (tuning()) return;
  // Regression floors under this build's test-set figures (docs/voice.md: 93.9 % with the
  // second pass, 85.6 % without).
  EXPECT_GE(with_rate, 0.90);
  EXPECT_GE(with_rate - without_rate, 0.04);
}

// People pause before a part's name ("select part ... index finger"). Each part command of the
// set, clean, spoken as its first two words and the name apart with 450 ms of silence between
// (longer than the VAD's 300 ms hangover), in one stream per voice: one command each, with the
// longer wait after an unfinished command and without it (same clips, same run).
TEST(VoiceAccuracy, APauseBeforeAPartsNameDoesNotSplitTheCommand) {
  RecognizerOptions without;
  without.prefix_hangover_frames = 0;
  Compared c = load_compared({}, without);
  if (!c.skip.empty()) GTEST_SKIP() << c.skip;
  const Set set = chosen_set();
  const PartHierarchy parts = hand_parts();
  const Grammar grammar = build_grammar(c.with->dictionary(), &parts);
  std::vector<std::string> commands, texts;  // the part commands; their heads and names
  std::vector<std::pair<std::size_t, std::size_t>> halves;
  auto text_index = [&](const std::string& t) {
    const auto it = std::find(texts.begin(), texts.end(), t);
    if (it != texts.end()) return static_cast<std::size_t>(it - texts.begin());
    texts.push_back(t);
    return texts.size() - 1;
  };
  for (const auto& c : set.in_grammar) {
    if (c.rfind("select part ", 0) != 0 && c.rfind("discard part ", 0) != 0) continue;
    const std::size_t cut = c.find(' ', c.find(' ') + 1);
    commands.push_back(c);
    halves.emplace_back(text_index(c.substr(0, cut)), text_index(c.substr(cut + 1)));
  }
  ASSERT_GE(commands.size(), 5u);
  test::TempDir dir;
  const auto clips = clips_of(set.voices, texts, dir);
  auto rate = [&](Recognizer& rec, bool) {
    rec.set_grammar(grammar);
    int ok = 0, n = 0;
    for (std::size_t v = 0; v < set.voices.size(); ++v) {
      std::vector<Pcm> paused;
      for (const auto& [head, name] : halves) {
        Pcm p = clips[v][head];
        p.samples.resize(static_cast<std::size_t>(speech_end(p)));
        p.samples.resize(p.samples.size() + static_cast<std::size_t>(0.45 * kSampleRate), 0);
        p.samples.insert(p.samples.end(), clips[v][name].samples.begin(), clips[v][name].samples.end());
        paused.push_back(std::move(p));
      }
      std::vector<const Pcm*> seq;
      for (const auto& p : paused) seq.push_back(&p);
      const auto stream = test::make_stream(seq, 1.2, std::numeric_limits<double>::infinity(), 0);
      std::vector<Recognition> got;
      rec.reset_stream();
      rec.on_result = [&](const Recognition& r) { got.push_back(r); };
      feed_all(rec, stream.pcm);
      for (std::size_t t = 0; t < commands.size(); ++t) {
        const auto [s0, s1] = stream.spans[t];
        std::vector<std::string> accepted;
        for (const auto& r : got)
          if (r.accepted && r.end_sample >= s0 - 1600 && r.start_sample <= s1 + 1600)
            accepted.push_back(r.command_text);
        ++n;
        ok += accepted.size() == 1 && accepted[0] == command_text(grammar, commands[t]);
      }
    }
    return double(ok) / n;
  };
  const auto [with_rate, without_rate] = rates(c, rate);
  std::printf(
      "[ a pause before the name ] %zu part commands x %zu voices, 450 ms before the name: %.1f %% one "
      "command with the longer wait, %.1f %% without\n",
      commands.size(), set.voices.size(), 100 * with_rate, 100 * without_rate);
  if (tuning()) return;
  // Floors under this build's test-set figures (docs/voice.md: 85.0 % with the wait, 0 % without).
  EXPECT_GE(with_rate, 0.75);
  EXPECT_GE(with_rate - without_rate, 0.5);
}

// Enrolment (adaptation.h): each test voice reads the 30 enrolment sentences under the same
// +6 dB white noise (its own noise, another seed), the model is adapted to them, and the
// voice's noisy stream of commands and out-of-grammar speech is decoded with it and without it.
// The sentences share no command word; what the model learns is the voice and the room.
// SEMCAGE_VOICE_ENROL=clean measures the clean streams instead (enrolled in quiet), =both both.
TEST(VoiceAccuracy, EnrolmentAdaptsTheModelToTheVoiceAndTheRoom) {
  if (kSanitized) GTEST_SKIP() << "accuracy is not measured under the sanitizers";
  if (!test::have_program("espeak-ng") || !test::have_program("sox"))
    GTEST_SKIP() << "espeak-ng and sox are needed to make test speech (apt-get install espeak-ng sox)";
  if (::access("/usr/lib/sphinxtrain/bw", X_OK) != 0 && !env("SEMCAGE_SPHINXTRAIN_DIR"))
    GTEST_SKIP() << "enrolment needs sphinxtrain (apt-get install sphinxtrain sphinxbase-utils pocketsphinx)";
  const std::string which = env("SEMCAGE_VOICE_ENROL") ? env("SEMCAGE_VOICE_ENROL") : "noisy";
  const bool clean = which != "noisy", noisy = which != "clean";
  const Set set = chosen_set();
  test::TempDir dir;
  const auto& prompts = enrolment_prompts();
  const auto clips = clips_of(set.voices, prompts, dir);
  std::map<std::pair<std::size_t, bool>, std::string> files;
  std::vector<std::pair<std::size_t, bool>> todo;
  for (std::size_t v = 0; v < set.voices.size(); ++v) {
    if (clean) todo.emplace_back(v, false);
    if (noisy) todo.emplace_back(v, true);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::string failure;
  auto enrol = [&](std::size_t first) {
    for (std::size_t k = first; k < todo.size(); k += 2) {
      const auto [v, is_noisy] = todo[k];
      std::vector<const Pcm*> seq;
      for (const auto& c : clips[v]) seq.push_back(&c);
      const auto stream = test::make_stream(seq, 1.2, is_noisy ? 6.0 : std::numeric_limits<double>::infinity(),
                                            4321u + static_cast<unsigned>(v));
      const std::string file = dir.path() + "/enrol" + std::to_string(k);
      try {
        const auto utts = enrolment_utterances(stream.pcm, prompts, {}, set.voices[v].label());
        const EnrolmentReport rep = estimate_adaptation(utts, file);
        std::lock_guard lock(mutex);
        if (!rep.skipped.empty()) failure += set.voices[v].label() + ": skipped " + rep.skipped.front() + "\n";
        files[todo[k]] = file;
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex);
        failure += set.voices[v].label() + (is_noisy ? " noisy: " : " clean: ") + e.what() + "\n";
      }
    }
  };
  std::thread other(enrol, std::size_t{1});
  enrol(0);
  other.join();
  ASSERT_TRUE(failure.empty()) << failure;
  std::printf("[ enrolment ] %zu enrolments of %zu sentences each, %.1f s wall (synthesis included)\n", files.size(),
              prompts.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  Measure without;
  without.clean = clean;
  without.noisy = noisy;
  Measure with = without;
  with.adaptation = [&](std::size_t v, bool is_noisy) { return files.at({v, is_noisy}); };
  const Results adapted = measure(with), plain = measure(without);
  ASSERT_TRUE(adapted.skip.empty() && plain.skip.empty()) << adapted.skip << plain.skip;
  print("enrolled", adapted);
  print("not enrolled", plain);
  const int cond = clean && noisy ? -1 : noisy ? 1 : 0;
  std::printf(
      "[ enrolment ] in-grammar recognised %.1f %% enrolled vs %.1f %% not; out-of-grammar rejected %.1f %% vs "
      "%.1f %% (sentences %.1f vs %.1f, near misses %.1f vs %.1f)\n",
      100 * adapted.rate(true, cond), 100 * plain.rate(true, cond), 100 * adapted.rate(false, cond),
      100 * plain.rate(false, cond), 100 * adapted.rate(false, cond, 1), 100 * plain.rate(false, cond, 1),
      100 * adapted.rate(false, cond, 0), 100 * plain.rate(false, cond, 0));
  report_target("enrolled: in-grammar recognised (%)", 100 * adapted.rate(true, cond), 97);
  report_target("enrolled: out-of-grammar rejected (%)", 100 * adapted.rate(false, cond), 90);
  if (tuning() || which != "noisy") return;
  // Floors under what this build measures on the test set (docs/voice.md: +6 dB, 85.6 % of the
  // commands recognised enrolled, 74.2 % not; 78.9 and 69.5 % of the rest rejected).
  EXPECT_GE(adapted.rate(true, 1), 0.80);
  EXPECT_GE(adapted.rate(true, 1), plain.rate(true, 1) + 0.07) << "enrolment should recognise more noisy commands";
  EXPECT_GE(adapted.rate(false, 1), plain.rate(false, 1) + 0.03) << "... and reject more of the rest";
}

// People, not espeak-ng: the recordings Debian ships in pocketsphinx-testdata (five LibriVox
// sentences read from "Sense and Sensibility", five card names, two digit strings, "go forward
// ten meters" and one more), none of them a command, in one stream with 1.2 s pauses, clean and
// under +6 dB white noise. Each must be rejected. Without the limits on speech outside and after
// a command's words, two of the long sentences were commands ("... how much there might be
// prudently in his power to do for them" was "undo"): the fillers around a short command had
// absorbed seconds of speech. The VAD finds each recording, and no utterance runs from one into
// the next.
TEST(VoiceAccuracy, RecordedHumanSpeechThatIsNoCommandIsRejected) {
  const char* env_dir = env("SEMCAGE_POCKETSPHINX_TESTDATA");
  const std::filesystem::path data = env_dir
                                         ? std::filesystem::path(env_dir)
                                         : std::filesystem::path(default_model_dir()).parent_path() / "test" / "data";
  const std::vector<std::string> files = {"goforward.raw",
                                          "numbers.raw",
                                          "something.raw",
                                          "tidigits/dhd.2934z.raw",
                                          "cards/001.wav",
                                          "cards/002.wav",
                                          "cards/003.wav",
                                          "cards/004.wav",
                                          "cards/005.wav",
                                          "librivox/sense_and_sensibility_01_austen_64kb-0870.wav",
                                          "librivox/sense_and_sensibility_01_austen_64kb-0880.wav",
                                          "librivox/sense_and_sensibility_01_austen_64kb-0890.wav",
                                          "librivox/sense_and_sensibility_01_austen_64kb-0920.wav",
                                          "librivox/sense_and_sensibility_01_austen_64kb-0930.wav"};
  std::vector<Pcm> clips;
  for (const auto& f : files) {
    const auto path = data / f;
    if (!std::filesystem::exists(path))
      GTEST_SKIP() << "no recording " << path
                   << " (apt-get install pocketsphinx-testdata, or set SEMCAGE_POCKETSPHINX_TESTDATA)";
    if (path.extension() == ".raw") {
      std::ifstream in(path, std::ios::binary);
      clips.push_back(read_raw_s16le(in));
    } else {
      clips.push_back(read_wav_16k(path.string()));
    }
  }
  RecognizerOptions without;
  without.max_speech_outside_command_s = without.max_speech_after_command_s = kNoLimit;
  std::unique_ptr<Recognizer> with_limit, no_limit;
  try {
    with_limit = std::make_unique<Recognizer>(RecognizerOptions{});
    no_limit = std::make_unique<Recognizer>(without, with_limit->shared_dictionary());
  } catch (const VoiceError& e) {
    GTEST_SKIP() << e.what();
  }
  const PartHierarchy parts = hand_parts();
  const Grammar grammar = build_grammar(with_limit->dictionary(), &parts);
  std::vector<const Pcm*> seq;
  for (const auto& c : clips) seq.push_back(&c);
  auto accepted = [&](Recognizer& rec, double snr) {
    const auto stream = test::make_stream(seq, 1.2, snr, 11);
    rec.set_grammar(grammar);
    rec.reset_stream();
    std::vector<std::string> got;
    std::vector<int> heard(stream.spans.size(), 0);  // utterances overlapping each recording
    rec.on_result = [&](const Recognition& r) {
      if (r.accepted) got.push_back(r.command_text);
      int overlapped = 0;
      for (std::size_t k = 0; k < stream.spans.size(); ++k)
        if (r.end_sample > stream.spans[k].first && r.start_sample < stream.spans[k].second) {
          ++heard[k];
          ++overlapped;
        }
      // The VAD ends an utterance within the 1.2 s between two recordings.
      EXPECT_LE(overlapped, 1) << "an utterance at " << r.start_sample / 16000.0 << " s spans two recordings";
    };
    feed_all(rec, stream.pcm);
    for (std::size_t k = 0; k < heard.size(); ++k) EXPECT_GE(heard[k], 1) << files[k] << ": no utterance found";
    return got;
  };
  const double clean = std::numeric_limits<double>::infinity();
  const auto clean_with = accepted(*with_limit, clean), noisy_with = accepted(*with_limit, 6.0);
  const auto clean_without = accepted(*no_limit, clean), noisy_without = accepted(*no_limit, 6.0);
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& t : v) s += " [" + t + "]";
    return s;
  };
  std::printf(
      "[ recorded human speech ] %zu recordings that are no command: accepted clean %zu%s, +6 dB %zu%s; "
      "without the limits on speech around the words: clean %zu%s, +6 dB %zu%s\n",
      clips.size(), clean_with.size(), list(clean_with).c_str(), noisy_with.size(), list(noisy_with).c_str(),
      clean_without.size(), list(clean_without).c_str(), noisy_without.size(), list(noisy_without).c_str());
  EXPECT_TRUE(clean_with.empty()) << list(clean_with);
  EXPECT_TRUE(noisy_with.empty()) << list(noisy_with);
  // The limits are what reject them: without them the same clean stream gives commands.
  EXPECT_GE(clean_without.size(), 1u);
}

// The observation, measured: a plain grammar turns unrelated speech into commands. Two
// of the test voices are enough to show it.
TEST(VoiceAccuracy, PlainGrammarWithoutRejectionAcceptsMostUnrelatedSpeech) {
  if (env("SEMCAGE_VOICE_SET")) GTEST_SKIP() << "only on the test set";
  if (kSanitized) GTEST_SKIP() << "accuracy baselines are not measured under the sanitizers";
  Measure m;
  m.rejection = Rejection::None;
  m.voices = 2;
  const Results r = measure(m);
  if (!r.skip.empty()) GTEST_SKIP() << r.skip;
  std::printf(
      "[ no rejection ] in-grammar recognised %.1f %% (clean %.1f %%, noise %.1f %%), out-of-grammar rejected "
      "%.1f %% (sentences %.1f %%, near misses %.1f %%)\n",
      100 * r.rate(true), 100 * r.rate(true, 0), 100 * r.rate(true, 1), 100 * r.rate(false), 100 * r.rate(false, -1, 1),
      100 * r.rate(false, -1, 0));
  // Far below what the phone loop rejects: the reason rejection exists.
  EXPECT_LT(r.rate(false), 0.40);
}

}  // namespace
}  // namespace semcage::voice
