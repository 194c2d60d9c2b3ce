// VoiceInput, the service a front end holds: a WAV source fed at real-time pace through the
// recogniser thread to poll(), push-to-talk gating, a model's part names, and the one-message
// errors. The speech is made here with espeak-ng and sox, as in the accuracy suite.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <thread>

#include "semcage/core/parts.h"
#include "speech_corpus.h"
#include "semcage/voice/recognizer.h"
#include "semcage/voice/voice_input.h"
#include "semcage/voice/wav.h"

namespace semcage::voice {
namespace {

using Source = VoiceInputOptions::Source;
using test::spoken_wav;

/// A VoiceInput that reads `path` without sounding the earcon.
VoiceInputOptions wav_options(const std::string& path) {
  VoiceInputOptions o;
  o.source = Source::WavFile;
  o.wav_path = path;
  o.earcon = false;
  return o;
}

/// Polls until the source is used up (and a little after), collecting commands.
std::vector<std::string> drain(VoiceInput& voice, double timeout_s = 20.0) {
  std::vector<std::string> got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    while (auto c = voice.poll()) got.push_back(*c);
    if (voice.finished()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  while (auto c = voice.poll()) got.push_back(*c);
  return got;
}

TEST(VoiceInput, AWavOfHideCageYieldsTheCommandAtRealTimePace) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  VoiceInputOptions o = wav_options(spoken_wav(dir, "hide cage"));
  const auto t0 = std::chrono::steady_clock::now();
  VoiceInput voice(o);
  ASSERT_TRUE(voice.ok()) << voice.error();
  EXPECT_EQ(voice.source_name(), o.wav_path);
  EXPECT_TRUE(voice.error().empty());
  double loudest = -200.0;
  std::vector<std::string> got;
  while (!voice.finished() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) {
    loudest = std::max(loudest, voice.input_level_db());
    while (auto c = voice.poll()) got.push_back(*c);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  while (auto c = voice.poll()) got.push_back(*c);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(got, std::vector<std::string>{"hide cage"});
  EXPECT_EQ(voice.last_phrase(), "hide cage");
  EXPECT_GT(loudest, -40.0);  // the meter saw the speech
  EXPECT_GT(took, 1.2);       // about 1.6 s of audio, fed in real time, not all at once
  EXPECT_TRUE(voice.ok());
}

// What the editor's panel and semcage-vr show for a command said with more after it: not the
// command, and not "incomplete" either.
TEST(VoiceInput, ACommandWithMoreSpeechAfterItIsShownAsNotACommand) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  VoiceInputOptions o = wav_options(spoken_wav(dir, "stop it now"));
  o.realtime = false;
  VoiceInput voice(o);
  ASSERT_TRUE(voice.ok()) << voice.error();
  const std::vector<std::string> got = drain(voice);
  EXPECT_TRUE(got.empty()) << got.front();
  EXPECT_EQ(voice.last_phrase(), "(not a command: 'stop' with more speech around it)");
}

// A WAV fed as fast as it is decoded (the editor's headless --voice-wav, semcage-vr's
// --voice-fast) loses nothing: before, the audio queue's 10 s dropped every command but those
// in the file's last seconds.
TEST(VoiceInput, AWavFedFasterThanRealTimeLosesNoCommand) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const std::string first = spoken_wav(dir, "hide cage"), last = spoken_wav(dir, "level one"),
                    joined = dir.path() + "/long.wav";
  const std::string cmd = "sox -q -R " + test::shell_quote(first) + " -p pad 0 20 | sox -q -R - " +
                          test::shell_quote(last) + " " + test::shell_quote(joined);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  VoiceInputOptions o = wav_options(joined);
  o.realtime = false;
  VoiceInput voice(o);
  ASSERT_TRUE(voice.ok()) << voice.error();
  const std::vector<std::string> got = drain(voice, 60.0);
  EXPECT_EQ(got, (std::vector<std::string>{"hide cage", "level 1"}));
}

TEST(VoiceInput, AMissingWavIsOneMessageNamingTheFile) {
  VoiceInputOptions o;
  o.source = Source::WavFile;
  o.wav_path = "/nonexistent/take.wav";
  VoiceInput voice(o);
  EXPECT_FALSE(voice.ok());
  EXPECT_NE(voice.error().find("/nonexistent/take.wav"), std::string::npos) << voice.error();
  // A service that did not start is inert, not broken.
  EXPECT_FALSE(voice.poll());
  EXPECT_TRUE(voice.set_model(nullptr, "x.obj").empty());
  voice.set_push_to_talk(true);
  EXPECT_FALSE(voice.in_speech());
  EXPECT_FALSE(voice.finished());
}

TEST(VoiceInput, AFileThatIsNotAWavIsOneMessage) {
  test::TempDir dir;
  const std::string path = dir.path() + "/notes.wav";
  std::ofstream(path) << "these are not samples";
  VoiceInputOptions o;
  o.source = Source::WavFile;
  o.wav_path = path;
  VoiceInput voice(o);
  EXPECT_FALSE(voice.ok());
  EXPECT_NE(voice.error().find(path), std::string::npos) << voice.error();
}

TEST(VoiceInput, NoModelDirectoryIsOneMessage) {
  VoiceInputOptions o;
  o.source = Source::WavFile;
  o.wav_path = test::silent_wav("voice_input_silence.wav");
  o.model_dir = "/nonexistent/pocketsphinx";
  VoiceInput voice(o);
  EXPECT_FALSE(voice.ok());
  EXPECT_NE(voice.error().find("/nonexistent/pocketsphinx"), std::string::npos) << voice.error();
}

// An enrolment that is not one: one message naming it, no voice (the front end goes on without
// it).
TEST(VoiceInput, ABadEnrolmentIsOneMessageNamingIt) {
  SEMCAGE_REQUIRE_MODEL();
  VoiceInputOptions o;
  o.source = Source::WavFile;
  o.wav_path = test::silent_wav("voice_input_silence2.wav");
  o.adaptation = testing::TempDir() + "/voice_input_not_an_enrolment";
  std::ofstream(o.adaptation) << "1\n3\n13\n";
  VoiceInput voice(o);
  EXPECT_FALSE(voice.ok());
  EXPECT_NE(voice.error().find("voice_input_not_an_enrolment: not an enrolment directory"), std::string::npos)
      << voice.error();
}

TEST(VoiceInput, PushToTalkHearsOnlyWhileTheKeyIsHeld) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  VoiceInputOptions o = wav_options(spoken_wav(dir, "show cage"));
  o.realtime = false;
  o.push_to_talk = true;
  {
    VoiceInput idle(o);  // the key is never pressed: nothing is heard
    ASSERT_TRUE(idle.ok()) << idle.error();
    EXPECT_TRUE(idle.push_to_talk_mode());
    EXPECT_TRUE(drain(idle).empty());
    EXPECT_EQ(idle.last_phrase(), "");
  }
  o.realtime = true;  // the key goes down within the file's first half second of silence
  VoiceInput held(o);
  held.set_push_to_talk(true);
  EXPECT_EQ(drain(held), std::vector<std::string>{"show cage"});
  held.set_push_to_talk(false);
}

