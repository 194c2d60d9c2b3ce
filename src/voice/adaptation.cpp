// Enrolment: MAP adaptation of the en-us model with CMU's trainer (see adaptation.h).

#include "semcage/voice/adaptation.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <utility>
#include <vector>

#include "semcage/core/error.h"

extern char** environ;

namespace semcage::voice {
namespace {

namespace fs = std::filesystem;

// Sentences written for semcage: everyday words, no command words, every phone of the model.
const std::vector<std::string> kPrompts = {
    "the quick brown fox jumps over the lazy dog",
    "she sells fresh fish at the market by the shore",
    "please move the chair closer to the window",
    "a warm breeze came through the open door this morning",
    "my brother keeps his bicycle in the garage",
    "we watched the boats sail past the harbour lights",
    "the children laughed as the puppy chased its tail",
    "turn the handle slowly until you hear a click",
    "there is a small yellow house at the end of the road",
    "he forgot his keys and had to climb through the kitchen",
    "the orange cat sleeps on the sofa every afternoon",
    "thick thistle sticks were stacked near the fence",
    "could you pass the salt and pepper please",
    "the teacher wrote a few questions on the board",
    "our train leaves the station at noon",
    "she measured the length of the table with a ruler",
    "the soup was too hot so we waited a minute",
    "a heavy storm knocked down the old oak tree",
    "bring your jacket because it may rain tonight",
    "the machine buzzed quietly in the corner of the room",
    "they painted the fence a bright shade of green",
    "just a few drops of oil will end the squeaking",
    "the pilot checked the engines before take off",
    "we need some loaves of bread and a jar of honey",
    "frogs called loudly beside the muddy pond",
    "the boy put a good book on the wooden shelf",
    "the museum shows paintings from many countries",
    "sweep the floor and then wash the dishes",
    "a thousand stars were shining over the valley",
    "the shoes were too big so he exchanged them",
};

std::string tail_of(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string s;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) s += "\n  " + all[i];
  return s;
}

// Runs argv[0] (searched on PATH unless it holds a '/') with stdout and stderr into `log`.
void run_tool(const std::vector<std::string>& argv, const std::string& log, const std::string& package) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0)
    throw VoiceError("enrolment needs '" + argv[0] + "' (" + std::strerror(err) + "): apt-get install " + package);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw VoiceError("enrolment: waiting for " + argv[0] + ": " + std::strerror(errno));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    throw VoiceError("enrolment needs '" + argv[0] + "': apt-get install " + package);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw VoiceError("enrolment: " + fs::path(argv[0]).filename().string() + " failed (its log, " + log +
                     ", ends:" + tail_of(log, 6) + ")");
}

std::string trainer_dir() {
  const char* d = std::getenv("SEMCAGE_SPHINXTRAIN_DIR");
  return d && *d ? d : "/usr/lib/sphinxtrain";
}

// A scratch directory, removed when this goes out of scope unless `keep` (a failed tool's log
// stays for the user to read).
struct ScratchDir {
  fs::path path;
  bool keep = false;
  ScratchDir() {
    std::string t = (fs::temp_directory_path() / "semcage-enrol-XXXXXX").string();
    if (!::mkdtemp(t.data()))
      throw VoiceError("enrolment: cannot make a directory in " + fs::temp_directory_path().string());
    path = t;
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!keep) fs::remove_all(path, ec);
  }
};

std::uint32_t read_u32(std::istream& in, bool swap) {
  unsigned char b[4];
  if (!in.read(reinterpret_cast<char*>(b), 4)) return 0;
  return swap ? (std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | b[3])
              : (std::uint32_t(b[3]) << 24 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[1]) << 8 | b[0]);
}

}  // namespace

const std::vector<std::string>& enrolment_prompts() { return kPrompts; }

RecognizerOptions enrolment_options(RecognizerOptions options) {
  options.keep_audio = true;
  options.complete_hangover_frames = 0;
  return options;
}

