// PocketSphinx (D. Huggins-Daines et al., "PocketSphinx: a free, real-time continuous speech
// recognition system for hand-held devices", ICASSP 2006) driven with a finite-state grammar
// built here: the command phrases as a prefix tree, in parallel with a phone-loop garbage model
// (Rose & Paul, ICASSP 1990; Wilpon et al., IEEE TASSP 38(11), 1990) -- see recognizer.h.

#include "semcage/voice/recognizer.h"

#include <pocketsphinx.h>
#include <sphinxbase/cmn.h>
#include <sphinxbase/err.h>
#include <sphinxbase/feat.h>
#include <sphinxbase/fsg_model.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_set>

#include "semcage/core/error.h"
#include "semcage/voice/adaptation.h"

#ifndef SEMCAGE_POCKETSPHINX_MODELDIR
#define SEMCAGE_POCKETSPHINX_MODELDIR "/usr/share/pocketsphinx/model"
#endif

// Every PocketSphinx call that can fail goes through this: the message names the call and the
// place, as the house style asks of GL and XR calls.
#define SEMCAGE_PS_CHECK(call)                                                                                    \
  do {                                                                                                            \
    if ((call) < 0)                                                                                               \
      throw ::semcage::voice::VoiceError(std::string("PocketSphinx: ") + #call + " failed at " + __FILE__ + ":" + \
                                         std::to_string(__LINE__));                                               \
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
constexpr const char* kPhones[] = {"AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D", "DH", "EH", "ER", "EY",
                                   "F",  "G",  "HH", "IH", "IY", "JH", "K",  "L",  "M", "N",  "NG", "OW", "OY",
                                   "P",  "R",  "S",  "SH", "T",  "TH", "UH", "UW", "V", "W",  "Y",  "Z",  "ZH"};
constexpr const char* kGarbagePrefix = "ph_";  // no English word starts so: never a command word

// Pronunciations of command words that cmudict lacks but speakers (and espeak-ng) use: the
// unstressed first vowel of "select" as in "sit" (/sI'lEkt/, the dictionaries' usual form)
// rather than cmudict's schwa.
void add_command_pronunciations(PronouncingDictionary& d) {
  static const std::pair<const char*, const char*> extra[] = {
      {"select", "S IH L EH K T"},
  };
  for (const auto& [word, phones] : extra) {
    const auto& have = d.pronunciations(word);
    if (!have.empty() && std::find(have.begin(), have.end(), phones) == have.end()) d.add(word, phones);
  }
}

bool is_garbage(const std::string& w) { return w.rfind(kGarbagePrefix, 0) == 0; }

// The search graph for `grammar` with the garbage loop at `penalty` (see recognizer.h).
fsg_model_t* build_search_graph(ps_decoder_t* ps, cmd_ln_t* config, const RecognizerOptions& options,
                                const Grammar& grammar, const std::string& name, double penalty) {
  // States: a prefix tree of the phrases (0 is its root and the start), one final state, one
  // garbage state. At each tree node the ways on (next words, or ending there) are equally
  // likely, as alternatives of a JSGF rule are.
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
  const bool escape = !std::isnan(options.garbage_escape_penalty);
  const int escape_state = escape ? garbage_state + 1 : -1;  // the loop's entry after a prefix
  logmath_t* lmath = ps_get_logmath(ps);
  const float lw = cmd_ln_float32_r(config, "-lw");
  fsg_model_t* fsg = fsg_model_init(name.c_str(), lmath, lw, escape ? escape_state + 1 : garbage_state + 1);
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
  const int32 phone = logp(-penalty - std::log(double(std::size(kPhones))));
  const int32 entry = logp(-options.garbage_entry_penalty);
  for (const char* p : kPhones) {
    std::string w = std::string(kGarbagePrefix) + p;
    for (auto& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const int32 wid = fsg_model_word_add(fsg, w.c_str());
    fsg_model_trans_add(fsg, 0, garbage_state, entry + phone, wid);
    fsg_model_trans_add(fsg, garbage_state, garbage_state, phone, wid);
    // At least one phone after a prefix, else "select part" + nothing would pass as
    // "select part" + garbage only by the ending's cost.
    if (escape) fsg_model_trans_add(fsg, escape_state, garbage_state, phone, wid);
  }
  if (escape) {
    const int32 leave = logp(-options.garbage_escape_penalty - options.garbage_entry_penalty);
    for (std::size_t s = 1; s < tree.size(); ++s)
      if (!tree[s].ends) fsg_model_null_trans_add(fsg, static_cast<int32>(s), escape_state, leave);
  }
  fsg_model_null_trans_add(fsg, garbage_state, final_state, 0);
  // Silence may come before, between and after the words of a command; breath and noise only
  // before and after. None inside the garbage loop, which must pay for every phone it uses.
  const float silprob = cmd_ln_float32_r(config, "-silprob");
  const float fillprob = cmd_ln_float32_r(config, "-fillprob");
  for (std::size_t s = 0; s < tree.size(); ++s) fsg_model_add_silence(fsg, "<sil>", static_cast<int>(s), silprob);
  fsg_model_add_silence(fsg, "<sil>", final_state, silprob);
  if (options.edge_noise_filler)
    for (const int s : {0, final_state}) fsg_model_add_silence(fsg, "[NOISE]", s, fillprob);
  glist_t nulls = fsg_model_null_trans_closure(fsg, nullptr);
  glist_free(nulls);
  return fsg;
}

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
  std::string search;                 ///< the one in use
  std::vector<std::string> searches;  ///< one per penalty: [0] the default, [1] the quiet one
  std::vector<double> penalties;
  /// The phrases no other phrase extends, as the decoder spells them (the endpoint may end an
  /// utterance early on these), and the word sequences that begin a phrase and are none (it
  /// waits longer on these).
  std::unordered_set<std::string> final_phrases, unfinished;
  std::vector<mfcc_t> initial_cmn;  ///< the model's cepstral mean (feat.params' -cmninit)
  bool cmn_cold = true;             ///< no utterance of this stream has set the mean yet
  /// Back to the state ps_init leaves: the initial mean with no frames behind it, so that the
  /// next utterance's mean replaces it whole (cmn_live_set would weigh it as 500 frames).
  void reset_cmn() {
    cmn_t* c = ps_get_feat(ps)->cmn_struct;
    for (int32 i = 0; i < c->veclen && i < static_cast<int32>(initial_cmn.size()); ++i) {
      c->cmn_mean[i] = initial_cmn[static_cast<std::size_t>(i)];
      c->sum[i] = 0;
    }
    c->nframe = 0;
    cmn_cold = true;
  }
  ~Impl() {
    if (ps) ps_free(ps);
    if (config) cmd_ln_free_r(config);
  }
};

Recognizer::Recognizer(RecognizerOptions options, std::shared_ptr<const PronouncingDictionary> dictionary)
    : options_(std::move(options)),
      dictionary_(std::move(dictionary)),
      impl_(std::make_unique<Impl>()),
      vad_(options_.vad),
      denoiser_(options_.denoise_options) {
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
      PronouncingDictionary d = PronouncingDictionary::load(dict.string());
      add_command_pronunciations(d);
      dictionary_ = std::make_shared<const PronouncingDictionary>(std::move(d));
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
  if (!options_.adaptation.empty()) {  // the user's enrolment: their own copy of the model
    try {
      check_adaptation(options_.adaptation, dir);
    } catch (const InputError& e) {
      throw VoiceError(std::string("enrolment: ") + e.what());
    }
    pairs[0].second = options_.adaptation;
    if (!std::isnan(options_.enrolled_garbage_phone_penalty))
      options_.garbage_phone_penalty = options_.enrolled_garbage_phone_penalty;
    if (!std::isnan(options_.enrolled_quiet_garbage_phone_penalty))
      options_.quiet_garbage_phone_penalty = options_.enrolled_quiet_garbage_phone_penalty;
  }
  for (const auto& [k, v] : options_.decoder_args) {  // later ones replace earlier ones
    const auto& key = k;                              // clang 14 cannot capture a structured binding
    auto it = std::find_if(pairs.begin(), pairs.end(), [&](const auto& p) { return p.first == key; });
    if (it != pairs.end())
      it->second = v;
    else
      pairs.emplace_back(k, v);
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
  const cmn_t* cmn = ps_get_feat(impl_->ps)->cmn_struct;
  impl_->initial_cmn.assign(cmn->cmn_mean, cmn->cmn_mean + cmn->veclen);
  reset_stream();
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

  // One search per garbage penalty (the quiet one and the default), switched between at each
  // utterance's start; the previous grammar's searches go once the new ones are in place.
  std::vector<double> penalties = {options_.garbage_phone_penalty};
  if (garbage && !std::isnan(options_.quiet_garbage_phone_penalty) &&
      options_.quiet_garbage_phone_penalty != options_.garbage_phone_penalty)
    penalties.push_back(options_.quiet_garbage_phone_penalty);
  std::vector<std::string> names;
  ++impl_->serial;
  for (std::size_t k = 0; k < penalties.size(); ++k) {
    const std::string name = "semcage" + std::to_string(impl_->serial) + "_" + std::to_string(k);
    if (!garbage) {
      // The baseline: the grammar's own JSGF text, as PocketSphinx compiles it.
      if (ps_set_jsgf_string(ps, name.c_str(), grammar.jsgf().c_str()) < 0)
        throw VoiceError("PocketSphinx refused the command grammar's JSGF");
    } else {
      fsg_model_t* fsg = build_search_graph(ps, impl_->config, options_, grammar, name, penalties[k]);
      const int rc = ps_set_fsg(ps, name.c_str(), fsg);
      fsg_model_free(fsg);  // the search holds its own reference
      if (rc < 0)
        throw VoiceError("PocketSphinx refused the command grammar (" + std::to_string(grammar.phrases.size()) +
                         " phrases)");
    }
    names.push_back(name);
  }
  std::unordered_set<std::string> whole, begun;  // phrases; the word sequences that begin a longer one
  for (const auto& p : grammar.phrases) {
    std::string text;
    for (std::size_t k = 0; k < p.words.size(); ++k) {
      text += (k ? " " : "") + p.words[k];
      (k + 1 == p.words.size() ? whole : begun).insert(text);
    }
  }
  impl_->final_phrases.clear();
  impl_->unfinished.clear();
  for (const auto& t : whole)
    if (!begun.count(t)) impl_->final_phrases.insert(t);
  for (const auto& t : begun)
    if (!whole.count(t)) impl_->unfinished.insert(t);
  SEMCAGE_PS_CHECK(ps_set_search(ps, names[0].c_str()));
  for (const auto& old : impl_->searches) ps_unset_search(ps, old.c_str());
  impl_->searches = names;
  impl_->penalties = penalties;
  impl_->search = names[0];
  grammar_ = grammar;
}

int Recognizer::feed(const std::int16_t* samples, std::size_t n) {
  const double t0 = now_ms();
  if (n > 0) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += double(samples[i]) * samples[i];
    input_db_ = 10.0 * std::log10(sum / double(n) / (32768.0 * 32768.0) + 1e-14);
  }
  std::vector<VadEvent> events;
  vad_.process(samples, n, events);
  hear(samples, n);
  fed_ += static_cast<std::int64_t>(n);
  const int completed = handle(events, t0);
  steer_endpoint();
  return completed;
}

void Recognizer::steer_endpoint() {
  if (!in_utterance_ || options_.whole_utterance) return;
  // While the user speaks: the VAD's own hangover. In a pause: the short one if the best path
  // so far is a final command and the stream is quiet, the long one if it is an unfinished one.
  if (vad_.quiet_frames() == 0) {
    vad_.set_hangover(0);
    return;
  }
  const bool quiet = snr_db_ >= options_.quiet_snr_db;  // false before the stream's level is known
  if (options_.prefix_hangover_frames <= 0 && (options_.complete_hangover_frames <= 0 || !quiet)) return;
  int32 score = 0;
  const char* hyp = ps_get_hyp(impl_->ps, &score);  // garbage phones are in no phrase
  int frames = 0;
  if (hyp && quiet && impl_->final_phrases.count(hyp)) frames = options_.complete_hangover_frames;
  if (hyp && impl_->unfinished.count(hyp)) frames = options_.prefix_hangover_frames;
  vad_.set_hangover(std::max(frames, 0));
}

int Recognizer::flush() {
  const double t0 = now_ms();
  // Silence up to a whole VAD frame, through both the VAD and the decoder's path, so that the
  // two stay aligned when more audio follows (push-to-talk flushes at every key release). The
  // denoiser keeps its last latency() samples (16 ms of the utterance's end) and its noise
  // estimate for the next utterance.
  const auto frame = static_cast<std::int64_t>(options_.vad.frame_samples);
  const std::vector<std::int16_t> pad(static_cast<std::size_t>((frame - fed_ % frame) % frame), 0);
  std::vector<VadEvent> events;
  vad_.process(pad.data(), pad.size(), events);
  hear(pad.data(), pad.size());
  fed_ += static_cast<std::int64_t>(pad.size());
  vad_.flush(events);
  return handle(events, t0);
}

void Recognizer::hear(const std::int16_t* samples, std::size_t n) {
  // Keep what a Start event can reach back to (its preroll and onset frames) before this
  // block, and nothing an open utterance has not decoded yet.
  const std::int64_t keep = static_cast<std::int64_t>(options_.vad.frame_samples) *
                                (options_.vad.preroll_frames + options_.vad.onset_window + 2) +
                            denoiser_.latency();
  const std::int64_t heard_end = heard_start_ + static_cast<std::int64_t>(heard_.size());
  std::int64_t drop_to = heard_end - keep;
  if (in_utterance_) drop_to = std::min(drop_to, decoded_to_);
  if (drop_to > heard_start_) {
    heard_.erase(heard_.begin(), heard_.begin() + (drop_to - heard_start_));
    heard_start_ = drop_to;
  }
  if (options_.denoise)
    denoiser_.process(samples, n, heard_);
  else
    heard_.insert(heard_.end(), samples, samples + n);
}

void Recognizer::decode_heard() {
  // The VAD's utterance, up to where the denoiser has got (it runs latency() samples behind).
  const std::int64_t to = std::min(utterance_end_, heard_start_ + static_cast<std::int64_t>(heard_.size()));
  const std::int64_t from = std::max(decoded_to_, heard_start_);
  if (to > from) decode(heard_.data() + (from - heard_start_), static_cast<std::size_t>(to - from));
  decoded_to_ = std::max(decoded_to_, to);
}

void Recognizer::decode(const std::int16_t* samples, std::size_t n) {
  const std::int16_t* data = samples;
  if (!std::isnan(options_.noise_floor_dbfs)) {
    // Triangular noise (the sum of two uniforms), scaled to the requested RMS: w / sqrt(6).
    const double w = 32768.0 * std::pow(10.0, options_.noise_floor_dbfs / 20.0) * std::sqrt(6.0);
    noisy_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto next = [&] {
        noise_state_ ^= noise_state_ << 13;
        noise_state_ ^= noise_state_ >> 17;
        noise_state_ ^= noise_state_ << 5;
        return double(noise_state_) / 4294967296.0;
      };
      const double x = (next() + next() - 1.0) * w;
      noisy_[i] = static_cast<std::int16_t>(std::clamp(std::lround(samples[i] + x), -32768L, 32767L));
    }
    data = noisy_.data();
  }
  kept_.insert(kept_.end(), data, data + n);
  if (!options_.whole_utterance) SEMCAGE_PS_CHECK(ps_process_raw(impl_->ps, data, n, FALSE, FALSE));
}

