#include "semcage/render_gl/session_renderer.h"

namespace semcage::render {
namespace {

bool same(const Thresholds& a, const Thresholds& b) { return a.global == b.global && a.per_part == b.per_part; }
bool same(const Hover& a, const Hover& b) { return a.kind == b.kind && a.index == b.index; }

}  // namespace

SessionRenderer::SessionRenderer(const EditSession& session) {
  renderer_.set_topology(session.rest_mesh().F, session.rest_cage().F);
  options.point_radius = static_cast<float>(0.02 * bounding_box_diagonal(session.rest_mesh().V));
  sync(session);
}

void SessionRenderer::sync(const EditSession& s) {
  const bool geometry = last_cage_.rows() != s.cage_positions().rows() || last_cage_ != s.cage_positions();
  if (geometry) {
    renderer_.update_mesh(s.deformed_vertices());
    last_cage_ = s.cage_positions();
  }
  const bool level = last_level_ != s.level();
  if (level) {
    renderer_.update_face_colors(view::face_colors(s, appearance));
    last_level_ = s.level();
  }
  const bool looks = level || s.selection() != last_selection_ || !same(s.hover(), last_hover_) ||
                     !same(s.thresholds(), last_thresholds_);
  if (geometry || looks) {
    renderer_.update_cage(s.cage_positions(), view::control_point_looks(s, appearance), appearance);
    last_selection_ = s.selection();
    last_hover_ = s.hover();
    last_thresholds_ = s.thresholds();
  }
}

void SessionRenderer::set_heat_map(const EditSession& session, int control_point) {
  heat_point_ = control_point;
  options.heat_map = control_point >= 0;
  if (control_point >= 0) renderer_.update_vertex_colors(view::weight_heat_map(session.weights(), control_point));
}

void SessionRenderer::draw(const FrameTarget& target, const Eigen::Matrix4f& view,
                           const Eigen::Matrix4f& projection) const {
  renderer_.draw(target, view, projection, options);
}

}  // namespace semcage::render
