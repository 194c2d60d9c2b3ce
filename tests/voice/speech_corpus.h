#pragma once
// Speech made at test time: espeak-ng speaks each phrase, sox brings it to 16 kHz mono 16-bit,
// and the clips are laid end to end into a stream with pauses, clean or under white noise at a
// given SNR -- so the recogniser is exercised with its VAD as it would be live, and no audio is
// committed.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "semcage/voice/grammar.h"
#include "semcage/voice/recognizer.h"
#include "semcage/voice/wav.h"

namespace semcage::voice::test {

inline bool have_program(const char* name) {
  return std::system(("command -v " + std::string(name) + " >/dev/null 2>&1").c_str()) == 0;
}

/// Skips the test, with the reason, when espeak-ng or sox is missing.
#define SEMCAGE_REQUIRE_SPEECH_TOOLS()                                                                      \
  do {                                                                                                      \
    if (!::semcage::voice::test::have_program("espeak-ng") || !::semcage::voice::test::have_program("sox")) \
      GTEST_SKIP() << "espeak-ng and sox are needed to make test speech (apt-get install espeak-ng sox)";   \
  } while (0)

struct Voice {
  std::string name;  ///< espeak-ng -v
  int speed = 160;   ///< espeak-ng -s, words per minute
  std::string label() const { return name + "@" + std::to_string(speed); }
};

inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// A temporary directory removed with the object.
class TempDir {
public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "semcage-voice-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data()) ? tmpl : std::string();
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

private:
  std::string path_;
};

/// A file name for one (voice, text) clip: the same pair always gets the same name.
inline std::string clip_name(const Voice& voice, const std::string& text) {
  std::string name = voice.label() + "_" + text;
  for (auto& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name + ".wav";
}

/// Speaks every (voice, text) pair into `dir`; clips[v][t] is text t in voice v. Runs two shells
/// at once (the machines this runs on have two cores). A clip already in `dir` is not spoken
/// again, so a directory kept between runs (SEMCAGE_VOICE_CACHE) makes re-tuning runs quicker.
inline std::vector<std::vector<Pcm>> synthesize(const std::vector<Voice>& voices, const std::vector<std::string>& texts,
                                                const std::string& dir) {
  std::vector<std::string> scripts(2);
  std::size_t k = 0;
  for (std::size_t v = 0; v < voices.size(); ++v)
    for (std::size_t t = 0; t < texts.size(); ++t) {
      const std::string out = dir + "/" + clip_name(voices[v], texts[t]);
      if (std::filesystem::exists(out)) continue;
      // Spoken to a temporary name and renamed, so an interrupted run leaves no half clip.
      scripts[k++ % 2] += "espeak-ng -v " + shell_quote(voices[v].name) + " -s " + std::to_string(voices[v].speed) +
                          " --stdout " + shell_quote(texts[t]) +
                          " | sox -q -R -t wav - -r 16000 -c 1 -b 16 -e signed-integer " +
                          shell_quote(out + ".part.wav") + " && mv " + shell_quote(out + ".part.wav") + " " +
                          shell_quote(out) + " || echo FAILED " + shell_quote(out) + "\n";
    }
  std::string cmd;
  for (std::size_t s = 0; s < scripts.size(); ++s) {
    if (scripts[s].empty()) continue;
    const std::string file = dir + "/synth" + std::to_string(s) + ".sh";
    std::ofstream(file) << scripts[s];
    cmd += "sh " + shell_quote(file) + " > " + shell_quote(file + ".log") + " 2>&1 & ";
  }
  if (!cmd.empty()) {
    EXPECT_EQ(std::system((cmd + "wait").c_str()), 0);
  }
  std::vector<std::vector<Pcm>> clips(voices.size());
  for (std::size_t v = 0; v < voices.size(); ++v)
    for (std::size_t t = 0; t < texts.size(); ++t)
      clips[v].push_back(read_wav_16k(dir + "/" + clip_name(voices[v], texts[t])));
  return clips;
}

/// Mean power of the active part of a clip: frames within 40 dB of the loudest, so leading
/// and trailing silence do not dilute it (the SNR is the speech's, not the file's).
inline double active_power(const Pcm& clip) {
  std::vector<double> frames;
  for (std::size_t i = 0; i + 160 <= clip.samples.size(); i += 160) {
    double s = 0.0;
    for (std::size_t j = 0; j < 160; ++j) s += double(clip.samples[i + j]) * clip.samples[i + j];
    frames.push_back(s / 160.0);
  }
  if (frames.empty()) return 0.0;
  const double peak = *std::max_element(frames.begin(), frames.end());
  double sum = 0.0;
  int n = 0;
  for (const double f : frames)
    if (f > peak * 1e-4) {
      sum += f;
      ++n;
    }
  return n ? sum / n : 0.0;
}

struct Stream {
  Pcm pcm;
  std::vector<std::pair<std::int64_t, std::int64_t>> spans;  ///< [start, end) of clip k
};

enum class NoiseColour { White, Pink };

/// Lays clips end to end with `gap_s` of silence between them (and before the first), then,
/// when snr_db is finite, adds Gaussian noise at that SNR relative to the clips' mean active
/// power, over the whole stream (a constant background, as a fan or a room would be): white, or
/// pink (power falling 3 dB an octave, most of it under 1 kHz, as a room's rumble and a fan's
/// hum are; white noise through Paul Kellet's economy filter, rescaled to the same power).
inline Stream make_stream(const std::vector<const Pcm*>& clips, double gap_s, double snr_db, unsigned seed,
                          NoiseColour colour = NoiseColour::White) {
  Stream s;
  const auto gap = static_cast<std::size_t>(gap_s * kSampleRate);
  double power = 0.0;
  for (const Pcm* c : clips) {
    s.pcm.samples.insert(s.pcm.samples.end(), gap, 0);
    const auto start = static_cast<std::int64_t>(s.pcm.samples.size());
    s.pcm.samples.insert(s.pcm.samples.end(), c->samples.begin(), c->samples.end());
    s.spans.emplace_back(start, static_cast<std::int64_t>(s.pcm.samples.size()));
    power += active_power(*c);
  }
  s.pcm.samples.insert(s.pcm.samples.end(), gap, 0);
  if (std::isfinite(snr_db) && !clips.empty()) {
    power /= double(clips.size());
    const double sigma = std::sqrt(power / std::pow(10.0, snr_db / 10.0));
    std::mt19937 rng(seed);
    std::normal_distribution<double> unit(0.0, 1.0);
    std::vector<double> n(s.pcm.samples.size());
    for (auto& v : n) v = unit(rng);
    if (colour == NoiseColour::Pink) {
      double b0 = 0, b1 = 0, b2 = 0, power = 0;
      for (auto& v : n) {
        b0 = 0.99765 * b0 + v * 0.0990460;
        b1 = 0.96300 * b1 + v * 0.2965164;
        b2 = 0.57000 * b2 + v * 1.0526913;
        v = b0 + b1 + b2 + v * 0.1848;
        power += v * v;
      }
      const double scale = n.empty() ? 1.0 : 1.0 / std::sqrt(power / double(n.size()));
      for (auto& v : n) v *= scale;
    }
    for (std::size_t i = 0; i < n.size(); ++i)
      s.pcm.samples[i] =
          static_cast<std::int16_t>(std::clamp(std::lround(s.pcm.samples[i] + sigma * n[i]), -32768L, 32767L));
  }
  return s;
}

/// `text` spoken by espeak-ng, with half a second of silence before and after, as a 16 kHz WAV.
inline std::string spoken_wav(const TempDir& dir, const std::string& text) {
  const std::string path = dir.path() + "/" + clip_name({"en-us", 160}, text);
  const std::string cmd = "espeak-ng -v en-us -s 160 --stdout " + shell_quote(text) +
                          " | sox -q -R -t wav - -r 16000 -c 1 -b 16 -e signed-integer " + shell_quote(path) +
                          " pad 0.5 0.5";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return path;
}

/// Skips when there is no acoustic model (the service would only report that). A look at the
/// files, not a Recognizer: loading the dictionary twice per test is what would cost time.
#define SEMCAGE_REQUIRE_MODEL()                                                                \
  do {                                                                                         \
    if (!std::filesystem::exists(::semcage::voice::default_model_dir() + "/en-us/en-us/mdef")) \
      GTEST_SKIP() << "no PocketSphinx model under " << ::semcage::voice::default_model_dir()  \
                   << " (pocketsphinx-en-us)";                                                 \
  } while (0)

/// Every utterance a fresh recogniser with `options` and the fixed vocabulary finds in `pcm`,
/// fed at once and flushed.
inline std::vector<Recognition> recognise(const RecognizerOptions& options, const Pcm& pcm) {
  Recognizer rec(options);
  rec.set_grammar(build_grammar(rec.dictionary(), nullptr));
  std::vector<Recognition> got;
  rec.on_result = [&](const Recognition& r) { got.push_back(r); };
  rec.feed(pcm.samples.data(), pcm.samples.size());
  rec.flush();
  return got;
}

/// A WAV of 0.1 s of digital silence under the test's temporary directory.
inline std::string silent_wav(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name;
  Pcm silence;
  silence.samples.assign(1600, 0);
  write_wav(path, silence);
  return path;
}

}  // namespace semcage::voice::test