TEST(VoiceInput, TheModelsPartNamesBecomeCommands) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  // Real-time pace: the grammar is in place within the leading silence.
  VoiceInputOptions o = wav_options(spoken_wav(dir, "select part wrist"));
  VoiceInput voice(o);
  ASSERT_TRUE(voice.ok()) << voice.error();
  PartHierarchy parts;
  Part hand, wrist, gizmo;
  hand.tag = hand.path = "Hand";
  wrist.tag = "Wrist";
  wrist.path = "Hand/Wrist";
  wrist.parent = 0;
  wrist.level = 1;
  gizmo.tag = "Qxzzy";  // no such word: reported, not dropped silently
  gizmo.path = "Hand/Qxzzy";
  gizmo.parent = 0;
  gizmo.level = 1;
  hand.children = {1, 2};
  parts.parts = {hand, wrist, gizmo};
  const auto messages = voice.set_model(&parts, "hand_edited.obj");
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_NE(messages[0].find("Qxzzy"), std::string::npos) << messages[0];
  EXPECT_EQ(drain(voice), std::vector<std::string>{"select part \"Wrist\""});
}

// Speech at the very start of a stream has nothing before it to learn the room from (the VAD's
// floor, the denoiser's noise estimate): "hide cage" from its first sample is rejected -- which
// is what pressing the push-to-talk key and speaking at once gave, when only audio heard while
// the key was down reached the recogniser. Fed while not listening, the recogniser learns the
// room and takes the same speech the moment it listens.
TEST(VoiceRecognizer, SpeechTheMomentListeningStartsIsHeardAgainstTheRoomsFloor) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const std::string padded = spoken_wav(dir, "hide cage"), trimmed = dir.path() + "/trimmed.wav";
  const std::string cmd =
      "sox -q -R " + test::shell_quote(padded) + " " + test::shell_quote(trimmed) + " silence 1 0.005 1%";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Pcm speech = read_wav_16k(trimmed), room = read_wav_16k(padded);
  ASSERT_LT(speech.samples.size() + 4000, room.samples.size()) << "the leading half second was trimmed";

  const auto alone = test::recognise(RecognizerOptions{}, speech);
  ASSERT_TRUE(alone.empty() || !alone[0].accepted)
      << "speech at a stream's first sample was taken: the test shows nothing";

  Recognizer rec{RecognizerOptions{}};
  rec.set_grammar(build_grammar(rec.dictionary(), nullptr));
  std::vector<Recognition> got;
  rec.on_result = [&](const Recognition& r) { got.push_back(r); };
  rec.set_listening(false);  // the key is up: the room (here the recording's first 0.4 s) is heard
  rec.feed(room.samples.data(), 6400);
  rec.feed(room.samples.data() + 6400, 6400);
  EXPECT_TRUE(got.empty());
  rec.set_listening(true);
  rec.feed(speech.samples.data(), speech.samples.size());
  rec.flush();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].accepted) << got[0].reason;
  EXPECT_EQ(got[0].command_text, "hide cage");
}