void Recognizer::reset_stream() {
  noise_state_ = 2463534242u;
  if (in_utterance_) ps_end_utt(impl_->ps);
  in_utterance_ = false;
  impl_->reset_cmn();
  vad_.reset();
  denoiser_.reset();
  heard_.clear();
  // The denoiser's first latency() samples come before the stream: silence.
  heard_start_ = options_.denoise ? -static_cast<std::int64_t>(denoiser_.latency()) : 0;
  utterance_end_ = decoded_to_ = 0;
  speech_level_db_ = std::numeric_limits<double>::quiet_NaN();
  input_db_ = -200.0;
  fed_ = 0;
}

int Recognizer::handle(std::vector<VadEvent>& events, double call_start_ms) {
  if (impl_->search.empty()) throw VoiceError("Recognizer::set_grammar was not called");
  ps_decoder_t* ps = impl_->ps;
  int completed = 0;
  for (auto& e : events) {
    switch (e.kind) {
      case VadEvent::Start: {
        kept_.clear();
        // The speech-to-noise ratio of the utterances so far picks the garbage penalty.
        snr_db_ = std::isnan(speech_level_db_) ? std::numeric_limits<double>::quiet_NaN()
                                               : speech_level_db_ - vad_.noise_floor_db();
        const std::size_t k = impl_->searches.size() > 1 && snr_db_ >= options_.quiet_snr_db ? 1 : 0;
        if (impl_->search != impl_->searches[k]) {
          SEMCAGE_PS_CHECK(ps_set_search(ps, impl_->searches[k].c_str()));
          impl_->search = impl_->searches[k];
        }
        penalty_ = impl_->penalties[k];
        SEMCAGE_PS_CHECK(ps_start_utt(ps));
        in_utterance_ = true;
        decoded_to_ = utterance_end_ = e.start_sample;
        utterance_end_ += static_cast<std::int64_t>(e.samples.size());
        decode_heard();
        break;
      }
      case VadEvent::Audio:
        // The VAD's samples are contiguous from the Start's position; the decoder takes the
        // same stretch of the stream from heard_ (denoised), as far as it is there yet.
        utterance_end_ += static_cast<std::int64_t>(e.samples.size());
        if (in_utterance_) decode_heard();
        break;
      case VadEvent::Dropped:
        if (in_utterance_) ps_end_utt(ps);
        in_utterance_ = false;
        if (impl_->cmn_cold) impl_->reset_cmn();  // a click must not become the stream's mean
        break;
      case VadEvent::End: {
        if (!in_utterance_) break;
        decode_heard();
        Recognition r = finish(e.start_sample, e.end_sample, true);
        r.snr_db = snr_db_;
        r.garbage_phone_penalty = penalty_;
        // The speech level the next utterance is judged by: half this one's, half the ones
        // before (a level meter's memory, not a long average).
        speech_level_db_ = std::isnan(speech_level_db_) ? e.peak_db : 0.5 * speech_level_db_ + 0.5 * e.peak_db;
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

Recognition Recognizer::finish(std::int64_t start, std::int64_t end, bool measured) {
  ps_decoder_t* ps = impl_->ps;
  if (options_.whole_utterance && !kept_.empty())
    SEMCAGE_PS_CHECK(ps_process_raw(ps, kept_.data(), kept_.size(), FALSE, TRUE));
  SEMCAGE_PS_CHECK(ps_end_utt(ps));  // the mean now includes this utterance
  in_utterance_ = false;
  Recognition r;
  r.start_sample = start;
  r.end_sample = end;
  // The VAD's utterance, from its preroll (a quarter second before the onset) to the end of its
  // last loud frame, and the quiet decoded after it (the hangover), in 10 ms frames; a clip
  // given whole has neither.
  SpeechSpan speech;
  if (measured) speech = {double(end - start) / 160.0, double(decoded_to_ - end) / 160.0};
  read_hypothesis(r, speech);
  if (impl_->cmn_cold && options_.first_utterance_second_pass && !options_.whole_utterance && !kept_.empty()) {
    // Heard against the model's initial mean: again, against this utterance's own. The
    // second ps_end_utt adds the same frames to the mean once more, which leaves it as it is.
    SEMCAGE_PS_CHECK(ps_start_utt(ps));
    SEMCAGE_PS_CHECK(ps_process_raw(ps, kept_.data(), kept_.size(), FALSE, TRUE));
    SEMCAGE_PS_CHECK(ps_end_utt(ps));
    r = Recognition{};
    r.start_sample = start;
    r.end_sample = end;
    read_hypothesis(r, speech);
    r.second_pass = true;
  }
  impl_->cmn_cold = false;
  if (options_.keep_audio) r.audio = std::move(kept_);
  kept_.clear();
  return r;
}

void Recognizer::read_hypothesis(Recognition& r, SpeechSpan speech) {
  ps_decoder_t* ps = impl_->ps;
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
    // How much of the utterance's speech its words leave to the fillers around them (the
    // segments of the best path against the VAD's speech).
    if (!std::isnan(speech.frames)) {
      int word_frames = 0, last_word_end = -1, path_end = -1;
      for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
        const char* w = ps_seg_word(seg);
        int sf = 0, ef = 0;
        ps_seg_frames(seg, &sf, &ef);
        path_end = std::max(path_end, ef);
        if (w && *w != '<' && *w != '[' && *w != '(') {  // fillers and null transitions are not words
          word_frames += ef - sf + 1;
          last_word_end = ef;
        }
      }
      r.speech_outside_words_s = (speech.frames - word_frames) / 100.0;
      r.speech_after_words_s = std::max(0.0, double(path_end - last_word_end) - speech.hangover_frames) / 100.0;
    }
    const double outside = options_.max_speech_outside_command_s, after = options_.max_speech_after_command_s;
    std::ostringstream why;
    why << std::fixed << std::setprecision(2);
    if (!std::isnan(outside) && r.speech_outside_words_s > outside)
      why << "not a command: " << r.speech_outside_words_s << " s of the speech around '" << phrase
          << "' is no command word";
    else if (!std::isnan(after) && r.speech_after_words_s > after)
      why << "not a command: " << r.speech_after_words_s << " s of speech after '" << phrase << "'";
    if (!why.str().empty()) {
      r.accepted = false;
      r.command_text.clear();
      r.reason = why.str();
    }
  } else {
    r.reason = "not a complete command: '" + phrase + "'";
  }
}

Recognition Recognizer::recognize_utterance(const std::int16_t* samples, std::size_t n) {
  if (impl_->search.empty()) throw VoiceError("Recognizer::set_grammar was not called");
  ps_decoder_t* ps = impl_->ps;
  if (in_utterance_) ps_end_utt(ps);
  std::vector<std::int16_t> clip(samples, samples + n);
  if (options_.denoise) {  // a denoiser of its own: the clip is not part of the stream
    Denoiser d(options_.denoise_options);
    std::vector<std::int16_t> out;
    d.process(samples, n, out);
    d.flush(out);
    clip.assign(out.begin() + d.latency(), out.begin() + d.latency() + static_cast<std::ptrdiff_t>(n));
  }
  SEMCAGE_PS_CHECK(ps_start_utt(ps));
  in_utterance_ = true;
  kept_.clear();
  // In blocks, as the microphone delivers them, so the timing below is the endpoint's.
  constexpr std::size_t kBlock = 320;
  std::size_t i = 0;
  for (; i + kBlock < n; i += kBlock) decode(clip.data() + i, kBlock);
  const double t0 = now_ms();
  if (i < n) decode(clip.data() + i, n - i);
  Recognition r = finish(0, static_cast<std::int64_t>(n), false);  // a clip: no VAD
  r.decode_ms = now_ms() - t0;
  return r;
}

}  // namespace semcage::voice
