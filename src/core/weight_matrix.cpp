#include "semcage/core/weight_matrix.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "semcage/core/memory.h"
#include "core/parallel.h"

namespace semcage {

const char* to_string(WeightStorage s) {
  switch (s) {
    case WeightStorage::Double:
      return "double";
    case WeightStorage::Float:
      return "float";
    case WeightStorage::Sparse:
      return "sparse";
  }
  return "?";
}

std::optional<WeightStorage> parse_weight_storage(const std::string& name) {
  if (name == "double") return WeightStorage::Double;
  if (name == "float") return WeightStorage::Float;
  if (name == "sparse") return WeightStorage::Sparse;
  return std::nullopt;
}

WeightMatrix::WeightMatrix() {
  static const std::shared_ptr<const Data> empty = std::make_shared<const Data>();
  d_ = empty;
}

WeightMatrix::WeightMatrix(Weights W) {
  auto d = std::make_shared<Data>();
  d->dbl = std::move(W);
  d_ = std::move(d);
}

WeightMatrix::WeightMatrix(Eigen::MatrixXf W) {
  auto d = std::make_shared<Data>();
  d->storage = WeightStorage::Float;
  d->flt = std::move(W);
  d_ = std::move(d);
}

WeightMatrix::WeightMatrix(SparseWeights&& W) {
  auto d = std::make_shared<Data>();
  d->storage = WeightStorage::Sparse;
  d->sp.swap(W);
  d->sp.makeCompressed();
  d_ = std::move(d);
}

Eigen::Index WeightMatrix::rows() const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.rows();
    case WeightStorage::Sparse:
      return d_->sp.rows();
    default:
      return d_->dbl.rows();
  }
}

Eigen::Index WeightMatrix::cols() const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.cols();
    case WeightStorage::Sparse:
      return d_->sp.cols();
    default:
      return d_->dbl.cols();
  }
}

std::size_t WeightMatrix::stored() const {
  if (d_->storage == WeightStorage::Sparse) return static_cast<std::size_t>(d_->sp.nonZeros());
  return static_cast<std::size_t>(rows()) * static_cast<std::size_t>(cols());
}

std::size_t WeightMatrix::bytes() const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return stored() * sizeof(float);
    case WeightStorage::Sparse:
      return stored() * (sizeof(double) + sizeof(std::int64_t)) +
             static_cast<std::size_t>(rows() + 1) * sizeof(std::int64_t);
    default:
      return stored() * sizeof(double);
  }
}

namespace {
[[noreturn]] void wrong_storage(const char* wanted, WeightStorage is) {
  throw std::logic_error(std::string("WeightMatrix: asked for ") + wanted + " weights, stored as " + to_string(is));
}
}  // namespace

const Weights& WeightMatrix::as_double() const {
  if (d_->storage != WeightStorage::Double) wrong_storage("double", d_->storage);
  return d_->dbl;
}
const Eigen::MatrixXf& WeightMatrix::as_float() const {
  if (d_->storage != WeightStorage::Float) wrong_storage("float", d_->storage);
  return d_->flt;
}
const SparseWeights& WeightMatrix::as_sparse() const {
  if (d_->storage != WeightStorage::Sparse) wrong_storage("sparse", d_->storage);
  return d_->sp;
}

Weights WeightMatrix::to_dense() const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.cast<double>();
    case WeightStorage::Sparse:
      return densify(d_->sp);
    default:
      return d_->dbl;
  }
}

double WeightMatrix::operator()(Eigen::Index i, Eigen::Index j) const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt(i, j);
    case WeightStorage::Sparse:
      return d_->sp.coeff(i, j);
    default:
      return d_->dbl(i, j);
  }
}

Eigen::VectorXd WeightMatrix::col(Eigen::Index j) const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.col(j).cast<double>();
    case WeightStorage::Sparse: {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(rows());
      for (Eigen::Index i = 0; i < rows(); ++i) c(i) = d_->sp.coeff(i, j);  // binary search per row
      return c;
    }
    default:
      return d_->dbl.col(j);
  }
}

Eigen::RowVectorXd WeightMatrix::row(Eigen::Index i) const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.row(i).cast<double>();
    case WeightStorage::Sparse: {
      Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(cols());
      for (SparseWeights::InnerIterator it(d_->sp, i); it; ++it) r(it.col()) = it.value();
      return r;
    }
    default:
      return d_->dbl.row(i);
  }
}

Eigen::VectorXd WeightMatrix::row_sums() const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.cast<double>().rowwise().sum();
    case WeightStorage::Sparse: {
      Eigen::VectorXd s = Eigen::VectorXd::Zero(rows());
      for (Eigen::Index i = 0; i < rows(); ++i)
        for (SparseWeights::InnerIterator it(d_->sp, i); it; ++it) s(i) += it.value();
      return s;
    }
    default:
      return d_->dbl.rowwise().sum();
  }
}