// Not listening, nothing is taken however loud: push-to-talk with the key up.
TEST(VoiceRecognizer, NothingStartsWhileNotListening) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const Pcm pcm = read_wav_16k(spoken_wav(dir, "show cage"));
  Recognizer rec{RecognizerOptions{}};
  rec.set_grammar(build_grammar(rec.dictionary(), nullptr));
  int results = 0;
  rec.on_result = [&](const Recognition&) { ++results; };
  rec.set_listening(false);
  for (int k = 0; k < 3; ++k) rec.feed(pcm.samples.data(), pcm.samples.size());
  rec.flush();
  EXPECT_EQ(results, 0);
  EXPECT_FALSE(rec.in_speech());
}

// The phone loop may take over after the first words of an unfinished command: "level eleven"
// is "level" + a free phone string, not "level one" with a poor last word. With the escape off
// the same recording passes as a command, which is what shows the escape is doing the work.
TEST(VoiceRecognizer, ACommandsFirstWordFollowedByOtherSpeechIsRejected) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const Pcm pcm = read_wav_16k(spoken_wav(dir, "level eleven"));
  auto decode = [&](double escape) {
    RecognizerOptions o;
    o.garbage_escape_penalty = escape;
    return test::recognise(o, pcm);
  };
  const auto with = decode(RecognizerOptions{}.garbage_escape_penalty);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_FALSE(with[0].accepted) << with[0].command_text;
  EXPECT_EQ(with[0].phrase.rfind("level ph_", 0), 0u) << with[0].phrase;  // "level", then phones
  const auto without = decode(std::numeric_limits<double>::quiet_NaN());
  ASSERT_EQ(without.size(), 1u);
  EXPECT_TRUE(without[0].accepted) << without[0].reason;
  EXPECT_EQ(without[0].command_text, "level 1");
}

