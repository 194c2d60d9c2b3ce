#include "semcage/gestures/hand_driver.h"

#include "semcage/view/camera.h"

namespace semcage::gestures {

void HandDriver::place(const EditSession& session, const View& view) {
  const MatrixX3d& V = session.rest_mesh().V;
  if (V.rows() == 0) return;
  placement_ = place_in_front(view, V.colwise().minCoeff().transpose(), V.colwise().maxCoeff().transpose());
}

HandDriver::Step HandDriver::step(const TrackingFrame& frame, EditSession& session) {
  if (gaze_hover && frame.view.valid && !recognizer_.active()) {
    const view::Ray gaze{placement_.to_model(frame.view.position),
                         placement_.direction_to_model(frame.view.forward()).normalized()};
    session.set_hover(view::hover_target(gaze, session, pick_radius));
  }
  return handle(recognizer_.update(frame), session);
}

HandDriver::Step HandDriver::stop(EditSession& session) { return handle(recognizer_.stop(), session); }

void HandDriver::reset() {
  recognizer_.reset();
  edits_.reset();
}

ModelPlacement moved(const ModelPlacement& p, const SceneMotion& m) {
  ModelPlacement q;
  q.scale = m.scale * p.scale;
  q.rotation = (m.rotation * p.rotation).normalized();
  q.translation = m.apply(p.translation);  // the model's origin moves as any point of the scene
  return q;
}

HandDriver::Step HandDriver::handle(std::span<const GestureEvent> events, EditSession& session) {
  Step s;
  for (const GestureEvent& e : events) {
    if (e.gesture == GestureKind::SceneGrab) {  // the scene's place, not an edit
      GestureEditDriver::Result r;
      if (e.phase == GesturePhase::Begin) {
        grab_start_ = placement_;
        r.acknowledge = true;
        r.message = "scene-grab engaged";
      } else {
        placement_ = moved(grab_start_, e.scene);
        r.changed = true;
        if (e.phase == GesturePhase::End)
          r.message =
              "scene-grab done: the model is " + std::to_string(placement_.scale * 1000.0) + " mm per model unit";
      }
      s.changed |= r.changed;
      s.acknowledge |= r.acknowledge;
      if (!r.message.empty()) s.results.push_back(std::move(r));
      continue;
    }
    GestureEditDriver::Result r = edits_.handle(e, session, placement_);
    s.changed |= r.changed;
    s.acknowledge |= r.acknowledge;
    if (!r.message.empty()) s.results.push_back(std::move(r));
  }
  return s;
}

}  // namespace semcage::gestures
