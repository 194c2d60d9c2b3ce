#include "semcage/io/weights_io.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>

#include "semcage/core/error.h"
#include "semcage/core/green_coordinates.h"
#include "io/hash.h"
#include "io/text_reader.h"
#include "test_support.h"

namespace semcage::io {
namespace {

Mesh mesh_inside() {
  Mesh m = test::icosahedron(0.5);
  return m;
}

WeightsData some_weights() {
  const Mesh cage = test::box();
  WeightsData w;
  w.coordinate_name = "Mean Value Coordinates";
  w.W = mean_value_coordinates(mesh_inside().V, cage);
  return w;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(WeightsIo, CoordRoundTripIsExact) {
  const WeightsData w = some_weights();
  std::stringstream s;
  write_coord(s, w);
  const WeightsData r = read_coord(s, "w.coord");
  EXPECT_EQ(r.coordinate_name, "Mean Value Coordinates");
  EXPECT_EQ(r.W.as_double(), w.W.as_double());
}

TEST(WeightsIo, CoordReadsTheAuthorsLayout) {
  std::istringstream s("Mean Value Coordinates\r\n2 3\r\n0.5 0.25 0.25\r\n1 0 0\r\n");
  const WeightsData r = read_coord(s, "w.coord");
  ASSERT_EQ(r.W.rows(), 2);
  ASSERT_EQ(r.W.cols(), 3);
  EXPECT_EQ(r.W(0, 1), 0.25);
  EXPECT_EQ(r.W(1, 0), 1.0);
}

TEST(WeightsIo, CoordErrorsNameLineAndValue) {
  auto read = [](const std::string& text) {
    return error_of([&] {
      std::istringstream s(text);
      read_coord(s, "w.coord");
    });
  };
  EXPECT_NE(read("MVC\n2 2\n0.5 0.5\n0.5 x\n").find("w.coord:4: bad weight 'x'"), std::string::npos);
  EXPECT_NE(read("MVC\n2 2\n0.5 0.5\n0.5\n").find("w.coord:4: row 1 has 1 weights, expected 2"), std::string::npos);
  EXPECT_NE(read("MVC\n2 2\n0.5 0.5\n").find("truncated"), std::string::npos);
  EXPECT_NE(read("MVC\ntwo 2\n").find("w.coord:2:"), std::string::npos);
  EXPECT_NE(read("MVC\n1 1\nnan\n").find("bad weight 'nan'"), std::string::npos);
  EXPECT_NE(read("MVC\n1 2\n0.5 0.5 0.5\n").find("more than 2"), std::string::npos);
  // A hostile size is refused before anything is allocated.
  EXPECT_NE(read("MVC\n4000000000 4000000000\n0 0\n").find("cannot fit"), std::string::npos);
  EXPECT_NE(read("MVC\n0 333333333333338\n").find("w.coord:2: weights need at least one model vertex"),
            std::string::npos);
}

TEST(WeightsIo, BinaryRoundTripIsExact) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  const WeightsData w = some_weights();
  std::stringstream s;
  write_weights_binary(s, w, mesh, cage);
  const WeightsData r = read_weights_binary(s, mesh, cage, "w.scw");
  EXPECT_EQ(r.coordinate_name, w.coordinate_name);
  EXPECT_EQ(r.W.as_double(), w.W.as_double());
}

// A byte order mark before the coordinate name is skipped, after blanks too: the name read is
// the name written back, so the file reads the same again (the fuzzer found one that did not).
TEST(WeightsIo, CoordNameAfterAByteOrderMarkReadsTheSameAgain) {
  for (const std::string& head : {std::string("\xEF\xBB\xBF"), std::string(" \xEF\xBB\xBF")}) {
    std::istringstream in(head + "Mean Value Coordinates\n1 2\n0.25 0.75\n");
    const WeightsData w = read_coord(in, "w.coord");
    EXPECT_EQ(w.coordinate_name, "Mean Value Coordinates");
    std::stringstream out;
    write_coord(out, w);
    EXPECT_EQ(read_coord(out, "again.coord").coordinate_name, w.coordinate_name);
  }
}

// The coordinate name is UTF-8 text. A stray byte that is no UTF-8 was kept, written first in the
// file, and read back as a UTF-16 byte order mark (the fuzzer's input: blanks, 0xFE 0xFF, blanks).
TEST(WeightsIo, ACoordinateNameThatIsNotUtf8IsRefusedOnLineOne) {
  std::istringstream in(std::string("\t\t\xFE\xFF\t\t\n1 1\r1 "));
  const std::string error = error_of([&] { read_coord(in, "w.coord"); });
  EXPECT_NE(error.find("w.coord:1:"), std::string::npos) << error;
  EXPECT_NE(error.find("not UTF-8"), std::string::npos) << error;
  // A name in another script is UTF-8 all the same, and reads the same again.
  std::istringstream french("Coordonn\xC3\xA9\x65s \xE2\x80\x94 \xF0\x9F\x96\x90\n1 1\n1\n");
  const WeightsData w = read_coord(french, "fr.coord");
  std::stringstream out;
  write_coord(out, w);
  EXPECT_EQ(read_coord(out, "again.coord").coordinate_name, w.coordinate_name);
}

TEST(WeightsIo, ABinaryCoordinateNameMustBeOneLineOfUtf8) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  for (const std::string& bad : {std::string("two\nlines"), std::string("\xFE\xFF"), std::string("a\0b", 3)}) {
    WeightsData w = some_weights();
    w.coordinate_name = bad;
    std::stringstream s;
    write_weights_binary(s, w, mesh, cage);
    const std::string error = error_of([&] { read_weights_binary(s, mesh, cage, "w.scw"); });
    EXPECT_NE(error.find("not one line of UTF-8"), std::string::npos) << error;
  }
}

// Cases from Markus Kuhn's UTF-8 decoder stress test (and Unicode 15, table 3-7).
TEST(TextReader, InvalidUtf8IsFoundAtItsFirstBadByte) {
  using namespace std::string_literals;
  EXPECT_EQ(invalid_utf8_offset("plain ASCII"), std::nullopt);
  EXPECT_EQ(invalid_utf8_offset("\xCE\xBA\xE1\xBD\xB9\xCF\x83\xCE\xBC\xCE\xB5"), std::nullopt);  // kosme
  EXPECT_EQ(invalid_utf8_offset("\xF4\x8F\xBF\xBF"), std::nullopt);                              // U+10FFFF
  EXPECT_EQ(invalid_utf8_offset("\xEF\xBF\xBD"), std::nullopt);                                  // U+FFFD
  EXPECT_EQ(invalid_utf8_offset("ab\x80"), 2u);            // lone continuation byte
  EXPECT_EQ(invalid_utf8_offset("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(invalid_utf8_offset("\xE0\x80\xAF"), 0u);      // overlong '/', 3 bytes
  EXPECT_EQ(invalid_utf8_offset("\xED\xA0\x80"), 0u);      // surrogate U+D800
  EXPECT_EQ(invalid_utf8_offset("\xF4\x90\x80\x80"), 0u);  // U+110000
  EXPECT_EQ(invalid_utf8_offset("x\xE2\x82"), 1u);         // truncated at the end
  EXPECT_EQ(invalid_utf8_offset("\xE2\x28\xA1"), 0u);      // bad second byte
  EXPECT_EQ(invalid_utf8_offset("\xFE\xFF"), 0u);
}

// Binary files keep every byte: the text readers skip a UTF-8 byte order mark, the .scw reader
// does not (a BOM before a valid file is no .scw; the fuzzer found it accepted when the text
// readers' skipping was done for every file read).
TEST(WeightsIo, ABinaryFileAfterAByteOrderMarkIsRefused) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  std::stringstream s;
  write_weights_binary(s, some_weights(), mesh, cage);
  std::stringstream bom("\xEF\xBB\xBF" + s.str());
  EXPECT_THROW(read_weights_binary(bom, mesh, cage, "w.scw"), InputError);
}

TEST(WeightsIo, BinaryFilesLoadThroughAMemoryMap) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  const WeightsData w = some_weights();
  const std::string path = ::testing::TempDir() + "/mapped.scw";
  save_weights(path, w, mesh, cage);
  const WeightsData r = load_weights(path, mesh, cage);
  EXPECT_EQ(r.coordinate_name, w.coordinate_name);
  EXPECT_EQ(r.W.as_double(), w.W.as_double());
  // A truncated file and an empty one are refused by name, not read past their end.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (const std::size_t keep : {bytes.size() - 8, std::size_t{0}}) {
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(keep));
    try {
      load_weights(path, mesh, cage);
      FAIL() << "a file cut to " << keep << " bytes was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
    }
  }
  EXPECT_THROW(load_weights(::testing::TempDir() + "/no-such.scw", mesh, cage), InputError);
}

