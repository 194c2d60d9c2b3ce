#include "semcage/io/mesh_io.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "semcage/core/error.h"
#include "test_support.h"

namespace semcage {
namespace {

using io::MeshReadInfo;

Mesh obj(const std::string& text, MeshReadInfo* info = nullptr) {
  std::istringstream in(text, std::ios::binary);
  return io::read_obj(in, "x.obj", info);
}
Mesh off(const std::string& text, MeshReadInfo* info = nullptr) {
  std::istringstream in(text, std::ios::binary);
  return io::read_off(in, "x.off", info);
}
Mesh ply(const std::string& bytes, MeshReadInfo* info = nullptr) {
  std::istringstream in(bytes, std::ios::binary);
  return io::read_ply(in, "x.ply", info);
}

// Runs `f`, which must throw InputError, and checks the message holds every `parts` substring.
void expect_input_error(const std::function<void()>& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

MatrixX3i faces(std::initializer_list<std::array<int, 3>> rows) {
  MatrixX3i F(static_cast<Eigen::Index>(rows.size()), 3);
  Eigen::Index r = 0;
  for (const auto& t : rows) F.row(r++) << t[0], t[1], t[2];
  return F;
}

// A box plus vertices whose coordinates need all 17 digits (and extremes) to survive a trip.
Mesh awkward_mesh() {
  Mesh m = test::box(-1.0, 1.0);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1000.0, 1000.0);
  const Eigen::Index n0 = m.V.rows();
  MatrixX3d V(n0 + 20, 3);
  V.topRows(n0) = m.V;
  for (Eigen::Index i = n0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) V(i, k) = u(rng) / 3.0;
  V.row(n0) << 1e-300, -1.7976931348623157e308, 0.1;
  V.row(n0 + 1) << -0.0, 4.9406564584124654e-300, 1.0 / 3.0;
  m.V = V;
  MatrixX3i F(m.F.rows() + 6, 3);
  F.topRows(m.F.rows()) = m.F;
  const int b = static_cast<int>(n0);
  for (int i = 0; i < 6; ++i) F.row(m.F.rows() + i) << b + i, b + 19 - i, b + 10;
  m.F = F;
  return m;
}

void expect_same(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  for (Eigen::Index i = 0; i < a.V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(std::memcmp(&a.V(i, k), &b.V(i, k), sizeof(double)), 0)
          << "vertex " << i << " axis " << k << ": " << a.V(i, k) << " vs " << b.V(i, k);
  EXPECT_EQ(a.F, b.F);
}

// Byte builders for handwritten binary PLY files.
template <typename T>
void put(std::string& s, T v, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir =
      std::filesystem::temp_directory_path() / ("semcage_mesh_io_" + std::to_string(::getpid()) + "_" + info->name());
  std::filesystem::create_directories(dir);
  return dir;
}

// ------------------------------------------------------------------------------------------------
// OBJ

TEST(MeshIoObj, CornerVariantsGiveTheSameFace) {
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  for (const std::string f : {"f 1 2 3\n", "f 1/1 2/1 3/1\n", "f 1//1 2//1 3//1\n", "f 1/1/1 2/1/1 3/1/1\n"}) {
    const Mesh m = obj(verts + f);
    EXPECT_EQ(m.V.rows(), 3) << f;
    EXPECT_EQ(m.F, faces({{0, 1, 2}})) << f;
  }
}

TEST(MeshIoObj, PositionsExactAndOrderKept) {
  const Mesh m = obj("v 1.5 -2 3e2\nv 0.1 0.2 0.3\nv +4 5 6\nf 3 1 2\nf 2 3 1\n");
  ASSERT_EQ(m.V.rows(), 3);
  EXPECT_EQ(m.V(0, 0), 1.5);
  EXPECT_EQ(m.V(0, 1), -2.0);
  EXPECT_EQ(m.V(0, 2), 300.0);
  EXPECT_EQ(m.V(1, 0), 0.1);
  EXPECT_EQ(m.V(2, 0), 4.0);
  EXPECT_EQ(m.F, faces({{2, 0, 1}, {1, 2, 0}}));
}

TEST(MeshIoObj, NegativeIndicesAreRelativeToVerticesSoFar) {
  // The second face's -1 means vertex 4 (the last one defined at that line), not the file's last.
  const Mesh m = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -3 -2 -1\nv 2 2 2\nf 1 -4/1 -1//2\n");
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {1, 2, 3}, {0, 1, 4}}));
}

