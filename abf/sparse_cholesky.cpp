#include "abf/sparse_cholesky.h"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "seams/errors.h"

namespace abf {

BlockPattern block_pattern(int nodes, const Eigen::MatrixXi& edges) {
  if (nodes < 0) throw std::invalid_argument("abf::block_pattern: negative node count");
  const int num_edges = static_cast<int>(edges.rows());
  // Per higher node, the edges to lower nodes (counting sort by the higher node).
  std::vector<int> count(nodes + 1, 0);
  for (int e = 0; e < num_edges; ++e) {
    const int i = edges(e, 0), j = edges(e, 1);
    if (i < 0 || j < 0) continue;
    if (i >= nodes || j >= nodes || i == j)
      throw std::invalid_argument("abf::block_pattern: bad edge " + std::to_string(e) + " (" +
                                  std::to_string(i) + ", " + std::to_string(j) + ")");
    ++count[std::max(i, j) + 1];
  }
  for (int v = 0; v < nodes; ++v) count[v + 1] += count[v];
  std::vector<int> lower_edges(count[nodes]);
  {
    std::vector<int> fill(count.begin(), count.end() - 1);
    for (int e = 0; e < num_edges; ++e) {
      const int i = edges(e, 0), j = edges(e, 1);
      if (i < 0 || j < 0) continue;
      lower_edges[fill[std::max(i, j)]++] = e;
    }
  }
  auto lower_node = [&](int e) { return std::min(edges(e, 0), edges(e, 1)); };

  BlockPattern pattern;
  SymmetricSparse& A = pattern.matrix;
  A.n = 2 * nodes;
  A.col_start.assign(A.n + 1, 0);
  pattern.diag_pos.resize(nodes, 2);
  pattern.edge_pos = Eigen::MatrixXi::Constant(num_edges, 2, -1);
  // Column 2j holds 2 rows per lower neighbour + 1 diagonal row; column 2j+1 one more.
  for (int j = 0; j < nodes; ++j) {
    const int lower = count[j + 1] - count[j];
    A.col_start[2 * j + 1] = A.col_start[2 * j] + 2 * lower + 1;
    A.col_start[2 * j + 2] = A.col_start[2 * j + 1] + 2 * lower + 2;
  }
  A.row.resize(A.col_start[A.n]);
  A.value.assign(A.col_start[A.n], 0.0);
  for (int j = 0; j < nodes; ++j) {
    auto begin = lower_edges.begin() + count[j], end = lower_edges.begin() + count[j + 1];
    std::sort(begin, end, [&](int a, int b) { return lower_node(a) < lower_node(b); });
    int p0 = A.col_start[2 * j], p1 = A.col_start[2 * j + 1];
    int previous = -1;
    for (auto it = begin; it != end; ++it) {
      const int i = lower_node(*it);
      if (i == previous)
        throw std::invalid_argument("abf::block_pattern: repeated edge (" + std::to_string(i) +
                                    ", " + std::to_string(j) + ")");
      previous = i;
      pattern.edge_pos(*it, 0) = p0;
      pattern.edge_pos(*it, 1) = p1;
      A.row[p0++] = 2 * i;
      A.row[p0++] = 2 * i + 1;
      A.row[p1++] = 2 * i;
      A.row[p1++] = 2 * i + 1;
    }
    pattern.diag_pos(j, 0) = p0;
    A.row[p0] = 2 * j;
    pattern.diag_pos(j, 1) = p1;
    A.row[p1] = 2 * j;
    A.row[p1 + 1] = 2 * j + 1;
  }
  return pattern;
}

void add_edge_block(BlockPattern& pattern, const Eigen::MatrixXi& edges, int e,
                    const Eigen::Matrix2d& B) {
  double* value = pattern.matrix.value.data();
  const int p0 = pattern.edge_pos(e, 0), p1 = pattern.edge_pos(e, 1);
  if (edges(e, 0) < edges(e, 1)) {  // stored block is B itself
    value[p0] += B(0, 0);
    value[p0 + 1] += B(1, 0);
    value[p1] += B(0, 1);
    value[p1 + 1] += B(1, 1);
  } else {  // stored block is B^T
    value[p0] += B(0, 0);
    value[p0 + 1] += B(0, 1);
    value[p1] += B(1, 0);
    value[p1 + 1] += B(1, 1);
  }
}

void add_node_block(BlockPattern& pattern, int i, const Eigen::Matrix2d& B) {
  double* value = pattern.matrix.value.data();
  value[pattern.diag_pos(i, 0)] += B(0, 0);
  value[pattern.diag_pos(i, 1)] += B(0, 1);
  value[pattern.diag_pos(i, 1) + 1] += B(1, 1);
}

Eigen::VectorXd multiply(const SymmetricSparse& A, const Eigen::VectorXd& x) {
  if (x.size() != A.n) throw std::invalid_argument("abf::multiply: vector size differs from n");
  Eigen::VectorXd y = Eigen::VectorXd::Zero(A.n);
  for (int j = 0; j < A.n; ++j) {
    double yj = 0.0;
    const double xj = x(j);
    for (int p = A.col_start[j]; p < A.col_start[j + 1]; ++p) {
      const int i = A.row[p];
      const double v = A.value[p];
      y(i) += v * xj;
      if (i != j) yj += v * x(i);
    }
    y(j) += yj;
  }
  return y;
}

struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  int n = 0;
  int nnz = 0;
  bool factorized = false;
  bool empty = false;  // a 0 x 0 system: nothing for CHOLMOD to do