TEST(WeightsIo, StaleBinaryIsRefusedSayingWhy) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  std::stringstream s;
  write_weights_binary(s, some_weights(), mesh, cage);
  const std::string bytes = s.str();
  auto read = [&](const Mesh& m, const Mesh& c) {
    return error_of([&] {
      std::istringstream in(bytes);
      read_weights_binary(in, m, c, "w.scw");
    });
  };
  Mesh moved_mesh = mesh;
  moved_mesh.V(3, 1) += 1e-9;
  EXPECT_NE(read(moved_mesh, cage).find("stale: computed for another rest mesh"), std::string::npos);
  Mesh moved_cage = cage;
  moved_cage.V(0, 0) -= 0.5;
  EXPECT_NE(read(mesh, moved_cage).find("stale: computed for another rest cage"), std::string::npos);
  Mesh reordered = cage;
  std::swap(reordered.F(0, 0), reordered.F(0, 1));
  EXPECT_NE(read(mesh, reordered).find("rest cage"), std::string::npos);
  EXPECT_NE(read(mesh, test::icosahedron()).find("stale: computed for 12 mesh vertices and 8 cage vertices"),
            std::string::npos);
}

TEST(WeightsIo, CorruptBinaryIsRefused) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  std::stringstream s;
  write_weights_binary(s, some_weights(), mesh, cage);
  const std::string bytes = s.str();
  auto read = [&](const std::string& b) {
    return error_of([&] {
      std::istringstream in(b);
      read_weights_binary(in, mesh, cage, "w.scw");
    });
  };
  EXPECT_NE(read("not a weights file at all").find("bad magic"), std::string::npos);
  EXPECT_NE(read(bytes.substr(0, bytes.size() - 8)).find("bytes of weights"), std::string::npos);
  EXPECT_NE(read(bytes.substr(0, 10)).find("truncated at byte 8"), std::string::npos);
  std::string hostile = bytes;
  hostile[12] = hostile[13] = hostile[14] = hostile[15] = '\xff';  // name length 4 GiB
  EXPECT_NE(read(hostile).find("truncated"), std::string::npos);
  std::string version = bytes;
  version[8] = 9;
  EXPECT_NE(read(version).find("format version 9"), std::string::npos);
}