TEST(MeshIoObj, PositiveIndicesMayReferToLaterVertices) {
  const Mesh m = obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(m.V.rows(), 3);
  EXPECT_EQ(m.F, faces({{0, 1, 2}}));
}

TEST(MeshIoObj, PolygonsAreFanTriangulatedInPlace) {
  MeshReadInfo info;
  info.polygons_triangulated = 99;  // the reader resets it
  const Mesh m =
      obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
          "f 1 2 3\nf 1 2 3 4\nf 5 1 2 3 4\nf 2 3 4\n",
          &info);
  // clang-format off
  EXPECT_EQ(m.F, faces({{0, 1, 2},                        // triangle
                        {0, 1, 2}, {0, 2, 3},             // quad
                        {4, 0, 1}, {4, 1, 2}, {4, 2, 3},  // pentagon
                        {1, 2, 3}}));                     // triangle after them
  // clang-format on
  EXPECT_EQ(info.polygons_triangulated, 2u);
}

TEST(MeshIoObj, IgnoresOtherStatementsAndExtraComponents) {
  const Mesh m =
      obj("# comment\n\nmtllib a.mtl\no thing\ng group\ns 1\nusemtl red\n"
          "v 1 2 3 1.0\n"             // w
          "v 4 5 6 0.5 0.25 0.125\n"  // vertex colour
          "\tv   7 8 9  \r\n"         // leading whitespace, CRLF
          "vt 0.5 0.5\nvn 0 0 1\nvp 0.1\nl 1 2\ncstype bezier\n"
          "f 1 2 3 # trailing comment\n");
  ASSERT_EQ(m.V.rows(), 3);
  EXPECT_EQ(m.V.row(1), Eigen::RowVector3d(4, 5, 6));
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(7, 8, 9));
  EXPECT_EQ(m.F, faces({{0, 1, 2}}));
}

TEST(MeshIoObj, BadNumberNamesLineAndToken) {
  expect_input_error([] { obj("v 0 0 0\nv 1 0 0\nv 1 0x 0\n"); }, {"x.obj:3:", "'0x'"});
  expect_input_error([] { obj("v 0 0\n"); }, {"x.obj:1:", "2 coordinates"});
}

TEST(MeshIoObj, NanAndInfAreRejected) {
  expect_input_error([] { obj("v 0 0 0\nv nan 0 0\n"); }, {"x.obj:2:", "'nan'"});
  expect_input_error([] { obj("v 0 0 inf\n"); }, {"x.obj:1:", "'inf'"});
  expect_input_error([] { obj("v 0 0 1e999\n"); }, {"x.obj:1:", "'1e999'"});
}

