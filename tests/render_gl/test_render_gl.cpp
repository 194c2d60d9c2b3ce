// Headless render tests: draw with the real renderer (EGL surfaceless, Mesa llvmpipe) and assert
// on pixels, against projections computed here.
#include <Eigen/Geometry>

#include "semcage/io/mesh_io.h"
#include "semcage/io/project.h"
#include "semcage/render_gl/headless.h"
#include "semcage/render_gl/session_renderer.h"
#include "test_support.h"
#include "semcage/view/camera.h"

namespace semcage::render {
namespace {

constexpr int kW = 640, kH = 480;

struct Scene {
  io::Project project;
  std::unique_ptr<EditSession> session;
  view::OrbitCamera camera;
  explicit Scene(const std::string& model)
      : Scene(io::ProjectPaths{test::seed_path(model + ".obj"), test::seed_path(model + "_cage.obj"),
                               test::seed_path(model + ".triant"), ""}) {}
  explicit Scene(const io::ProjectPaths& paths) {
    project = io::load_project(paths);
    session = std::make_unique<EditSession>(project.mesh, project.cage, project.weights.W, project.parts);
    camera.yaw = 0.2;
    camera.pitch = 0.1;
    camera.frame(project.mesh.V);
  }
  Eigen::Vector2d pixel(const Eigen::Vector3d& p) const {
    const Eigen::Vector4d c = camera.projection(double(kW) / kH) * camera.view() * p.homogeneous();
    return {(c.x() / c.w() + 1) * 0.5 * kW, (1 - c.y() / c.w()) * 0.5 * kH};
  }
  Image render(SessionRenderer& r) const {
    OffscreenTarget target(kW, kH);
    r.draw(target.target(), to_float(camera.view()), to_float(camera.projection(double(kW) / kH)));
    return target.read();
  }
  bool visible(const Eigen::Vector3d& p, double margin) const {
    return !view::occluded(camera.eye(), p, margin, session->deformed_vertices(), session->rest_mesh().F);
  }
};

HeadlessContext& context() {
  static HeadlessContext c;  // one per process: EGL set-up costs tens of milliseconds
  return c;
}

Eigen::Vector3i px(const Image& img, const Eigen::Vector2d& p) {
  const auto* c = img.at(static_cast<int>(p.x()), static_cast<int>(p.y()));
  return {c[0], c[1], c[2]};
}

/// A shaded version of `base`: every channel scaled by one factor in the shading range.
bool shaded_from(const Eigen::Vector3i& pixel, const Rgb& base) {
  const Eigen::Vector3d b(base[0], base[1], base[2]);
  const double k = pixel.cast<double>().dot(b) / b.squaredNorm();
  return k > 0.2 && k < 1.05 && (pixel.cast<double>() - k * b).cwiseAbs().maxCoeff() < 14.0;
}

}  // namespace

TEST(RenderGl, ContextIsCore33OrNewer) {
  context();
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  EXPECT_GE(major * 10 + minor, 33);
  EXPECT_FALSE(context().renderer_name().empty());
}

TEST(RenderGl, PartColoursAppearWhereThePartsAre) {
  SEMCAGE_REQUIRE_SEED();
  context();
  for (const char* model : {"hand", "teapot"}) {
    Scene s(model);
    SessionRenderer r(*s.session);
    r.options.show_cage = false;
    r.options.show_control_points = false;
    const Image img = s.render(r);
    const Mesh& m = s.project.mesh;
    int checked = 0, matched = 0;
    for (const int p : s.session->parts().parts_at_level(1)) {
      const Part& part = s.session->parts().parts[static_cast<std::size_t>(p)];
      // Faces of this part, facing the camera, whose centre nothing hides and no other level-1
      // part also claims (overlapping parts draw the later one).
      for (std::size_t k = 0; k < part.triangles.size(); k += 37) {
        const int f = part.triangles[k];
        const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
        const Eigen::Vector3d centre = (a + b + c) / 3, n = (b - a).cross(c - a).normalized();
        if (std::abs(n.dot((s.camera.eye() - centre).normalized())) < 0.5) continue;
        if (!s.visible(centre, 1e-6 * s.camera.distance)) continue;
        const std::vector<int> owner = view::face_parts_at_level(s.session->parts(), 1, m.num_faces());
        if (owner[static_cast<std::size_t>(f)] != p) continue;
        // Neighbouring pixels may belong to another face; require the face to cover the pixel.
        ++checked;
        matched += shaded_from(px(img, s.pixel(centre)), part.color);
      }
    }
    EXPECT_GT(checked, 50) << model;
    EXPECT_GE(matched, 0.9 * checked) << model << ": " << matched << " of " << checked;
  }
}

// The bundled critter's textured twin shown as its author made it: where a face's centre shows,
// the pixel is the sample's checker texture at that point (the colours scripts/make_sample.py
// paints, computed here from the texture coordinates), shaded; with the look off, the part colours.
TEST(RenderGl, TheAssetsTextureIsShownWhereItsCoordinatesSay) {
  context();
  const std::string dir = SEMCAGE_SAMPLE_DIR;
  Scene s(io::ProjectPaths{dir + "/critter.glb", dir + "/critter_cage.off", dir + "/critter.triant", ""});
  const std::optional<AssetLook> look = io::asset_look(s.project.mesh_source);
  ASSERT_TRUE(look && look->has_look());
  ASSERT_EQ(look->textures.size(), 1u);
  SessionRenderer r(*s.session);
  r.set_asset_look(*look);
  ASSERT_TRUE(r.has_asset_look());
  r.options.show_cage = false;
  r.options.show_control_points = false;
  r.options.asset_look = true;
  const Image textured = s.render(r);
  r.options.asset_look = false;
  const Image parts = s.render(r);
  const Mesh& m = s.project.mesh;
  int checked = 0, matched = 0, differs = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); f += 7) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d centre = (a + b + c) / 3, n = (b - a).cross(c - a).normalized();
    if (std::abs(n.dot((s.camera.eye() - centre).normalized())) < 0.6) continue;
    if (!s.visible(centre, 1e-6 * s.camera.distance)) continue;
    const Eigen::Vector2f uv =
        (look->uv.row(m.F(f, 0)) + look->uv.row(m.F(f, 1)) + look->uv.row(m.F(f, 2))).transpose() / 3.0f;
    const double x = uv.x() * 128, y = uv.y() * 128;
    // Away from the checker's edges (within 2 texels the pixel may show either square).
    if (std::abs(x / 16 - std::round(x / 16)) * 16 < 2 || std::abs(y / 16 - std::round(y / 16)) * 16 < 2) continue;
    const int tx = static_cast<int>(x), ty = static_cast<int>(y);
    const double shade = 1.0 - 0.35 * ty / 127.0;
    const bool light = ((tx / 16) + (ty / 16)) % 2 == 0;
    const Rgb expected{static_cast<std::uint8_t>((light ? 236 : 176) * shade),
                       static_cast<std::uint8_t>((light ? 190 : 96) * shade),
                       static_cast<std::uint8_t>((light ? 120 : 64) * shade)};
    ++checked;
    matched += shaded_from(px(textured, s.pixel(centre)), expected);
    differs += px(textured, s.pixel(centre)) != px(parts, s.pixel(centre));
  }
  EXPECT_GT(checked, 40);
  EXPECT_GE(matched, 0.9 * checked) << matched << " of " << checked;
  EXPECT_GE(differs, 0.9 * checked) << "the part colours are another look";
}

