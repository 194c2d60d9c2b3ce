// Enrolment (voice/adaptation.h): the expansion of the model's compressed mixture weights, the
// check of an enrolment directory, that a loaded enrolment is what the decoder uses, and one
// enrolment end to end (espeak-ng reads the prompts; sphinxtrain adapts), through the library
// and through semcage-voice --enrol. How much it gains is measured in test_accuracy.cpp.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <chrono>

#include "semcage/core/error.h"
#include "speech_corpus.h"
#include "semcage/voice/adaptation.h"
#include "semcage/voice/grammar.h"
#include "semcage/voice/live_enrolment.h"
#include "semcage/voice/recognizer.h"

namespace semcage::voice {
namespace {

namespace fs = std::filesystem;

void put_u32(std::string& s, std::uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void put_string(std::string& s, const std::string& text) {
  put_u32(s, static_cast<std::uint32_t>(text.size() + 1));
  s += text;
  s += '\0';
}
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A sendump of 2 streams x 3 codewords x 4 senones, the layout PocketSphinx writes (the counts
// after the headers, then for each stream and codeword one byte per senone).
std::string small_sendump(std::uint32_t senones_claimed = 4, std::size_t body_bytes = 24) {
  std::string s;
  put_string(s, "BEGIN FILE FORMAT DESCRIPTION");
  put_string(s, "feature_count 2");
  put_string(s, "mixw_shift 10");
  put_u32(s, 0);                // end of the headers
  put_u32(s, 3);                // codewords
  put_u32(s, senones_claimed);  // senones
  for (std::size_t k = 0; k < body_bytes; ++k) s += static_cast<char>(k * 7 % 256);
  return s;
}

TEST(VoiceAdaptation, MixtureWeightsAreExpandedFromTheCompressedForm) {
  test::TempDir dir;
  const std::string in = dir.path() + "/sendump", out = dir.path() + "/mixw";
  std::ofstream(in, std::ios::binary) << small_sendump();
  write_mixture_weights(in, out);
  const std::string f = slurp(out);
  const std::size_t end = f.find("endhdr\n");
  ASSERT_NE(end, std::string::npos);
  ASSERT_EQ(f.rfind("s3\n", 0), 0u);
  const std::size_t data = end + 7;
  EXPECT_EQ(data % 4, 0u) << "the trainer reads the numbers from a 4-byte boundary";
  std::uint32_t head[5];
  ASSERT_EQ(f.size(), data + sizeof head + 24 * 4);
  std::memcpy(head, f.data() + data, sizeof head);
  EXPECT_EQ(head[0], 0x11223344u);  // byte order mark
  EXPECT_EQ(head[1], 4u);           // senones
  EXPECT_EQ(head[2], 2u);           // streams
  EXPECT_EQ(head[3], 3u);           // codewords
  EXPECT_EQ(head[4], 24u);
  std::vector<float> w(24);
  std::memcpy(w.data(), f.data() + data + sizeof head, 24 * 4);
  // The byte for (stream f, codeword c, senone s) is at (f * 3 + c) * 4 + s; its weight is
  // 1.0001^-(byte << shift), stored at (s * 2 + f) * 3 + c.
  for (int st = 0; st < 2; ++st)
    for (int c = 0; c < 3; ++c)
      for (int sn = 0; sn < 4; ++sn) {
        const int byte = ((st * 3 + c) * 4 + sn) * 7 % 256;
        EXPECT_FLOAT_EQ(w[static_cast<std::size_t>((sn * 2 + st) * 3 + c)],
                        static_cast<float>(std::pow(1.0001, -(byte << 10))))
            << "stream " << st << " codeword " << c << " senone " << sn;
      }
}

TEST(VoiceAdaptation, AMalformedSendumpIsRefusedBeforeAnythingIsAllocated) {
  test::TempDir dir;
  const std::string in = dir.path() + "/sendump", out = dir.path() + "/mixw";
  // A hostile count: 2 x 3 x 4e6 senones claimed for 24 bytes of weights.
  std::ofstream(in, std::ios::binary) << small_sendump(4000000u);
  try {
    write_mixture_weights(in, out);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("do not match the 24 bytes"), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), in);
  }
  std::ofstream(in, std::ios::binary | std::ios::trunc) << small_sendump(4, 20);  // truncated
  EXPECT_THROW(write_mixture_weights(in, out), InputError);
  std::ofstream(in, std::ios::binary | std::ios::trunc) << "not a sendump at all, just text";
  EXPECT_THROW(write_mixture_weights(in, out), InputError);
  EXPECT_FALSE(fs::exists(out));
}

TEST(VoiceAdaptation, TheModelsOwnWeightsExpandToDistributions) {
  const std::string sendump = default_model_dir() + "/en-us/en-us/sendump";
  if (!fs::exists(sendump)) GTEST_SKIP() << "no " << sendump << " (pocketsphinx-en-us)";
  test::TempDir dir;
  const std::string out = dir.path() + "/mixw";
  write_mixture_weights(sendump, out);
  const std::string f = slurp(out);
  const std::size_t data = f.find("endhdr\n") + 7;
  std::uint32_t head[5];
  std::memcpy(head, f.data() + data, sizeof head);
  const std::uint32_t senones = head[1], streams = head[2], codewords = head[3];
  EXPECT_EQ(streams, 3u);
  EXPECT_EQ(codewords, 128u);
  ASSERT_GT(senones, 1000u);
  ASSERT_EQ(f.size(), data + sizeof head + std::size_t(senones) * streams * codewords * 4);
  // Each senone's weights over one stream's codewords are a distribution (quantised: within 10 %).
  const float* w = reinterpret_cast<const float*>(f.data() + data + sizeof head);
  int off = 0;
  for (std::uint32_t s = 0; s < senones; ++s)
    for (std::uint32_t st = 0; st < streams; ++st) {
      double sum = 0.0;
      for (std::uint32_t c = 0; c < codewords; ++c) sum += w[(std::size_t(s) * streams + st) * codewords + c];
      off += sum < 0.9 || sum > 1.1;
    }
  EXPECT_EQ(off, 0) << "senone/stream weight sums outside [0.9, 1.1]";
}

// An enrolment directory made from the stock model itself: its files copied, the weights
// expanded, and every mean moved by `shift` (the file rewritten without its checksum).
std::string stock_enrolment(const std::string& dir, double shift = 0.0) {
  const fs::path stock = fs::path(default_model_dir()) / "en-us" / "en-us", out = dir;
  fs::create_directories(out);
  for (const char* f : {"mdef", "feat.params", "noisedict", "transition_matrices", "variances"})
    fs::copy_file(stock / f, out / f, fs::copy_options::overwrite_existing);
  write_mixture_weights((stock / "sendump").string(), (out / "mixture_weights").string());
  std::string means = slurp((stock / "means").string());
  const std::size_t end = means.find("endhdr\n") + 7;
  std::string body = means.substr(end);
  if (means.find("chksum0 yes") < end) body.resize(body.size() - 4);
  // After the byte order mark: 3 dimensions, 3 vector lengths, the count, then the floats.
  for (std::size_t at = 4 + 12 + 12 + 4; at + 4 <= body.size(); at += 4) {
    float v = 0.0f;
    std::memcpy(&v, body.data() + at, 4);
    v += static_cast<float>(shift);
    std::memcpy(body.data() + at, &v, 4);
  }
  std::string header = "s3\nversion 1.0\n";
  header += std::string((4 - (header.size() + 7) % 4) % 4, ' ') + "endhdr\n";
  std::ofstream(out / "means", std::ios::binary) << header << body;
  return dir;
}

TEST(VoiceAdaptation, AnEnrolmentThatDoesNotFitTheModelIsRefused) {
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const std::string e = stock_enrolment(dir.path() + "/me");
  EXPECT_NO_THROW(check_adaptation(e));
  EXPECT_TRUE(is_enrolment(e));
  EXPECT_FALSE(is_enrolment(dir.path() + "/nobody"));
  auto refused = [&](const std::string& path) -> std::string {
    try {
      check_adaptation(path);
    } catch (const InputError& err) {
      return err.what();
    }
    ADD_FAILURE() << "accepted " << path;
    return "";
  };
  std::ofstream(dir.path() + "/a_file") << "1\n3\n13\n";
  EXPECT_NE(refused(dir.path() + "/a_file").find("a_file: not an enrolment directory"), std::string::npos);
  const std::string vars = slurp(e + "/variances");
  fs::remove(e + "/variances");
  EXPECT_NE(refused(e).find("me/variances: missing from the enrolment"), std::string::npos) << refused(e);
  EXPECT_FALSE(is_enrolment(e));
  std::string other = vars;  // 42 codebooks of 64 densities
  const std::uint32_t densities = 64;
  std::memcpy(other.data() + other.find("endhdr\n") + 7 + 4 + 8, &densities, 4);
  std::ofstream(e + "/variances", std::ios::binary) << other;
  EXPECT_NE(refused(e).find("me/variances: 42 x 3 x 64 Gaussians where the model has 42 x 3 x 128"), std::string::npos)
      << refused(e);
  std::ofstream(e + "/variances", std::ios::binary | std::ios::trunc) << vars.substr(0, vars.size() / 2);
  EXPECT_NE(refused(e).find("me/variances: truncated"), std::string::npos) << refused(e);
  std::ofstream(e + "/variances", std::ios::binary) << vars;
  EXPECT_NO_THROW(check_adaptation(e));
  std::string mixw = slurp(e + "/mixture_weights");
  const std::size_t dims = mixw.find("endhdr\n") + 7 + 4;
  const std::uint32_t streams = 2;
  std::memcpy(mixw.data() + dims + 4, &streams, 4);
  std::ofstream(e + "/mixture_weights", std::ios::binary) << mixw;
  EXPECT_NE(refused(e).find("x 2 x 128 weights, expected"), std::string::npos) << refused(e);
  std::ofstream(e + "/mixture_weights", std::ios::binary) << "s3\nno header end";
  EXPECT_NE(refused(e).find("mixture_weights: no byte order mark"), std::string::npos) << refused(e);
}

// The enrolment is what the decoder scores with: the stock model copied into one recognises as
// the stock model does, the same model with its means moved scores the same clip differently.
TEST(VoiceAdaptation, TheRecogniserDecodesWithTheEnrolmentItLoads) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const Pcm pcm = read_wav_16k(test::spoken_wav(dir, "hide control points"));
  auto decode = [&](const std::string& enrolment) {
    RecognizerOptions o;
    o.adaptation = enrolment;
    return test::recognise(o, pcm);
  };
  const auto plain = decode(""), copy = decode(stock_enrolment(dir.path() + "/copy"));
  const auto moved = decode(stock_enrolment(dir.path() + "/moved", 0.5));
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_EQ(copy.size(), 1u);
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_TRUE(plain[0].accepted) << plain[0].reason;
  EXPECT_EQ(copy[0].command_text, plain[0].command_text);
  EXPECT_NE(moved[0].score, copy[0].score) << "the moved means were not used";