TEST(MeshIoObj, OutOfRangeIndexNamesLineIndexAndVertexCount) {
  expect_input_error([] { obj("v 0 0 0\nv 1 0 0\nf 1 2 17\nv 0 1 0\n"); },
                     {"x.obj:3: face index 17 out of range (1..3)"});
  expect_input_error([] { obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"); },
                     {"x.obj:4: face index -4 out of range (-3..-1): 3 vertices defined so far"});
}

TEST(MeshIoObj, IndexZeroIsAnError) {
  expect_input_error([] { obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 0 1 2\n"); }, {"x.obj:5:", "index 0"});
}

TEST(MeshIoObj, FaceNeedsThreeCornersAndSaneCorners) {
  expect_input_error([] { obj("v 0 0 0\nv 1 0 0\nf 1 2\n"); }, {"x.obj:3:", "2 corners"});
  expect_input_error([] { obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/x\n"); }, {"x.obj:4:", "'3/x'"});
  expect_input_error([] { obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a\n"); }, {"x.obj:4:", "'a'"});
}

// ------------------------------------------------------------------------------------------------
// OFF

// A UTF-8 byte order mark and lone-CR line ends read as the same mesh as plain LF text (before,
// the BOM hid the first vertex, shifting every face, and CR-only text was one line).
TEST(MeshIoText, ByteOrderMarkAndEveryLineEndReadTheSame) {
  const std::string lf = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n";
  const Mesh want = obj(lf);
  ASSERT_EQ(want.V.rows(), 4);
  std::string crlf, cr;
  for (const char c : lf) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    cr += c == '\n' ? '\r' : c;
  }
  for (const std::string& text : {"\xEF\xBB\xBF" + lf, crlf, cr, "\xEF\xBB\xBF" + cr}) {
    const Mesh m = obj(text);
    EXPECT_EQ(m.V, want.V);
    EXPECT_EQ(m.F, want.F);
  }
  const std::string off_text = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(off("\xEF\xBB\xBF" + off_text).V, off(off_text).V);
  // A lone CR counts lines too: errors name the right one.
  expect_input_error([] { obj("v 0 0 0\rv 1 0 0\rv 0 x 0\r"); }, {"x.obj:3:"});
}

TEST(MeshIoOff, HeaderCommentsColoursAndPolygons) {
  MeshReadInfo info;
  const Mesh m =
      off("OFF\n# a comment\n\n4 2 0\n"
          "0 0 0\n1 0 0 # comment after a vertex\n1 1 0\n"
          "\n0 1 0\n"
          "4 0 1 2 3 255 0 0\n"  // quad with a colour
          "3 3 2 1\n",
          &info);
  ASSERT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(1, 1, 0));
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 2, 3}, {3, 2, 1}}));
  EXPECT_EQ(info.polygons_triangulated, 1u);
}

TEST(MeshIoOff, CountsOnHeaderLineNoHeaderAndColourVariant) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(off("OFF 3 1 0\n" + body).F, faces({{0, 1, 2}}));
  EXPECT_EQ(off("3 1\n" + body).F, faces({{0, 1, 2}}));
  const Mesh c =
      off("COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n"
          "3 0 1 2\n");
  EXPECT_EQ(c.V.row(1), Eigen::RowVector3d(1, 0, 0));
  expect_input_error([] { off("4OFF\n1 0 0\n0 0 0 0\n"); }, {"x.off:1:", "'4OFF'"});
}

// Vertex lines long enough that the up-front size check passes and the readers get to the data.
const std::string kOffVerts = "0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n";

TEST(MeshIoOff, TruncatedFileNamesWhatIsMissing) {
  expect_input_error([] { off("OFF\n3 1 0\n0.000000 0.000000 0.000000\n1.000000 0 0\n"); },
                     {"x.off:", "2 of 3 vertices"});
  expect_input_error([] { off("OFF\n3 2 0\n" + kOffVerts + "3 0 1 2\n"); }, {"x.off:", "1 of 2 faces"});
  expect_input_error([] { off("OFF\n3 1 0\n" + kOffVerts + "4 0 1 2\n"); }, {"x.off:6:", "4 corners"});
  // Too short for what the counts announce, caught before reading the data.
  expect_input_error([] { off("OFF\n3 1 0\n0 0 0\n1 0 0\n"); },
                     {"x.off:2:", "vertex count 3 exceeds what the file can hold (12 bytes left)"});
}

TEST(MeshIoOff, HostileCountsFailBeforeAllocating) {
  const auto t0 = std::chrono::steady_clock::now();
  expect_input_error([] { off("OFF\n4000000000 1 0\n0 0 0\n"); },
                     {"x.off:2:", "vertex count 4000000000 exceeds what the file can hold"});
  expect_input_error([] { off("OFF\n1 900000000 0\n0 0 0\n3 0 0 0\n"); }, {"x.off:2:", "face count 900000000"});
  expect_input_error([] { off("OFF\n-3 1 0\n"); }, {"x.off:2:", "'-3'"});
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
}