TEST(RenderGl, SelectedControlPointsAreRedAndHiddenOnesYellow) {
  SEMCAGE_REQUIRE_SEED();
  context();
  Scene s("hand");
  s.session->apply(parse_command("select part \"Index finger\""));
  SessionRenderer r(*s.session);
  r.options.show_cage = false;
  const double radius = r.options.point_radius;
  const MatrixX3d& C = s.session->cage_positions();
  int red = 0, yellow = 0, visible = 0, hidden = 0;
  // Views all around the hand, so that some selected points are seen and some are hidden.
  for (double yaw = 0.0; yaw < 6.2; yaw += 0.7) {
    s.camera.yaw = yaw;
    const Image img = s.render(r);
    for (const int j : s.session->selection()) {
      const Eigen::Vector3d c = C.row(j).transpose();
      // Skip points whose centre pixel another control point may cover.
      bool covered = false;
      for (Eigen::Index k = 0; k < C.rows(); ++k)
        if (k != j && (s.pixel(C.row(k).transpose()) - s.pixel(c)).norm() < 16) covered = true;
      if (covered) continue;
      const Eigen::Vector2d at = s.pixel(c);
      if (at.x() < 1 || at.y() < 1 || at.x() > kW - 2 || at.y() > kH - 2) continue;
      const Eigen::Vector3i p = px(img, at);
      const Eigen::Vector3d towards = (s.camera.eye() - c).normalized();
      if (s.visible(c + radius * towards, 1e-9)) {
        ++visible;
        red += p.x() > 150 && p.y() < 90 && p.z() < 90;
      } else if (!s.visible(c - radius * towards, 1e-9)) {  // wholly behind the surface
        ++hidden;
        yellow += p.x() > 200 && p.y() > 170 && p.z() < 90;
      }
    }
  }
  EXPECT_GT(visible, 5);
  EXPECT_EQ(red, visible);
  EXPECT_GT(hidden, 2);
  EXPECT_EQ(yellow, hidden);
}

