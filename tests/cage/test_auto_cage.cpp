// Automatic cages (src/cage/auto_cage.h) over a family of meshes and target sizes: every cage is
// closed, manifold, outward, free of degenerate faces, has about the asked number of vertices and
// encloses every mesh vertex by generalized winding number. Bad input gets an InputError.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <string>
#include <unistd.h>

#include "semcage/cage/auto_cage.h"
#include "semcage/core/cage_check.h"
#include "semcage/core/error.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage {
namespace {

/// The vertices some face references (the ones a cage must enclose), #P by 3.
MatrixX3d referenced_vertices(const Mesh& m) {
  std::vector<char> used(static_cast<std::size_t>(m.num_vertices()), 0);
  for (Eigen::Index f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) used[static_cast<std::size_t>(m.F(f, c))] = 1;
  MatrixX3d P(std::count(used.begin(), used.end(), 1), 3);
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < m.num_vertices(); ++i)
    if (used[static_cast<std::size_t>(i)]) P.row(r++) = m.V.row(i);
  return P;
}

/// Makes a cage of `target` vertices and checks everything the header promises; prints the figures.
void check_auto_cage(const std::string& name, const Mesh& mesh, int target) {
  SCOPED_TRACE(name + " at " + std::to_string(target) + " vertices");
  AutoCageOptions opt;
  opt.target_vertices = target;
  AutoCageResult r;
  ASSERT_NO_THROW(r = make_cage(mesh, opt));
  const CageReport report = check_cage(r.cage);
  EXPECT_TRUE(report.closed());
  EXPECT_TRUE(report.manifold());
  EXPECT_TRUE(report.oriented());
  EXPECT_TRUE(report.ok()) << (report.problems().empty() ? "" : report.problems().front());
  EXPECT_GT(report.signed_volume, 0.0);
  EXPECT_EQ(r.vertices, r.cage.num_vertices());
  EXPECT_LE(r.vertices, static_cast<int>(std::floor(1.1 * target)));
  EXPECT_GE(r.vertices, 4);
  // Enclosure, checked independently of make_cage's own check.
  const EnclosureReport enc = check_enclosure(referenced_vertices(mesh), r.cage);
  EXPECT_TRUE(enc.outside.empty()) << enc.outside.size() << " mesh vertices outside";
  EXPECT_GT(enc.winding.minCoeff(), 0.5);
  EXPECT_NEAR(enc.winding.minCoeff(), r.min_winding, 1e-9);
  EXPECT_EQ(r.vertices_outside, 0);
  EXPECT_GT(r.max_distance_to_mesh, 0.0);
  EXPECT_LE(r.mean_distance, r.max_distance_to_mesh);
  std::cout << std::fixed << std::setprecision(4) << "[ figures  ] " << name << " target " << target << ": "
            << r.vertices << " vertices, min winding " << r.min_winding << ", max/diag " << r.max_distance_relative()
            << ", mean/diag " << r.mean_distance_relative() << ", " << std::setprecision(2) << r.seconds << " s, "
            << r.attempts << " wrap(s)\n";
  for (const auto& n : r.notes) std::cout << "[ note     ] " << n << "\n";
}

TEST(AutoCage, BundledCritter) {
  const std::string path = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const Mesh mesh = io::read_mesh(path);
  for (int target : {40, 150}) check_auto_cage("critter", mesh, target);
}

TEST(AutoCage, BoxAndConcaveStar) {
  check_auto_cage("box", test::box(), 30);
  check_auto_cage("star bipyramid", test::star_bipyramid(), 30);
}

class SeedModel : public ::testing::TestWithParam<std::string> {};

TEST_P(SeedModel, Encloses) {
  SEMCAGE_REQUIRE_SEED();
  const Mesh mesh = io::read_mesh(test::seed_path(GetParam() + ".obj"));
  for (int target : {60, 300}) check_auto_cage(GetParam(), mesh, target);
}

INSTANTIATE_TEST_SUITE_P(AutoCage, SeedModel, ::testing::Values("hand", "bob", "teapot"));

/// The libcgal-demo meshes, unpacked once into a temporary directory.
class CgalDemoMeshes : public ::testing::Test {
protected:
  // The meshes, unpacked once per process into a temporary folder removed at exit (by the
  // holder's destructor: an atexit handler would run after the static it needs is destroyed).
  struct Unpacked {
    std::string root, meshes;
    Unpacked() {
      if (!std::filesystem::exists(SEMCAGE_CGAL_DATA_ARCHIVE)) return;
      root = (std::filesystem::temp_directory_path() / ("semcage_cage_tests_" + std::to_string(getpid()))).string();
      std::filesystem::create_directories(root);
      const std::string cmd = "tar xzf " SEMCAGE_CGAL_DATA_ARCHIVE " -C '" + root +
                              "' data/meshes/elephant.off data/meshes/elephant-with-holes.off "
                              "data/meshes/knot1.off data/meshes/hand.off data/meshes/anchor.off";
      if (std::system(cmd.c_str()) == 0) meshes = root + "/data/meshes";
    }
    ~Unpacked() {
      std::error_code ec;
      if (!root.empty()) std::filesystem::remove_all(root, ec);
    }
  };
  static const std::string& dir() {
    static const Unpacked unpacked;
    return unpacked.meshes;
  }
  static Mesh load(const std::string& file) { return io::read_mesh(dir() + "/" + file); }
  void SetUp() override {
    if (dir().empty())
      GTEST_SKIP() << "CGAL's sample meshes not found (" SEMCAGE_CGAL_DATA_ARCHIVE
                      " from Debian's libcgal-demo) or not unpacked";
  }
};

