#include "semcage/gestures/demo_sequences.h"

#include <cmath>

#include "semcage/gestures/synthetic_hand.h"

namespace semcage::gestures {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

DemoSession demo_session(double rate) {
  DemoSession demo;
  // The head looks down at the model's centre as place_in_front puts it (0.45 m ahead, 0.3 m
  // below the eyes).
  View view = default_view();
  view.orientation = Quaterniond(AngleAxisd(-std::atan2(0.3, 0.45), Vector3d::UnitX()));

  auto shaped = [](HandPose shape, const HandPose& motion) {
    shape.palm_position = motion.palm_position;
    shape.palm_orientation = motion.palm_orientation;
    shape.tracked = motion.tracked && shape.tracked;
    return shape;
  };
  HandPose relaxed = relaxed_hand(), point = pointing_hand(), pinch = pinching_hand(), open = open_hand(),
           closed = fist();
  pinch.pinch = 0.97;
  HandPose opened = open;  // opening from pointing: the index stays as it was
  opened.curl[1] = point.curl[1];
  opened.spread[1] = point.spread[1];

  // The right hand: pinch, drag, then over to the model's right side.
  const Vector3d p0(0.12, 1.33, -0.3);
  const Quaterniond q0 = palm_orientation(Vector3d(0, -1, 0), Vector3d(0, -0.2, -1));
  const Vector3d centre(0.0, 1.3, -0.42);
  const double half = 0.2;
  const Vector3d pr = centre + half * Vector3d::UnitX(), pl = centre - half * Vector3d::UnitX();
  const Quaterniond qr = palm_orientation(Vector3d(-1, 0, 0), Vector3d(0, 0.3, -1));
  const Quaterniond ql = palm_orientation(Vector3d(1, 0, 0), Vector3d(0, 0.3, -1));

  HandPose m0;
  m0.palm_position = p0;
  m0.palm_orientation = q0;
  HandPose m_drag_end = m0;
  m_drag_end.palm_position = p0 + demo.drag;
  HandPose m_right = m0;
  m_right.palm_position = pr;
  m_right.palm_orientation = qr;

  PoseTrack right_motion(m0), right_shape(relaxed);
  right_shape.hold(0.6).move_to(pinch, 0.25).hold(0.5).move_to(relaxed, 0.25).hold(0.6);  // select
  right_motion.hold(right_shape.duration());
  right_shape.move_to(point, 0.3).hold(0.5);
  right_motion.hold(0.8).move_to(m_drag_end, 0.8).hold(0.4);
  right_shape.hold(0.8).move_to(opened, 0.3).hold(0.4).move_to(relaxed, 0.3).hold(0.3);  // drag
  right_motion.hold(right_shape.duration() - right_motion.duration());
  const double t_over = right_motion.duration();
  right_motion.move_to(m_right, 0.6);
  right_shape.move_to(open, 0.6);

  // The left hand is out of tracking until it joins for the rotation.
  HandPose gone = m0;
  gone.tracked = false;
  gone.palm_position = Vector3d(-0.25, 0.9, -0.1);
  HandPose m_left = gone;
  m_left.tracked = true;
  m_left.palm_position = pl;
  m_left.palm_orientation = ql;
  HandPose m_left_rest = gone;  // comes into tracking at the side, then up to the model
  m_left_rest.tracked = true;
  PoseTrack left_motion(gone), left_shape(open);
  left_motion.hold(t_over - 0.4).move_to(m_left_rest, 1.0 / 90).move_to(m_left, 1.0);

  const double r0 = t_over + 0.6 + 1.0, t_rotate = 1.2;
  demo.rotation_angle = 35.0 * std::acos(-1.0) / 180.0;
  for (PoseTrack* s : {&right_shape, &left_shape}) {
    s->hold(r0 + t_rotate + 0.4 - s->duration()).move_to(closed, 0.3).hold(0.6);
  }
  const double duration = right_shape.duration();

  demo.frames = render_sequence(
      [&](double t, HandPose& left, HandPose& right, View& v) {
        v = view;
        HandPose lm = left_motion.at(t), rm = right_motion.at(t);
        if (t >= r0) {
          const double phi = demo.rotation_angle * minimum_jerk(std::min(1.0, (t - r0) / t_rotate));
          const AngleAxisd R(phi, Vector3d::UnitY());
          rm.palm_position = centre + R * (pr - centre);
          rm.palm_orientation = Quaterniond(R) * qr;
          lm.palm_position = centre + R * (pl - centre);
          lm.palm_orientation = Quaterniond(R) * ql;
        }
        right = shaped(right_shape.at(t), rm);
        left = shaped(left_shape.at(t), lm);
      },
      duration, rate);
  return demo;
}

}  // namespace semcage::gestures