TEST(WeightsIo, SparseBinaryRoundTripIsExact) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  WeightsData w = some_weights();
  const Weights dense = w.W.as_double();
  w.W = WeightMatrix(sparsify(dense, 0.05));
  std::stringstream s;
  write_weights_binary(s, w, mesh, cage);
  // Header, nnz, row starts, then 12 bytes per kept weight: only what was kept is stored.
  const std::size_t nv = std::size_t(mesh.num_vertices()), nnz = w.W.stored();
  EXPECT_LT(nnz, std::size_t(dense.size()));
  EXPECT_EQ(s.str().size(), 8 + 4 + 4 + w.coordinate_name.size() + 16 + 16 + 4 + 8 + (nv + 1) * 8 + nnz * 12);
  const WeightsData r = read_weights_binary(s, mesh, cage, "w.scw");
  ASSERT_EQ(r.W.storage(), WeightStorage::Sparse);
  EXPECT_EQ(r.W.to_dense(), w.W.to_dense());
  EXPECT_EQ(r.W.stored(), nnz);
  EXPECT_EQ(r.coordinate_name, w.coordinate_name);
}

TEST(WeightsIo, FloatBinaryRoundTripIsExactAndHalfTheSize) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  WeightsData w = some_weights();
  const Weights dense = w.W.as_double();
  std::stringstream d;
  write_weights_binary(d, w, mesh, cage);
  w.W = WeightMatrix(Eigen::MatrixXf(dense.cast<float>()));
  std::stringstream s;
  write_weights_binary(s, w, mesh, cage);
  const std::size_t header = 8 + 4 + 4 + w.coordinate_name.size() + 16 + 16 + 4;
  EXPECT_EQ(s.str().size(), header + std::size_t(dense.size()) * 4);
  EXPECT_EQ(d.str().size(), header + std::size_t(dense.size()) * 8);
  const WeightsData r = read_weights_binary(s, mesh, cage, "w.scw");
  ASSERT_EQ(r.W.storage(), WeightStorage::Float);
  EXPECT_EQ(r.W.as_float(), w.W.as_float());
  // Float rounding of each weight, no more.
  EXPECT_LT((r.W.to_dense() - dense).cwiseAbs().maxCoeff(), 0x1p-24 * dense.cwiseAbs().maxCoeff());
  // With face weights (storage 4).
  const Eigen::MatrixXd psi = Eigen::MatrixXd::Random(mesh.num_vertices(), cage.num_faces());
  w.face_weights = psi;
  std::stringstream f;
  write_weights_binary(f, w, mesh, cage);
  const WeightsData rf = read_weights_binary(f, mesh, cage, "w.scw");
  EXPECT_EQ(rf.W.as_float(), w.W.as_float());
  EXPECT_EQ(rf.face_weights.as_double(), psi);
  // Float face weights (--storage float) are written as float64, widened exactly.
  w.face_weights = WeightMatrix(Eigen::MatrixXf(psi.cast<float>()));
  std::stringstream ff;
  write_weights_binary(ff, w, mesh, cage);
  EXPECT_EQ(ff.str().size(), f.str().size());
  EXPECT_EQ(read_weights_binary(ff, mesh, cage, "w.scw").face_weights.as_double(),
            psi.cast<float>().cast<double>().eval());
}

