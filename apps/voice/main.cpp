// semcage-voice: the voice front end on its own -- recognise commands in a WAV file, a raw
// stream or the microphone, and print them (and the rejections) as the editor would receive
// them. Exit status: 0 ok, 1 bad input (file, model), 2 usage.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <thread>

#include "semcage/core/error.h"
#include "semcage/core/parts.h"
#include "semcage/io/annotations_io.h"
#include "semcage/io/mesh_io.h"
#include "semcage/io/project.h"
#include "semcage/voice/adaptation.h"
#include "semcage/voice/live_enrolment.h"
#include "semcage/voice/audio_device.h"
#include "semcage/voice/earcon.h"
#include "semcage/voice/grammar.h"
#include "semcage/voice/recognizer.h"
#include "semcage/voice/wav.h"

namespace {

using namespace semcage;
using namespace semcage::voice;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

PartHierarchy load_parts(const std::string& mesh_path, const std::string& annotations_path) {
  const Mesh mesh = io::read_mesh(mesh_path);
  AnnotationFile file = io::read_annotations(annotations_path);
  const auto guess = guess_triangle_order(file.annotations, mesh);
  if (guess.order == TriangleOrder::Reversed)
    apply_triangle_order(file.annotations, TriangleOrder::Reversed, mesh.num_faces());
  return build_part_hierarchy(file.annotations, mesh, io::file_stem(mesh_path), annotations_path);
}

std::string clock(std::int64_t sample) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%7.2f", double(sample) / kSampleRate);
  return buf;
}

std::vector<std::string> read_prompts(const std::string& path) {
  if (path.empty()) return enrolment_prompts();
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open");
  std::vector<std::string> prompts;
  std::size_t line_no = 0;
  for (std::string l; std::getline(in, l);) {
    ++line_no;
    std::string words;
    for (const char c : l) {
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '\'')
        words += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      else if (!words.empty() && words.back() != ' ')
        words += ' ';
    }
    while (!words.empty() && words.back() == ' ') words.pop_back();
    if (!words.empty()) prompts.push_back(words);
    if (prompts.size() > 1000) throw InputError(path, line_no, "more than 1000 sentences");
  }
  if (prompts.empty()) throw InputError(path, "no sentences (one per line)");
  return prompts;
}

