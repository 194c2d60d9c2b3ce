#pragma once
// Hands driving a session, frame by frame: the loop every front end with hands runs (the VR app
// on live OpenXR frames, the desktop editor and `semcage gestures` on a recorded stream).
//
// Each frame: the gaze (the view's forward ray, when the frame has a view) sets the session's
// hover target unless a gesture is in progress -- so "look at a part and pinch" selects it, as
// "look and say select" does in the paper -- then the recogniser sees the hands and its events
// are applied by GestureEditDriver in model coordinates.

#include <vector>

#include "semcage/core/edit_session.h"
#include "semcage/gestures/gesture_edits.h"
#include "semcage/gestures/gesture_recognizer.h"

namespace semcage::gestures {

/// The per-frame loop above, for one session at a time.
class HandDriver {
public:
  /// `options` for the recogniser. Until placed, model coordinates are the tracking space's.
  explicit HandDriver(const GestureOptions& options = {}) : recognizer_(options) {}

  /// Where the model is in the tracking space (see place_in_front).
  void set_placement(const ModelPlacement& p) { placement_ = p; }
  const ModelPlacement& placement() const { return placement_; }
  /// The model in front of `view` (place_in_front with its defaults) for the session's rest mesh (no
  /// change for an empty mesh).
  void place(const EditSession& session, const View& view);

  /// Whether the gaze sets the hover target (default on).
  bool gaze_hover = true;
  /// Control point pick radius for the gaze, model units.
  double pick_radius = 0.0;

  /// What one step did.
  struct Step {
    bool changed = false;      ///< the session changed: redraw, resync
    bool acknowledge = false;  ///< a gesture engaged or triggered: play the earcon
    /// HandReplay only (several frames per step): each acknowledgement's time, seconds since the
    /// stream's first frame.
    std::vector<double> acknowledge_times;
    std::vector<GestureEditDriver::Result> results;  ///< those with a message, in order
  };
  /// One frame.
  Step step(const TrackingFrame& frame, EditSession& session);
  /// The `stop` command: ends the current gesture, keeping its edit.
  Step stop(EditSession& session);
  /// Forgets filters, states and the preview (a new stream, a new model).
  void reset();

  const GestureRecognizer& recognizer() const { return recognizer_; }  ///< its state, for overlays and tests

private:
  Step handle(std::span<const GestureEvent> events, EditSession& session);
  GestureRecognizer recognizer_;
  GestureEditDriver edits_;
  ModelPlacement placement_;
  ModelPlacement grab_start_;  ///< the placement when the scene grab in progress engaged
};

/// The placement `p` after the scene moved by `m` (both in the tracking space).
ModelPlacement moved(const ModelPlacement& p, const SceneMotion& m);

}  // namespace semcage::gestures
