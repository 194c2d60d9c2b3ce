// WAV reading (good and bad files), resampling, the VAD on synthetic signals, the queue, the
// earcon, and the recogniser's messages when something is missing.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>
#include <filesystem>
#include <thread>

#include "semcage/core/error.h"
#include "semcage/voice/command_queue.h"
#include "semcage/voice/denoise.h"
#include "semcage/voice/earcon.h"
#include "semcage/voice/recognizer.h"
#include "semcage/voice/vad.h"
#include "semcage/voice/wav.h"

namespace semcage::voice {
namespace {

// A WAV header and data written by hand, so every field can be made wrong.
std::string wav_bytes(int format, int channels, int rate, int bits, const std::string& data, bool with_data = true,
                      int block_align = -1) {
  auto le32 = [](std::uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; };
  auto le16 = [](std::uint16_t v) { return std::string{char(v), char(v >> 8)}; };
  if (block_align < 0) block_align = channels * bits / 8;
  std::string fmt = le16(std::uint16_t(format)) + le16(std::uint16_t(channels)) + le32(std::uint32_t(rate)) +
                    le32(std::uint32_t(rate * block_align)) + le16(std::uint16_t(block_align)) +
                    le16(std::uint16_t(bits));
  std::string body = "WAVE" + std::string("fmt ") + le32(std::uint32_t(fmt.size())) + fmt;
  body += "LIST" + le32(4) + "INFO";  // a chunk to skip
  if (with_data) body += "data" + le32(std::uint32_t(data.size())) + data;
  return "RIFF" + le32(std::uint32_t(body.size())) + body;
}

std::string s16(const std::vector<std::int16_t>& v) {
  std::string out;
  for (const auto x : v) out += std::string{char(x & 0xff), char((x >> 8) & 0xff)};
  return out;
}

std::string error_of(const std::string& bytes) {
  std::istringstream in(bytes);
  try {
    read_wav(in, "bad.wav");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VoiceWav, ReadsMonoAndDownmixesStereo) {
  std::istringstream mono(wav_bytes(1, 1, 16000, 16, s16({0, 1000, -1000, 32767})));
  WavInfo info;
  const Pcm m = read_wav(mono, "m.wav", &info);
  EXPECT_EQ(m.sample_rate, 16000);
  EXPECT_EQ(m.samples, (std::vector<std::int16_t>{0, 1000, -1000, 32767}));
  EXPECT_EQ(info.channels, 1);
  EXPECT_EQ(info.frames, 4u);
  std::istringstream stereo(wav_bytes(1, 2, 44100, 16, s16({1000, 3000, -2000, 2000})));
  const Pcm s = read_wav(stereo, "s.wav", &info);
  EXPECT_EQ(s.sample_rate, 44100);
  EXPECT_EQ(s.samples, (std::vector<std::int16_t>{2000, 0}));
  EXPECT_EQ(info.channels, 2);
}

TEST(VoiceWav, Reads8And24BitAndFloat) {
  std::istringstream u8(wav_bytes(1, 1, 8000, 8, std::string{char(128), char(255), char(0)}));
  EXPECT_EQ(read_wav(u8).samples, (std::vector<std::int16_t>{0, 32512, -32768}));
  std::istringstream s24(wav_bytes(1, 1, 16000, 24, std::string{0, 0, 0x40, 0, 0, char(0xC0)}));
  EXPECT_EQ(read_wav(s24).samples, (std::vector<std::int16_t>{16384, -16384}));
  float f[2] = {0.5f, -0.25f};
  std::istringstream fl(wav_bytes(3, 1, 16000, 32, std::string(reinterpret_cast<char*>(f), 8)));
  EXPECT_EQ(read_wav(fl).samples, (std::vector<std::int16_t>{16384, -8192}));
}

TEST(VoiceWav, BadFilesSayWhatIsWrong) {
  EXPECT_NE(error_of("").find("shorter than a RIFF header"), std::string::npos);
  EXPECT_NE(error_of("ID3\x03 this is an mp3 file.....").find("does not start with RIFF"), std::string::npos);
  EXPECT_NE(error_of(wav_bytes(0x11, 1, 16000, 4, "abcd")).find("IMA ADPCM"), std::string::npos);
  EXPECT_NE(error_of(wav_bytes(7, 1, 8000, 8, "abcd")).find("mu-law"), std::string::npos);
  EXPECT_NE(error_of(wav_bytes(1, 1, 16000, 12, "abcd", true, 2)).find("12 bits"), std::string::npos);
  EXPECT_NE(error_of(wav_bytes(1, 0, 16000, 16, "abcd", true, 2)).find("0 channels"), std::string::npos);
  EXPECT_NE(error_of(wav_bytes(1, 1, 0, 16, "abcd")).find("sample rate"), std::string::npos);
  EXPECT_NE(error_of(wav_bytes(1, 1, 16000, 16, "abcd", false)).find("no 'data' chunk"), std::string::npos);
  EXPECT_NE(error_of(wav_bytes(1, 2, 16000, 16, "abcd", true, 3)).find("inconsistent"), std::string::npos);
  const std::string bare("RIFF\x04\0\0\0WAVE", 12);
  EXPECT_NE(error_of(bare).find("no 'fmt ' chunk"), std::string::npos);
  // Every message names the file and how to convert it when the encoding is the problem.
  EXPECT_EQ(error_of(bare).rfind("bad.wav: ", 0), 0u);
  EXPECT_NE(error_of(wav_bytes(0x55, 1, 16000, 0, "abcd", true, 1)).find("sox in.wav -r 16000"), std::string::npos);
}

TEST(VoiceWav, ATruncatedDataChunkIsReadUpToItsEnd) {
  std::string bytes = wav_bytes(1, 1, 16000, 16, s16({1, 2, 3, 4}));
  bytes.resize(bytes.size() - 3);  // cut into the third sample
  std::istringstream in(bytes);
  WavInfo info;
  EXPECT_EQ(read_wav(in, "cut.wav", &info).samples, (std::vector<std::int16_t>{1, 2}));
  EXPECT_EQ(info.frames, 2u);
}

TEST(VoiceWav, MissingFileIsAnInputError) { EXPECT_THROW(read_wav("/nonexistent/x.wav"), InputError); }

TEST(VoiceWav, WriteThenReadRoundTrips) {
  Pcm p;
  p.sample_rate = 22050;
  p.samples = {0, -32768, 32767, 5, -5};
  std::stringstream buf;
  write_wav(buf, p);
  const Pcm q = read_wav(buf);
  EXPECT_EQ(q.sample_rate, 22050);
  EXPECT_EQ(q.samples, p.samples);
}

TEST(VoiceWav, RawStreamIsLittleEndianInt16) {
  std::istringstream in(s16({1, -2, 300}) + "x");  // a trailing odd byte is ignored
  EXPECT_EQ(read_raw_s16le(in).samples, (std::vector<std::int16_t>{1, -2, 300}));
}

Pcm sine(int rate, double hz, double seconds, double amplitude = 0.5) {
  Pcm p;
  p.sample_rate = rate;
  const auto n = static_cast<std::size_t>(seconds * rate);
  for (std::size_t i = 0; i < n; ++i)
    p.samples.push_back(
        static_cast<std::int16_t>(amplitude * 32767 * std::sin(2 * std::numbers::pi * hz * double(i) / rate)));
  return p;
}

double rms(const std::vector<std::int16_t>& v, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t i = from; i < to; ++i) s += double(v[i]) * v[i];
  return std::sqrt(s / double(to - from));
}

TEST(VoiceResample, KeepsInBandTonesAndRemovesAliases) {
  // 1 kHz at 48 kHz -> 16 kHz keeps its level; 10 kHz (above the new Nyquist) is removed.
  const Pcm in_band = resample(sine(48000, 1000, 0.5), 16000);
  ASSERT_EQ(in_band.samples.size(), 8000u);
  EXPECT_NEAR(rms(in_band.samples, 1000, 7000), 0.5 * 32767 / std::sqrt(2.0), 300);
  const Pcm alias = resample(sine(48000, 10000, 0.5), 16000);
  EXPECT_LT(rms(alias.samples, 1000, 7000), 0.01 * 32767);
  // Upsampling 8 kHz -> 16 kHz doubles the length and keeps a 500 Hz tone.
  const Pcm up = resample(sine(8000, 500, 0.5), 16000);
  EXPECT_EQ(up.samples.size(), 8000u);
  EXPECT_NEAR(rms(up.samples, 1000, 7000), 0.5 * 32767 / std::sqrt(2.0), 300);
}

TEST(VoiceResample, StreamingInBlocksEqualsOneCall) {
  const Pcm in = sine(44100, 440, 0.3);
  const Pcm whole = resample(in, 16000);
  StreamResampler r(44100, 16000);
  std::vector<std::int16_t> out;
  for (std::size_t i = 0; i < in.samples.size(); i += 441)
    r.process(in.samples.data() + i, std::min<std::size_t>(441, in.samples.size() - i), out);
  ASSERT_LE(out.size(), whole.samples.size());
  ASSERT_GT(out.size(), whole.samples.size() - 100);
  for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], whole.samples[i]) << i;
}