std::vector<EnrolmentUtterance> enrolment_utterances(const Pcm& recording, const std::vector<std::string>& prompts,
                                                     RecognizerOptions options, const std::string& source) {
  Recognizer rec(enrolment_options(std::move(options)));
  rec.set_grammar(build_grammar(rec.dictionary(), nullptr));
  std::vector<Recognition> found;
  rec.on_result = [&](const Recognition& r) { found.push_back(r); };
  const Pcm pcm = recording.sample_rate == kSampleRate ? recording : resample(recording, kSampleRate);
  for (std::size_t i = 0; i < pcm.samples.size(); i += 320)
    rec.feed(pcm.samples.data() + i, std::min<std::size_t>(320, pcm.samples.size() - i));
  rec.flush();
  // Pieces of one sentence (a stop closure or a breath under the VAD's threshold) are joined:
  // the reader was asked to pause for a second between sentences.
  for (std::size_t k = 1; k < found.size();) {
    if (double(found[k].start_sample - found[k - 1].end_sample) < kEnrolmentJoinSeconds * kSampleRate) {
      found[k - 1].audio.insert(found[k - 1].audio.end(), found[k].audio.begin(), found[k].audio.end());
      found[k - 1].end_sample = found[k].end_sample;
      found.erase(found.begin() + static_cast<std::ptrdiff_t>(k));
    } else {
      ++k;
    }
  }
  if (found.size() != prompts.size()) {
    std::ostringstream msg;
    msg << found.size() << " utterances for " << prompts.size() << " sentences (read each sentence once, in order, "
        << "with a pause of a second between them); heard at";
    for (std::size_t k = 0; k < found.size() && k < 40; ++k)
      msg << (k ? ", " : " ") << std::fixed << std::setprecision(1) << found[k].start_sample / double(kSampleRate)
          << "-" << found[k].end_sample / double(kSampleRate) << " s";
    throw InputError(source, msg.str());
  }
  std::vector<EnrolmentUtterance> out;
  for (std::size_t k = 0; k < found.size(); ++k) out.push_back({prompts[k], std::move(found[k].audio)});
  return out;
}

bool is_enrolment(const std::string& dir, const std::string& model_dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  try {
    check_adaptation(dir, model_dir);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void write_mixture_weights(const std::string& sendump_path, const std::string& out_path) {
  std::ifstream in(sendump_path, std::ios::binary);
  if (!in) throw InputError(sendump_path, "cannot open");
  const auto file_size = static_cast<std::uint64_t>(fs::file_size(sendump_path));
  // Length-prefixed strings (the title, then "key value" headers, then an empty one). The byte
  // order is the one that gives a plausible first length.
  bool swap = false;
  auto read_string = [&](std::string& s) {
    const auto at = in.tellg();
    std::uint32_t n = read_u32(in, swap);
    if (n > 65536 && !swap) {
      swap = true;
      in.seekg(at);
      n = read_u32(in, swap);
    }
    if (!in || n > 65536)
      throw InputError(sendump_path, "not a sendump file (a header string of " + std::to_string(n) + " bytes)");
    s.assign(n, '\0');
    if (n && !in.read(s.data(), n)) throw InputError(sendump_path, "truncated header");
    if (!s.empty() && s.back() == '\0') s.pop_back();
    return n > 0;
  };
  std::string s;
  read_string(s);  // title
  std::uint32_t senones = 0, codewords = 0, streams = 0, shift = 10, clusters = 0;
  for (int k = 0; read_string(s); ++k) {
    if (k > 100) throw InputError(sendump_path, "more than 100 header lines");
    std::istringstream h(s);
    std::string key;
    std::uint64_t v = 0;
    if (!(h >> key >> v)) continue;
    if (v > (1u << 24)) throw InputError(sendump_path, "header '" + s + "': value out of range");
    if (key == "mixture_count") senones = static_cast<std::uint32_t>(v);
    if (key == "model_count") codewords = static_cast<std::uint32_t>(v);
    if (key == "feature_count") streams = static_cast<std::uint32_t>(v);
    if (key == "mixw_shift") shift = static_cast<std::uint32_t>(v);
    if (key == "cluster_count") clusters = static_cast<std::uint32_t>(v);
  }
  if (clusters != 0)
    throw InputError(sendump_path,
                     "clustered weights (cluster_count " + std::to_string(clusters) + ") are not supported");
  if (senones == 0) {
    codewords = read_u32(in, swap);
    senones = read_u32(in, swap);
  }
  const std::uint64_t body = std::uint64_t(streams) * codewords * senones;
  const auto left = file_size - static_cast<std::uint64_t>(in.tellg());
  if (!in || streams == 0 || codewords == 0 || senones == 0 || shift > 20 || body != left)
    throw InputError(sendump_path, std::to_string(streams) + " streams x " + std::to_string(codewords) +
                                       " codewords x " + std::to_string(senones) + " senones do not match the " +
                                       std::to_string(left) + " bytes of weights");
  std::vector<float> w(body);  // [senone][stream][codeword]
  std::vector<unsigned char> row(senones);
  for (std::uint32_t f = 0; f < streams; ++f)
    for (std::uint32_t c = 0; c < codewords; ++c) {
      in.read(reinterpret_cast<char*>(row.data()), senones);
      for (std::uint32_t sn = 0; sn < senones; ++sn)
        w[(std::uint64_t(sn) * streams + f) * codewords + c] =
            static_cast<float>(std::pow(1.0001, -double(std::uint32_t(row[sn]) << shift)));
    }
  std::ofstream out(out_path, std::ios::binary);
  std::string header = "s3\nversion 1.0\n";
  header += std::string((4 - (header.size() + 7) % 4) % 4, ' ') + "endhdr\n";  // data on 4 bytes
  out << header;
  const std::uint32_t head[] = {0x11223344u, senones, streams, codewords, static_cast<std::uint32_t>(body)};
  out.write(reinterpret_cast<const char*>(head), sizeof head);
  out.write(reinterpret_cast<const char*>(w.data()), static_cast<std::streamsize>(w.size() * sizeof(float)));
  if (!out) throw VoiceError("cannot write " + out_path);
}

namespace {

// The first `count` numbers after a Sphinx-3 binary parameter file's "s3 ... endhdr" header and
// byte order mark: its dimensions and count (4 for mixture weights; 7 for 3-stream Gaussians:
// codebooks, streams, densities, the three stream lengths, the count).
std::vector<std::uint32_t> s3_dimensions(const std::string& path, int count) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "missing");
  std::string line;
  if (!std::getline(in, line) || line != "s3") throw InputError(path, "not a Sphinx-3 parameter file");
  for (int k = 0; std::getline(in, line); ++k) {
    if (k > 50) throw InputError(path, "no end to its header");
    if (line.find("endhdr") != std::string::npos) break;
  }
  const std::uint32_t mark = read_u32(in, false);
  const bool swap = mark != 0x11223344u;
  if (swap && mark != 0x44332211u) throw InputError(path, "no byte order mark after the header");
  std::vector<std::uint32_t> dims;
  for (int k = 0; k < count; ++k) dims.push_back(read_u32(in, swap));
  if (!in) throw InputError(path, "truncated header");
  return dims;
}

}  // namespace

