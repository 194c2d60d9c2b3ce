#include "script.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "semcage/core/error.h"
#include "semcage/gestures/hand_stream.h"

namespace semcage::xr_test {
namespace {

const char* const kStates[] = {"synchronized", "visible", "focused", "stopping", "loss-pending", "instance-loss"};

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) {
    if (w[0] == '#') break;
    out.push_back(w);
  }
  return out;
}

}  // namespace

Script read_script(std::istream& in, const std::string& source, const std::string& base_dir) {
  Script s;
  s.source = source;
  std::string line;
  std::size_t n = 0;
  bool header = false, timeline_given = false;
  auto fail = [&](const std::string& what) -> void { throw InputError(source, n, what); };
  auto integer = [&](const std::string& w, long lo, long hi) {
    long v = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size() || v < lo || v > hi)
      fail("expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + quote(w));
    return v;
  };
  auto real = [&](const std::string& w, double lo, double hi) {
    double v = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size() || !(v >= lo && v <= hi))
      fail("expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + quote(w));
    return v;
  };
  auto path = [&](const std::string& p) {
    return std::filesystem::path(p).is_absolute() ? p : (std::filesystem::path(base_dir) / p).string();
  };
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> w = words(line);
    if (w.empty()) continue;
    if (!header) {
      if (w.size() != 2 || w[0] != "semcage-xr-script" || w[1] != "1")
        fail("expected the header 'semcage-xr-script 1', got " + quote(line));
      header = true;
      continue;
    }
    const std::string& k = w[0];
    auto want = [&](std::size_t args) {
      if (w.size() != args + 1)
        fail("'" + k + "' takes " + std::to_string(args) + " value(s), got " + std::to_string(w.size() - 1));
    };
    if (k == "hands") {
      want(1);
      s.frames = gestures::read_hand_stream(path(w[1]));
    } else if (k == "frame-rate") {
      want(1);
      s.frame_rate = real(w[1], 1.0, 1000.0);
    } else if (k == "frames") {
      want(1);
      s.frame_count = integer(w[1], 0, 100000000);
    } else if (k == "eye-size") {
      want(2);
      s.eye_width = static_cast<int>(integer(w[1], 1, 4096));
      s.eye_height = static_cast<int>(integer(w[2], 1, 4096));
    } else if (k == "ipd") {
      want(1);
      s.ipd = real(w[1], 0.0, 0.2);
    } else if (k == "no-hmd") {
      want(0);
      s.hmd = false;
    } else if (k == "hand-tracking") {
      want(1);
      if (w[1] != "on" && w[1] != "off") fail("'hand-tracking' is on or off, got " + quote(w[1]));
      s.hand_tracking = w[1] == "on";
    } else if (k == "without") {
      want(1);
      s.without.push_back(w[1]);
    } else if (k == "at") {
      want(2);
      StateChange c;
      c.frame = w[1] == "END" ? kEnd : integer(w[1], 0, 100000000);
      if (std::find(std::begin(kStates), std::end(kStates), w[2]) == std::end(kStates))
        fail("unknown state " + quote(w[2]) +
             " (synchronized, visible, focused, stopping, loss-pending, instance-loss)");
      c.state = w[2];
      s.timeline.push_back(c);
      timeline_given = true;
    } else if (k == "readback") {
      want(1);
      if (w[1] != "on" && w[1] != "off") fail("'readback' is on or off, got " + quote(w[1]));
      s.readback = w[1] == "on";
    } else if (k == "snapshot") {
      want(2);
      s.snapshots.push_back({integer(w[1], 0, 100000000), path(w[2])});
    } else if (k == "realtime") {
      want(0);
      s.realtime = true;
    } else if (k == "max-frames") {
      want(1);
      s.max_frames = integer(w[1], 1, 100000000);
    } else if (k == "log") {
      want(1);
      s.log_path = path(w[1]);
    } else {
      fail("unknown directive " + quote(k) +
           " (hands, frame-rate, frames, eye-size, ipd, no-hmd, hand-tracking, without, at, readback, snapshot, "
           "realtime, max-frames, log)");
    }
  }
  if (!header) throw InputError(source, "empty: expected the header 'semcage-xr-script 1'");
  if (!timeline_given) s.timeline = {{0, "focused"}, {kEnd, "stopping"}};
  const long end = s.scripted_frames();
  for (StateChange& c : s.timeline) {
    if (c.frame != kEnd) continue;
    if (end < 0) {
      // Without hands or frames, END means "never": the app ends the session.
      c.frame = -2;
      continue;
    }
    c.frame = end;
  }
  s.timeline.erase(
      std::remove_if(s.timeline.begin(), s.timeline.end(), [](const StateChange& c) { return c.frame < 0; }),
      s.timeline.end());
  std::stable_sort(s.timeline.begin(), s.timeline.end(),
                   [](const StateChange& a, const StateChange& b) { return a.frame < b.frame; });
  return s;
}

Script read_script(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open the test runtime's script");
  const std::filesystem::path p(file);
  return read_script(in, file, p.has_parent_path() ? p.parent_path().string() : ".");
}

}  // namespace semcage::xr_test