// ---- VAD ----

std::vector<std::int16_t> noise(std::size_t n, double rms_level, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, rms_level * 32767);
  std::vector<std::int16_t> v(n);
  for (auto& x : v) x = static_cast<std::int16_t>(std::clamp(g(rng), -32768.0, 32767.0));
  return v;
}

// A "syllable": a 300 Hz tone with harmonics, in band for the VAD's band-pass.
std::vector<std::int16_t> burst(double seconds, double amplitude) {
  const Pcm a = sine(16000, 300, seconds, amplitude * 0.6), b = sine(16000, 900, seconds, amplitude * 0.4);
  std::vector<std::int16_t> v(a.samples.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::int16_t>(a.samples[i] + b.samples[i]);
  return v;
}

struct Split {
  std::vector<VadEvent> starts, ends, dropped;
  std::size_t speech_samples = 0;
};

Split run_vad(const std::vector<std::int16_t>& signal, VadOptions o = {}, std::size_t block = 333) {
  VoiceActivityDetector vad(o);
  std::vector<VadEvent> ev;
  for (std::size_t i = 0; i < signal.size(); i += block)
    vad.process(signal.data() + i, std::min(block, signal.size() - i), ev);
  vad.flush(ev);
  Split s;
  for (auto& e : ev) {
    s.speech_samples += e.samples.size();
    if (e.kind == VadEvent::Start) s.starts.push_back(e);
    if (e.kind == VadEvent::End) s.ends.push_back(e);
    if (e.kind == VadEvent::Dropped) s.dropped.push_back(e);
  }
  return s;
}

void append(std::vector<std::int16_t>& to, const std::vector<std::int16_t>& what) {
  to.insert(to.end(), what.begin(), what.end());
}

TEST(VoiceVad, SplitsBurstsSeparatedByPausesInSilence) {
  std::vector<std::int16_t> s(8000, 0);  // 0.5 s
  append(s, burst(0.6, 0.3));
  s.resize(s.size() + 16000, 0);  // 1 s pause
  append(s, burst(0.4, 0.3));
  s.resize(s.size() + 16000, 0);
  const Split r = run_vad(s);
  ASSERT_EQ(r.ends.size(), 2u);
  EXPECT_TRUE(r.dropped.empty());
  // The onset is declared a few frames in; the preroll (25 frames) reaches back before it.
  EXPECT_LE(r.ends[0].start_sample, 8000 - 20 * 160);
  EXPECT_GE(r.ends[0].start_sample, 8000 - 25 * 160);
  EXPECT_NEAR(double(r.ends[0].end_sample), 8000.0 + 9600, 400);
  EXPECT_NEAR(double(r.ends[1].end_sample), 8000.0 + 9600 + 16000 + 6400, 400);
}

TEST(VoiceVad, ShortPausesInsideAnUtteranceDoNotSplitIt) {
  std::vector<std::int16_t> s(8000, 0);
  append(s, burst(0.3, 0.3));
  s.resize(s.size() + 2400, 0);  // 150 ms: a stop closure or a breath between words
  append(s, burst(0.3, 0.3));
  s.resize(s.size() + 16000, 0);
  EXPECT_EQ(run_vad(s).ends.size(), 1u);
}

TEST(VoiceVad, FindsSpeechInNoiseAtSixDbAndIgnoresNoiseAlone) {
  const double noise_rms = 0.02;
  std::vector<std::int16_t> s = noise(16000 * 4, noise_rms, 7);
  const auto b = burst(0.6, noise_rms * std::sqrt(2.0) * std::pow(10.0, 6.0 / 20));  // tone RMS 6 dB over noise
  for (std::size_t i = 0; i < b.size(); ++i) s[16000 + i] = static_cast<std::int16_t>(s[16000 + i] + b[i]);
  const Split r = run_vad(s);
  ASSERT_EQ(r.ends.size(), 1u);
  EXPECT_NEAR(double(r.ends[0].end_sample), 16000.0 + b.size(), 800);
  EXPECT_TRUE(run_vad(noise(16000 * 4, noise_rms, 8)).ends.empty());
}

TEST(VoiceVad, ClicksAreDroppedAndLongSpeechIsCut) {
  std::vector<std::int16_t> s(8000, 0);
  append(s, burst(0.05, 0.5));  // 50 ms click
  s.resize(s.size() + 16000, 0);
  const Split click = run_vad(s);
  EXPECT_TRUE(click.ends.empty());
  EXPECT_EQ(click.dropped.size(), 1u);
  VadOptions o;
  o.max_speech_frames = 200;  // 2 s
  std::vector<std::int16_t> l(8000, 0);
  append(l, burst(5.0, 0.3));
  EXPECT_GE(run_vad(l, o).ends.size(), 2u);
}

TEST(VoiceVad, BlockSizeDoesNotChangeTheResult) {
  std::vector<std::int16_t> s = noise(16000 * 3, 0.01, 3);
  const auto b = burst(0.5, 0.1);
  for (std::size_t i = 0; i < b.size(); ++i) s[12000 + i] = static_cast<std::int16_t>(s[12000 + i] + b[i]);
  const Split a = run_vad(s, {}, 1), c = run_vad(s, {}, 160), d = run_vad(s, {}, 4096);
  ASSERT_EQ(a.ends.size(), 1u);
  EXPECT_EQ(a.ends[0].start_sample, c.ends[0].start_sample);
  EXPECT_EQ(a.ends[0].end_sample, d.ends[0].end_sample);
  EXPECT_EQ(a.speech_samples, d.speech_samples);
}

TEST(VoiceVad, StartCarriesThePreroll) {
  std::vector<std::int16_t> s(8000, 0);
  append(s, burst(0.5, 0.3));
  s.resize(s.size() + 16000, 0);
  const Split r = run_vad(s);
  ASSERT_EQ(r.starts.size(), 1u);
  EXPECT_EQ(r.starts[0].samples.size(), 25u * 160u);
}

TEST(VoiceVad, UnderNoiseAPauseOfAStopClosureDoesNotSplitTheUtterance) {
  // 350 ms between two syllables: in silence that ends the utterance (300 ms of quiet), under
  // noise, where the syllables stand only ~10 dB over the floor, the longer noisy hangover holds.
  auto two_syllables = [](std::vector<std::int16_t> s, double amplitude, std::size_t at) {
    const auto b = burst(0.3, amplitude);
    for (std::size_t i = 0; i < b.size(); ++i) {
      s[at + i] = static_cast<std::int16_t>(s[at + i] + b[i]);
      s[at + b.size() + 5600 + i] = static_cast<std::int16_t>(s[at + b.size() + 5600 + i] + b[i]);
    }
    return s;
  };
  const auto quiet = two_syllables(std::vector<std::int16_t>(16000 * 3, 0), 0.3, 16000);
  EXPECT_EQ(run_vad(quiet).ends.size(), 2u);
  const double noise_rms = 0.02;
  const auto noisy = two_syllables(noise(16000 * 4, noise_rms, 11), noise_rms * 3.0, 16000);
  EXPECT_EQ(run_vad(noisy).ends.size(), 1u);
}

TEST(VoiceVad, EndCarriesThePeakLevel) {
  std::vector<std::int16_t> s(8000, 0);
  append(s, burst(0.5, 0.3));
  s.resize(s.size() + 16000, 0);
  const Split r = run_vad(s);
  ASSERT_EQ(r.ends.size(), 1u);
  // 300 Hz at 0.18 and 900 Hz at 0.12 of full scale: about -16.5 dBFS in the band.
  EXPECT_NEAR(r.ends[0].peak_db, 10 * std::log10(0.18 * 0.18 / 2 + 0.12 * 0.12 / 2), 1.5);
}

// ---- denoiser ----

std::vector<std::int16_t> denoise_all(const std::vector<std::int16_t>& in, std::size_t block) {
  Denoiser d;
  std::vector<std::int16_t> out;
  for (std::size_t i = 0; i < in.size(); i += block) d.process(in.data() + i, std::min(block, in.size() - i), out);
  d.flush(out);
  return out;
}

TEST(VoiceDenoise, WithoutNoiseTheInputComesBackDelayed) {
  std::vector<std::int16_t> s(8000, 0);
  append(s, burst(0.5, 0.3));
  s.resize(s.size() + 8000, 0);
  const auto out = denoise_all(s, 333);
  const auto lat = static_cast<std::size_t>(Denoiser{}.latency());
  ASSERT_GE(out.size(), s.size() + lat);
  for (std::size_t i = 0; i < lat; ++i) ASSERT_EQ(out[i], 0) << i;
  for (std::size_t i = 0; i < s.size(); ++i) ASSERT_NEAR(out[i + lat], s[i], 1) << i;
}

TEST(VoiceDenoise, BlockSizeDoesNotChangeTheOutput) {
  std::vector<std::int16_t> s = noise(16000 * 2, 0.02, 5);
  const auto b = burst(0.5, 0.1);
  for (std::size_t i = 0; i < b.size(); ++i) s[12000 + i] = static_cast<std::int16_t>(s[12000 + i] + b[i]);
  const auto a = denoise_all(s, 1), c = denoise_all(s, 320), d = denoise_all(s, 5000);
  EXPECT_EQ(a, c);
  EXPECT_EQ(a, d);
}

TEST(VoiceDenoise, EstimatesWhiteNoiseAndLowersItMoreThanSpeech) {
  const double sigma = 0.02 * 32767;
  std::vector<std::int16_t> s = noise(16000 * 4, 0.02, 9);
  Denoiser d;
  std::vector<std::int16_t> out;
  d.process(s.data(), 16000 * 2, out);
  // The periodogram of white noise through the window is sigma^2 * sum(w^2) = sigma^2 * N / 2.
  const double expected = sigma * sigma * d.options().frame / 2.0;
  double mean = 0.0;
  for (std::size_t k = 5; k + 5 < d.noise_power().size(); ++k) mean += d.noise_power()[k];
  mean /= double(d.noise_power().size() - 10);
  EXPECT_GT(mean, 0.6 * expected);
  EXPECT_LT(mean, 1.4 * expected);
  // Then a tone 10 dB over the noise: the tone keeps most of its level, the noise loses more.
  const auto tone = sine(16000, 500, 1.0, 0.02 * std::sqrt(2.0) * std::pow(10.0, 10.0 / 20)).samples;
  const std::size_t at = 16000 * 2 + 4000;
  for (std::size_t i = 0; i < tone.size(); ++i) s[at + i] = static_cast<std::int16_t>(s[at + i] + tone[i]);
  d.process(s.data() + 16000 * 2, s.size() - 16000 * 2, out);
  const std::size_t lat = static_cast<std::size_t>(d.latency());
  const double noise_before = rms(s, 16000 * 3 + 6000, 16000 * 4 - 1000);  // after the tone
  const double noise_after = rms(out, 16000 * 3 + 6000 + lat, 16000 * 4 - 1000 + lat);
  const double tone_before = rms(s, 16000 * 2 + 6000, 16000 * 3);
  const double tone_after = rms(out, 16000 * 2 + 6000 + lat, 16000 * 3 + lat);
  EXPECT_LT(20 * std::log10(noise_after / noise_before), -6.0);
  EXPECT_GT(20 * std::log10(tone_after / tone_before), -3.0);
}

// ---- queue ----

TEST(VoiceQueue, DeliversInOrderAcrossThreadsAndCloses) {
  CommandQueue q(1000);
  std::thread producer([&] {
    for (int i = 0; i < 500; ++i) q.push({"level " + std::to_string(i % 10), "", 0, 0, 0});
    q.close();
  });
  int n = 0;
  while (auto c = q.pop()) {
    EXPECT_EQ(c->text, "level " + std::to_string(n % 10));
    ++n;
  }
  producer.join();
  EXPECT_EQ(n, 500);
  EXPECT_FALSE(q.push({"undo", "", 0, 0, 0}));
  EXPECT_FALSE(q.try_pop());
}

TEST(VoiceQueue, TimesOutAndDropsTheOldestWhenFull) {
  BlockingQueue<int> q(2);
  EXPECT_FALSE(q.pop_for(std::chrono::milliseconds(5)));
  q.push(1);
  q.push(2);
  q.push(3);
  EXPECT_EQ(q.dropped(), 1u);
  EXPECT_EQ(q.try_pop(), 2);
  EXPECT_EQ(q.pop_for(std::chrono::milliseconds(5)), 3);
}

// ---- earcon ----

TEST(VoiceEarcon, SixtyMillisecondsOfTwoTonesWithoutClicks) {
  const Pcm e = make_earcon();
  ASSERT_EQ(e.samples.size(), 960u);  // 60 ms at 16 kHz
  EXPECT_LE(std::abs(e.samples.front()), 50);
  EXPECT_LE(std::abs(e.samples.back()), 500);
  const auto peak = *std::max_element(e.samples.begin(), e.samples.end());
  EXPECT_NEAR(peak, 0.3 * 32767, 400);
  // The second half is higher: count zero crossings.
  auto crossings = [&](std::size_t a, std::size_t b) {
    int c = 0;
    for (std::size_t i = a + 1; i < b; ++i) c += (e.samples[i - 1] < 0) != (e.samples[i] < 0);
    return c;
  };
  EXPECT_GT(crossings(480, 960), crossings(0, 480));
  const std::string path = testing::TempDir() + "/earcon.wav";
  write_wav(path, e);
  EXPECT_EQ(read_wav(path).samples, e.samples);
}

// ---- missing pieces ----

TEST(VoiceRecognizer, NoModelDirectoryIsAClearError) {
  RecognizerOptions o;
  o.model_dir = "/nonexistent/pocketsphinx";
  try {
    Recognizer r(o);
    FAIL();
  } catch (const VoiceError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/pocketsphinx"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("pocketsphinx-en-us"), std::string::npos);
  }
  const std::string empty = testing::TempDir() + "/empty-model";
  std::filesystem::create_directories(empty + "/en-us/en-us");
  o.model_dir = empty;
  try {
    Recognizer r(o);
    FAIL();
  } catch (const VoiceError& e) {
    EXPECT_NE(std::string(e.what()).find("'mdef' is missing"), std::string::npos);
  }
}

// Starting the audio library says nothing of its own: without a JACK server, PortAudio's JACK
// probe made libjack print five lines ("Cannot connect to server socket", "jack server is not
// running or cannot be started", ...) before anything semcage said.
TEST(VoiceAudio, StartingTheAudioLibraryPrintsOnlyWhatSemcageSays) {
  FILE* p = popen((std::string(SEMCAGE_VOICE_CLI) + " --list-devices 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << out;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);)
    EXPECT_TRUE(line.rfind("default input:", 0) == 0 || line.rfind("default output:", 0) == 0 ||
                line.rfind("  ", 0) == 0 || line.rfind("input ", 0) == 0 || line.rfind("output ", 0) == 0)
        << "not semcage's: " << line;
  EXPECT_EQ(out.find("jack"), std::string::npos) << out;
  EXPECT_EQ(out.find("Jack"), std::string::npos) << out;
}

}  // namespace
}  // namespace semcage::voice
