#pragma once
// Keeps a Renderer in step with an EditSession, uploading only what changed since the last sync:
// positions after an edit, face colours when the level changes, control-point looks when the
// selection, hover or thresholds change.

#include <optional>

#include "semcage/core/edit_session.h"
#include "semcage/render_gl/renderer.h"

namespace semcage::render {

/// A Renderer kept in step with one session; like Renderer it needs its GL context current.
class SessionRenderer {
public:
  /// Uploads the session's topology and its whole state; control points are drawn at 2 % of the
  /// mesh's diagonal.
  explicit SessionRenderer(const EditSession& session);
  /// Uploads what changed. Cheap when nothing did.
  void sync(const EditSession& session);
  /// Draws with `options`, as Renderer::draw.
  void draw(const FrameTarget& target, const Eigen::Matrix4f& view, const Eigen::Matrix4f& projection) const;

  DrawOptions options;                 ///< used by draw()
  view::AppearanceOptions appearance;  ///< used by sync() when it recolours
  /// Show one control point's weights as a heat map instead of the parts (-1: parts); `control_point`
  /// in [-1, #C).
  void set_heat_map(const EditSession& session, int control_point);
  int heat_map_point() const { return heat_point_; }  ///< -1: parts
  /// The asset's own look (io::asset_look), shown when options.asset_look is set.
  void set_asset_look(const AssetLook& look) { renderer_.set_asset_look(look); }
  bool has_asset_look() const { return renderer_.has_asset_look(); }
  /// Tracked hands to draw with the session (model coordinates), e.g. HandReplay::capsules().
  void set_capsules(const std::vector<view::Capsule>& capsules) { renderer_.update_capsules(capsules); }

private:
  Renderer renderer_;
  MatrixX3d last_cage_;
  int last_level_ = -1;
  std::vector<int> last_selection_;
  Hover last_hover_;
  Thresholds last_thresholds_;
  int heat_point_ = -1;
};

}  // namespace semcage::render
