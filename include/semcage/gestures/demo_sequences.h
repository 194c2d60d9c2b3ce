#pragma once
// A scripted hand-tracking session for demos, the README tour and end-to-end tests: what a user
// in a headset does to adjust a model placed in front of them by place_in_front() with its
// defaults, made with the synthetic hand (synthetic_hand.h). Deterministic; light tracker noise.
//
//   0.0 s  both hands relaxed, the head looking down at the model (its gaze picks a part)
//   ~1 s   right pinch             -> select (the part under the gaze)
//   ~3 s   right finger-drag       -> translate the selection by drag_gain x (8, 3, 0) cm
//   ~6 s   both hands, open, facing, turned 35 degrees about +Y -> rotate the selection
//   ~9.5 s done

#include <vector>

#include "semcage/gestures/hand.h"

namespace semcage::gestures {

/// The script's frames, and what they perform.
struct DemoSession {
  std::vector<TrackingFrame> frames;
  /// What the script performs, for checks: the index tip's displacement during the drag (m,
  /// tracking space) and the rotation's angle (radians) about +Y.
  Eigen::Vector3d drag{0.08, 0.03, 0.0};
  double rotation_angle = 0.0;
};

/// The session at `rate` Hz.
DemoSession demo_session(double rate = 90.0);

}  // namespace semcage::gestures
