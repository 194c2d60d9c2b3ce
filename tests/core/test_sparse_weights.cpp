#include "semcage/core/sparse_weights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "semcage/core/mean_value_coordinates.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage {
namespace {

struct Critter {
  Mesh mesh, cage;
  Weights W;
  Critter() {
    const std::string d = SEMCAGE_SAMPLE_DIR;
    mesh = io::read_mesh(d + "/critter.off");
    cage = io::read_mesh(d + "/critter_cage.off");
    W = mean_value_coordinates(mesh.V, cage);
  }
};

const Critter& critter() {
  static const Critter c;
  return c;
}

}  // namespace

TEST(SparseWeights, DropsExactlyTheSmallWeightsAndKeepsEachRowsSum) {
  const Critter& c = critter();
  const double eps = 1e-3;
  SparsifyReport r;
  const MatrixX3d rest = c.W * c.cage.V;
  const SparseWeights S = sparsify(c.W, eps, &r, &c.cage.V, &rest);
  std::size_t expected_kept = 0;
  for (Eigen::Index i = 0; i < c.W.rows(); ++i) {
    double kept_sum = 0.0;
    int kept = 0;
    for (Eigen::Index j = 0; j < c.W.cols(); ++j)
      if (std::abs(c.W(i, j)) >= eps) {
        kept_sum += c.W(i, j);
        ++kept;
      }
    expected_kept += static_cast<std::size_t>(kept);
    const double scale = c.W.row(i).sum() / kept_sum;
    for (Eigen::Index j = 0; j < c.W.cols(); ++j) {
      const double want = std::abs(c.W(i, j)) >= eps ? c.W(i, j) * scale : 0.0;
      ASSERT_NEAR(S.coeff(i, j), want, 1e-15) << i << "," << j;
    }
    EXPECT_NEAR(S.row(i).sum(), 1.0, 1e-12);  // MVC rows sum to 1, and still do
  }
  EXPECT_EQ(r.dense_rows, 0u);
  EXPECT_EQ(r.kept, expected_kept);
  EXPECT_EQ(r.total, std::size_t(c.W.size()));
  EXPECT_LT(r.share_kept(), 1.0);
  EXPECT_GT(r.share_kept(), 0.0);
  const MatrixX3d V = densify(S) * c.cage.V;
  EXPECT_NEAR(r.max_error, (V - rest).rowwise().norm().maxCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(r.diagonal, bounding_box_diagonal(rest));
}

TEST(SparseWeights, LargerEpsilonKeepsFewerAndReproducesWorse) {
  const Critter& c = critter();
  const MatrixX3d rest = c.W * c.cage.V;
  SparsifyReport a, b, zero;
  sparsify(c.W, 0.0, &zero, &c.cage.V, &rest);
  sparsify(c.W, 1e-3, &a, &c.cage.V, &rest);
  sparsify(c.W, 2e-2, &b, &c.cage.V, &rest);
  EXPECT_EQ(zero.kept, std::size_t((c.W.array() != 0.0).count()));
  EXPECT_LT(zero.max_error, 1e-12 * zero.diagonal);
  EXPECT_GT(a.kept, b.kept);
  EXPECT_LE(a.max_error, b.max_error);
}

TEST(SparseWeights, ARowWhoseKeptWeightsCancelIsKeptWhole) {
  Weights W(2, 4);
  W << 0.6, 0.2, 0.1, 0.1,  // ordinary: only 0.6 is kept
      0.6, -0.6, 0.5, 0.5;  // kept at eps 0.55: 0.6 - 0.6 = 0, so the row stays whole
  SparsifyReport r;
  const SparseWeights S = sparsify(W, 0.55, &r);
  EXPECT_EQ(r.dense_rows, 1u);
  EXPECT_EQ(densify(S).row(1), W.row(1));
  EXPECT_NEAR(S.row(1).sum(), 1.0, 1e-15);
  EXPECT_EQ(S.coeff(0, 0), 1.0);  // 0.6 alone, scaled to the row's sum
  EXPECT_EQ(S.row(0).nonZeros(), 1);
}

TEST(SparseWeights, ABadEpsilonIsRefused) {
  const Weights W = Weights::Constant(2, 2, 0.5);
  EXPECT_THROW(sparsify(W, -1.0), std::invalid_argument);
  EXPECT_THROW(sparsify(W, std::nan("")), std::invalid_argument);
}

}  // namespace semcage