  Impl() {
    cholmod_start(&common);
    common.print = 0;
    common.error_handler = nullptr;
    // AMD, then METIS if AMD's fill is poor (CHOLMOD's default strategy), supernodal
    // when the factor is dense enough to profit from BLAS.
    common.supernodal = CHOLMOD_AUTO;
    common.final_ll = 1;  // LL^T: a non-positive pivot is reported (LDL^T would accept it)
  }
  ~Impl() {
    if (factor) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }

  // A CHOLMOD view of A's arrays (no copy). CHOLMOD does not write through it.
  cholmod_sparse view(const SymmetricSparse& A) {
    cholmod_sparse s{};
    s.nrow = s.ncol = static_cast<size_t>(A.n);
    s.nzmax = A.row.size();
    s.p = const_cast<int*>(A.col_start.data());
    s.i = const_cast<int*>(A.row.data());
    s.x = const_cast<double*>(A.value.data());
    s.stype = 1;  // upper triangle stored
    s.itype = CHOLMOD_INT;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
  }

  void check(const char* what) const {
    if (common.status == CHOLMOD_OK) return;
    std::string reason;
    switch (common.status) {
      case CHOLMOD_NOT_POSDEF: reason = "matrix not positive definite"; break;
      case CHOLMOD_OUT_OF_MEMORY: reason = "out of memory"; break;
      case CHOLMOD_TOO_LARGE: reason = "problem too large"; break;
      case CHOLMOD_INVALID: reason = "invalid input"; break;
      case CHOLMOD_DSMALL: reason = "diagonal entry tiny"; break;
      default: reason = "status " + std::to_string(common.status); break;
    }
    if (common.status == CHOLMOD_DSMALL) return;  // a warning only; the solve checks finiteness
    throw seams::SolverFailure(std::string("abf::SparseCholesky::") + what + ": CHOLMOD " + reason +
                               " (n = " + std::to_string(n) + ")");
  }
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::analyzed() const { return impl_->factor != nullptr || impl_->empty; }

double SparseCholesky::factor_nonzeros() const { return impl_->empty ? 0.0 : impl_->common.lnz; }

void SparseCholesky::analyze(const SymmetricSparse& A) {
  Impl& m = *impl_;
  if (m.factor) cholmod_free_factor(&m.factor, &m.common);
  m.factorized = false;
  m.empty = false;
  m.n = A.n;
  m.nnz = A.nonzeros();
  if (static_cast<int>(A.col_start.size()) != A.n + 1 || A.col_start[A.n] != m.nnz)
    throw std::invalid_argument("abf::SparseCholesky::analyze: inconsistent matrix arrays");
  m.empty = A.n == 0;
  if (m.empty) return;
  cholmod_sparse s = m.view(A);
  m.factor = cholmod_analyze(&s, &m.common);
  if (!m.factor) {
    m.check("analyze");
    throw seams::SolverFailure("abf::SparseCholesky::analyze: CHOLMOD returned no factor");
  }
  m.check("analyze");
}

void SparseCholesky::factorize(const SymmetricSparse& A) {
  Impl& m = *impl_;
  if (A.n == 0 && m.empty) {
    m.factorized = true;
    return;
  }
  if (!m.factor) throw std::logic_error("abf::SparseCholesky::factorize: analyze() first");
  if (A.n != m.n || A.nonzeros() != m.nnz)
    throw std::invalid_argument("abf::SparseCholesky::factorize: pattern differs from analyze()");
  m.factorized = false;
  cholmod_sparse s = m.view(A);
  cholmod_factorize(&s, m.factor, &m.common);
  if (m.common.status == CHOLMOD_NOT_POSDEF)
    throw seams::SolverFailure("abf::SparseCholesky::factorize: matrix not positive definite at column " +
                               std::to_string(m.factor->minor) + " of " + std::to_string(m.n));
  m.check("factorize");
  m.factorized = true;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  Impl& m = *impl_;
  if (!m.factorized) throw seams::SolverFailure("abf::SparseCholesky::solve: no factorization");
  if (b.size() != m.n) throw std::invalid_argument("abf::SparseCholesky::solve: rhs size differs from n");
  Eigen::VectorXd x(m.n);
  if (m.n == 0) return x;
  cholmod_dense rhs{};
  rhs.nrow = static_cast<size_t>(m.n);
  rhs.ncol = 1;
  rhs.nzmax = static_cast<size_t>(m.n);
  rhs.d = static_cast<size_t>(m.n);
  rhs.x = const_cast<double*>(b.data());
  rhs.xtype = CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* sol = cholmod_solve(CHOLMOD_A, m.factor, &rhs, &m.common);
  if (!sol) {
    m.check("solve");
    throw seams::SolverFailure("abf::SparseCholesky::solve: CHOLMOD returned no solution");
  }
  const double* xs = static_cast<const double*>(sol->x);
  std::copy(xs, xs + m.n, x.data());
  cholmod_free_dense(&sol, &m.common);
  m.check("solve");
  if (!x.allFinite()) throw seams::SolverFailure("abf::SparseCholesky::solve: non-finite solution");
  return x;
}

}  // namespace abf