TEST(RenderGl, HideCageRemovesEveryCageLine) {
  SEMCAGE_REQUIRE_SEED();
  context();
  Scene s("hand");
  SessionRenderer r(*s.session);
  r.options.show_control_points = false;
  const Image with_cage = s.render(r);
  s.session->apply(parse_command("hide cage"));
  r.options.show_cage = s.session->view().cage_visible;
  const Image hidden = s.render(r);
  Scene bare("hand");
  SessionRenderer r2(*bare.session);
  r2.options.show_cage = false;
  r2.options.show_control_points = false;
  const Image reference = bare.render(r2);
  EXPECT_EQ(hidden.rgb, reference.rgb);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < hidden.rgb.size(); ++i) differ += hidden.rgb[i] != with_cage.rgb[i];
  EXPECT_GT(differ, 3000u);  // the cage was there before
}

TEST(RenderGl, HeatMapShowsNegativeWeightsBlue) {
  SEMCAGE_REQUIRE_SEED();
  context();
  Scene s("hand");
  // The cage vertex with the most negative weight, and the vertex where it is reached.
  Eigen::Index i = 0, j = 0;
  s.project.weights.W.as_double().minCoeff(&i, &j);
  SessionRenderer r(*s.session);
  r.options.show_cage = false;
  r.options.show_control_points = false;
  r.set_heat_map(*s.session, static_cast<int>(j));
  const Image img = s.render(r);
  // Some pixel is clearly blue (negative) and some clearly red (positive).
  bool blue = false, red = false;
  for (int k = 0; k < kW * kH; ++k) {
    const std::uint8_t* c = img.rgb.data() + 3 * k;
    blue = blue || (c[2] > 120 && c[0] < c[2] - 40);
    red = red || (c[0] > 120 && c[2] < c[0] - 60);
  }
  EXPECT_TRUE(blue);
  EXPECT_TRUE(red);
}

TEST(RenderGl, CapsulesCoverTheirShapeAndHideWhatIsBehind) {
  context();
  // No model: one capsule along x (a bone) and one sphere (a joint) behind its middle.
  Renderer r;
  r.set_topology(MatrixX3i(0, 3), MatrixX3i(0, 3));
  r.update_mesh(MatrixX3d(0, 3));
  const Rgb bone{255, 165, 90}, joint{110, 160, 255};
  std::vector<view::Capsule> capsules{{{-0.5f, 0, 0}, {0.5f, 0, 0}, 0.1f, bone}, {{0, 0, -1}, {0, 0, -1}, 0.3f, joint}};
  r.update_capsules(capsules);
  view::OrbitCamera camera;  // on the +z axis looking at the origin
  camera.distance = 3.0;
  const Eigen::Matrix4d V = camera.view(), P = camera.projection(double(kW) / kH);
  auto pixel = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector4d c = P * V * p.homogeneous();
    return Eigen::Vector2d((c.x() / c.w() + 1) * 0.5 * kW, (1 - c.y() / c.w()) * 0.5 * kH);
  };
  OffscreenTarget target(kW, kH);
  DrawOptions o;
  r.draw(target.target(), to_float(V), to_float(P), o);
  const Image img = target.read();
  const Eigen::Vector3i background(o.background[0], o.background[1], o.background[2]);
  // The bone: its middle (in front of the sphere, which it hides), along its body, into its
  // rounded end cap, not above its radius nor beyond its cap.
  EXPECT_TRUE(shaded_from(px(img, pixel({0, 0, 0.1})), bone));
  EXPECT_TRUE(shaded_from(px(img, pixel({0.3, 0.06, 0.1})), bone));
  EXPECT_TRUE(shaded_from(px(img, pixel({0.56, 0, 0.1})), bone));
  EXPECT_TRUE(shaded_from(px(img, pixel({-0.56, 0, 0.1})), bone));
  EXPECT_EQ(px(img, pixel({0.75, 0, 0})), background);
  EXPECT_EQ(px(img, pixel({0.3, 0.2, 0.1})), background);
  // The sphere behind shows above and below the bone, inside its radius only.
  EXPECT_TRUE(shaded_from(px(img, pixel({0, 0.2, -1})), joint));
  EXPECT_TRUE(shaded_from(px(img, pixel({0, -0.2, -1})), joint));
  EXPECT_EQ(px(img, pixel({0, 0.36, -1})), background);
  // Hidden hands draw nothing.
  o.show_hands = false;
  r.draw(target.target(), to_float(V), to_float(P), o);
  const Image none = target.read();
  EXPECT_EQ(px(none, pixel({0, 0, 0.1})), background);
}

}  // namespace semcage::render
