// The three ways a session can hold W (double, float, sparse rows): every operation the session
// uses agrees with the same operation on the dense double matrix they stand for.
#include "semcage/core/weight_matrix.h"

#include <unistd.h>

#include <filesystem>
#include <random>

#include "semcage/core/control_points.h"
#include "semcage/core/edit_session.h"
#include "semcage/core/selection_deformer.h"
#include "semcage/io/project.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage {
namespace {

// Every operation of `W` against Eigen's on `dense`, to `tol` relative to the largest weight.
void expect_same_operations(const WeightMatrix& W, const Weights& dense, double tol) {
  ASSERT_EQ(W.rows(), dense.rows());
  ASSERT_EQ(W.cols(), dense.cols());
  const double scale = dense.cwiseAbs().maxCoeff();
  EXPECT_LE((W.to_dense() - dense).cwiseAbs().maxCoeff(), tol * scale);
  for (Eigen::Index i = 0; i < dense.rows(); i += 7)
    for (Eigen::Index j = 0; j < dense.cols(); j += 3) EXPECT_NEAR(W(i, j), dense(i, j), tol * scale);
  EXPECT_LE((W.col(4) - dense.col(4)).cwiseAbs().maxCoeff(), tol * scale);
  EXPECT_LE((W.row(5) - dense.row(5)).cwiseAbs().maxCoeff(), tol * scale);
  EXPECT_LE((W.row_sums() - dense.rowwise().sum()).cwiseAbs().maxCoeff(), dense.cols() * tol * scale);
  EXPECT_NEAR(W.min_coeff(), dense.minCoeff(), tol * scale);
  EXPECT_NEAR(W.max_coeff(), dense.maxCoeff(), tol * scale);
  EXPECT_LE((W.column_max() - dense.colwise().maxCoeff()).cwiseAbs().maxCoeff(), tol * scale);
  const MatrixX3d C = MatrixX3d::Random(dense.cols(), 3) * 2.0;
  for (unsigned threads : {1u, 2u})
    EXPECT_LE((W.multiply(C, threads) - dense * C).cwiseAbs().maxCoeff(), dense.cols() * tol * scale * 2.0);
  // The per-selection sums of an interactive edit, for rows [10, 10 + 50).
  const std::vector<int> S = {1, 4, 9};
  std::vector<char> in(static_cast<std::size_t>(dense.cols()), 0);
  for (const int j : S) in[static_cast<std::size_t>(j)] = 1;
  Eigen::MatrixX3d P(50, 3);
  Eigen::VectorXd w(50);
  W.selection_sums(S, in, C, 10, P, w);
  Eigen::MatrixX3d P_expected = Eigen::MatrixX3d::Zero(50, 3);
  Eigen::VectorXd w_expected = Eigen::VectorXd::Zero(50);
  for (const int j : S) {
    P_expected += dense.col(j).segment(10, 50) * C.row(j);
    w_expected += dense.col(j).segment(10, 50);
  }
  EXPECT_LE((P - P_expected).cwiseAbs().maxCoeff(), 3 * tol * scale * 2.0);
  EXPECT_LE((w - w_expected).cwiseAbs().maxCoeff(), 3 * tol * scale);
}

}  // namespace

TEST(WeightMatrix, EveryStorageAgreesWithItsDenseMatrix) {
  std::mt19937 rng(5);
  const Weights dense = test::random_weights(400, 12, rng, -0.1, 3);
  {
    SCOPED_TRACE("double");
    const WeightMatrix W(dense);
    EXPECT_EQ(W.storage(), WeightStorage::Double);
    EXPECT_EQ(W.bytes(), 400u * 12u * 8u);
    expect_same_operations(W, dense, 1e-15);
  }
  {
    SCOPED_TRACE("float");
    const WeightMatrix W = convert_weights(WeightMatrix(dense), WeightStorage::Float);
    EXPECT_EQ(W.storage(), WeightStorage::Float);
    EXPECT_EQ(W.bytes(), 400u * 12u * 4u);
    expect_same_operations(W, dense, 0x1p-23);
  }
  {
    SCOPED_TRACE("sparse");
    const WeightMatrix W = convert_weights(WeightMatrix(dense), WeightStorage::Sparse, 0.01);
    EXPECT_EQ(W.storage(), WeightStorage::Sparse);
    EXPECT_LT(W.stored(), 400u * 12u);
    EXPECT_GT(W.stored(), 400u);
    // Against the dense matrix it stands for (zeros where dropped), built by sparsify's contract.
    expect_same_operations(W, densify(sparsify(dense, 0.01)), 1e-15);
    // And back to dense storage.
    expect_same_operations(convert_weights(W, WeightStorage::Double), densify(sparsify(dense, 0.01)), 0.0);
  }
}

TEST(WeightMatrix, EntriesNotStoredCountAsZero) {
  // Column 1 holds only a negative weight, in one row of three: its maximum is the 0 of the others.
  SparseWeights S(3, 2);
  S.insert(0, 0) = 1.25;
  S.insert(0, 1) = -0.25;
  S.insert(1, 0) = 1.0;
  S.insert(2, 0) = 1.0;
  const WeightMatrix W(std::move(S));
  EXPECT_EQ(W.column_max()(1), 0.0);
  EXPECT_EQ(W.column_max()(0), 1.25);
  EXPECT_EQ(W.min_coeff(), -0.25);
  EXPECT_EQ(W(1, 1), 0.0);
  PartHierarchy parts;
  parts.parts.push_back(Part{});
  parts.parts[0].vertices = {0, 1};
  const Eigen::MatrixXd influence = part_influence(W, parts);
  EXPECT_EQ(influence(0, 0), 1.25);
  EXPECT_EQ(influence(0, 1), 0.0);  // row 1 has no entry in column 1: weight 0
  parts.parts[0].vertices = {0};
  EXPECT_EQ(part_influence(W, parts)(0, 1), -0.25);
}