void check_adaptation(const std::string& dir, const std::string& model_dir_in) {
  const std::string model_dir = model_dir_in.empty() ? default_model_dir() : model_dir_in;
  const fs::path stock = fs::path(model_dir) / "en-us" / "en-us", mine = dir;
  std::error_code ec;
  if (!fs::is_directory(mine, ec))
    throw InputError(dir, "not an enrolment directory (semcage-voice --enrol writes one)");
  for (const char* f :
       {"mdef", "feat.params", "noisedict", "transition_matrices", "means", "variances", "mixture_weights"})
    if (!fs::is_regular_file(mine / f, ec)) throw InputError((mine / f).string(), "missing from the enrolment");
  // The Gaussians: the stock model's shape (codebooks, streams, densities, each stream's length,
  // the count); the numbers are the user's.
  for (const char* f : {"means", "variances"}) {
    const auto want = s3_dimensions((stock / f).string(), 7), have = s3_dimensions((mine / f).string(), 7);
    if (want != have) {
      auto shape = [](const std::vector<std::uint32_t>& d) {
        return std::to_string(d[0]) + " x " + std::to_string(d[1]) + " x " + std::to_string(d[2]);
      };
      throw InputError((mine / f).string(), shape(have) + " Gaussians where the model has " + shape(want) +
                                                ": an enrolment of another model");
    }
    const std::uint64_t bytes = fs::file_size(mine / f, ec);
    if (bytes < std::uint64_t(have[6]) * 4) throw InputError((mine / f).string(), "truncated");
  }
  const std::string mixw = (mine / "mixture_weights").string();
  const auto d = s3_dimensions(mixw, 4);  // senones, streams, codewords, count
  const std::uint64_t n = std::uint64_t(d[0]) * d[1] * d[2];
  if (d[1] != 3 || d[2] != 128 || d[3] != n || fs::file_size(mixw, ec) < n * 4)
    throw InputError(mixw, std::to_string(d[0]) + " x " + std::to_string(d[1]) + " x " + std::to_string(d[2]) +
                               " weights, expected senones x 3 streams x 128 codewords, all of them in the file");
}