TEST_F(CgalDemoMeshes, Elephant) {
  const Mesh mesh = load("elephant.off");
  for (int target : {50, 200, 800}) check_auto_cage("elephant", mesh, target);
}

TEST_F(CgalDemoMeshes, ElephantWithHoles) {
  const Mesh mesh = load("elephant-with-holes.off");
  AutoCageOptions opt;
  opt.target_vertices = 100;
  const AutoCageResult r = make_cage(mesh, opt);
  bool noted = false;
  for (const auto& n : r.notes) noted = noted || n.find("open") != std::string::npos;
  EXPECT_TRUE(noted) << "the notes should say the mesh is open";
  check_auto_cage("elephant-with-holes", mesh, 100);
}

TEST_F(CgalDemoMeshes, Knot) {  // genus 1: the cage keeps the hole
  const Mesh mesh = load("knot1.off");
  for (int target : {100, 400}) check_auto_cage("knot1", mesh, target);
}

TEST_F(CgalDemoMeshes, HandAndAnchor) {
  check_auto_cage("cgal hand", load("hand.off"), 50);
  check_auto_cage("anchor", load("anchor.off"), 200);
}

TEST(AutoCage, MeshWithoutFacesIsInputError) {
  Mesh points;
  points.V = test::box().V;
  points.F.resize(0, 3);
  try {
    make_cage(points);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no faces"), std::string::npos) << e.what();
  }
}

TEST(AutoCage, TargetBelowFourIsInputError) {
  AutoCageOptions opt;
  opt.target_vertices = 3;
  try {
    make_cage(test::box(), opt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 4"), std::string::npos) << e.what();
  }
}

TEST(AutoCage, UnreachableTargetIsInputError) {
  // A torus cannot be enclosed by 4 vertices (a tetrahedron has no hole), nor can the guards
  // coarsen a genus-1 wrap that far: the message says how far it got.
  AutoCageOptions opt;
  opt.target_vertices = 4;
  opt.max_attempts = 1;
  Mesh torus;
  const int n = 24, m = 12;
  torus.V.resize(n * m, 3);
  torus.F.resize(2 * n * m, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * 3.14159265358979 * i / n, v = 2 * 3.14159265358979 * j / m;
      torus.V.row(i * m + j) << (1 + 0.3 * std::cos(v)) * std::cos(u), (1 + 0.3 * std::cos(v)) * std::sin(u),
          0.3 * std::sin(v);
      const int a = i * m + j, b = ((i + 1) % n) * m + j, c = ((i + 1) % n) * m + (j + 1) % m, d = i * m + (j + 1) % m;
      torus.F.row(2 * a) << a, b, c;
      torus.F.row(2 * a + 1) << a, c, d;
    }
  try {
    make_cage(torus, opt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot enclose"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at least"), std::string::npos) << e.what();
  }
}

TEST(AutoCage, BadIndexIsInputError) {
  Mesh m = test::box();
  m.F(3, 1) = 99;
  EXPECT_THROW(make_cage(m), InputError);
}

}  // namespace
}  // namespace semcage

namespace semcage {

// A cage whose surface passes through itself folds the coordinates; the check finds the faces.
TEST(CageSelfIntersections, AVertexPushedThroughTheOppositeFaceIsFound) {
  const Mesh box = test::box();
  EXPECT_TRUE(self_intersections(box).empty());
  Mesh folded = box;
  // The corner of largest x + y + z pushed far through the box and out of the far side.
  Eigen::Index corner = 0;
  for (Eigen::Index i = 0; i < box.num_vertices(); ++i)
    if (box.V.row(i).sum() > box.V.row(corner).sum()) corner = i;
  folded.V.row(corner) = -3.0 * box.V.row(corner);
  const auto pairs = self_intersections(folded);
  ASSERT_FALSE(pairs.empty());
  for (const auto& [a, b] : pairs) {
    EXPECT_LT(a, b);
    EXPECT_LT(b, folded.num_faces());
  }
  // What the generator makes never crosses itself.
  const std::string d = SEMCAGE_SAMPLE_DIR;
  EXPECT_TRUE(self_intersections(make_cage(io::read_mesh(d + "/critter.off"), {.target_vertices = 40}).cage).empty());
  EXPECT_TRUE(self_intersections(io::read_mesh(d + "/critter_cage.off")).empty());
}

}  // namespace semcage