TEST(WeightsIo, CorruptSparseBinaryIsRefused) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  WeightsData w = some_weights();
  w.W = WeightMatrix(sparsify(w.W.as_double(), 0.05));
  std::stringstream s;
  write_weights_binary(s, w, mesh, cage);
  const std::string bytes = s.str();
  // Layout: magic 8, version 4, name length 4 + name, #V #C 16, hashes 16, storage 4, nnz 8.
  const std::size_t nnz_at = 8 + 4 + 4 + w.coordinate_name.size() + 16 + 16 + 4, starts_at = nnz_at + 8;
  const std::size_t nv = std::size_t(mesh.num_vertices()), nnz = w.W.stored();
  const std::size_t cols_at = starts_at + (nv + 1) * 8;
  auto read = [&](const std::string& b) {
    return error_of([&] {
      std::istringstream in(b);
      read_weights_binary(in, mesh, cage, "w.scw");
    });
  };
  auto patched = [&](std::size_t at, auto value) {
    std::string b = bytes;
    std::memcpy(b.data() + at, &value, sizeof value);
    return b;
  };
  EXPECT_NE(read(patched(nnz_at, std::uint64_t(1) << 60)).find("weights kept of a"), std::string::npos);
  EXPECT_NE(read(patched(nnz_at, std::uint64_t(nnz + 1))).find("bytes of sparse weights"), std::string::npos);
  EXPECT_NE(read(patched(starts_at, std::int64_t(3))).find("row starts run from 3"), std::string::npos);
  // Row 0 claimed to run far past the entries present (row 1 then ends before it starts): refused
  // before row 0 is read, not read out of bounds.
  EXPECT_NE(read(patched(starts_at + 8, std::int64_t(nnz) * 1000)).find("row 1 ends before it starts"),
            std::string::npos);
  EXPECT_NE(read(patched(cols_at, std::uint32_t(99))).find("column 99 is out of range"), std::string::npos);
  // The second entry of row 0 made equal to the first: not increasing.
  std::uint32_t first;
  std::memcpy(&first, bytes.data() + cols_at, 4);
  EXPECT_NE(read(patched(cols_at + 4, first)).find("is not after the previous one"), std::string::npos);
  EXPECT_NE(read(patched(cols_at + nnz * 4, std::nan(""))).find("is not finite"), std::string::npos);
  EXPECT_NE(read(patched(nnz_at - 4, std::uint32_t(7))).find("unknown storage kind 7"), std::string::npos);
}

TEST(WeightsIo, VersionOneFilesStillLoad) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  const WeightsData w = some_weights();
  std::stringstream s;
  write_weights_binary(s, w, mesh, cage);
  std::string v1 = s.str();
  const std::size_t storage_at = 8 + 4 + 4 + w.coordinate_name.size() + 16 + 16;
  v1.erase(storage_at, 4);
  v1[8] = 1;
  std::istringstream in(v1);
  EXPECT_EQ(read_weights_binary(in, mesh, cage, "old.scw").W.as_double(), w.W.as_double());
}

TEST(WeightsIo, GreenCoordinatesKeepTheirFaceWeights) {
  const Mesh mesh = mesh_inside(), cage = test::box();
  const GreenCoordinates g = green_coordinates(mesh.V, cage);
  WeightsData w;
  w.coordinate_name = "Green Coordinates";
  w.W = g.phi;
  w.face_weights = g.psi;
  std::stringstream s;
  write_weights_binary(s, w, mesh, cage);
  const std::string bytes = s.str();
  std::istringstream in(bytes);
  const WeightsData r = read_weights_binary(in, mesh, cage, "g.scw");
  EXPECT_EQ(r.W.as_double(), g.phi);
  EXPECT_EQ(r.face_weights.as_double(), g.psi);
  // A cage with other faces (the same vertices, one face fewer) is refused.
  Mesh fewer = cage;
  fewer.F.conservativeResize(cage.num_faces() - 1, 3);
  EXPECT_NE(error_of([&] {
              std::istringstream again(bytes);
              read_weights_binary(again, mesh, fewer, "g.scw");
            }).find("stale"),
            std::string::npos);
  std::ostringstream coord;
  EXPECT_THROW(save_weights(std::filesystem::temp_directory_path() / "semcage-green.coord", w, mesh, cage),
               std::runtime_error);
}

TEST(WeightsIo, HashSeesEveryChange) {
  const Mesh a = test::box();
  Mesh b = a;
  EXPECT_EQ(mesh_hash(a), mesh_hash(b));
  b.V(7, 2) = std::nextafter(b.V(7, 2), 2.0);
  EXPECT_NE(mesh_hash(a), mesh_hash(b));
  EXPECT_EQ(hash_hex(0x1234).size(), 18u);
}

}  // namespace semcage::io