// A command followed by more speech is not that command: "stop it now" is no "stop". The
// silence filler after a command's last word can stretch over any length of speech, so the
// recogniser measures the speech the VAD heard after the words and rejects more than 0.3 s of it.
TEST(VoiceRecognizer, ACommandFollowedByMoreSpeechIsRejected) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  for (const auto& [text, command] : {std::pair{"stop it now", "stop"}, {"select that one", "select"}}) {
    const Pcm pcm = read_wav_16k(spoken_wav(dir, text));
    auto decode = [&](double limit) {
      RecognizerOptions o;
      o.max_speech_after_command_s = limit;
      return test::recognise(o, pcm);
    };
    const auto with = decode(RecognizerOptions{}.max_speech_after_command_s);
    ASSERT_EQ(with.size(), 1u) << text;
    EXPECT_FALSE(with[0].accepted) << text << ": " << with[0].command_text;
    EXPECT_NE(with[0].reason.find("of speech after"), std::string::npos) << text << ": " << with[0].reason;
    EXPECT_GT(with[0].speech_after_words_s, 0.3) << text;
    const auto without = decode(std::numeric_limits<double>::quiet_NaN());
    ASSERT_EQ(without.size(), 1u) << text;
    EXPECT_TRUE(without[0].accepted) << text << ": " << without[0].reason;
    EXPECT_EQ(without[0].command_text, command) << text;
  }
  // The command alone, from the same voice, has (nearly) no speech after its words.
  const auto alone = test::recognise({}, read_wav_16k(spoken_wav(dir, "stop")));
  ASSERT_EQ(alone.size(), 1u);
  EXPECT_TRUE(alone[0].accepted) << alone[0].reason;
  EXPECT_LT(alone[0].speech_after_words_s, 0.15);
}

// The grammar-aware endpoint: in quiet, once the best path is a command nothing extends, a short
// pause ends the utterance. "hide cage" twice in one clean stream (the first tells the
// recogniser the stream is quiet); the second is timed from its last sound to its result.
TEST(VoiceRecognizer, InQuietAFinalCommandEndsAfterAShortPause) {
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  SEMCAGE_REQUIRE_MODEL();
  test::TempDir dir;
  const Pcm clip = read_wav_16k(spoken_wav(dir, "hide cage"));
  std::size_t last = 0;  // the clip's last sample above -60 dBFS: the end of its speech
  for (std::size_t i = 0; i < clip.samples.size(); ++i)
    if (std::abs(int(clip.samples[i])) > 33) last = i;
  std::vector<std::int16_t> stream = clip.samples;
  stream.insert(stream.end(), clip.samples.begin(), clip.samples.end());
  const auto second_end = static_cast<std::int64_t>(clip.samples.size() + last + 1);
  auto delay_ms = [&](int frames) {
    RecognizerOptions o;
    o.complete_hangover_frames = frames;
    Recognizer rec(o);
    rec.set_grammar(build_grammar(rec.dictionary(), nullptr));
    std::vector<std::string> got;
    std::int64_t at = -1;
    rec.on_result = [&](const Recognition& r) {
      got.push_back(r.accepted ? r.command_text : "(rejected) " + r.reason);
      at = rec.samples_fed();
    };
    for (std::size_t i = 0; i < stream.size(); i += 320)
      rec.feed(stream.data() + i, std::min<std::size_t>(320, stream.size() - i));
    EXPECT_EQ(got, (std::vector<std::string>{"hide cage", "hide cage"}));
    return 1000.0 * double(at - second_end) / kSampleRate;
  };
  const double early = delay_ms(RecognizerOptions{}.complete_hangover_frames);
  const double vad = delay_ms(0);
  std::printf(
      "[ endpoint ] last sound of the second \"hide cage\" to its result: %.0f ms, "
      "with the VAD alone %.0f ms\n",
      early, vad);
  EXPECT_LT(early, 200.0);  // 120 ms of quiet and the block that completes it
  EXPECT_GE(vad, 290.0);    // the VAD's 300 ms
}

}  // namespace
}  // namespace semcage::voice
