// PocketSphinx (D. Huggins-Daines et al., "PocketSphinx: a free, real-time continuous speech
// recognition system for hand-held devices", ICASSP 2006) driven with a finite-state grammar
// built here: the command phrases as a prefix tree, in parallel with a phone-loop garbage model
// (Rose & Paul, ICASSP 1990; Wilpon et al., IEEE TASSP 38(11), 1990) -- see recognizer.h.

#include "voice/recognizer.h"

#include <pocketsphinx.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fsg_model.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/error.h"

#ifndef SEMCAGE_POCKETSPHINX_MODELDIR
#define SEMCAGE_POCKETSPHINX_MODELDIR "/usr/share/pocketsphinx/model"
#endif

// Every PocketSphinx call that can fail goes through this: the message names the call and the
// place, as the house style asks of GL and XR calls.
#define SEMCAGE_PS_CHECK(call)                                                                 \
  do {                                                                                         \
    if ((call) < 0)                                                                            \
      throw ::semcage::voice::VoiceError(std::string("PocketSphinx: ") + #call + " failed at " + \
                                         __FILE__ + ":" + std::to_string(__LINE__));            \
  } while (0)

namespace semcage::voice {
namespace {

namespace fs = std::filesystem;

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// The phones of the en-us acoustic model (CMU/ARPAbet, 39, no stress marks): the alphabet of
// the garbage loop.
constexpr const char* kPhones[] = {"AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D",  "DH",
                                   "EH", "ER", "EY", "F",  "G",  "HH", "IH", "IY", "JH", "K",
                                   "L",  "M",  "N",  "NG", "OW", "OY", "P",  "R",  "S",  "SH",
                                   "T",  "TH", "UH", "UW", "V",  "W",  "Y",  "Z",  "ZH"};
constexpr const char* kGarbagePrefix = "ph_";  // no English word starts so: never a command word

bool is_garbage(const std::string& w) { return w.rfind(kGarbagePrefix, 0) == 0; }

}  // namespace

std::string default_model_dir() {
  if (const char* env = std::getenv("SEMCAGE_POCKETSPHINX_MODELDIR"); env && *env) return env;
  return SEMCAGE_POCKETSPHINX_MODELDIR;
}

struct Recognizer::Impl {
  cmd_ln_t* config = nullptr;
  ps_decoder_t* ps = nullptr;
  std::map<std::string, bool> added;  ///< words given to the decoder
  int serial = 0;
  std::string search;
  ~Impl() {
    if (ps) ps_free(ps);
    if (config) cmd_ln_free_r(config);
  }
};

Recognizer::Recognizer(RecognizerOptions options, std::shared_ptr<const PronouncingDictionary> dictionary)
    : options_(std::move(options)), dictionary_(std::move(dictionary)), impl_(std::make_unique<Impl>()),
      vad_(options_.vad) {
  const std::string dir = options_.model_dir.empty() ? default_model_dir() : options_.model_dir;
  const fs::path hmm = fs::path(dir) / "en-us" / "en-us";
  const fs::path dict = fs::path(dir) / "en-us" / "cmudict-en-us.dict";
  const char* install =
      " (install the Debian package pocketsphinx-en-us, or point --model-dir / "
      "SEMCAGE_POCKETSPHINX_MODELDIR at a directory holding en-us/en-us/ and en-us/cmudict-en-us.dict)";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw VoiceError("no PocketSphinx model directory '" + dir + "'" + install);
  for (const char* f : {"mdef", "means", "variances", "transition_matrices", "feat.params"})
    if (!fs::exists(hmm / f, ec))
      throw VoiceError("no acoustic model at '" + hmm.string() + "': '" + f + "' is missing" + install);
  if (!dictionary_) {
    if (!fs::exists(dict, ec)) throw VoiceError("no pronouncing dictionary '" + dict.string() + "'" + install);
    try {
      dictionary_ = std::make_shared<const PronouncingDictionary>(PronouncingDictionary::load(dict.string()));
    } catch (const InputError& e) {
      throw VoiceError(e.what());
    }
  }

  // The decoder starts with an empty dictionary: only the words of the grammar are added (the
  // full cmudict would cost a second load of 134k words).
  std::vector<std::pair<std::string, std::string>> pairs = {
      {"-hmm", hmm.string()},
      {"-dict", "/dev/null"},
      // Fillers are placed by set_grammar (silence between words, noise only before and
      // after): PocketSphinx's own placement puts them in every state, and a noise filler
      // inside the garbage loop explains any speech for one fixed cost.
      {"-fsgusefiller", "no"},
      {"-logfn", options_.decoder_log.empty() ? "/dev/null" : options_.decoder_log}};
  for (const auto& [k, v] : options_.decoder_args) {  // later ones replace earlier ones
    auto it = std::find_if(pairs.begin(), pairs.end(), [&](const auto& p) { return p.first == k; });
    if (it != pairs.end()) it->second = v;
    else pairs.emplace_back(k, v);
  }
  std::vector<std::string> args;
  for (const auto& [k, v] : pairs) {
    args.push_back(k);
    args.push_back(v);
  }
  if (options_.decoder_log.empty()) err_set_logfp(nullptr);  // silence sphinxbase's stderr chatter
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  impl_->config = cmd_ln_parse_r(nullptr, ps_args(), static_cast<int32>(argv.size()), argv.data(), TRUE);
  if (!impl_->config) throw VoiceError("PocketSphinx refused its arguments (see --decoder-arg values)");
  impl_->ps = ps_init(impl_->config);
  if (!impl_->ps) throw VoiceError("PocketSphinx could not load the acoustic model at '" + hmm.string() + "'");
}

Recognizer::~Recognizer() = default;

void Recognizer::set_grammar(const Grammar& grammar) {
  ps_decoder_t* ps = impl_->ps;
  if (in_utterance_) {
    ps_end_utt(ps);
    in_utterance_ = false;  // the VAD keeps its place; the rest of that utterance is ignored
  }

  // Words: the grammar's (all their pronunciations), guessed ones, and the garbage phones.
  auto add_word = [&](const std::string& word, const std::string& phones, bool alternate) {
    const std::string key = word + "|" + phones;
    if (impl_->added.count(key)) return;
    std::string name = word;
    if (alternate) {
      int k = 2;
      while (ps_lookup_word(ps, (word + "(" + std::to_string(k) + ")").c_str())) ++k;
      name = word + "(" + std::to_string(k) + ")";
    } else if (char* existing = ps_lookup_word(ps, word.c_str())) {
      std::free(existing);
      impl_->added[key] = true;
      return;
    }
    if (ps_add_word(ps, name.c_str(), phones.c_str(), FALSE) < 0)
      throw VoiceError("PocketSphinx cannot add the word '" + word + "' /" + phones +
                       "/: a phone is not in the acoustic model");
    impl_->added[key] = true;
  };
  for (const auto& w : grammar.vocabulary()) {
    if (const auto it = grammar.extra_words.find(w); it != grammar.extra_words.end()) {
      add_word(w, it->second, false);
      continue;
    }
    const auto& prons = dictionary_->pronunciations(w);
    if (prons.empty()) throw VoiceError("'" + w + "' is in the grammar but not in the dictionary");
    for (std::size_t k = 0; k < prons.size(); ++k) add_word(w, prons[k], k > 0);
  }
  const bool garbage = options_.rejection == Rejection::GarbageLoop;
  if (garbage)
    for (const char* p : kPhones) {
      std::string w = std::string(kGarbagePrefix) + p;
      for (auto& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      add_word(w, p, false);
    }

  const std::string name = "semcage" + std::to_string(++impl_->serial);
  if (!garbage) {
    // The baseline: the grammar's own JSGF text, as PocketSphinx compiles it.
    if (ps_set_jsgf_string(ps, name.c_str(), grammar.jsgf().c_str()) < 0)
      throw VoiceError("PocketSphinx refused the command grammar's JSGF");
  } else {
  // The search graph. States: a prefix tree of the phrases (0 is its root and the start), one
  // final state, one garbage state. At each tree node the ways on (next words, or ending there)
  // are equally likely, as alternatives of a JSGF rule are.
  struct Node {
    std::map<std::string, int> next;
    bool ends = false;
  };
  std::vector<Node> tree(1);
  for (const auto& p : grammar.phrases) {
    int s = 0;
    for (const auto& w : p.words) {
      auto it = tree[static_cast<std::size_t>(s)].next.find(w);
      if (it == tree[static_cast<std::size_t>(s)].next.end()) {
        tree.push_back({});
        it = tree[static_cast<std::size_t>(s)].next.emplace(w, static_cast<int>(tree.size()) - 1).first;
      }
      s = it->second;
    }
    tree[static_cast<std::size_t>(s)].ends = true;
  }
  const int final_state = static_cast<int>(tree.size());
  const int garbage_state = final_state + 1;
  logmath_t* lmath = ps_get_logmath(ps);
  const float lw = cmd_ln_float32_r(impl_->config, "-lw");
  fsg_model_t* fsg = fsg_model_init(name.c_str(), lmath, lw, garbage_state + 1);
  fsg->start_state = 0;
  fsg->final_state = final_state;
  auto logp = [&](double natural_log) {
    return static_cast<int32>(std::lround(logmath_log(lmath, std::exp(natural_log)) * lw));
  };
  for (std::size_t s = 0; s < tree.size(); ++s) {
    const auto& node = tree[s];
    const std::size_t ways = node.next.size() + (node.ends ? 1 : 0);
    if (ways == 0) continue;
    const int32 lp = logp(-std::log(double(ways)));
    for (const auto& [w, to] : node.next)
      fsg_model_trans_add(fsg, static_cast<int32>(s), to, lp, fsg_model_word_add(fsg, w.c_str()));
    if (node.ends) fsg_model_null_trans_add(fsg, static_cast<int32>(s), final_state, lp);
  }
  if (garbage) {
    const int32 phone = logp(-options_.garbage_phone_penalty - std::log(double(std::size(kPhones))));
    const int32 entry = logp(-options_.garbage_entry_penalty);
    for (const char* p : kPhones) {
      std::string w = std::string(kGarbagePrefix) + p;
      for (auto& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const int32 wid = fsg_model_word_add(fsg, w.c_str());
      fsg_model_trans_add(fsg, 0, garbage_state, entry + phone, wid);
      fsg_model_trans_add(fsg, garbage_state, garbage_state, phone, wid);
    }
    fsg_model_null_trans_add(fsg, garbage_state, final_state, 0);
  }
  // Silence may come before, between and after the words of a command; breath and noise only
  // before and after. None inside the garbage loop, which must pay for every phone it uses.
  const float silprob = cmd_ln_float32_r(impl_->config, "-silprob");
  const float fillprob = cmd_ln_float32_r(impl_->config, "-fillprob");
  for (std::size_t s = 0; s < tree.size(); ++s)
    fsg_model_add_silence(fsg, "<sil>", static_cast<int>(s), silprob);
  fsg_model_add_silence(fsg, "<sil>", final_state, silprob);
  for (const char* filler : {"[NOISE]"})
    for (const int s : {0, final_state}) fsg_model_add_silence(fsg, filler, s, fillprob);
  glist_t nulls = fsg_model_null_trans_closure(fsg, nullptr);
  glist_free(nulls);
  const int rc = ps_set_fsg(ps, name.c_str(), fsg);
  fsg_model_free(fsg);  // the search holds its own reference
  if (rc < 0) throw VoiceError("PocketSphinx refused the command grammar (" + std::to_string(grammar.phrases.size()) +
                               " phrases)");
  }
  SEMCAGE_PS_CHECK(ps_set_search(ps, name.c_str()));
  if (!impl_->search.empty()) ps_unset_search(ps, impl_->search.c_str());
  impl_->search = name;
  grammar_ = grammar;
}

int Recognizer::feed(const std::int16_t* samples, std::size_t n) {
  const double t0 = now_ms();
  std::vector<VadEvent> events;
  vad_.process(samples, n, events);
  fed_ += static_cast<std::int64_t>(n);
  return handle(events, t0);
}

int Recognizer::flush() {
  const double t0 = now_ms();
  std::vector<VadEvent> events;
  vad_.flush(events);
  return handle(events, t0);
}

void Recognizer::decode(const std::vector<std::int16_t>& samples) {
  const std::int16_t* data = samples.data();
  if (!std::isnan(options_.noise_floor_dbfs)) {
    // Triangular noise (the sum of two uniforms), scaled to the requested RMS: w / sqrt(6).
    const double w = 32768.0 * std::pow(10.0, options_.noise_floor_dbfs / 20.0) * std::sqrt(6.0);
    noisy_.resize(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      auto next = [&] {
        noise_state_ ^= noise_state_ << 13;
        noise_state_ ^= noise_state_ >> 17;
        noise_state_ ^= noise_state_ << 5;
        return double(noise_state_) / 4294967296.0;
      };
      const double n = (next() + next() - 1.0) * w;
      noisy_[i] = static_cast<std::int16_t>(std::clamp(std::lround(samples[i] + n), -32768L, 32767L));
    }
    data = noisy_.data();
  }
  if (options_.keep_audio || options_.whole_utterance) kept_.insert(kept_.end(), data, data + samples.size());
  if (!options_.whole_utterance) SEMCAGE_PS_CHECK(ps_process_raw(impl_->ps, data, samples.size(), FALSE, FALSE));
}

void Recognizer::reset_stream() {
  noise_state_ = 2463534242u;
  if (in_utterance_) ps_end_utt(impl_->ps);
  in_utterance_ = false;
  vad_.reset();
  fed_ = 0;
}

int Recognizer::handle(std::vector<VadEvent>& events, double call_start_ms) {
  if (impl_->search.empty()) throw VoiceError("Recognizer::set_grammar was not called");
  ps_decoder_t* ps = impl_->ps;
  int completed = 0;
  for (auto& e : events) {
    switch (e.kind) {
      case VadEvent::Start:
        kept_.clear();
        SEMCAGE_PS_CHECK(ps_start_utt(ps));
        in_utterance_ = true;
        [[fallthrough]];
      case VadEvent::Audio:
        if (in_utterance_ && !e.samples.empty()) decode(e.samples);
        break;
      case VadEvent::Dropped:
        if (in_utterance_) ps_end_utt(ps);
        in_utterance_ = false;
        break;
      case VadEvent::End: {
        if (!in_utterance_) break;
        Recognition r = finish(e.start_sample, e.end_sample);
        r.decode_ms = now_ms() - call_start_ms;
        ++completed;
        if (r.accepted && queue_)
          queue_->push({r.command_text, r.phrase, double(r.start_sample) / kSampleRate,
                        double(r.end_sample) / kSampleRate, r.decode_ms});
        if (on_result) on_result(r);
        break;
      }
    }
  }
  return completed;
}

Recognition Recognizer::finish(std::int64_t start, std::int64_t end) {
  ps_decoder_t* ps = impl_->ps;
  if (options_.whole_utterance && !kept_.empty())
    SEMCAGE_PS_CHECK(ps_process_raw(ps, kept_.data(), kept_.size(), FALSE, TRUE));
  SEMCAGE_PS_CHECK(ps_end_utt(ps));
  in_utterance_ = false;
  Recognition r;
  r.audio = std::move(kept_);
  kept_.clear();
  r.start_sample = start;
  r.end_sample = end;
  int32 score = 0;
  const char* hyp = ps_get_hyp(ps, &score);
  r.score = score;
  std::vector<std::string> words;
  bool garbage = false;
  if (hyp) {
    std::istringstream s(hyp);
    for (std::string w; s >> w;) {
      garbage = garbage || is_garbage(w);
      words.push_back(w);
    }
  }
  std::string phrase;
  for (const auto& w : words) phrase += (phrase.empty() ? "" : " ") + w;
  r.phrase = phrase;
  if (words.empty()) {
    r.reason = "nothing recognised (no path through the grammar)";
  } else if (garbage) {
    r.reason = "not a command (the phone loop explains it better than any command)";
  } else if (auto text = command_text(grammar_, phrase)) {
    r.accepted = true;
    r.command_text = *text;
  } else {
    r.reason = "not a complete command: '" + phrase + "'";
  }
  return r;
}

Recognition Recognizer::recognize_utterance(const std::int16_t* samples, std::size_t n) {
  if (impl_->search.empty()) throw VoiceError("Recognizer::set_grammar was not called");
  ps_decoder_t* ps = impl_->ps;
  if (in_utterance_) ps_end_utt(ps);
  SEMCAGE_PS_CHECK(ps_start_utt(ps));
  in_utterance_ = true;
  kept_.clear();
  // In blocks, as the microphone delivers them, so the timing below is the endpoint's.
  constexpr std::size_t kBlock = 320;
  std::size_t i = 0;
  for (; i + kBlock < n; i += kBlock) decode(std::vector<std::int16_t>(samples + i, samples + i + kBlock));
  const double t0 = now_ms();
  if (i < n) decode(std::vector<std::int16_t>(samples + i, samples + n));
  Recognition r = finish(0, static_cast<std::int64_t>(n));
  r.decode_ms = now_ms() - t0;
  return r;
}

}  // namespace semcage::voice
