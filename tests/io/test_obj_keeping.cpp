// An OBJ asset made by others (Debian's assimp-testmodels) goes through load, edit and save with
// everything but its positions and normals as it was: texture coordinates, materials, groups,
// smoothing groups, vertex colours, polygons and their order.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/text_reader.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace semcage;

namespace {

const std::string kModels = test::kAssimpModels + "/OBJ";

struct Obj {
  std::vector<Eigen::Vector3d> v, vn;
  std::vector<std::string> other;  ///< every line that is neither v nor vn, in order
};

// An independent reading of the lines (not the library's): keyword, then numbers.
Obj parse(const std::string& text) {
  Obj o;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "v" || key == "vn") {
      Eigen::Vector3d x;
      words >> x[0] >> x[1] >> x[2];
      (key == "v" ? o.v : o.vn).push_back(x);
    } else {
      o.other.push_back(line);
    }
  }
  return o;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string written(const Mesh& deformed, const io::MeshSource& source) {
  std::ostringstream out;
  io::write_obj_keeping(out, deformed, source.text);
  return out.str();
}

}  // namespace

// Loaded and saved without an edit, every OBJ of the package that semcage reads comes back byte
// for byte (those whose lines all end in a newline).
TEST(ObjKeeping, AnUneditedAssetIsWrittenBackByteForByte) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(kModels)) {
    if (entry.path().extension() != ".obj") continue;
    io::MeshSource source;
    Mesh mesh;
    try {
      mesh = io::read_mesh(entry.path().string(), nullptr, &source);
    } catch (const InputError&) {
      continue;  // refused (point clouds, UTF-16): nothing to write back
    }
    const std::string& text = source.text;
    if (text.empty() || text.back() != '\n' || text.find('\r') != std::string::npos) continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_EQ(written(mesh, source), text);
    ++compared;
  }
  EXPECT_GE(compared, 10) << "the package's OBJ files were not found or not read";
}

// A rigid motion of the spider (747 normals, 302 texture coordinates, materials, groups):
// positions are the moved ones exactly, normals rotate with it, every other line is unchanged.
TEST(ObjKeeping, ARigidMotionMovesPositionsAndRotatesNormalsKeepingTheRest) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  io::MeshSource source;
  const Mesh rest = io::read_mesh(kModels + "/spider.obj", nullptr, &source);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(5, -2, 0.5);
  Mesh moved = rest;
  for (Eigen::Index i = 0; i < moved.V.rows(); ++i) moved.V.row(i) = (R * rest.V.row(i).transpose() + t).transpose();

  const Obj before = parse(source.text), after = parse(written(moved, source));
  EXPECT_EQ(after.other, before.other) << "vt, mtllib, usemtl, g, s, f lines and comments";
  ASSERT_EQ(after.v.size(), static_cast<std::size_t>(rest.V.rows()));
  for (std::size_t i = 0; i < after.v.size(); ++i)
    ASSERT_EQ(after.v[i], moved.V.row(static_cast<Eigen::Index>(i)).transpose()) << "vertex " << i;
  ASSERT_EQ(after.vn.size(), before.vn.size());
  ASSERT_EQ(after.vn.size(), 747u);
  for (std::size_t k = 0; k < after.vn.size(); ++k)
    EXPECT_LT((after.vn[k] - R * before.vn[k].normalized()).norm(), 1e-9) << "normal " << k;

  // Read back by the library: the same triangles, the moved positions.
  std::istringstream again(written(moved, source));
  const Mesh back = io::read_obj(again, "back.obj");
  EXPECT_EQ(back.F, rest.F);
  EXPECT_EQ(back.V, moved.V);
}

// A stretch tilts normals: a flat-shaded box's face normals become the stretched faces' normals.
TEST(ObjKeeping, AStretchTiltsFaceNormalsToTheStretchedFaces) {
  const std::string text =
      "# a wedge: two faces with their own normals\n"
      "mtllib wedge.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
      "vn 0 0 -1\nvn 0.5773502691896258 0.5773502691896258 0.5773502691896258\n"
      "usemtl a\ns off\nf 1/1/1 3/3/1 2/2/1\nf 2/1/2 3/2/2 4/3/2\n";
  io::MeshSource source;
  source.text = text;
  std::istringstream in(text);
  const Mesh rest = io::read_obj(in, "wedge.obj");
  Mesh stretched = rest;
  stretched.V.col(0) *= 3.0;  // x three times longer
  const Obj after = parse(written(stretched, source));
  ASSERT_EQ(after.vn.size(), 2u);
  auto face_normal = [&](int f) {
    const Eigen::Vector3d a = stretched.V.row(stretched.F(f, 0)), b = stretched.V.row(stretched.F(f, 1)),
                          c = stretched.V.row(stretched.F(f, 2));
    return Eigen::Vector3d((b - a).cross(c - a).normalized());
  };
  EXPECT_LT((after.vn[0] - face_normal(0)).norm(), 1e-12);
  EXPECT_LT((after.vn[1] - face_normal(1)).norm(), 1e-12) << after.vn[1].transpose();
  EXPECT_EQ(after.other, parse(text).other);
}

// Vertex colours after the coordinates stay; CRLF line ends stay CRLF.
TEST(ObjKeeping, VertexColoursAndLineEndsAreKept) {
  const std::string text = "v 0 0 0 1 0 0\r\nv 1 0 0 0 1 0\r\nv 0 1 0 0 0 1 # blue\r\nf 1 2 3\r\n";
  io::MeshSource source;
  source.text = text;
  std::istringstream in(text);
  Mesh m = io::read_obj(in, "c.obj");
  m.V.col(2).array() += 0.5;
  EXPECT_EQ(written(m, source), "v 0 0 0.5 1 0 0\r\nv 1 0 0.5 0 1 0\r\nv 0 1 0.5 0 0 1 # blue\r\nf 1 2 3\r\n");
}

// Through the files: write_mesh with the source keeps the asset; with another format, the plain
// writer is used.
TEST(ObjKeeping, WriteMeshKeepsTheAssetForAnObjAndWritesPlainOtherwise) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  io::MeshSource source;
  Mesh m = io::read_mesh(kModels + "/spider.obj", nullptr, &source);
  m.V.array() += 1.0;
  const fs::path dir = fs::temp_directory_path() / ("semcage-obj-keeping-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  io::write_mesh((dir / "out.obj").string(), m, source);
  const std::string out = slurp((dir / "out.obj").string());
  EXPECT_NE(out.find("mtllib spider.mtl"), std::string::npos);
  EXPECT_EQ(parse(out).other, parse(source.text).other);
  io::write_mesh((dir / "out.ply").string(), m, source);
  EXPECT_EQ(io::read_mesh((dir / "out.ply").string()).V, m.V);
  fs::remove_all(dir);
}