TEST(WeightMatrix, BlockByBlockEqualsTheWholeConverted) {
  std::mt19937 rng(9);
  const Weights dense = test::random_weights(1000, 10, rng, -0.1, 3);
  for (const WeightStorage storage : {WeightStorage::Double, WeightStorage::Float, WeightStorage::Sparse}) {
    WeightAssembler a(1000, 10, storage, 0.02);
    for (Eigen::Index b = 0; b < 1000; b += 300) a.append(dense.middleRows(b, std::min<Eigen::Index>(300, 1000 - b)));
    const WeightMatrix blocks = a.finish();
    const WeightMatrix whole = convert_weights(WeightMatrix(dense), storage, 0.02);
    EXPECT_EQ(blocks.storage(), storage);
    EXPECT_EQ(blocks.stored(), whole.stored()) << to_string(storage);
    EXPECT_EQ(blocks.to_dense(), whole.to_dense()) << to_string(storage);
    if (storage == WeightStorage::Sparse) {
      EXPECT_EQ(a.report().kept, whole.stored());
    }
  }
  WeightAssembler short_of_rows(10, 10, WeightStorage::Float);
  short_of_rows.append(dense.topRows(4));
  EXPECT_THROW(short_of_rows.append(dense.topRows(7)), std::invalid_argument);
  EXPECT_THROW(short_of_rows.finish(), std::logic_error);
}

TEST(WeightMatrix, SessionsEditTheSameInEveryStorage) {
  const Mesh mesh = test::icosahedron(0.6), cage = test::box();
  const Weights W = mean_value_coordinates(mesh.V, cage);
  const PartHierarchy parts = build_part_hierarchy({}, mesh, "ball", "ball.triant");
  for (const WeightStorage storage : {WeightStorage::Float, WeightStorage::Sparse}) {
    SCOPED_TRACE(to_string(storage));
    const WeightMatrix stored = convert_weights(WeightMatrix(W), storage, 0.02);
    const Weights stands_for = stored.to_dense();
    EditSession s(mesh, cage, stored, parts), reference(mesh, cage, W, parts);
    for (const char* line : {"select point 0", "select point 5", "translate 0.1 -0.2 0.05", "rotate 1 0 0  0.8 0.6 0",
                             "scale 1.3", "select all", "translate 0 0.1 0"})
      for (EditSession* e : {&s, &reference}) e->apply(parse_command(line));
    // The stored matrix times the deformed cage, exactly as the dense one it stands for.
    EXPECT_LT((s.deformed_mesh().V - stands_for * s.deformed_cage().V).cwiseAbs().maxCoeff(), 1e-12);
    // (Rotations and scalings turn about points of the deformed mesh, which the storage rounds.)
    EXPECT_LT((s.deformed_cage().V - reference.deformed_cage().V).cwiseAbs().maxCoeff(), 1e-6);
    // A preview (the O(#V) path) agrees with the committed product to float rounding.
    s.preview(parse_command("translate 0.3 0 0"));
    const MatrixX3d previewed = s.deformed_mesh().V;
    s.commit_preview();
    EXPECT_LT((previewed - s.deformed_mesh().V).cwiseAbs().maxCoeff(), 1e-5);
    // Float weights differ from the doubles by their rounding only, so the meshes do too.
    if (storage == WeightStorage::Float) {
      reference.apply(parse_command("translate 0.3 0 0"));
      EXPECT_LT((s.deformed_mesh().V - reference.deformed_mesh().V).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

TEST(WeightMatrix, ProjectsComputeFloatAndSparseMeanValueCoordinatesBlockByBlock) {
  // More vertices than one block (32768) of the loader.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("semcage_weight_matrix_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  struct Remove {
    std::filesystem::path p;
    ~Remove() { std::filesystem::remove_all(p); }
  } remove{dir};
  const Mesh mesh = test::torus(300, 120, 1.0, 0.3), cage = test::box(-1.5, 1.5);
  const std::string m = (dir / "m.obj").string(), c = (dir / "c.obj").string();
  io::write_mesh(m, mesh);
  io::write_mesh(c, cage);
  io::ProjectPaths paths{m, c, "", ""};
  const io::Project dense = io::load_project(paths);
  ASSERT_EQ(dense.weights.W.storage(), WeightStorage::Double);
  ASSERT_GT(mesh.num_vertices(), 32768);
  io::LoadOptions opt;
  opt.storage = WeightStorage::Float;
  const io::Project f = io::load_project(paths, opt);
  ASSERT_EQ(f.weights.W.storage(), WeightStorage::Float);
  EXPECT_EQ(f.weights.W.as_float(), dense.weights.W.as_double().cast<float>());
  opt.storage = WeightStorage::Sparse;
  opt.sparse_epsilon = 0.01;
  const io::Project s = io::load_project(paths, opt);
  ASSERT_EQ(s.weights.W.storage(), WeightStorage::Sparse);
  EXPECT_EQ(s.weights.W.to_dense(), densify(sparsify(dense.weights.W.as_double(), 0.01)));
  bool noted = false;
  for (const auto& n : s.notes) noted = noted || n.find("sparse weights, |w| >= 0.01") != std::string::npos;
  EXPECT_TRUE(noted);
}

}  // namespace semcage