// Enrolment: the prompts read from a recording (--wav) or at the microphone, one at a time;
// the adapted model is written to the directory `out`.
int enrol(const std::string& out, const std::string& wav, bool mic, int device, const std::vector<std::string>& prompts,
          RecognizerOptions ropt) {
  std::vector<EnrolmentUtterance> utts;
  if (!wav.empty()) {
    utts = enrolment_utterances(read_wav_16k(wav), prompts, ropt, wav);
  } else if (mic) {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    LiveEnrolmentOptions lo;
    lo.device = device;
    lo.model_dir = ropt.model_dir;
    lo.out_dir = out;
    lo.prompts = prompts;
    LiveEnrolment enrolment(lo);
    std::size_t shown = prompts.size() + 1;
    std::string said;
    for (;;) {
      const LiveEnrolment::Status st = enrolment.status();
      if (st.stage == LiveEnrolment::Stage::Reading && st.read != shown) {
        if (shown > prompts.size())
          std::cerr << "semcage-voice: enrolling on " << st.source << ": read each sentence aloud, where you will use "
                    << "semcage, then pause (Ctrl+C stops)\n";
        shown = st.read;
        std::cout << "[" << st.read + 1 << "/" << st.total << "]  " << st.prompt << "\n" << std::flush;
      } else if (st.stage == LiveEnrolment::Stage::Reading && st.message != said &&
                 st.message.rfind("that was", 0) == 0) {
        std::cout << "    (" << st.message << ")\n" << std::flush;  // the same sentence again
      }
      said = st.message;
      if (st.stage == LiveEnrolment::Stage::Failed) {
        std::cerr << "semcage-voice: " << st.message << "\n";
        return 1;
      }
      if (st.stage == LiveEnrolment::Stage::Done) {
        std::cout << st.message << "\nwrote " << out << "; use it with --adaptation " << out << "\n";
        return 0;
      }
      if (g_stop) {
        std::cerr << "semcage-voice: enrolment stopped after " << st.read << " of " << st.total << " sentences; " << out
                  << " is unchanged\n";
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  const EnrolmentReport r = estimate_adaptation(utts, out, ropt.model_dir);
  for (const auto& s : r.skipped) std::cerr << "semcage-voice: skipped: " << s << "\n";
  std::cout << "wrote " << out << ": adapted to " << r.utterances << " sentences, " << std::fixed
            << std::setprecision(1) << r.seconds << " s; use it with --adaptation " << out << "\n";
  return 0;
}

/// What the command line asks for.
struct CommandLine {
  std::string wav, raw, annotations, mesh, model_dir, save_path, earcon_out, rejection = "garbage";
  bool whole = false, no_denoise = false;
  std::string dump_dir;
  bool mic = false, list_grammar = false, no_earcon = false, list_devices = false, quiet = false;
  double penalty = RecognizerOptions{}.garbage_phone_penalty;
  double quiet_penalty = RecognizerOptions{}.quiet_garbage_phone_penalty;
  double escape = RecognizerOptions{}.garbage_escape_penalty;
  int complete_hangover = RecognizerOptions{}.complete_hangover_frames;
  int prefix_hangover = RecognizerOptions{}.prefix_hangover_frames;
  int device = -1;
  std::vector<std::string> decoder_args;
  std::string adaptation, enrol_out, prompts_file;
  bool print_prompts = false;
  bool penalties_given = false;  ///< --garbage-penalty or --quiet-garbage-penalty was given
};

// Where the audio comes from, what the commands may name, and what is printed.
void add_input_options(CLI::App& app, CommandLine& c) {
  app.add_option("--wav", c.wav, "recognise the commands in this WAV file (any rate, mono or stereo)");
  app.add_option("--raw", c.raw, "recognise a raw 16 kHz mono s16le stream ('-' for standard input)");
  app.add_flag("--mic", c.mic, "listen on the microphone until Ctrl+C (or the spoken 'stop' twice)");
  app.add_flag("--whole", c.whole, "treat the --wav file as one utterance (no voice activity detection)");
  app.add_option("--dump-utterances", c.dump_dir, "write each utterance the VAD found to DIR/utt_N.wav");
  app.add_flag("--list-grammar", c.list_grammar, "print the grammar as JSGF, and what was left out");
  app.add_option("--annotations,-a", c.annotations, "part names from this .triant (needs --mesh)");
  app.add_option("--mesh,-m", c.mesh, "the mesh the annotations belong to");
  app.add_option("--model-dir", c.model_dir, "PocketSphinx model directory (holding en-us/)")
      ->default_str(default_model_dir());
  app.add_option("--save-path", c.save_path, "file the spoken 'save' writes (default: <mesh>_edited.obj)");
}

// How the recogniser decides: rejection, penalties, hangovers, denoising, decoder arguments.
void add_recognizer_options(CLI::App& app, CommandLine& c) {
  app.add_option("--rejection", c.rejection, "garbage (phone-loop rejection) or none (plain grammar)")
      ->check(CLI::IsMember({"garbage", "none"}));
  app.add_option("--garbage-penalty", c.penalty, "natural-log penalty per garbage phone (higher accepts more)");
  app.add_option("--quiet-garbage-penalty", c.quiet_penalty,
                 "the penalty once the speech stands well over the noise (NaN: --garbage-penalty always)");
  app.add_option("--escape-penalty", c.escape,
                 "cost of leaving an unfinished command for the phone loop (NaN: whole utterances only)");
  app.add_option("--complete-hangover", c.complete_hangover,
                 "10 ms frames of quiet that end a complete command in quiet (0: the VAD's 300 ms)");
  app.add_option("--prefix-hangover", c.prefix_hangover,
                 "10 ms frames of quiet waited for after an unfinished command (0: the VAD's)");
  app.add_flag("--no-denoise", c.no_denoise, "decode the input as it is, without noise suppression");
  app.add_option("--decoder-arg", c.decoder_args, "extra PocketSphinx argument pairs: --decoder-arg -beam 1e-60");
}

// Devices, the acknowledgement sound, and the speaker's enrolment.
void add_device_and_enrolment_options(CLI::App& app, CommandLine& c) {
  app.add_option("--device", c.device, "microphone device index (see --list-devices)");
  app.add_flag("--list-devices", c.list_devices, "list audio input devices");
  app.add_option("--earcon-wav", c.earcon_out, "write the acknowledgement sound to this WAV and exit");
  app.add_flag("--no-earcon", c.no_earcon, "do not play the acknowledgement sound");
  app.add_flag("--quiet,-q", c.quiet, "print only accepted commands, one per line");
  app.add_option("--adaptation", c.adaptation, "the speaker's enrolment (the directory --enrol writes)")
      ->check(CLI::ExistingPath);
  app.add_option("--enrol", c.enrol_out,
                 "enrol: adapt the model to the prompts read in --wav (in order) or at --mic, into DIR");
  app.add_option("--prompts", c.prompts_file, "the sentences to enrol with, one per line (default: --print-prompts)");
  app.add_flag("--print-prompts", c.print_prompts, "print the enrolment sentences and exit");
}

/// The commands that only print or write something and exit (--earcon-wav, --list-devices,
/// --print-prompts): their exit status, or nullopt when none was asked for.
std::optional<int> run_utility(const CommandLine& c) {
  if (!c.earcon_out.empty()) {
    try {
      write_wav(c.earcon_out, make_earcon());
      std::cout << "wrote " << c.earcon_out << " (" << make_earcon().samples.size() << " samples at 16 kHz)\n";
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "semcage-voice: " << e.what() << "\n";
      return 1;
    }
  }
  if (c.list_devices) {
    const AudioDevices d = list_audio_devices();
    if (!d.ok) {
      std::cerr << "semcage-voice: " << d.error << "\n";
      return 1;
    }
    std::cout << "default input:  " << (d.default_input.empty() ? "(none)" : d.default_input) << "\n"
              << "default output: " << (d.default_output.empty() ? "(none)" : d.default_output) << "\n";
    for (const auto& i : d.inputs) std::cout << "input " << i << "\n";
    return 0;
  }
  if (c.print_prompts) {
    for (const auto& p : enrolment_prompts()) std::cout << p << "\n";
    return 0;
  }
  return std::nullopt;
}

/// Options that do not fit together: the usage status (2) after saying why, or 0.
int check_usage(const CommandLine& c) {
  if (c.annotations.empty() != c.mesh.empty()) {
    std::cerr << "semcage-voice: --annotations and --mesh go together\n";
    return 2;
  }
  if (!c.enrol_out.empty() && c.wav.empty() == !c.mic) {
    std::cerr << "semcage-voice: --enrol needs the sentences read in --wav FILE, or --mic\n";
    return 2;
  }
  if (!c.list_grammar && !c.mic && c.wav.empty() && c.raw.empty()) {
    std::cerr << "semcage-voice: nothing to do: give --wav, --raw, --mic or --list-grammar (see --help)\n";
    return 2;
  }
  return 0;
}

/// The recogniser's options from the command line, without the speaker's enrolment.
RecognizerOptions recognizer_options(const CommandLine& c) {
  RecognizerOptions ropt;
  ropt.model_dir = c.model_dir;
  ropt.rejection = c.rejection == "none" ? Rejection::None : Rejection::GarbageLoop;
  ropt.garbage_phone_penalty = c.penalty;
  ropt.quiet_garbage_phone_penalty = c.quiet_penalty;
  ropt.garbage_escape_penalty = c.escape;
  ropt.complete_hangover_frames = c.complete_hangover;
  ropt.prefix_hangover_frames = c.prefix_hangover;
  ropt.denoise = !c.no_denoise;
  ropt.keep_audio = !c.dump_dir.empty();
  for (std::size_t i = 0; i + 1 < c.decoder_args.size(); i += 2)
    ropt.decoder_args.emplace_back(c.decoder_args[i], c.decoder_args[i + 1]);
  return ropt;
}

/// The pronouncing dictionary alone, for --list-grammar without starting the decoder.
std::shared_ptr<const PronouncingDictionary> load_dictionary(const std::string& model_dir) {
  const std::string dir = model_dir.empty() ? default_model_dir() : model_dir;
  try {
    return std::make_shared<const PronouncingDictionary>(
        PronouncingDictionary::load(dir + "/en-us/cmudict-en-us.dict"));
  } catch (const InputError& e) {
    throw VoiceError(std::string(e.what()) + " (install pocketsphinx-en-us, or give --model-dir)");
  }
}

/// Prints what the grammar left out: parts that cannot be said, and its notes.
void report_grammar(const Grammar& grammar) {
  for (const auto& u : grammar.unspeakable) {
    std::cerr << "semcage-voice: part #" << u.part << " '" << u.tag << "' cannot be said: ";
    if (u.missing_words.empty())
      std::cerr << "its name has no letters or digits\n";
    else {
      std::cerr << "not in the pronouncing dictionary:";
      for (const auto& w : u.missing_words) std::cerr << " '" << w << "'";
      std::cerr << "\n";
    }
  }
  for (const auto& n : grammar.notes) std::cerr << "semcage-voice: note: " << n << "\n";
}

/// Prints each recognition (and writes its audio with --dump-utterances), plays the earcon for
/// an accepted one, and stops the microphone at the second 'stop' in a row.
struct ResultPrinter {
  const CommandLine& c;
  SoundPlayer* player;
  const Pcm& earcon;
  int stops = 0, utterances = 0;

  void operator()(const Recognition& r) {
    if (!c.dump_dir.empty()) {
      Pcm u;
      u.samples = r.audio;
      write_wav(c.dump_dir + "/utt_" + std::to_string(++utterances) + ".wav", u);
    }
    if (r.accepted) {
      if (c.quiet)
        std::cout << r.command_text << "\n";
      else
        std::cout << clock(r.start_sample) << " -" << clock(r.end_sample) << " s  \"" << r.phrase << "\"  ->  "
                  << r.command_text << "   (decoded " << std::fixed << std::setprecision(1) << r.decode_ms
                  << " ms after the endpoint" << (r.second_pass ? ", decoded twice: the stream's first" : "") << ")\n";
      if (player) player->play(earcon);
      stops = r.phrase == "stop" ? stops + 1 : 0;
      if (c.mic && stops >= 2) g_stop = true;
    } else if (!c.quiet) {
      std::cout << clock(r.start_sample) << " -" << clock(r.end_sample) << " s  rejected: " << r.reason
                << (r.phrase.empty() ? "" : " [" + r.phrase + "]") << "\n";
    }
    std::cout.flush();
  }
};

// Files are fed in 20 ms blocks, as the microphone would deliver them, so the reported
// decode times are what live use would see.
void feed_all(Recognizer& rec, const Pcm& pcm) {
  constexpr std::size_t kBlock = 320;
  for (std::size_t i = 0; i < pcm.samples.size(); i += kBlock)
    rec.feed(pcm.samples.data() + i, std::min(kBlock, pcm.samples.size() - i));
  rec.flush();
}

/// Recognises the --wav file and the --raw stream, in that order.
void recognise_files(Recognizer& rec, const CommandLine& c) {
  if (!c.wav.empty()) {
    WavInfo info;
    const Pcm pcm = read_wav_16k(c.wav, &info);
    if (!c.quiet)
      std::cout << c.wav << ": " << info.channels << " channel(s), " << info.sample_rate << " Hz, "
                << info.bits_per_sample << " bits, " << std::fixed << std::setprecision(2)
                << double(info.frames) / info.sample_rate << " s\n";
    if (c.whole)
      rec.on_result(rec.recognize_utterance(pcm.samples.data(), pcm.samples.size()));
    else
      feed_all(rec, pcm);
  }
  if (!c.raw.empty()) {
    if (c.raw == "-")
      feed_all(rec, read_raw_s16le(std::cin));
    else {
      std::ifstream f(c.raw, std::ios::binary);
      if (!f) throw InputError(c.raw, "cannot open");
      feed_all(rec, read_raw_s16le(f));
    }
  }
}

/// Recognises the microphone until Ctrl+C, the second 'stop', or the device's end.
void recognise_microphone(Recognizer& rec, int device) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // The microphone thread only queues audio; recognition runs here.
  BlockingQueue<std::vector<std::int16_t>> audio(512);
  Microphone m([&](const std::int16_t* s, std::size_t n) { audio.push(std::vector<std::int16_t>(s, s + n)); },
               MicrophoneOptions{device});
  std::cerr << "semcage-voice: listening on " << m.device_name() << " at " << m.device_rate()
            << " Hz; say a command, Ctrl+C (or 'stop' twice) ends\n";
  while (!g_stop && m.running()) {
    if (auto block = audio.pop_for(std::chrono::milliseconds(100))) rec.feed(block->data(), block->size());
  }
  if (!m.error().empty()) std::cerr << "semcage-voice: " << m.error() << "\n";
  m.stop();
  rec.flush();
}

/// Enrols, lists the grammar, or recognises the commands asked for; the exit status. Throws
/// what its steps throw.
int run(const CommandLine& c) {
  std::optional<PartHierarchy> parts;
  if (!c.mesh.empty()) parts = load_parts(c.mesh, c.annotations);
  GrammarOptions gopt;
  gopt.save_path = !c.save_path.empty() ? c.save_path
                   : !c.mesh.empty()    ? io::file_stem(c.mesh) + "_edited.obj"
                                        : "edited.obj";

  RecognizerOptions ropt = recognizer_options(c);
  if (!c.enrol_out.empty()) return enrol(c.enrol_out, c.wav, c.mic, c.device, read_prompts(c.prompts_file), ropt);
  ropt.adaptation = c.adaptation;
  if (c.penalties_given)  // asked for: used as given
    ropt.enrolled_garbage_phone_penalty = ropt.enrolled_quiet_garbage_phone_penalty =
        std::numeric_limits<double>::quiet_NaN();

  // The grammar only needs the dictionary; --list-grammar works without starting the decoder.
  std::shared_ptr<const PronouncingDictionary> dict;
  std::unique_ptr<Recognizer> rec;
  if (c.list_grammar && !c.mic && c.wav.empty() && c.raw.empty()) {
    dict = load_dictionary(c.model_dir);
  } else {
    rec = std::make_unique<Recognizer>(ropt);
    dict = rec->shared_dictionary();
  }
  const Grammar grammar = build_grammar(*dict, parts ? &*parts : nullptr, gopt);
  report_grammar(grammar);
  if (c.list_grammar) {
    std::cout << grammar.jsgf();
    if (!rec) return 0;
  }
  rec->set_grammar(grammar);

  SoundPlayer* player = nullptr;
  std::unique_ptr<SoundPlayer> player_holder;
  const Pcm earcon = make_earcon();
  if (c.mic && !c.no_earcon) {
    player_holder = std::make_unique<SoundPlayer>();
    if (player_holder->available())
      player = player_holder.get();
    else
      std::cerr << "semcage-voice: " << player_holder->why() << "\n";
  }
  ResultPrinter print{c, player, earcon};
  rec->on_result = [&print](const Recognition& r) { print(r); };
  recognise_files(*rec, c);
  if (c.mic) recognise_microphone(*rec, c.device);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"semcage-voice: offline voice commands for semcage (PocketSphinx)"};
  CommandLine c;
  add_input_options(app, c);
  add_recognizer_options(app, c);
  add_device_and_enrolment_options(app, c);
  CLI11_PARSE(app, argc, argv);
  c.penalties_given = app.count("--garbage-penalty") || app.count("--quiet-garbage-penalty");

  if (const std::optional<int> rc = run_utility(c)) return *rc;
  if (const int rc = check_usage(c)) return rc;
  try {
    return run(c);
  } catch (const VoiceError& e) {
    std::cerr << "semcage-voice: " << e.what() << "\n";
    return 1;
  } catch (const InputError& e) {
    std::cerr << "semcage-voice: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {  // a library's precondition (std::invalid_argument), a write failure
    std::cerr << "semcage-voice: " << e.what() << "\n";
    return 1;
  }
}
