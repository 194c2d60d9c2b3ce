#pragma once
// From gesture events to edits of a session, shared by every front end that has hands (the VR
// app live, the desktop editor replaying a recorded stream, `semcage gestures`).
//
// Hands live in the tracking space (metres, +Y up); the model lives in its own coordinates. A
// ModelPlacement puts the model in the tracking space (a similarity: world = s R model + t), and
// to_model_frame() carries a gesture's command into model coordinates: translations by R^T / s,
// axes by R^T, factors unchanged.
//
// GestureEditDriver applies the events with the preview protocol of gesture_recognizer.h: each
// Update is previewed by the session from where the gesture began (EditSession::preview, O(#V)
// a frame), and the End commits it, so a whole gesture ends as one entry in the history, and the
// mesh follows every frame.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "semcage/core/command.h"
#include "semcage/core/edit_session.h"
#include "semcage/gestures/gesture_recognizer.h"
#include "semcage/gestures/hand.h"

namespace semcage::gestures {

/// world = scale * rotation * model + translation.
struct ModelPlacement {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  /// A model point in the tracking space (metres).
  Eigen::Vector3d to_world(const Eigen::Vector3d& model_point) const {
    return scale * (rotation * model_point) + translation;
  }
  /// A tracking-space point in model coordinates.
  Eigen::Vector3d to_model(const Eigen::Vector3d& world_point) const {
    return rotation.conjugate() * (world_point - translation) / scale;
  }
  /// A displacement (metres) in model units.
  Eigen::Vector3d displacement_to_model(const Eigen::Vector3d& d) const { return rotation.conjugate() * d / scale; }
  /// A direction (axis), unscaled.
  Eigen::Vector3d direction_to_model(const Eigen::Vector3d& a) const { return rotation.conjugate() * a; }
};

/// The model (bounding box lo..hi, model units) upright in front of a view: its centre
/// `distance` metres ahead of the eye along the horizontal view direction and `drop` metres
/// below the eye, turned to face the viewer (about +Y only), its bounding-box diagonal `size`
/// metres. Without a valid view: the default view of synthetic_hand.h is used.
ModelPlacement place_in_front(const View& view, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                              double distance = 0.45, double drop = 0.3, double size = 0.4);

/// `world`, a command of the recogniser (metres, tracking space), in model coordinates.
Command to_model_frame(const Command& world, const ModelPlacement& placement);

/// Applies gesture events to a session.
class GestureEditDriver {
public:
  /// What one event did.
  struct Result {
    bool changed = false;      ///< the session's state changed (redraw)
    bool acknowledge = false;  ///< play the earcon / flash: a gesture engaged or triggered
    std::string message;       ///< what happened, for the log ("" when nothing worth saying)
    bool error = false;        ///< message is an error (e.g. "select" with nothing hovered)
  };

  /// Applies one event. Errors of the session (InputError) become a Result with error set; the
  /// session is unchanged by a failed command.
  Result handle(const GestureEvent& event, EditSession& session, const ModelPlacement& placement);

  /// Forgets the current gesture's preview, e.g. when the session was replaced.
  void reset() { saw_update_ = failed_ = false; }

private:
  bool saw_update_ = false;  ///< this gesture had an Update (so the session previewed it)
  bool failed_ = false;      ///< this gesture's edit failed once (said once, not per frame)
};

/// The bones of the capsule hand (the paper's Leap Motion capsule hands): joint index pairs,
/// palm excluded, wrist to each metacarpal, then along each finger.
struct Bone {
  int from, to;
};
inline constexpr int kHandBoneCount = 24;
extern const Bone kHandBones[kHandBoneCount];  ///< in the order above

}  // namespace semcage::gestures
