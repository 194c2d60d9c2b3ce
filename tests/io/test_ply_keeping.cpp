// Writing an edited PLY as the asset it was read from, checked on files others made
// (assimp-testmodels' cube_uv.ply: ascii positions, normals, texture coordinates) and a binary
// file made here. Expectations come from each file's own layout, read here independently of
// semcage's reader.

#include <Eigen/Geometry>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage::io {
namespace {

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string kept(const Mesh& mesh, const std::string& source) {
  std::ostringstream out(std::ios::binary);
  write_ply_keeping(out, mesh, source);
  return out.str();
}

Eigen::Affine3d similarity() { return test::similarity(1.3); }
Mesh moved(const Mesh& m, const Eigen::Affine3d& T) { return test::transformed(m, T); }

TEST(PlyKeeping, AnUneditedPlyComesBackByteForByte) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  for (const char* name : {"cube_uv.ply", "cube_binary.ply", "cube.ply", "float-color.ply"}) {
    const std::string path = test::kAssimpModels + "/PLY/" + name;
    MeshSource source;
    const Mesh mesh = read_mesh(path, nullptr, &source);
    EXPECT_EQ(kept(mesh, source.text), bytes_of(path)) << name;
  }
}

// A binary PLY made here, of a known layout: vertex records of x y z nx ny nz (float), red green
// blue (uchar) and an id (int), 31 bytes; faces as a uchar count, int indices and a uchar label.
// (The package's binary pond.0.ply is cut short and is refused.) In both byte orders, after a
// similarity, positions and normals are the edit's and every other byte is the file's.
std::string binary_ply(const Mesh& m, bool big_endian) {
  std::string s = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\ncomment made by the test\nelement vertex " + std::to_string(m.V.rows()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                  "property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty int id\n"
                  "element face " +
                  std::to_string(m.F.rows()) +
                  "\nproperty list uchar int vertex_indices\nproperty uchar label\nend_header\n";
  const auto put = [&](auto v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    if (big_endian) std::reverse(b, b + sizeof v);
    s.append(b, sizeof v);
  };
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector3d n = m.V.row(i).normalized();
    for (int k = 0; k < 3; ++k) put(static_cast<float>(m.V(i, k)));
    for (int k = 0; k < 3; ++k) put(static_cast<float>(n[k]));
    for (int k = 0; k < 3; ++k) put(static_cast<std::uint8_t>(40 * i + 70 * k));
    put(static_cast<std::int32_t>(1000 + i));
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    put(static_cast<std::uint8_t>(3));
    for (int k = 0; k < 3; ++k) put(static_cast<std::int32_t>(m.F(f, k)));
    put(static_cast<std::uint8_t>(f % 5));
  }
  return s;
}

TEST(PlyKeeping, ABinaryPlyKeepsEveryOtherPropertyAndItsNormalsFollow) {
  const Eigen::Affine3d T = similarity();
  const Eigen::Matrix3d R = T.linear() / 1.3;
  for (const bool big : {false, true}) {
    const std::string original = binary_ply(test::icosahedron(1.0), big);
    std::istringstream in(original, std::ios::binary);
    const Mesh rest = read_ply(in, "ico.ply");
    EXPECT_EQ(kept(rest, original), original) << "unedited: byte for byte";
    const Mesh edited = moved(rest, T);
    const std::string out = kept(edited, original);
    ASSERT_EQ(out.size(), original.size());
    const std::size_t data = original.find("end_header\n") + 11, record = 31;
    ASSERT_EQ(out.substr(0, data), original.substr(0, data)) << "the header";
    const auto get = [&](const std::string& s, std::size_t at) {
      char b[4];
      std::memcpy(b, s.data() + at, 4);
      if (big) std::reverse(b, b + 4);
      float v;
      std::memcpy(&v, b, 4);
      return static_cast<double>(v);
    };
    for (Eigen::Index i = 0; i < rest.V.rows(); ++i) {
      const std::size_t r = data + static_cast<std::size_t>(i) * record;
      EXPECT_EQ(out.substr(r + 24, 7), original.substr(r + 24, 7)) << "colour and id of vertex " << i;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(get(out, r + 4 * k), edited.V(i, k), 1e-5);
      const Eigen::Vector3d before(get(original, r + 12), get(original, r + 16), get(original, r + 20));
      const Eigen::Vector3d after(get(out, r + 12), get(out, r + 16), get(out, r + 20));
      EXPECT_LT((after - R * before).norm(), 1e-5) << "normal of vertex " << i << (big ? " (big endian)" : "");
    }
    const std::size_t faces = data + static_cast<std::size_t>(rest.V.rows()) * record;
    EXPECT_EQ(out.substr(faces), original.substr(faces)) << "the faces and their labels";
  }
}

// Ascii: vertex lines are "x y z nx ny nz s t"; texture coordinates stay as written, and the face
// lines too.
TEST(PlyKeeping, AnAsciiPlyKeepsItsTextureCoordinatesAsWritten) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const std::string path = test::kAssimpModels + "/PLY/cube_uv.ply";
  MeshSource source;
  const Mesh rest = read_mesh(path, nullptr, &source);
  const Mesh edited = moved(rest, similarity());
  const std::string out = kept(edited, source.text);
  std::istringstream a(bytes_of(path)), b(out);
  std::string la, lb;
  while (std::getline(a, la) && la.rfind("end_header", 0) != 0) {
    ASSERT_TRUE(std::getline(b, lb));
    EXPECT_EQ(la, lb);
  }
  ASSERT_TRUE(std::getline(b, lb));
  const auto tokens = [](const std::string& line) {
    std::istringstream in(line);
    return std::vector<std::string>{std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
  };
  for (Eigen::Index i = 0; i < rest.V.rows(); ++i) {
    ASSERT_TRUE(std::getline(a, la) && std::getline(b, lb));
    const auto ta = tokens(la), tb = tokens(lb);
    ASSERT_EQ(ta.size(), 8u);
    ASSERT_EQ(tb.size(), 8u);
    EXPECT_EQ(ta[6], tb[6]);
    EXPECT_EQ(ta[7], tb[7]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::stod(tb[static_cast<std::size_t>(k)]), edited.V(i, k), 1e-5);
  }
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    EXPECT_EQ(la, lb) << "face lines";
  }
  std::istringstream again(out, std::ios::binary);
  EXPECT_LT((read_ply(again, "again.ply").V - edited.V).cwiseAbs().maxCoeff(), 1e-5);
}

}  // namespace
}  // namespace semcage::io