  RecognizerOptions o;
  o.adaptation = dir.path() + "/nothing_there";
  try {
    Recognizer rec(o);
    FAIL() << "a missing enrolment was accepted";
  } catch (const VoiceError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing_there: not an enrolment directory"), std::string::npos) << e.what();
  }
}

TEST(VoiceAdaptation, EveryPromptWordIsInTheDictionaryAndEveryPhoneIsRead) {
  const std::string path = default_model_dir() + "/en-us/cmudict-en-us.dict";
  if (!fs::exists(path)) GTEST_SKIP() << "no pronouncing dictionary at " << path;
  const auto dict = PronouncingDictionary::load(path);
  std::map<std::string, int> phones;
  const Grammar commands = build_grammar(dict, nullptr);
  std::set<std::string> command_words;
  for (const auto& p : commands.phrases) command_words.insert(p.words.begin(), p.words.end());
  for (const auto& sentence : enrolment_prompts()) {
    std::istringstream words(sentence);
    for (std::string w; words >> w;) {
      ASSERT_TRUE(dict.contains(w)) << "'" << w << "' (in \"" << sentence << "\") is not in the dictionary";
      EXPECT_FALSE(command_words.count(w)) << "'" << w << "' is a command word: enrolment would train on commands";
      std::istringstream ph(dict.pronunciations(w).front());
      for (std::string p; ph >> p;) ++phones[p];
    }
  }
  EXPECT_EQ(phones.size(), 39u);
  for (const auto& [p, n] : phones) EXPECT_GE(n, 2) << "phone " << p << " is read " << n << " time(s)";
}

// A trainer that is not there names its package; one that fails leaves its log, named in the
// message (a stand-in bw that prints and exits 1).
TEST(VoiceAdaptation, AMissingOrFailingToolIsNamed) {
  SEMCAGE_REQUIRE_MODEL();
  if (!test::have_program("sphinx_fe") || !test::have_program("pocketsphinx_mdef_convert"))
    GTEST_SKIP() << "enrolment needs sphinxbase-utils and pocketsphinx";
  const char* before = std::getenv("SEMCAGE_SPHINXTRAIN_DIR");
  const std::string saved = before ? before : "";
  ::setenv("SEMCAGE_SPHINXTRAIN_DIR", "/nonexistent/sphinxtrain", 1);
  try {
    estimate_adaptation({}, "/nonexistent/out.enrolment");
    ADD_FAILURE() << "no error without the trainer";
  } catch (const VoiceError& e) {
    EXPECT_NE(std::string(e.what()).find("apt-get install sphinxtrain"), std::string::npos) << e.what();
  }
  test::TempDir dir;
  for (const char* tool : {"bw", "map_adapt"}) {
    const std::string path = dir.path() + "/" + tool;
    std::ofstream(path) << "#!/bin/sh\necho 'stand-in " << tool << ": refusing' >&2\nexit 1\n";
    fs::permissions(path, fs::perms::owner_all);
  }
  ::setenv("SEMCAGE_SPHINXTRAIN_DIR", dir.path().c_str(), 1);
  std::vector<EnrolmentUtterance> utts(10, {"the cat sat on the mat", std::vector<std::int16_t>(kSampleRate * 2)});
  for (auto& u : utts)
    for (std::size_t i = 0; i < u.samples.size(); ++i)
      u.samples[i] = static_cast<std::int16_t>((i * 7919) % 2001) - 1000;
  const std::string out = dir.path() + "/out.enrolment";
  try {
    estimate_adaptation(utts, out);
    ADD_FAILURE() << "a failing bw went unnoticed";
  } catch (const VoiceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bw failed"), std::string::npos) << m;
    EXPECT_NE(m.find("stand-in bw: refusing"), std::string::npos) << m;
    const auto at = m.find("its log, "), end = m.find(", ends:");
    ASSERT_TRUE(at != std::string::npos && end != std::string::npos) << m;
    const std::string log = m.substr(at + 9, end - at - 9);
    EXPECT_NE(slurp(log).find("refusing"), std::string::npos) << log;
    fs::remove_all(fs::path(log).parent_path());
  }
  EXPECT_FALSE(fs::exists(out));
  if (before)
    ::setenv("SEMCAGE_SPHINXTRAIN_DIR", saved.c_str(), 1);
  else
    ::unsetenv("SEMCAGE_SPHINXTRAIN_DIR");
}

// Polls a live enrolment until it is done or failed (two minutes at most).
LiveEnrolment::Status wait_for_enrolment(const LiveEnrolmentOptions& options) {
  LiveEnrolment enrolment(options);
  for (int i = 0; i < 1200; ++i) {
    const auto st = enrolment.status();
    if (st.stage == LiveEnrolment::Stage::Done || st.stage == LiveEnrolment::Stage::Failed) return st;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return enrolment.status();
}

// Live enrolment, what the reader is told: a sentence much shorter than its words is asked for
// again, and a recording that ends before the last sentence leaves the enrolment unwritten.
TEST(VoiceAdaptation, ALiveEnrolmentAsksAgainForAShortSentenceAndWritesNothingUnfinished) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const std::vector<std::string> prompts = {"the quick brown fox jumps over the lazy dog", "a second sentence to read"};
  const auto clips = test::synthesize({{"en-us", 160}}, {"yes", prompts[0]}, dir.path());
  const test::Stream stream =
      test::make_stream({&clips[0][0], &clips[0][1]}, 1.2, std::numeric_limits<double>::infinity(), 1u);
  const std::string wav = dir.path() + "/short.wav";
  write_wav(wav, stream.pcm);
  LiveEnrolmentOptions lo;
  lo.microphone = false;
  lo.wav_path = wav;
  lo.out_dir = dir.path() + "/me.enrolment";
  lo.prompts = prompts;
  LiveEnrolment enrolment(lo);
  std::vector<LiveEnrolment::Status> seen;
  for (int i = 0; i < 6000; ++i) {
    seen.push_back(enrolment.status());
    if (seen.back().stage != LiveEnrolment::Stage::Reading) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const LiveEnrolment::Status& last = seen.back();
  ASSERT_EQ(last.stage, LiveEnrolment::Stage::Failed) << last.message;
  EXPECT_EQ(last.read, 1u);  // "yes" was not taken for the fox; the fox was taken
  EXPECT_EQ(last.total, 2u);
  EXPECT_NE(last.message.find(wav + ": the recording ended after 1 of 2 sentences"), std::string::npos) << last.message;
  EXPECT_FALSE(fs::exists(lo.out_dir));
  EXPECT_EQ(seen.front().prompt, prompts[0]);
  EXPECT_EQ(last.again, 1u);
  bool told = false;
  for (const auto& st : seen) told |= st.message.find("too short for the sentence: again, please") != std::string::npos;
  if (!told) std::cout << "note: the 'again' message was replaced before a poll saw it\n";

  lo.wav_path = dir.path() + "/absent.wav";
  const LiveEnrolment::Status missing = LiveEnrolment(lo).status();
  EXPECT_EQ(missing.stage, LiveEnrolment::Stage::Failed);
  EXPECT_NE(missing.message.find("absent.wav"), std::string::npos) << missing.message;
}

// The whole enrolment, once: en-us reads the 30 prompts (clean, 1.2 s apart); the utterances are
// cut, the adapted model is written, and a recogniser loads it and recognises. Then the ways it
// fails: too few sentences (the previous enrolment stays), a word the dictionary lacks, a
// recording with a sentence missing -- and the same through semcage-voice --enrol.
TEST(VoiceAdaptation, AnEnrolmentFromARecordingIsWrittenAndLoaded) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  if (::access("/usr/lib/sphinxtrain/bw", X_OK) != 0 && !std::getenv("SEMCAGE_SPHINXTRAIN_DIR"))
    GTEST_SKIP() << "enrolment needs sphinxtrain (apt-get install sphinxtrain sphinxbase-utils pocketsphinx)";
  test::TempDir dir;
  const auto& prompts = enrolment_prompts();
  const auto clips = test::synthesize({{"en-us", 160}}, prompts, dir.path());
  std::vector<const Pcm*> seq;
  for (const auto& c : clips[0]) seq.push_back(&c);
  const test::Stream stream = test::make_stream(seq, 1.2, std::numeric_limits<double>::infinity(), 1u);

  const auto utts = enrolment_utterances(stream.pcm, prompts, {}, "reading.wav");
  ASSERT_EQ(utts.size(), prompts.size());
  for (std::size_t k = 0; k < utts.size(); ++k) {
    EXPECT_EQ(utts[k].text, prompts[k]);
    // Each utterance holds its sentence: within the VAD's preroll and hangover of the clip.
    const double clip_s = clips[0][k].seconds(), got_s = utts[k].samples.size() / double(kSampleRate);
    EXPECT_GT(got_s, clip_s - 0.3) << prompts[k];
    EXPECT_LT(got_s, clip_s + 1.0) << prompts[k];
  }
  const std::string out = dir.path() + "/me.enrolment";
  const EnrolmentReport rep = estimate_adaptation(utts, out);
  EXPECT_EQ(rep.utterances, 30);
  EXPECT_TRUE(rep.skipped.empty());
  EXPECT_GT(rep.seconds, 60.0);
  EXPECT_NO_THROW(check_adaptation(out));
  {
    RecognizerOptions o;
    o.adaptation = out;
    const auto got = test::recognise(o, read_wav_16k(test::spoken_wav(dir, "show control points")));
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].accepted ? got[0].command_text : "(rejected) " + got[0].reason, "show control points");
  }

  // Too few sentences: an error, and the file written before is as it was.
  const std::string before = slurp(out + "/means");
  std::vector<EnrolmentUtterance> few(utts.begin(), utts.begin() + 5);
  try {
    estimate_adaptation(few, out);
    ADD_FAILURE() << "5 sentences were enough";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 10 sentences"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(out + "/means"), before);
  // A word the dictionary lacks: that sentence is left out and named.
  std::vector<EnrolmentUtterance> odd = utts;
  odd[3].text = "the zzqxv sat on the mat";
  const EnrolmentReport rep2 = estimate_adaptation(odd, dir.path() + "/odd.enrolment");
  EXPECT_EQ(rep2.utterances, 29);
  ASSERT_EQ(rep2.skipped.size(), 1u);
  EXPECT_NE(rep2.skipped[0].find("zzqxv"), std::string::npos) << rep2.skipped[0];
  // A sentence missing from the recording.
  std::vector<std::string> more = prompts;
  more.push_back("one sentence nobody read");
  try {
    enrolment_utterances(stream.pcm, more, {}, "reading.wav");
    ADD_FAILURE() << "30 utterances were taken for 31 sentences";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reading.wav: 30 utterances for 31 sentences"), std::string::npos) << e.what();
  }

  // The same reading heard live (the editor's panel, semcage-voice --enrol --mic): each sentence
  // cut as it comes, the same cut as the whole recording's, so the same adapted model.
  {
    const std::string live_wav = dir.path() + "/live.wav";
    write_wav(live_wav, stream.pcm);
    LiveEnrolmentOptions lo;
    lo.microphone = false;
    lo.wav_path = live_wav;
    lo.out_dir = dir.path() + "/live.enrolment";
    const LiveEnrolment::Status st = wait_for_enrolment(lo);
    ASSERT_EQ(st.stage, LiveEnrolment::Stage::Done) << st.message;
    EXPECT_EQ(st.read, 30u);
    EXPECT_NE(st.message.find("adapted to 30 sentences"), std::string::npos) << st.message;
    EXPECT_NO_THROW(check_adaptation(lo.out_dir));
    EXPECT_TRUE(slurp(lo.out_dir + "/means") == slurp(out + "/means")) << "the live cut differs from the recording's";
  }

  // The command line: the recording in, the enrolment out; a bad recording leaves it alone.
  const std::string wav = dir.path() + "/reading.wav", cli_out = dir.path() + "/cli.enrolment";
  write_wav(wav, stream.pcm);
  const std::string cli = std::string(SEMCAGE_VOICE_CLI) + " --enrol " + cli_out + " --wav " + wav;
  ASSERT_EQ(std::system((cli + " > " + dir.path() + "/cli.txt 2>&1").c_str()), 0) << slurp(dir.path() + "/cli.txt");
  EXPECT_NE(slurp(dir.path() + "/cli.txt").find("adapted to 30 sentences"), std::string::npos);
  EXPECT_NO_THROW(check_adaptation(cli_out));
  const std::string prompts_file = dir.path() + "/more.txt";
  std::ofstream pf(prompts_file);
  for (const auto& p : more) pf << p << "\n";
  pf.close();
  const std::string cli_before = slurp(cli_out + "/means");
  EXPECT_NE(std::system((cli + " --prompts " + prompts_file + " > " + dir.path() + "/cli2.txt 2>&1").c_str()), 0);
  EXPECT_NE(slurp(dir.path() + "/cli2.txt").find("30 utterances for 31 sentences"), std::string::npos)
      << slurp(dir.path() + "/cli2.txt");
  EXPECT_EQ(slurp(cli_out + "/means"), cli_before);
}

}  // namespace
}  // namespace semcage::voice