TEST(MeshIoOff, BadValuesNameTheLine) {
  expect_input_error([] { off("OFF\n3 1 0\n" + kOffVerts + "3 0 1 3\n"); },
                     {"x.off:6: face index 3 out of range (0..2)"});
  expect_input_error([] { off("OFF\n3 1 0\n0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n"); }, {"x.off:4:", "'NaN'"});
  expect_input_error([] { off("OFF\n3 1 0\n" + kOffVerts + "2 0 1\n"); }, {"x.off:6:", "2 corners"});
  expect_input_error([] { off("OFF\n3 1 0\n" + kOffVerts + "3 0 -1 2\n"); }, {"x.off:6:", "face index -1"});
}

// ------------------------------------------------------------------------------------------------
// PLY

TEST(MeshIoPly, AsciiSkipsOtherPropertiesListsAndElements) {
  MeshReadInfo info;
  const Mesh m =
      ply("ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info nothing\r\n"
          "element vertex 4\r\n"
          "property float nx\r\nproperty double x\r\nproperty list uchar int tags\r\n"
          "property int y\r\nproperty float z\r\nproperty uchar red\r\n"
          "element face 2\r\n"
          "property uchar flags\r\nproperty list uchar uint vertex_index\r\n"
          "property list int float texcoord\r\n"
          "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\n"
          "end_header\r\n"
          "nan 0.5 2 7 7 0 1.5 255\r\n"  // a NaN in a skipped property is fine
          "0 1 0 2 0 0\r\n1 1 1 9 1 0 0\r\n0 0.25 0 0 -1 12\r\n"
          "0 4 0 1 2 3 2 0.5 0.5\r\n1 3 3 2 1 0\r\n"
          "0 1\r\n",
          &info);
  ASSERT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.V.row(0), Eigen::RowVector3d(0.5, 0, 1.5));
  EXPECT_EQ(m.V.row(1), Eigen::RowVector3d(1, 2, 0));
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(1, 1, 0));
  EXPECT_EQ(m.V.row(3), Eigen::RowVector3d(0.25, 0, -1));
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 2, 3}, {3, 2, 1}}));
  EXPECT_EQ(info.polygons_triangulated, 1u);
}

// Big endian, with a uchar property between the coordinates, a list on the vertices, an element
// before the vertices, mixed index types and an element after the faces.
TEST(MeshIoPly, HandwrittenBigEndianBinary) {
  std::string s =
      "ply\nformat binary_big_endian 1.0\n"
      "element material 2\nproperty uchar r\nproperty list ushort short ids\n"
      "element vertex 3\nproperty float x\nproperty uchar red\nproperty double y\n"
      "property short z\nproperty list uchar uint extra\n"
      "element face 2\nproperty int material_index\nproperty list uchar ushort vertex_indices\n"
      "element edge 1\nproperty int a\nproperty int b\n"
      "end_header\n";
  const bool be = true;
  // material: r, list of n shorts
  put<std::uint8_t>(s, 10, be);
  put<std::uint16_t>(s, 2, be);
  put<std::int16_t>(s, -5, be);
  put<std::int16_t>(s, 6, be);
  put<std::uint8_t>(s, 11, be);
  put<std::uint16_t>(s, 0, be);
  // vertices
  const float xs[3] = {1.5f, -2.25f, 1e-3f};
  const double ys[3] = {0.1, 1.0 / 3.0, -7e10};
  const std::int16_t zs[3] = {-300, 0, 32767};
  for (int i = 0; i < 3; ++i) {
    put<float>(s, xs[i], be);
    put<std::uint8_t>(s, 200, be);
    put<double>(s, ys[i], be);
    put<std::int16_t>(s, zs[i], be);
    put<std::uint8_t>(s, static_cast<std::uint8_t>(i), be);
    for (int k = 0; k < i; ++k) put<std::uint32_t>(s, 0xdeadbeef, be);
  }
  // faces
  put<std::int32_t>(s, 7, be);
  put<std::uint8_t>(s, 3, be);
  for (std::uint16_t v : {2, 1, 0}) put<std::uint16_t>(s, v, be);
  put<std::int32_t>(s, 8, be);
  put<std::uint8_t>(s, 4, be);
  for (std::uint16_t v : {0, 1, 2, 1}) put<std::uint16_t>(s, v, be);
  // edge
  put<std::int32_t>(s, 0, be);
  put<std::int32_t>(s, 1, be);

  MeshReadInfo info;
  const Mesh m = ply(s, &info);
  ASSERT_EQ(m.V.rows(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(m.V(i, 0), static_cast<double>(xs[i]));
    EXPECT_EQ(m.V(i, 1), ys[i]);
    EXPECT_EQ(m.V(i, 2), static_cast<double>(zs[i]));
  }
  EXPECT_EQ(m.F, faces({{2, 1, 0}, {0, 1, 2}, {0, 2, 1}}));
  EXPECT_EQ(info.polygons_triangulated, 1u);

  // The same file cut inside its fixed-size last record: the message names element, count,
  // offset of the element and the record the data ends in.
  const std::string cut = s.substr(0, s.size() - 2);
  expect_input_error([&] { ply(cut); },
                     {"x.ply: byte " + std::to_string(s.size() - 8) + ":", "element 'edge'", "count 1", "record 0"});
}

TEST(MeshIoPly, TruncatedBinaryNamesElementRecordAndOffset) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nelement face 0\n"
      "property list uchar int vertex_indices\nend_header\n";
  const std::size_t header = s.size();
  for (int i = 0; i < 8; ++i) put<double>(s, i, false);          // two vertices and two thirds of one
  expect_input_error([&] { ply(s); }, {"x.ply:", "3 exceeds"});  // caught by the size check
  // With room for the vertices overall but a face list cut short.
  s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put<double>(s, i, false);
  put<std::uint8_t>(s, 3, false);
  put<std::int32_t>(s, 0, false);
  put<std::int32_t>(s, 1, false);
  const std::size_t missing_at = s.size();
  expect_input_error([&] { ply(s); },
                     {"x.ply: byte " + std::to_string(missing_at) + ":", "truncated", "element 'face'", "record 0"});
  EXPECT_GT(missing_at, header);
}

