#include <Eigen/Geometry>

#include "semcage/core/edit_session.h"
#include "test_support.h"
#include "semcage/view/appearance.h"
#include "semcage/view/camera.h"

namespace semcage::view {
namespace {

Eigen::Vector2d project(const OrbitCamera& cam, const Eigen::Vector3d& p, double w, double h) {
  const Eigen::Vector4d c = cam.projection(w / h) * cam.view() * p.homogeneous();
  return {(c.x() / c.w() + 1) * 0.5 * w, (1 - c.y() / c.w()) * 0.5 * h};
}

/// A box mesh inside a bigger box cage, two parts ("Low", "High") at level 1 with distinct colours.
EditSession make_session() {
  Mesh mesh = test::box(-0.5, 0.5), cage = test::box(-1, 1);
  std::vector<Annotation> a(2);
  a[0].tag = "Low";
  a[0].color = Rgb{10, 20, 30};
  a[0].triangles = {0, 1};  // z = lo
  a[1].tag = "High";
  a[1].color = Rgb{200, 100, 50};
  a[1].triangles = {2, 3};  // z = hi
  PartHierarchy parts = build_part_hierarchy(a, mesh, "box", "box.triant");
  Weights W = mean_value_coordinates(mesh.V, cage);
  return EditSession(mesh, cage, W, parts);
}

}  // namespace

TEST(ViewAppearance, FacesTakeTheirPartColourAtTheCurrentLevel) {
  EditSession s = make_session();
  AppearanceOptions o;
  auto c = face_colors(s, o);
  EXPECT_EQ(c(0, 0), 10);
  EXPECT_EQ(c(2, 0), 200);
  EXPECT_EQ(c(5, 0), o.unannotated[0]);
  s.apply(parse_command("level 0"));
  c = face_colors(s, o);
  EXPECT_EQ(c(5, 0), s.parts().parts[0].color[0]);  // the root covers everything
}

TEST(ViewAppearance, ControlPointColourIsTheAverageOfItsParts) {
  EditSession s = make_session();
  s.apply(parse_command("threshold 0"));  // every cage vertex with a positive weight on a part
  const auto looks = control_point_looks(s);
  const int low = s.resolve_part("Low", "", 0), high = s.resolve_part("High", "", 0);
  for (int j = 0; j < 8; ++j) {
    const auto in = [&](int p) {
      const auto cps = s.control_points_of(p);
      return std::find(cps.begin(), cps.end(), j) != cps.end();
    };
    const bool l = in(low), h = in(high);
    Rgb expected = AppearanceOptions{}.free_point;
    if (l && h)
      expected = Rgb{105, 60, 40};
    else if (l)
      expected = Rgb{10, 20, 30};
    else if (h)
      expected = Rgb{200, 100, 50};
    EXPECT_EQ(looks[static_cast<std::size_t>(j)].color, expected) << j;
    EXPECT_EQ(looks[static_cast<std::size_t>(j)].state, PointState::Normal);
  }
  s.apply(parse_command("select point 3"));
  s.set_hover({Hover::Kind::Point, 4});
  const auto after = control_point_looks(s);
  EXPECT_EQ(after[3].state, PointState::Selected);
  EXPECT_TRUE(after[3].mark_occluded);
  EXPECT_EQ(after[4].state, PointState::Hovered);
  EXPECT_FALSE(after[5].mark_occluded);
}

TEST(ViewAppearance, HeatMapIsDivergingAroundZero) {
  Weights W(3, 1);
  W << 0.5, 0.0, -0.05;
  const auto c = weight_heat_map(W, 0);
  EXPECT_EQ((Eigen::Vector3i(c(0, 0), c(0, 1), c(0, 2))), Eigen::Vector3i(255, 0, 0));
  EXPECT_EQ((Eigen::Vector3i(c(1, 0), c(1, 1), c(1, 2))), Eigen::Vector3i(255, 255, 255));
  EXPECT_EQ((Eigen::Vector3i(c(2, 0), c(2, 1), c(2, 2))), Eigen::Vector3i(0, 0, 255));
}

TEST(ViewCamera, CentreRayHitsTheTargetAndFrameFits) {
  OrbitCamera cam;
  cam.yaw = 0.3;
  cam.pitch = 0.2;
  const Mesh m = test::box(2, 4);
  cam.frame(m.V);
  const Ray r = pixel_ray(cam.view(), cam.projection(1.5), 300, 200, 600, 400);
  EXPECT_LT((r.origin + (cam.target - r.origin).norm() * r.direction - cam.target).norm(), 1e-6);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector2d px = project(cam, m.V.row(i).transpose(), 600, 400);
    EXPECT_GT(px.y(), 0);
    EXPECT_LT(px.y(), 400);
  }
}

