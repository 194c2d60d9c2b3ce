#pragma once
// The weights W (#V by #C) of a session, stored as the user chose (issue 8): dense doubles (the
// default, exact), dense floats (half the memory: 4 GB for 1M x 1K, rounding 6e-8 of each
// weight) or sparse rows (only the kept entries, see sparse_weights.h). Everything the session
// does with W -- the product W C, the per-selection sums of an interactive edit, the control
// points of the parts, the heat map of one control point -- goes through this class, so a
// session never needs the dense double matrix of a float or sparse one.

#include <cstddef>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semcage/core/mean_value_coordinates.h"
#include "semcage/core/mesh.h"
#include "semcage/core/sparse_weights.h"

namespace semcage {

/// How a WeightMatrix keeps W.
enum class WeightStorage { Double, Float, Sparse };

/// "double" / "float" / "sparse".
const char* to_string(WeightStorage s);
/// The storage named "double", "float" or "sparse"; nullopt for any other name.
std::optional<WeightStorage> parse_weight_storage(const std::string& name);

/// Immutable; copies share the matrix.
class WeightMatrix {
public:
  /// Empty: 0 by 0, double storage.
  WeightMatrix();
  /// Implicit, so that computed dense weights are stored as they are.
  WeightMatrix(Weights W);
  /// Float storage.
  explicit WeightMatrix(Eigen::MatrixXf W);
  /// Takes W's contents (Eigen 3.4's SparseMatrix has no move constructor: a move would copy).
  explicit WeightMatrix(SparseWeights&& W);

  WeightStorage storage() const { return d_->storage; }
  Eigen::Index rows() const;  ///< #V
  Eigen::Index cols() const;  ///< #C
  bool empty() const { return rows() == 0 || cols() == 0; }
  /// Entries stored (rows x cols when dense) and the bytes they take.
  std::size_t stored() const;
  std::size_t bytes() const;

  /// The stored matrix; each throws std::logic_error for another storage.
  const Weights& as_double() const;
  const Eigen::MatrixXf& as_float() const;
  const SparseWeights& as_sparse() const;
  /// The dense double matrix, whatever the storage (a copy: #V x #C x 8 bytes).
  Weights to_dense() const;

  /// W(i, j), column j (#V), row i (#C) and the row sums (#V), in double; i in [0, #V), j in
  /// [0, #C); entries not stored count as 0.
  double operator()(Eigen::Index i, Eigen::Index j) const;
  Eigen::VectorXd col(Eigen::Index j) const;
  Eigen::RowVectorXd row(Eigen::Index i) const;
  Eigen::VectorXd row_sums() const;
  /// Over every entry, the entries not stored counting as 0.
  double min_coeff() const;
  double max_coeff() const;
  /// max_i W(i, j) for every j.
  Eigen::RowVectorXd column_max() const;

  /// W C (#V by 3) for C #C by 3, accumulated in double. `threads` as in parallel_for_blocks (0: all
  /// cores). Throws std::invalid_argument when C does not have #C rows.
  MatrixX3d multiply(const MatrixX3d& C, unsigned threads = 0) const;
  MatrixX3d operator*(const MatrixX3d& C) const { return multiply(C); }  ///< multiply(C) on all cores

  /// For the rows [begin, begin + P.rows()): P_i = sum_{j in S} W_ij C_j and w_i = sum_{j in S}
  /// W_ij; `in_selection` has #C entries, true for the cage vertices of S (which lists them). C is #C by
  /// 3; P (m by 3) gives the row count m and is overwritten, w is resized to m.
  void selection_sums(const std::vector<int>& S, const std::vector<char>& in_selection, const MatrixX3d& C,
                      Eigen::Index begin, Eigen::MatrixX3d& P, Eigen::VectorXd& w) const;

private:
  // Weights never change once made, so copies share them: a session made from a project holds
  // the project's matrix, not a second one.
  struct Data {
    WeightStorage storage = WeightStorage::Double;
    Weights dbl;
    Eigen::MatrixXf flt;
    SparseWeights sp;
  };
  std::shared_ptr<const Data> d_;
};

/// Bytes `storage` needs for a #V x #C matrix (sparse: for `kept_share` of the entries).
double weight_bytes(WeightStorage storage, double rows, double cols, double kept_share = 1.0);

/// W in another storage. To sparse: sparsify(W, epsilon) with its report (reproduction error
/// when `cage` and `rest_vertices` are given); from sparse to dense: zeros where entries were
/// dropped. From float or sparse storage the dense doubles are made on the way: throws
/// InputError (file "weights") when they would not fit in memory.
WeightMatrix convert_weights(const WeightMatrix& W, WeightStorage storage, double epsilon = 1e-3,
                             SparsifyReport* report = nullptr, const MatrixX3d* cage = nullptr,
                             const MatrixX3d* rest_vertices = nullptr);

/// Rows appended to a weight matrix in blocks, in order, each converted to the storage on
/// arrival: weights of a million points in float or sparse form without ever holding their dense
/// double matrix (only one block of it).
class WeightAssembler {
public:
  /// A `rows` by `cols` (#V by #C) matrix in `storage`; `epsilon` as in sparsify (sparse only).
  WeightAssembler(Eigen::Index rows, Eigen::Index cols, WeightStorage storage, double epsilon = 1e-3);
  /// The next block's dense weights (block.rows() rows); `cage` and `rest` (its rows of W C) for
  /// the sparse reproduction error, or null. Throws std::invalid_argument when the block does not have
  /// #C columns or runs past the last row.
  void append(const Weights& block, const MatrixX3d* cage = nullptr, const MatrixX3d* rest = nullptr);
  /// The whole matrix; all rows must have been appended (std::logic_error otherwise).
  WeightMatrix finish();
  /// Sparse only: the combined report of every block (diagonal 0: the caller knows the whole
  /// mesh's).
  const SparsifyReport& report() const { return report_; }

private:
  Eigen::Index rows_, cols_, next_ = 0;
  WeightStorage storage_;
  double epsilon_;
  Weights double_;
  Eigen::MatrixXf float_;
  std::deque<SparseWeights>
      blocks_;  ///< sparse: each block's rows, joined by finish() (a deque: never copied on growth)
  SparsifyReport report_;
};

}  // namespace semcage
