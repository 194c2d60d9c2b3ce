#pragma once
// The script of the scripted OpenXR test runtime (docs/vr.md, "The test runtime"): what the
// runtime pretends to track, frame by frame (a hand stream, `semcage-hands 1`), how its
// session's state moves, what it offers, and what it checks.
//
//   semcage-xr-script 1
//   hands session.hands        # head, fov and both hands per frame; relative to this file
//   eye-size 160 120           # recommended swapchain size per eye (default 640 480)
//   at 0 focused               # the session state after N frames (0: at xrBeginSession)
//   at END stopping            # END: the number of frames in the stream
//
// Errors are InputError "file:line: what".

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include "semcage/gestures/hand.h"

namespace semcage::xr_test {

inline constexpr long kEnd = -1;  ///< `at END ...`: the last scripted frame

struct StateChange {
  long frame = 0;     ///< after this many frames were ended (0: at xrBeginSession); kEnd resolved on read
  std::string state;  ///< synchronized, visible, focused, stopping, loss-pending, instance-loss
};

struct Snapshot {
  long frame = 0;      ///< 0-based frame index
  std::string prefix;  ///< writes PREFIX-0.ppm and PREFIX-1.ppm (the two eyes)
};

struct Script {
  std::string source = "<default script>";
  std::vector<gestures::TrackingFrame> frames;  ///< `hands FILE`; empty: a still head, no hands
  double frame_rate = 90.0;                     ///< without hands
  long frame_count = -1;                        ///< `frames N` without hands; -1: until the app ends
  int eye_width = 640, eye_height = 480;
  double ipd = 0.064;                 ///< metres between the eyes
  bool hmd = true;                    ///< false: xrGetSystem says XR_ERROR_FORM_FACTOR_UNAVAILABLE
  bool hand_tracking = true;          ///< XrSystemHandTrackingPropertiesEXT::supportsHandTracking
  std::vector<std::string> without;   ///< extensions not offered
  std::vector<StateChange> timeline;  ///< in frame order; default: focused at 0, stopping at END
  bool readback = true;               ///< read both eyes back at xrEndFrame (drawn, hash)
  std::vector<Snapshot> snapshots;
  bool realtime = false;    ///< xrWaitFrame waits until the frame's time
  long max_frames = 20000;  ///< the runtime asks the app to stop after this many
  std::string log_path;     ///< `log FILE`; SEMCAGE_XR_LOG overrides it

  /// The number of scripted frames: the stream's, or `frames`, or -1.
  long scripted_frames() const { return frames.empty() ? frame_count : static_cast<long>(frames.size()); }
};

/// Reads a script; `base_dir` resolves the relative paths in it.
Script read_script(std::istream& in, const std::string& source, const std::string& base_dir);
Script read_script(const std::string& path);

}  // namespace semcage::xr_test