TEST(MeshIoPly, HostileCountsFailFastWithTheCount) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string tail = "property float x\nproperty float y\nproperty float z\nend_header\n";
  expect_input_error([&] { ply("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n" + tail); },
                     {"x.ply: byte ", "4000000000", "exceeds"});
  expect_input_error([&] { ply("ply\nformat ascii 1.0\nelement vertex 4000000000\n" + tail + "0 0 0\n"); },
                     {"x.ply:", "4000000000", "exceeds"});
  // An element nobody reads is checked too.
  expect_input_error(
      [&] {
        ply("ply\nformat binary_big_endian 1.0\nelement vertex 0\n" + tail.substr(0, 51) +
            "element junk 9000000000000000000\nproperty uchar q\nend_header\nabc");
      },
      {"9000000000000000000"});
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
}

TEST(MeshIoPly, AbsurdOrNegativeListCounts) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty uchar x\n"
      "property uchar y\nproperty uchar z\nelement face 1\n"
      "property list int int vertex_indices\nend_header\n";
  s.append(9, '\0');
  std::string neg = s;
  put<std::int32_t>(neg, -1, false);
  expect_input_error([&] { ply(neg); }, {"x.ply: byte ", "list count -1"});
  std::string huge = s;
  put<std::int32_t>(huge, 2000000000, false);
  expect_input_error([&] { ply(huge); }, {"x.ply: byte ", "list count 2000000000"});
  expect_input_error(
      [] {
        ply("ply\nformat ascii 1.0\nelement vertex 3\nproperty uchar x\nproperty uchar y\n"
            "property uchar z\nelement face 1\nproperty list int int vertex_indices\n"
            "end_header\n0 0 0\n0 0 0\n0 0 0\n99999999 0 1 2\n");
      },
      {"x.ply:13:", "'99999999'"});
}