double WeightMatrix::min_coeff() const {
  if (empty()) return 0.0;
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.minCoeff();
    case WeightStorage::Sparse: {
      double m = stored() < static_cast<std::size_t>(rows() * cols()) ? 0.0 : std::numeric_limits<double>::infinity();
      for (Eigen::Index k = 0; k < d_->sp.nonZeros(); ++k) m = std::min(m, d_->sp.valuePtr()[k]);
      return m;
    }
    default:
      return d_->dbl.minCoeff();
  }
}

double WeightMatrix::max_coeff() const {
  if (empty()) return 0.0;
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.maxCoeff();
    case WeightStorage::Sparse: {
      double m = stored() < static_cast<std::size_t>(rows() * cols()) ? 0.0 : -std::numeric_limits<double>::infinity();
      for (Eigen::Index k = 0; k < d_->sp.nonZeros(); ++k) m = std::max(m, d_->sp.valuePtr()[k]);
      return m;
    }
    default:
      return d_->dbl.maxCoeff();
  }
}

Eigen::RowVectorXd WeightMatrix::column_max() const {
  switch (d_->storage) {
    case WeightStorage::Float:
      return d_->flt.colwise().maxCoeff().cast<double>();
    case WeightStorage::Sparse: {
      // A column with fewer entries than rows has an implicit 0 somewhere.
      Eigen::RowVectorXd m = Eigen::RowVectorXd::Constant(cols(), -std::numeric_limits<double>::infinity());
      std::vector<Eigen::Index> count(static_cast<std::size_t>(cols()), 0);
      for (Eigen::Index i = 0; i < rows(); ++i)
        for (SparseWeights::InnerIterator it(d_->sp, i); it; ++it) {
          m(it.col()) = std::max(m(it.col()), it.value());
          ++count[static_cast<std::size_t>(it.col())];
        }
      for (Eigen::Index j = 0; j < cols(); ++j)
        if (count[static_cast<std::size_t>(j)] < rows()) m(j) = std::max(m(j), 0.0);
      return m;
    }
    default:
      return d_->dbl.colwise().maxCoeff();
  }
}

MatrixX3d WeightMatrix::multiply(const MatrixX3d& C, unsigned threads) const {
  if (C.rows() != cols())
    throw std::invalid_argument("WeightMatrix::multiply: " + std::to_string(cols()) + " columns, C has " +
                                std::to_string(C.rows()) + " rows");
  MatrixX3d V(rows(), 3);
  parallel_for_blocks(
      rows(),
      [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        const Eigen::Index m = e - b;
        switch (d_->storage) {
          case WeightStorage::Float: {
            // In blocks of rows, widened to double: the products are summed as exactly as the
            // double matrix's (the weights themselves carry float rounding).
            constexpr Eigen::Index kBlock = 1024;
            for (Eigen::Index s = b; s < e; s += kBlock) {
              const Eigen::Index k = std::min<Eigen::Index>(kBlock, e - s);
              V.middleRows(s, k).noalias() = d_->flt.middleRows(s, k).cast<double>() * C;
            }
            break;
          }
          case WeightStorage::Sparse:
            for (Eigen::Index i = b; i < e; ++i) {
              Eigen::RowVector3d v = Eigen::RowVector3d::Zero();
              for (SparseWeights::InnerIterator it(d_->sp, i); it; ++it) v += it.value() * C.row(it.col());
              V.row(i) = v;
            }
            break;
          default:
            V.middleRows(b, m).noalias() = d_->dbl.middleRows(b, m) * C;
        }
      },
      threads, 4096);
  return V;
}

void WeightMatrix::selection_sums(const std::vector<int>& S, const std::vector<char>& in_selection, const MatrixX3d& C,
                                  Eigen::Index begin, Eigen::MatrixX3d& P, Eigen::VectorXd& w) const {
  const Eigen::Index m = P.rows();
  P.setZero();
  w.setZero(m);
  switch (d_->storage) {
    case WeightStorage::Float:
      for (const int j : S) {
        const Eigen::VectorXd col = d_->flt.col(j).segment(begin, m).cast<double>();
        P.noalias() += col * C.row(j);
        w += col;
      }
      break;
    case WeightStorage::Sparse:
      for (Eigen::Index k = 0; k < m; ++k)
        for (SparseWeights::InnerIterator it(d_->sp, begin + k); it; ++it)
          if (in_selection[static_cast<std::size_t>(it.col())]) {
            P.row(k) += it.value() * C.row(it.col());
            w(k) += it.value();
          }
      break;
    default:
      for (const int j : S) {
        const auto col = d_->dbl.col(j).segment(begin, m);
        P.noalias() += col * C.row(j);
        w += col;
      }
  }
}

double weight_bytes(WeightStorage storage, double rows, double cols, double kept_share) {
  switch (storage) {
    case WeightStorage::Float:
      return rows * cols * 4.0;
    case WeightStorage::Sparse:
      return rows * cols * kept_share * 16.0 + (rows + 1) * 8.0;
    default:
      return rows * cols * 8.0;
  }
}

