// Writing an edited OFF as the file it was read from: Wuson.off (assimp-testmodels) unedited byte
// for byte, and a CNOFF made here (positions, normals, colours per vertex, a colour per face).

#include <Eigen/Geometry>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage::io {
namespace {

std::string kept(const Mesh& mesh, const std::string& source) {
  std::ostringstream out;
  write_off_keeping(out, mesh, source);
  return out.str();
}

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

TEST(OffKeeping, AnUneditedOffComesBackByteForByte) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const std::string path = test::kAssimpModels + "/OFF/Wuson.off";
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  MeshSource source;
  const Mesh mesh = read_mesh(path, nullptr, &source);
  EXPECT_EQ(kept(mesh, source.text), bytes);
}

// "CNOFF": each vertex line is x y z nx ny nz r g b a; after a similarity the positions are the
// edit's, the normals rotated with it, the colours and the face lines as written.
TEST(OffKeeping, ColoursStayAndNormalsFollowTheEdit) {
  const Mesh ico = test::icosahedron(1.0);
  std::string text =
      "CNOFF\n# made by the test\n" + std::to_string(ico.V.rows()) + " " + std::to_string(ico.F.rows()) + " 0\n";
  for (Eigen::Index i = 0; i < ico.V.rows(); ++i) {
    const Eigen::Vector3d n = ico.V.row(i).normalized();
    std::ostringstream line;
    line.precision(17);
    line << ico.V(i, 0) << " " << ico.V(i, 1) << " " << ico.V(i, 2) << " " << n[0] << " " << n[1] << " " << n[2]
         << " 0." << i << " 0.5 0.25 1\n";
    text += line.str();
  }
  for (Eigen::Index f = 0; f < ico.F.rows(); ++f)
    text += "3 " + std::to_string(ico.F(f, 0)) + " " + std::to_string(ico.F(f, 1)) + " " + std::to_string(ico.F(f, 2)) +
            " 200 " + std::to_string(f) + " 30\n";
  std::istringstream in(text);
  const Mesh rest = read_off(in, "ico.off");
  EXPECT_EQ(kept(rest, text), text) << "unedited";
  const Eigen::Affine3d T = test::similarity(1.3);
  const Mesh edited = test::transformed(rest, T);
  std::istringstream a(text), b(kept(edited, text));
  std::string la, lb;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(std::getline(a, la) && std::getline(b, lb));
    EXPECT_EQ(la, lb) << "the header";
  }
  const Eigen::Matrix3d R = T.linear() / 1.3;
  for (Eigen::Index i = 0; i < rest.V.rows(); ++i) {
    ASSERT_TRUE(std::getline(a, la) && std::getline(b, lb));
    const auto ta = tokens(la), tb = tokens(lb);
    ASSERT_EQ(tb.size(), 10u);
    for (std::size_t k = 6; k < 10; ++k) EXPECT_EQ(ta[k], tb[k]) << "colour of vertex " << i;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::stod(tb[static_cast<std::size_t>(k)]), edited.V(i, k), 1e-12);
    const Eigen::Vector3d before(std::stod(ta[3]), std::stod(ta[4]), std::stod(ta[5]));
    const Eigen::Vector3d after(std::stod(tb[3]), std::stod(tb[4]), std::stod(tb[5]));
    EXPECT_LT((after - R * before).norm(), 1e-9) << "normal of vertex " << i;
  }
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    EXPECT_EQ(la, lb) << "face lines";
  }
}

}  // namespace
}  // namespace semcage::io
