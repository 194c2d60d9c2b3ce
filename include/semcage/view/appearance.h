#pragma once
// What the visualisation manager shows (Scalas et al. 2020, §4.3), as data: the colour of every
// face and control point for the current level, threshold, selection and hover. Knows nothing of
// GL, so the desktop editor, the VR app and headless renders share it, and tests read it.

#include <vector>

#include "semcage/core/edit_session.h"

namespace semcage::view {

/// A capsule (a cylinder with hemispherical ends; a sphere when a == b), for drawing tracked
/// hands as the paper's capsule hands: a sphere per joint, a capsule per bone.
struct Capsule {
  Eigen::Vector3f a = Eigen::Vector3f::Zero(), b = Eigen::Vector3f::Zero();
  float radius = 0.0f;
  Rgb color{200, 200, 200};
};

/// The colours that do not come from the parts.
struct AppearanceOptions {
  Rgb unannotated{90, 90, 96};    ///< surface in no part of the current level
  Rgb selected{230, 30, 30};      ///< selected control points
  Rgb hovered{60, 220, 255};      ///< the hovered control point(s): cyan, unlike any part
  Rgb occluded{255, 220, 0};      ///< selected or hovered control points hidden by the model
  Rgb free_point{160, 160, 160};  ///< control points in no part of the current level
};

/// For each face (#F), the part at `level` that contains it, or -1: the last such part in part
/// order when parts overlap (the authors' viewer draws them in file order, later on top). `level` is
/// a depth of the hierarchy (root 0), `num_faces` the mesh's #F.
std::vector<int> face_parts_at_level(const PartHierarchy& parts, int level, Eigen::Index num_faces);

/// Per-face colours (#F by 3) for the session's current level: each face takes the colour of a
/// part at that level containing it (the last such part in part order when parts overlap, as the
/// authors' viewer draws them in file order), or `unannotated`.
Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3> face_colors(const EditSession& session,
                                                           const AppearanceOptions& options = {});

/// What a control point is drawn as, besides its colour.
enum class PointState : std::uint8_t { Normal, Hovered, Selected };

/// How one control point is drawn.
struct ControlPointLook {
  Rgb color;  ///< resting colour: average of the current level's parts it belongs to
  PointState state = PointState::Normal;
  bool mark_occluded = false;  ///< draw its hidden parts in `occluded` (hovered or selected)
};

/// One entry per control point (#C): colour by the paper's rule (the average colour of the parts
/// at the current level that the point belongs to at their threshold; `free_point` when none),
/// with selection and hover applied.
std::vector<ControlPointLook> control_point_looks(const EditSession& session, const AppearanceOptions& options = {});

/// Heat-map colours for one control point's weights over the mesh (#V by 3): white at 0, red up
/// to the column's largest weight, blue down to its most negative one (each side on its own
/// scale, so small negative MVC weights still show). W is #V by #C, `control_point` in [0, #C).
Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3> weight_heat_map(const WeightMatrix& W, int control_point);

}  // namespace semcage::view