WeightMatrix convert_weights(const WeightMatrix& W, WeightStorage storage, double epsilon, SparsifyReport* report,
                             const MatrixX3d* cage, const MatrixX3d* rest_vertices) {
  if (storage == W.storage() && storage != WeightStorage::Sparse) return W;
  // Every conversion but from double goes through the dense doubles: refused before they are
  // made when they would not fit.
  if (W.storage() != WeightStorage::Double)
    require_memory(weight_bytes(WeightStorage::Double, double(W.rows()), double(W.cols())),
                   std::to_string(W.rows()) + " x " + std::to_string(W.cols()) + " dense doubles to convert " +
                       to_string(W.storage()) + " weights to " + to_string(storage),
                   "weights");
  switch (storage) {
    case WeightStorage::Double:
      return W.to_dense();
    case WeightStorage::Float:
      return W.storage() == WeightStorage::Double ? WeightMatrix(Eigen::MatrixXf(W.as_double().cast<float>()))
                                                  : WeightMatrix(Eigen::MatrixXf(W.to_dense().cast<float>()));
    case WeightStorage::Sparse:
      if (W.storage() == WeightStorage::Double)
        return WeightMatrix(sparsify(W.as_double(), epsilon, report, cage, rest_vertices));
      return WeightMatrix(sparsify(W.to_dense(), epsilon, report, cage, rest_vertices));
  }
  return W;
}

WeightAssembler::WeightAssembler(Eigen::Index rows, Eigen::Index cols, WeightStorage storage, double epsilon)
    : rows_(rows), cols_(cols), storage_(storage), epsilon_(epsilon) {
  if (storage_ == WeightStorage::Double) {
    double_.resize(rows, cols);
    advise_huge_pages(double_.data(), static_cast<std::size_t>(double_.size()) * sizeof(double));
  }
  if (storage_ == WeightStorage::Float) {
    float_.resize(rows, cols);
    advise_huge_pages(float_.data(), static_cast<std::size_t>(float_.size()) * sizeof(float));
  }
  report_.epsilon = epsilon;
}

void WeightAssembler::append(const Weights& block, const MatrixX3d* cage, const MatrixX3d* rest) {
  const Eigen::Index m = block.rows();
  if (block.cols() != cols_ || next_ + m > rows_)
    throw std::invalid_argument("WeightAssembler::append: a " + std::to_string(m) + " x " +
                                std::to_string(block.cols()) + " block does not fit at row " + std::to_string(next_) +
                                " of " + std::to_string(rows_) + " x " + std::to_string(cols_));
  switch (storage_) {
    case WeightStorage::Double:
      double_.middleRows(next_, m) = block;
      break;
    case WeightStorage::Float:
      float_.middleRows(next_, m) = block.cast<float>();
      break;
    case WeightStorage::Sparse: {
      SparsifyReport r;
      SparseWeights S = sparsify(block, epsilon_, &r, cage, rest);
      blocks_.emplace_back().swap(S);  // swapped in: SparseMatrix has no move constructor
      report_.kept += r.kept;
      report_.total += r.total;
      report_.dense_rows += r.dense_rows;
      report_.max_error = std::max(report_.max_error, r.max_error);
      break;
    }
  }
  next_ += m;
}

WeightMatrix WeightAssembler::finish() {
  if (next_ != rows_)
    throw std::logic_error("WeightAssembler::finish: " + std::to_string(next_) + " of " + std::to_string(rows_) +
                           " rows appended");
  switch (storage_) {
    case WeightStorage::Double:
      return WeightMatrix(std::move(double_));
    case WeightStorage::Float:
      return WeightMatrix(std::move(float_));
    case WeightStorage::Sparse: {
      // One allocation at the final size; each block is freed once copied (at most the blocks
      // and the whole are held at once: twice the sparse matrix, briefly).
      Eigen::Index nnz = 0;
      for (const auto& b : blocks_) nnz += b.nonZeros();
      SparseWeights S(rows_, cols_);
      S.resizeNonZeros(nnz);
      Eigen::Index row = 0, at = 0;
      S.outerIndexPtr()[0] = 0;
      for (auto& b : blocks_) {
        for (Eigen::Index i = 0; i < b.rows(); ++i) S.outerIndexPtr()[row + i + 1] = at + b.outerIndexPtr()[i + 1];
        std::copy(b.innerIndexPtr(), b.innerIndexPtr() + b.nonZeros(), S.innerIndexPtr() + at);
        std::copy(b.valuePtr(), b.valuePtr() + b.nonZeros(), S.valuePtr() + at);
        row += b.rows();
        at += b.nonZeros();
        SparseWeights().swap(b);  // frees it (an assignment would keep its capacity)
      }
      blocks_.clear();
      return WeightMatrix(std::move(S));
    }
  }
  return {};
}

}  // namespace semcage