namespace {

// The stock model's files and the trainer's programs that an enrolment needs.
struct EnrolmentTools {
  fs::path hmm, dict;
  std::string bw, map;
};

EnrolmentTools find_enrolment_tools(const std::string& model_dir) {
  const fs::path lang = fs::path(model_dir) / "en-us";
  EnrolmentTools t{lang / "en-us", lang / "cmudict-en-us.dict", trainer_dir() + "/bw", trainer_dir() + "/map_adapt"};
  for (const fs::path& p :
       {t.hmm / "mdef", t.hmm / "means", t.hmm / "variances", t.hmm / "sendump", t.hmm / "feat.params", t.dict})
    if (!fs::exists(p)) throw VoiceError("enrolment: no " + p.string() + " (apt-get install pocketsphinx-en-us)");
  for (const std::string& tool : {t.bw, t.map})
    if (::access(tool.c_str(), X_OK) != 0)
      throw VoiceError("enrolment needs " + tool +
                       " (apt-get install sphinxtrain; SEMCAGE_SPHINXTRAIN_DIR points elsewhere)");
  return t;
}

// Writes the usable utterances as WAVs with their control and transcription files into `dir`;
// the others are listed in the report as skipped. Throws InputError when too little remains.
EnrolmentReport write_training_set(const std::vector<EnrolmentUtterance>& utterances, const PronouncingDictionary& dict,
                                   const fs::path& dir) {
  EnrolmentReport report;
  const fs::path wav = dir / "wav";
  std::ofstream ctl(dir / "ctl"), trans(dir / "transcription");
  for (std::size_t k = 0; k < utterances.size(); ++k) {
    const auto& u = utterances[k];
    std::istringstream words(u.text);
    std::string missing;
    for (std::string w; words >> w;)
      if (!dict.contains(w)) missing += (missing.empty() ? "" : ", ") + w;
    if (!missing.empty()) {
      report.skipped.push_back(u.text + ": not in the dictionary: " + missing);
      continue;
    }
    if (u.samples.size() < std::size_t(kSampleRate) / 4) {
      report.skipped.push_back(u.text + ": under 250 ms of audio");
      continue;
    }
    const std::string id = "u" + std::to_string(k);
    write_wav((wav / (id + ".wav")).string(), Pcm{kSampleRate, u.samples});
    ctl << id << "\n";
    trans << "<s> " << u.text << " </s> (" << id << ")\n";
    ++report.utterances;
    report.seconds += u.samples.size() / double(kSampleRate);
  }
  if (report.utterances < 10 || report.seconds < 15.0) {
    std::ostringstream msg;
    msg << "enrolment needs at least 10 sentences and 15 s of speech; " << report.utterances << " sentences, "
        << std::fixed << std::setprecision(1) << report.seconds << " s remain";
    for (const auto& s : report.skipped) msg << "; skipped " << s;
    throw InputError("<enrolment>", msg.str());
  }
  return report;
}

// Features, then Baum-Welch statistics of the stock model on the user's sentences (bw), then the
// MAP update of the Gaussians and mixture weights into `fresh` (map_adapt). `d` is the scratch
// directory that write_training_set filled; each tool's log stays there.
void train_adaptation(const EnrolmentTools& t, const std::string& d, const fs::path& fresh) {
  const std::string wav = d + "/wav", feats = d + "/feats", hmm = t.hmm.string();
  run_tool({"sphinx_fe", "-argfile", hmm + "/feat.params", "-samprate", std::to_string(kSampleRate), "-c", d + "/ctl",
            "-di", wav, "-do", feats, "-ei", "wav", "-eo", "mfc", "-mswav", "yes"},
           d + "/fe.log", "sphinxbase-utils");
  run_tool({"pocketsphinx_mdef_convert", "-text", hmm + "/mdef", d + "/mdef.txt"}, d + "/mdef.log", "pocketsphinx");
  try {
    write_mixture_weights(hmm + "/sendump", d + "/mixture_weights");
  } catch (const InputError& e) {
    throw VoiceError(std::string("enrolment: ") + e.what());
  }
  fs::create_directories(d + "/acc");
  using Options = std::vector<std::pair<std::string, std::string>>;
  const Options bw = {{"-hmmdir", hmm},
                      {"-moddeffn", d + "/mdef.txt"},
                      {"-ts2cbfn", ".ptm."},
                      {"-feat", "1s_c_d_dd"},
                      {"-svspec", "0-12/13-25/26-38"},
                      {"-cmn", "batch"},
                      {"-agc", "none"},
                      {"-dictfn", t.dict.string()},
                      {"-fdictfn", hmm + "/noisedict"},
                      {"-ctlfn", d + "/ctl"},
                      {"-lsnfn", d + "/transcription"},
                      {"-accumdir", d + "/acc"},
                      {"-mixwfn", d + "/mixture_weights"},
                      {"-cepdir", feats},
                      {"-cepext", "mfc"}};
  // Transitions are kept as trained: a few sentences say little about durations.
  const Options map = {{"-moddeffn", d + "/mdef.txt"},
                       {"-ts2cbfn", ".ptm."},
                       {"-meanfn", hmm + "/means"},
                       {"-varfn", hmm + "/variances"},
                       {"-mixwfn", d + "/mixture_weights"},
                       {"-tmatfn", hmm + "/transition_matrices"},
                       {"-accumdir", d + "/acc"},
                       {"-mapmeanfn", (fresh / "means").string()},
                       {"-mapvarfn", (fresh / "variances").string()},
                       {"-mapmixwfn", (fresh / "mixture_weights").string()},
                       {"-maptmatfn", d + "/transition_matrices"}};
  auto command = [](const std::string& tool, const Options& options) {
    std::vector<std::string> argv{tool};
    for (const auto& [option, value] : options) argv.insert(argv.end(), {option, value});
    return argv;
  };
  run_tool(command(t.bw, bw), d + "/bw.log", "sphinxtrain");
  run_tool(command(t.map, map), d + "/map_adapt.log", "sphinxtrain");
}

// The new enrolment at `fresh` replaces the one at `out` (kept as .old until the swap is done),
// so that a failed enrolment leaves the user's previous one as it was.
void install_enrolment(const fs::path& fresh, const fs::path& out) {
  std::error_code ec;
  const fs::path old = out.string() + ".old";
  fs::remove_all(old, ec);
  if (fs::exists(out, ec)) fs::rename(out, old, ec);
  if (!ec) fs::rename(fresh, out, ec);
  if (ec)
    throw VoiceError("enrolment: cannot put the new enrolment at " + out.string() + ": " + ec.message() +
                     " (it is in " + fresh.string() + ")");
  fs::remove_all(old, ec);
}

}  // namespace

