// The recorded hand stream (gestures/hand_stream.h): round trips, exactly and at the default
// decimals, through streams and files; and every kind of bad input, each refused with the file,
// the line and the value.

#include "semcage/gestures/hand_stream.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <regex>
#include <sstream>

#include "semcage/core/error.h"
#include "gesture_scenarios.h"
#include "semcage/gestures/gesture_recognizer.h"
#include "semcage/gestures/synthetic_hand.h"

namespace semcage::gestures {
namespace {

std::vector<TrackingFrame> sample(int n = 40, std::uint64_t seed = 3) {
  TrackingNoise noise;
  noise.position_sigma = 0.002;
  noise.orientation_sigma = 0.02;
  noise.joint_dropout = 0.05;
  noise.hand_dropout = 0.05;
  noise.untracked = 0.1;
  TrackingSimulator sim(noise, seed);
  PoseTrack l(open_hand()), r(fist());
  l.move_to(relaxed_hand(), 0.3);
  r.move_to(pinching_hand(), 0.3);
  std::vector<TrackingFrame> fs = render_sequence(
      [&](double t, HandPose& a, HandPose& b, View& v) {
        a = l.at(t);
        b = r.at(t);
        v = default_view();
      },
      (n - 1) / 90.0, 90.0, &sim);
  if (fs.size() > 5) fs[5].view = View{};  // one frame without a view
  return fs;
}

void expect_same(const TrackingFrame& a, const TrackingFrame& b, double tol) {
  EXPECT_NEAR(a.t, b.t, tol);
  EXPECT_EQ(a.view.valid, b.view.valid);
  if (a.view.valid) {
    EXPECT_LE((a.view.position - b.view.position).cwiseAbs().maxCoeff(), tol);
    EXPECT_LE((a.view.orientation.coeffs() - b.view.orientation.coeffs()).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(a.view.angle_left, b.view.angle_left, tol);
    EXPECT_NEAR(a.view.angle_down, b.view.angle_down, tol);
  }
  for (const Side s : {Side::Left, Side::Right}) {
    const HandFrame& x = a.hand(s);
    const HandFrame& y = b.hand(s);
    ASSERT_EQ(x.active, y.active);
    if (!x.active) continue;
    for (std::size_t j = 0; j < x.joints.size(); ++j) {
      EXPECT_EQ(x.joints[j].flags, y.joints[j].flags);
      EXPECT_LE((x.joints[j].position - y.joints[j].position).cwiseAbs().maxCoeff(), tol);
      EXPECT_LE((x.joints[j].orientation.coeffs() - y.joints[j].orientation.coeffs()).cwiseAbs().maxCoeff(), tol);
      EXPECT_NEAR(x.joints[j].radius, y.joints[j].radius, tol);
    }
  }
}

std::string error_of(const std::string& text, const HandStreamLimits& limits = {}) {
  try {
    std::istringstream in(text);
    read_hand_stream(in, "rec.hands", limits);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A valid stream of one frame whose right hand is `joints` (26 joints unless changed).
std::string one_frame(const std::string& right_hand) {
  return "semcage-hands 1\nt 0.5 head 0 1.6 0 0 0 0 1 fov -0.8 0.8 0.7 -0.7 left - right " + right_hand + "\n";
}

std::string joints(int n, const std::string& joint = "0 1 -0.3 0 0 0 1 0.01 15") {
  std::string s = std::to_string(n);
  for (int i = 0; i < n; ++i) s += " " + joint;
  return s;
}

TEST(HandStream, RoundTripsExactly) {
  const std::vector<TrackingFrame> frames = sample();
  std::ostringstream out;
  write_hand_stream(out, frames, {true, 0});
  std::istringstream in(out.str());
  const std::vector<TrackingFrame> back = read_hand_stream(in, "exact.hands");
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) expect_same(frames[i], back[i], 0.0);
}

TEST(HandStream, RoundTripsWithinItsDecimals) {
  const std::vector<TrackingFrame> frames = sample();
  std::ostringstream out;
  write_hand_stream(out, frames);
  std::istringstream in(out.str());
  const std::vector<TrackingFrame> back = read_hand_stream(in, "rounded.hands");
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) expect_same(frames[i], back[i], 0.5e-6 + 1e-15);
  // Compact: trailing zeros dropped, inactive hands one character.
  EXPECT_NE(out.str().find(" right 26 0."), std::string::npos);
  EXPECT_NE(out.str().find(" head - left "), std::string::npos);
  EXPECT_FALSE(std::regex_search(out.str(), std::regex("\\.[0-9]*0( |\n)")));  // no trailing zeros
  EXPECT_FALSE(std::regex_search(out.str(), std::regex(" -0( |\n)")));
}

// A recording replays to the same gesture events as the live frames.
TEST(HandStream, AReplayedRecordingGivesTheSameGestures) {
  const test::Trial trial = test::make_trial(GestureKind::FingerDrag, 21);
  std::ostringstream out;
  write_hand_stream(out, trial.frames, {true, 0});
  std::istringstream in(out.str());
  HandStreamReader reader(in, "drag.hands");
  GestureRecognizer live, replay;
  std::vector<std::string> a, b;
  TrackingFrame f;
  std::size_t i = 0;
  while (reader.next(f)) {
    for (const GestureEvent& e : live.update(trial.frames[i++])) a.push_back(describe(e));
    for (const GestureEvent& e : replay.update(f)) b.push_back(describe(e));
  }
  EXPECT_EQ(i, trial.frames.size());
  EXPECT_EQ(reader.frames(), trial.frames.size());
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

TEST(HandStream, FilesCommentsBlankLinesAndCrlf) {
  const auto path = std::filesystem::temp_directory_path() / "semcage_test_stream.hands";
  const std::vector<TrackingFrame> frames = sample(10);
  write_hand_stream(path.string(), frames);
  EXPECT_EQ(read_hand_stream(path.string()).size(), frames.size());
  std::filesystem::remove(path);
  EXPECT_NE(error_of("").find("rec.hands: empty hand stream"), std::string::npos);
  try {
    read_hand_stream((std::filesystem::temp_directory_path() / "no_such_file.hands").string());
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_file.hands: cannot open"), std::string::npos);
  }
  std::istringstream in(
      "# recorded by a test\r\n\r\nsemcage-hands 1\r\n  # a comment\r\nt 1 head - left - right -\r\n\r\n");
  const std::vector<TrackingFrame> one = read_hand_stream(in, "crlf.hands");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_FALSE(one[0].view.valid);
  EXPECT_FALSE(one[0].left.active);
  // The writer's comments are comments.
  std::ostringstream out;
  HandStreamWriter w(out);
  w.comment("two\nlines");
  w.write(one[0]);
  EXPECT_EQ(out.str(), "semcage-hands 1\n# two lines\nt 1 head - left - right -\n");
}

TEST(HandStream, WriterRefusesWhatCouldNotBeReadBack) {
  std::ostringstream out;
  HandStreamWriter w(out);
  TrackingFrame f = sample(1)[0];
  w.write(f);
  EXPECT_THROW(w.write(f), std::invalid_argument);  // the same time again
  f.t += 1;
  f.right.active = true;
  f.right.joints[3].flags = joint_flags::kAll;
  f.right.joints[3].position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(w.write(f), std::invalid_argument);
  // ... but garbage in an invalid joint is the runtime's, and is written as 0.
  f.right.joints[3].flags = 0;
  std::ostringstream out2;
  HandStreamWriter w2(out2, {true, 0});
  w2.write(f);
  std::istringstream in(out2.str());
  EXPECT_EQ(read_hand_stream(in, "w.hands")[0].right.joints[3].position.x(), 0.0);
}

TEST(HandStreamErrors, NameTheFileTheLineAndTheValue) {
  const std::string head = "semcage-hands 1\n";
  const std::string frame = "t 0.5 head 0 1.6 0 0 0 0 1 fov -0.8 0.8 0.7 -0.7 left - right -\n";
  struct Case {
    std::string text;
    std::string message;
  } cases[] = {
      {"t 1 head - left - right -\n", "rec.hands:1: expected the header 'semcage-hands 1', got 't'"},
      {"semcage-hands 2\n", "rec.hands:1: unsupported hand stream version 2"},
      {"semcage-hands one\n", "rec.hands:1: expected an integer for the format version, got 'one'"},
      {"semcage-hands 1 extra\n", "rec.hands:1: unexpected 'extra' after the header"},
      {head + "x 0.5\n", "rec.hands:2: expected 't' and the frame time, got 'x'"},
      {head + "t abc head - left - right -\n", "rec.hands:2: expected a number for the frame time, got 'abc'"},
      {head + "t nan head - left - right -\n", "rec.hands:2: the frame time must be finite, got 'nan'"},
      {head + "t 1e999 head - left - right -\n", "rec.hands:2: expected a number for the frame time, got '1e999'"},
      {head + frame + frame, "rec.hands:3: time 0.5 is not after the previous frame's 0.5"},
      {head + "t 1 head 0 1.6 0 0 0 0 0 fov -1 1 1 -1 left - right -\n",
       "rec.hands:2: head orientation must be a unit quaternion, got norm 0"},
      {head + "t 1 head 0 1.6 0 0 0 0 1 fov -2 1 1 -1 left - right -\n",
       "rec.hands:2: fov angles must be within (-pi/2, pi/2) radians, got -2"},
      {head + "t 1 head 0 1.6 0 0 0 0 1 fov 1 -1 1 -1 left - right -\n",
       "rec.hands:2: fov must have left < right and down < up"},
      {head + "t 1 head 0 1.6 0 0 0 0 1 left - right -\n",
       "rec.hands:2: expected 'fov' and four angles (left right up down, radians), got 'left'"},
      {head + "t 1 head - right -\n", "rec.hands:2: expected 'left' and the left hand, got 'right'"},
      {head + "t 1 head - left -\n", "rec.hands:2: expected 'right' and the right hand, got the end of the line"},
      {head + "t 1 head - left - right - more\n", "rec.hands:2: unexpected 'more' after the right hand"},
      {one_frame(joints(27)),
       "rec.hands:2: the right hand must have 26 joints (XR_HAND_JOINT_COUNT_EXT) or be '-', got '27'"},
      {one_frame("1000000000 0 1 -0.3"), "got '1000000000'"},
      {one_frame("26" + joints(25).substr(2)),
       "rec.hands:2: expected a number for right little tip x, got the end of the line"},
      {one_frame(joints(25)),
       "rec.hands:2: the right hand must have 26 joints (XR_HAND_JOINT_COUNT_EXT) or be '-', got '25'"},
      {one_frame(joints(26, "0 1 -0.3 0 0 0 1 0.01 16")),
       "rec.hands:2: right palm flags must be in 0..15 (XrSpaceLocationFlags), got 16"},
      {one_frame(joints(26, "0 1 -0.3 0 0 0 1 0.01 1.5")),
       "rec.hands:2: expected an integer for right palm flags, got '1.5'"},
      {one_frame(joints(26, "0 1e5 -0.3 0 0 0 1 0.01 15")),
       "rec.hands:2: right palm position is more than 10000 m from the origin, got (0 1e+05 -0.3)"},
      {one_frame(joints(26, "0 1 -0.3 0 0 0 1 -0.01 15")),
       "rec.hands:2: right palm radius must be in [0, 1] m, got -0.01"},
      {one_frame(joints(26, "0 1 -0.3 0 0 0 3 0.01 15")),
       "rec.hands:2: right palm orientation must be a unit quaternion, got norm 3"},
      {one_frame(joints(26, "0 1 -0.3 0 0 0 1 0.01 x")),
       "rec.hands:2: expected an integer for right palm flags, got 'x'"},
      {one_frame(joints(26, "0 inf -0.3 0 0 0 1 0.01 15")), "rec.hands:2: right palm y must be finite, got 'inf'"},
      {one_frame(joints(26, "0 1 -0.3 0 0 0 1 0.01 \x01")), "got '\\x01'"},
  };
  for (const Case& c : cases) EXPECT_NE(error_of(c.text).find(c.message), std::string::npos) << error_of(c.text);
  // Values of invalid joints (flags 0) are not range-checked: runtimes leave garbage there.
  EXPECT_EQ(error_of(one_frame(joints(26, "0 1e9 -0.3 0 0 0 0 -5 0"))), "(no error)");
}

TEST(HandStreamErrors, HostileSizesAreBounded) {
  HandStreamLimits small;
  small.max_line_bytes = 200;
  EXPECT_NE(error_of(one_frame(joints(26)), small).find("rec.hands:2: line longer than 200 bytes"), std::string::npos);
  // A huge line with no newline is refused after max_line_bytes, not read into memory whole.
  const std::string endless = "semcage-hands 1\nt " + std::string(std::size_t{1} << 20, '1');
  EXPECT_NE(error_of(endless).find("rec.hands:2: line longer than 65536 bytes"), std::string::npos);
  HandStreamLimits few;
  few.max_frames = 3;
  std::string text = "semcage-hands 1\n";
  for (int i = 0; i < 5; ++i) text += "t " + std::to_string(i) + " head - left - right -\n";
  EXPECT_NE(error_of(text, few).find("rec.hands:5: more than 3 frames"), std::string::npos);
}

}  // namespace
}  // namespace semcage::gestures

namespace semcage::gestures {
// A stream read whole is bounded in memory, not only in frames: a frame takes kilobytes whatever
// its size in the file (both hands "-" is a dozen bytes of text), so the frame limit is what keeps
// a few MB of hostile text from becoming gigabytes.
TEST(HandStream, TheWholeStreamLimitBoundsItsMemory) {
  EXPECT_LE(static_cast<double>(HandStreamLimits{}.max_frames) * sizeof(TrackingFrame), 1e9);
  EXPECT_GE(HandStreamLimits{}.max_frames, 90u * 60u * 30u) << "half an hour at 90 Hz still reads whole";
}
}  // namespace semcage::gestures