TEST(MeshIoPly, HeaderErrors) {
  expect_input_error([] { ply("plyx\nformat ascii 1.0\nend_header\n"); }, {"x.ply:1:"});
  expect_input_error([] { ply("ply\nformat binary_middle_endian 1.0\nend_header\n"); },
                     {"x.ply:2:", "'binary_middle_endian'"});
  expect_input_error([] { ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n"); },
                     {"x.ply:4:", "'float128'"});
  expect_input_error(
      [] {
        ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float z\n"
            "end_header\n0 0\n");
      },
      {"x.ply:3:", "'y'"});
  expect_input_error(
      [] {
        ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nelement face 0\nproperty list uchar int corners\nend_header\n"
            "0 0 0\n");
      },
      {"x.ply:7:", "vertex_indices"});
  expect_input_error([] { ply("ply\nformat ascii 1.0\nelement vertex 0\n"); }, {"end_header"});
}

TEST(MeshIoPly, BadValuesInAsciiNameTheLine) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_input_error([&] { ply(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"); },
                     {"x.ply:13: face index 3 out of range (0..2)"});
  expect_input_error([&] { ply(head + "0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"); }, {"x.ply:11:", "'inf'"});
  expect_input_error([&] { ply(head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n"); }, {"x.ply:13:", "2 corners"});
  expect_input_error([&] { ply(head + "0 0 0\n1 0 0\n0 1 0\n"); }, {"x.ply:", "end of file", "'face'"});
}

TEST(MeshIoPly, NonFiniteAndOutOfRangeInBinary) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n"
      "property double y\nproperty double z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  std::string s = head;
  put<double>(s, 0.0, false);
  const std::size_t y_at = s.size();
  put<double>(s, std::numeric_limits<double>::quiet_NaN(), false);
  put<double>(s, 0.0, false);
  put<std::uint8_t>(s, 3, false);
  for (int i = 0; i < 3; ++i) put<std::int32_t>(s, 0, false);
  expect_input_error([&] { ply(s); }, {"x.ply: byte " + std::to_string(y_at) + ":", "'y'"});

  s = head;
  for (int i = 0; i < 3; ++i) put<double>(s, 0.0, false);
  put<std::uint8_t>(s, 3, false);
  put<std::int32_t>(s, 0, false);
  const std::size_t bad_at = s.size();
  put<std::int32_t>(s, 1, false);
  put<std::int32_t>(s, 0, false);
  expect_input_error([&] { ply(s); },
                     {"x.ply: byte " + std::to_string(bad_at) + ":", "face 0: face index 1 out of range (0..0)"});
}

// ------------------------------------------------------------------------------------------------
// Writers and round trips

TEST(MeshIoRoundTrip, StreamsReproduceVerticesAndFacesExactly) {
  const Mesh m = awkward_mesh();
  {
    std::stringstream ss(std::ios::in | std::ios::out | std::ios::binary);
    io::write_obj(ss, m);
    expect_same(m, io::read_obj(ss));
  }
  {
    std::stringstream ss(std::ios::in | std::ios::out | std::ios::binary);
    io::write_off(ss, m);
    expect_same(m, io::read_off(ss));
  }
  {
    std::stringstream ss(std::ios::in | std::ios::out | std::ios::binary);
    io::write_ply(ss, m, io::PlyEncoding::Ascii);
    EXPECT_EQ(ss.str().rfind("ply\nformat ascii 1.0\n", 0), 0u);
    expect_same(m, io::read_ply(ss));
  }
  {
    std::stringstream ss(std::ios::in | std::ios::out | std::ios::binary);
    io::write_ply(ss, m);
    const std::string bytes = ss.str();
    EXPECT_NE(bytes.find("format binary_little_endian 1.0\n"), std::string::npos);
    EXPECT_NE(bytes.find("property double x\n"), std::string::npos);
    EXPECT_NE(bytes.find("property list uchar int vertex_indices\n"), std::string::npos);
    // Binary body: 24 bytes per vertex, 13 per triangle.
    const std::size_t body = bytes.size() - (bytes.find("end_header\n") + 11);
    EXPECT_EQ(body, static_cast<std::size_t>(m.V.rows() * 24 + m.F.rows() * 13));
    expect_same(m, io::read_ply(ss));
  }
}

TEST(MeshIoRoundTrip, ObjTextIsOneBasedTriangles) {
  Mesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  std::ostringstream out;
  io::write_obj(out, m);
  EXPECT_EQ(out.str(), "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nf 1 2 3\n");
}

TEST(MeshIoRoundTrip, FilesByExtension) {
  const auto dir = temp_dir();
  const Mesh m = awkward_mesh();
  for (const char* name : {"a.obj", "b.off", "c.ply", "D.OBJ", "e.Ply"}) {
    const std::string path = (dir / name).string();
    io::write_mesh(path, m);
    MeshReadInfo info;
    expect_same(m, io::read_mesh(path, &info));
    EXPECT_EQ(info.polygons_triangulated, 0u);
  }
  // write_mesh writes PLY as binary.
  std::ifstream in(dir / "c.ply", std::ios::binary);
  std::string head(64, '\0');
  in.read(head.data(), 64);
  EXPECT_NE(head.find("binary_little_endian"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(MeshIoPath, FormatFromExtension) {
  EXPECT_EQ(io::mesh_format_from_path("a/b.obj"), io::MeshFormat::Obj);
  EXPECT_EQ(io::mesh_format_from_path("x.OFF"), io::MeshFormat::Off);
  EXPECT_EQ(io::mesh_format_from_path("dir.v2/x.PlY"), io::MeshFormat::Ply);
  EXPECT_EQ(io::mesh_format_from_path("scan.STL"), io::MeshFormat::Assimp);
  EXPECT_EQ(io::mesh_format_from_path("asset.gltf"), io::MeshFormat::Gltf);
  EXPECT_EQ(io::mesh_format_from_path("asset.GLB"), io::MeshFormat::Glb);
  expect_input_error([] { io::mesh_format_from_path("model.xyz"); },
                     {"model.xyz:", "'.xyz'", ".obj", ".off", ".ply", ".gltf", ".fbx"});
  expect_input_error([] { io::mesh_format_from_path("model"); }, {"model:"});
}

TEST(MeshIoPath, MissingFileAndUnknownExtension) {
  const auto dir = temp_dir();
  const std::string missing = (dir / "nope.obj").string();
  expect_input_error([&] { io::read_mesh(missing); }, {missing + ": cannot open file"});
  expect_input_error([] { io::read_mesh("whatever.xyz"); }, {"whatever.xyz:", "supported"});
  std::filesystem::remove_all(dir);
}

TEST(MeshIoPath, WriteFailureNamesThePath) {
  const auto dir = temp_dir();
  const std::string bad = (dir / "no_such_dir" / "m.obj").string();
  try {
    io::write_mesh(bad, test::box());
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(MeshIoPath, ReadErrorsNameThePath) {
  const auto dir = temp_dir();
  const std::string path = (dir / "broken.obj").string();
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nf 1 2 9\n";
  expect_input_error([&] { io::read_mesh(path); }, {path + ":3:", "face index 9"});
  std::filesystem::remove_all(dir);
}

// ------------------------------------------------------------------------------------------------
// Seed data

TEST(MeshIoSeed, ModelsHaveTheDocumentedSizes) {
  SEMCAGE_REQUIRE_SEED();
  struct Expected {
    const char* file;
    Eigen::Index v, f;
  };
  for (const Expected& e : {Expected{"hand.obj", 10345, 20686}, Expected{"hand_cage.obj", 70, 136},
                            Expected{"bob.obj", 5344, 10688}, Expected{"teapot.obj", 11647, 23294}}) {
    const std::string path = test::seed_path(e.file);
    if (!std::filesystem::exists(path)) {
      ADD_FAILURE() << "seed file missing: " << path;
      continue;
    }
    MeshReadInfo info;
    const Mesh m = io::read_mesh(path, &info);
    EXPECT_EQ(m.V.rows(), e.v) << e.file;
    EXPECT_EQ(m.F.rows(), e.f) << e.file;
    EXPECT_EQ(info.polygons_triangulated, 0u) << e.file;
    EXPECT_GE(m.F.minCoeff(), 0) << e.file;
    EXPECT_LT(m.F.maxCoeff(), m.V.rows()) << e.file;
    EXPECT_TRUE(m.V.allFinite()) << e.file;
  }
}

}  // namespace
}  // namespace semcage
