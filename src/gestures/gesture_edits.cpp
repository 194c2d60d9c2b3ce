#include "semcage/gestures/gesture_edits.h"

#include <cmath>

#include "semcage/core/error.h"

namespace semcage::gestures {

const Bone kHandBones[kHandBoneCount] = {
    // thumb: wrist to metacarpal, then proximal, distal, tip
    {1, 2},
    {2, 3},
    {3, 4},
    {4, 5},
    // index, middle, ring, little: wrist to metacarpal, then along the finger
    {1, 6},
    {6, 7},
    {7, 8},
    {8, 9},
    {9, 10},
    {1, 11},
    {11, 12},
    {12, 13},
    {13, 14},
    {14, 15},
    {1, 16},
    {16, 17},
    {17, 18},
    {18, 19},
    {19, 20},
    {1, 21},
    {21, 22},
    {22, 23},
    {23, 24},
    {24, 25},
};

ModelPlacement place_in_front(const View& view_in, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                              double distance, double drop, double size) {
  View view = view_in;
  if (!view.valid) {
    view.position = Eigen::Vector3d(0.0, 1.6, 0.0);
    view.orientation = Eigen::Quaterniond::Identity();
  }
  Eigen::Vector3d f = view.forward();
  f.y() = 0.0;
  if (f.norm() < 1e-6) f = Eigen::Vector3d(0.0, 0.0, -1.0);  // looking straight up or down
  f.normalize();
  ModelPlacement p;
  // The model's +Z (its front, as modelling tools place it) faces the viewer: R (0,0,1) = -f.
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(-f.x(), -f.z()), Eigen::Vector3d::UnitY()));
  const double diagonal = (hi - lo).norm();
  p.scale = diagonal > 0.0 && std::isfinite(diagonal) ? size / diagonal : 1.0;
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const Eigen::Vector3d target = view.position + distance * f - Eigen::Vector3d(0.0, drop, 0.0);
  p.translation = target - p.scale * (p.rotation * centre);
  return p;
}

Command to_model_frame(const Command& world, const ModelPlacement& placement) {
  Command c = world;
  switch (c.kind) {
    case CommandKind::Translate:
      c.a = placement.displacement_to_model(c.a);
      break;
    case CommandKind::Rotate:
      c.a = placement.direction_to_model(c.a);
      c.b = placement.direction_to_model(c.b);
      break;
    case CommandKind::Stretch:
      c.a = placement.direction_to_model(c.a);
      break;
    default:
      break;  // factors, levels and selections do not depend on the frame
  }
  return c;
}

GestureEditDriver::Result GestureEditDriver::handle(const GestureEvent& e, EditSession& session,
                                                    const ModelPlacement& placement) {
  Result r;
  const std::string name(gesture_name(e.gesture));
  // Applies c; on success returns true and says whether it added exactly one history entry.
  auto apply = [&](const Command& c, bool& added_one) {
    const std::size_t before = session.history_position();
    try {
      const CommandResult result = session.apply(to_model_frame(c, placement), "gesture " + name);
      r.changed = true;
      added_one = session.history_position() == before + 1;
      if (!result.message.empty()) r.message = result.message;
      return true;
    } catch (const InputError& error) {
      r.message = name + ": " + error.detail();
      r.error = true;
      added_one = false;
      return false;
    }
  };

  switch (e.phase) {
    case GesturePhase::Begin:
      if (session.previewing()) session.commit_preview();  // an interaction left open elsewhere
      saw_update_ = false;
      failed_ = false;
      r.acknowledge = true;
      r.message = name + " engaged";
      break;
    case GesturePhase::Update:
      saw_update_ = true;
      if (failed_) break;  // said once for this gesture; the user sees the gesture has no effect
      // The session previews the edit from where the gesture began (O(#V) a frame). An undo
      // typed during the gesture cancels the preview; the next Update starts a new one.
      try {
        session.preview(to_model_frame(e.command, placement), "gesture " + name);
        r.changed = true;
      } catch (const InputError& error) {
        r.message = name + ": " + error.detail();
        r.error = true;
        failed_ = true;
      }
      break;
    case GesturePhase::End:
      if (session.previewing()) {
        session.commit_preview();
        r.changed = true;
        r.message = name + " done: " + session.history()[session.history_position()].label;
      } else if (e.has_command && !failed_ && !saw_update_) {
        bool added = false;
        apply(e.command, added);  // the Updates were missed
      } else {
        r.message = name + " ended (" + std::string(end_reason_name(e.reason)) + ")";
      }
      break;
    case GesturePhase::Trigger: {
      r.acknowledge = true;
      bool added = false;
      if (apply(e.command, added) && r.message.empty()) r.message = name + ": " + to_string(e.command);
      break;
    }
  }
  return r;
}

}  // namespace semcage::gestures
