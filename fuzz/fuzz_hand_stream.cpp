// libFuzzer target for the recorded hand stream (gestures/hand_stream.h) and what replays it,
// the gesture recogniser. Bad input must surface as InputError. Every frame that reads must
// come back bit for bit from the writer's exact text, must be writable with the default decimals
// and read again, and must go through GestureRecognizer::update without a crash, a sanitizer
// report, more than kMaxEvents events, or a command that does not round-trip through
// parse_command (the contract in core/command.h). Anything else is a bug.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "semcage/core/command.h"
#include "semcage/core/error.h"
#include "semcage/gestures/gesture_recognizer.h"
#include "semcage/gestures/hand_stream.h"

namespace {

using namespace semcage::gestures;

[[noreturn]] void fail(const char* what, std::size_t frame) {
  std::fprintf(stderr, "fuzz_hand_stream: %s (frame %zu)\n", what, frame);
  std::abort();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}
bool same(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z()) && same_bits(a.w(), b.w());
}

bool same(const TrackingFrame& a, const TrackingFrame& b) {
  if (!same_bits(a.t, b.t) || a.view.valid != b.view.valid) return false;
  if (a.view.valid &&
      (!same(a.view.position, b.view.position) || !same(a.view.orientation, b.view.orientation) ||
       !same_bits(a.view.angle_left, b.view.angle_left) || !same_bits(a.view.angle_right, b.view.angle_right) ||
       !same_bits(a.view.angle_up, b.view.angle_up) || !same_bits(a.view.angle_down, b.view.angle_down)))
    return false;
  for (const Side s : {Side::Left, Side::Right}) {
    const HandFrame& x = a.hand(s);
    const HandFrame& y = b.hand(s);
    if (x.active != y.active) return false;
    if (!x.active) continue;
    for (std::size_t j = 0; j < x.joints.size(); ++j) {
      const JointLocation& p = x.joints[j];
      const JointLocation& q = y.joints[j];
      if (!same(p.position, q.position) || !same(p.orientation, q.orientation) || !same_bits(p.radius, q.radius) ||
          p.flags != q.flags)
        return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  HandStreamLimits limits;
  limits.max_line_bytes = std::size_t{1} << 16;
  limits.max_frames = 4096;

  std::vector<TrackingFrame> frames;
  try {
    std::istringstream in(input);
    frames = read_hand_stream(in, "fuzz.hands", limits);
  } catch (const semcage::InputError&) {
    return 0;
  }

  GestureRecognizer recognizer;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const TrackingFrame& f = frames[i];
    // Exact text reads back to the same bits.
    std::ostringstream exact;
    try {
      HandStreamWriter w(exact, {true, 0});
      w.write(f);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      fail("the writer refused a frame the reader accepted", i);
    }
    try {
      std::istringstream back(exact.str());
      const std::vector<TrackingFrame> again = read_hand_stream(back, "exact.hands", limits);
      if (again.size() != 1 || !same(f, again[0])) fail("exact text does not read back to the same frame", i);
    } catch (const semcage::InputError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      fail("exact text does not read back", i);
    }
    // Rounded text is written without complaint and reads back as one frame -- or is refused
    // as input, when rounding carried a value across one of the reader's limits (a norm of
    // 0.5000001 to 0.4999998, two fov angles a millionth apart to the same value).
    std::ostringstream rounded;
    HandStreamWriter(rounded).write(f);
    try {
      std::istringstream back(rounded.str());
      if (read_hand_stream(back, "rounded.hands", limits).size() != 1) fail("rounded text lost the frame", i);
    } catch (const semcage::InputError&) {}

    const auto events = recognizer.update(f);
    if (events.size() > GestureRecognizer::kMaxEvents) fail("too many events", i);
    for (const GestureEvent& e : events) {
      if (!e.has_command) continue;
      const semcage::Command& c = e.command;
      if (!std::isfinite(c.value) || !c.a.allFinite() || !c.b.allFinite())
        fail("a command with a non-finite number", i);
      try {
        if (!(semcage::parse_command(semcage::to_string(c)) == c)) fail("a command does not round-trip", i);
      } catch (const semcage::InputError& err) {
        std::fprintf(stderr, "%s: %s\n", semcage::to_string(c).c_str(), err.what());
        fail("a command does not parse", i);
      }
    }
  }
  recognizer.stop();
  return 0;
}