EnrolmentReport estimate_adaptation(const std::vector<EnrolmentUtterance>& utterances, const std::string& out_dir,
                                    const std::string& model_dir_in) {
  const std::string model_dir = model_dir_in.empty() ? default_model_dir() : model_dir_in;
  const EnrolmentTools tools = find_enrolment_tools(model_dir);
  PronouncingDictionary dict;
  try {
    dict = PronouncingDictionary::load(tools.dict.string());
  } catch (const InputError& e) {
    throw VoiceError(e.what());
  }
  ScratchDir dir;
  fs::create_directories(dir.path / "wav");
  fs::create_directories(dir.path / "feats");
  const EnrolmentReport report = write_training_set(utterances, dict, dir.path);

  // The new model is made beside the old one and swapped in whole.
  const fs::path out = out_dir, fresh = out.string() + ".part";
  std::error_code ec;
  fs::remove_all(fresh, ec);
  fs::create_directories(fresh, ec);
  if (ec) throw VoiceError("enrolment: cannot make " + fresh.string() + ": " + ec.message());
  try {  // on failure the scratch directory stays: the error names a log in it
    train_adaptation(tools, dir.path.string(), fresh);
    for (const char* f : {"mdef", "feat.params", "noisedict", "transition_matrices"}) {
      fs::copy_file(tools.hmm / f, fresh / f, fs::copy_options::overwrite_existing, ec);
      if (ec) throw VoiceError("enrolment: cannot write " + (fresh / f).string() + ": " + ec.message());
    }
    std::ofstream(fresh / "README") << "semcage voice enrolment: the en-us model of " << tools.hmm.string()
                                    << " adapted (MAP) to " << report.utterances << " sentences, " << report.seconds
                                    << " s of speech. Load it with --adaptation / --voice-adaptation.\n";
    check_adaptation(fresh.string(), model_dir);
  } catch (...) {
    dir.keep = true;
    fs::remove_all(fresh, ec);
    throw;
  }
  install_enrolment(fresh, out);
  return report;
}

}  // namespace semcage::voice