TEST(ViewCamera, DragMovesAPointByThePixelsDragged) {
  OrbitCamera cam;
  cam.yaw = -0.7;
  cam.pitch = 0.4;
  cam.distance = 5;
  const Eigen::Vector3d p(0.3, -0.2, 0.1);
  const double depth = -(cam.view() * p.homogeneous()).z();
  const Eigen::Vector2d before = project(cam, p, 800, 600);
  const Eigen::Vector3d d = drag_translation(cam.view(), cam.fov_y, 600, depth, 40, -25, false);
  const Eigen::Vector2d after = project(cam, p + d, 800, 600);
  EXPECT_NEAR(after.x() - before.x(), 40, 0.5);
  EXPECT_NEAR(after.y() - before.y(), -25, 0.5);
  const Eigen::Vector3d dz = drag_translation(cam.view(), cam.fov_y, 600, depth, 0, -30, true);
  EXPECT_GT((cam.eye() - (p + dz)).norm(), (cam.eye() - p).norm());  // dragging up pushes away
}

TEST(ViewCamera, TrackballDragRotatesLikeTheMouse) {
  OrbitCamera cam;
  const Eigen::Vector3d a = trackball_vector(cam.view(), 400, 300, 800, 600);  // centre: towards the viewer
  EXPECT_LT((a - (cam.eye() - cam.target).normalized()).norm(), 1e-12);
  const Eigen::Vector3d b = trackball_vector(cam.view(), 600, 300, 800, 600);
  EXPECT_NEAR(b.norm(), 1.0, 1e-12);
  // Dragging right turns the front of the object to the right: about +y in this view.
  const Eigen::Vector3d axis = a.cross(b).normalized();
  EXPECT_GT(axis.dot(Eigen::Vector3d::UnitY()), 0.99);
}

TEST(ViewCamera, PickPrefersVisibleControlPoints) {
  const Mesh m = test::box(-0.5, 0.5);
  MatrixX3d C(2, 3);
  C << 0, 0, 1.0,  // in front of the box, seen from +z
      0, 0, -1.0;  // behind it
  const Ray from_front{{0, 0, 5}, {0, 0, -1}};
  Pick p = pick(from_front, C, 0.1, m.V, m.F);
  EXPECT_EQ(p.kind, Pick::Kind::Point);
  EXPECT_EQ(p.index, 0);
  const Ray from_back{{0, 0, -5}, {0, 0, 1}};
  p = pick(from_back, C.topRows(1), 0.1, m.V, m.F);  // the front point is hidden from behind
  EXPECT_EQ(p.kind, Pick::Kind::Face);
  EXPECT_NEAR(p.t, 4.5, 1e-12);
  EXPECT_TRUE(occluded({0, 0, -5}, C.row(0).transpose(), 1e-6, m.V, m.F));
  EXPECT_FALSE(occluded({0, 0, 5}, C.row(0).transpose(), 1e-6, m.V, m.F));
  EXPECT_EQ(pick({{5, 5, 5}, Eigen::Vector3d(1, 0, 0)}, C, 0.1, m.V, m.F).kind, Pick::Kind::None);
}

}  // namespace semcage::view
