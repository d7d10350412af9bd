#include "abf/sparse_cholesky.h"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include "abf/coordinate_dissection.h"
#include "abf/tree_solve.h"
#include "seams/mesh/errors.h"

namespace abf {

namespace {

// Per node j, the edges {i, j} with i < j, sorted by i: edges[start[j] .. start[j+1]).
struct LowerEdges {
  std::vector<int> start;
  std::vector<int> edge;
};

LowerEdges lower_edges(int nodes, const Eigen::MatrixXi& edges, const char* who) {
  if (nodes < 0) throw std::invalid_argument(std::string(who) + ": negative node count");
  const int num_edges = static_cast<int>(edges.rows());
  LowerEdges lower;
  // Counting sort by the higher node.
  lower.start.assign(nodes + 1, 0);
  for (int e = 0; e < num_edges; ++e) {
    const int i = edges(e, 0), j = edges(e, 1);
    if (i < 0 || j < 0) continue;
    if (i >= nodes || j >= nodes || i == j)
      throw std::invalid_argument(std::string(who) + ": bad edge " + std::to_string(e) + " (" +
                                  std::to_string(i) + ", " + std::to_string(j) + ")");
    ++lower.start[std::max(i, j) + 1];
  }
  for (int v = 0; v < nodes; ++v) lower.start[v + 1] += lower.start[v];
  lower.edge.resize(lower.start[nodes]);
  std::vector<int> fill(lower.start.begin(), lower.start.end() - 1);
  for (int e = 0; e < num_edges; ++e) {
    const int i = edges(e, 0), j = edges(e, 1);
    if (i < 0 || j < 0) continue;
    lower.edge[fill[std::max(i, j)]++] = e;
  }
  auto lower_node = [&](int e) { return std::min(edges(e, 0), edges(e, 1)); };
  for (int j = 0; j < nodes; ++j) {
    auto begin = lower.edge.begin() + lower.start[j], end = lower.edge.begin() + lower.start[j + 1];
    std::sort(begin, end, [&](int a, int b) { return lower_node(a) < lower_node(b); });
    for (auto it = begin; it != end && it + 1 != end; ++it)
      if (lower_node(*it) == lower_node(*(it + 1)))
        throw std::invalid_argument(std::string(who) + ": repeated edge (" + std::to_string(lower_node(*it)) +
                                    ", " + std::to_string(j) + ")");
  }
  return lower;
}

// METIS keeps its random generator in globals that every call seeds: two orderings at once
// (charts or seam searches side by side) garble each other's sequence, and the same graph
// took three different fills in one command. One at a time, an ordering is reproducible.
std::mutex metis_mutex;

template <class Analyze>
auto metis_analysis(Analyze& analyze_with) {
  std::lock_guard<std::mutex> lock(metis_mutex);
  return analyze_with(CHOLMOD_METIS, nullptr);
}

}  // namespace

BlockPattern block_pattern(int nodes, const Eigen::MatrixXi& edges) {
  const LowerEdges lower = lower_edges(nodes, edges, "abf::block_pattern");
  auto lower_node = [&](int e) { return std::min(edges(e, 0), edges(e, 1)); };

  BlockPattern pattern;
  SymmetricSparse& A = pattern.matrix;
  A.n = 2 * nodes;
  A.block_size = 2;
  A.col_start.assign(A.n + 1, 0);
  pattern.diag_pos.resize(nodes, 2);
  pattern.edge_pos = Eigen::MatrixXi::Constant(edges.rows(), 2, -1);
  // Column 2j holds 2 rows per lower neighbour + 1 diagonal row; column 2j+1 one more.
  for (int j = 0; j < nodes; ++j) {
    const int count = lower.start[j + 1] - lower.start[j];
    A.col_start[2 * j + 1] = A.col_start[2 * j] + 2 * count + 1;
    A.col_start[2 * j + 2] = A.col_start[2 * j + 1] + 2 * count + 2;
  }
  A.row.resize(A.col_start[A.n]);
  A.value.assign(A.col_start[A.n], 0.0);
  for (int j = 0; j < nodes; ++j) {
    int p0 = A.col_start[2 * j], p1 = A.col_start[2 * j + 1];
    for (int q = lower.start[j]; q < lower.start[j + 1]; ++q) {
      const int e = lower.edge[q], i = lower_node(e);
      pattern.edge_pos(e, 0) = p0;
      pattern.edge_pos(e, 1) = p1;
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

HermitianPattern hermitian_pattern(int nodes, const Eigen::MatrixXi& edges) {
  const LowerEdges lower = lower_edges(nodes, edges, "abf::hermitian_pattern");
  HermitianPattern pattern;
  SymmetricSparse& A = pattern.matrix;
  A.n = nodes;
  A.is_complex = true;
  A.col_start.assign(nodes + 1, 0);
  for (int j = 0; j < nodes; ++j) A.col_start[j + 1] = A.col_start[j] + (lower.start[j + 1] - lower.start[j]) + 1;
  A.row.resize(A.col_start[nodes]);
  A.value.assign(2 * A.col_start[nodes], 0.0);
  pattern.diag_pos.resize(nodes);
  pattern.edge_pos.assign(edges.rows(), -1);
  for (int j = 0; j < nodes; ++j) {
    int p = A.col_start[j];
    for (int q = lower.start[j]; q < lower.start[j + 1]; ++q) {
      const int e = lower.edge[q];
      pattern.edge_pos[e] = p;
      A.row[p++] = std::min(edges(e, 0), edges(e, 1));
    }
    pattern.diag_pos[j] = p;
    A.row[p] = j;
  }
  return pattern;
}

void add_edge_value(HermitianPattern& pattern, const Eigen::MatrixXi& edges, int e, std::complex<double> z) {
  // The stored entry is (lower, higher): z itself when edge e is listed lower node first.
  if (edges(e, 0) > edges(e, 1)) z = std::conj(z);
  double* value = pattern.matrix.value.data() + 2 * pattern.edge_pos[e];
  value[0] += z.real();
  value[1] += z.imag();
}

void add_node_value(HermitianPattern& pattern, int i, double value) {
  pattern.matrix.value[2 * pattern.diag_pos[i]] += value;
}

Eigen::MatrixXi unknown_edges(const Eigen::MatrixXi& EV, const std::vector<int>& id) {
  Eigen::MatrixXi edges(EV.rows(), 2);
  for (int e = 0; e < EV.rows(); ++e) {
    const int a = id[EV(e, 0)], b = id[EV(e, 1)];
    edges(e, 0) = (a >= 0 && b >= 0) ? a : -1;
    edges(e, 1) = (a >= 0 && b >= 0) ? b : -1;
  }
  return edges;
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
  if (A.is_complex) throw std::invalid_argument("abf::multiply: real matrices only");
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

// A CHOLMOD view of compressed-column int arrays (no copy; CHOLMOD does not write through
// it): stype 1 for a symmetric matrix's upper triangle, 0 for a general one; no values
// (x null) for a pattern.
cholmod_sparse csc_view(size_t nrow, size_t ncol, size_t nonzeros, const int* p, const int* i, const double* x,
                        int stype, int xtype) {
  cholmod_sparse s{};
  s.nrow = nrow;
  s.ncol = ncol;
  s.nzmax = nonzeros;
  s.p = const_cast<int*>(p);
  s.i = const_cast<int*>(i);
  s.x = const_cast<double*>(x);
  s.stype = stype;
  s.itype = CHOLMOD_INT;
  s.xtype = x ? xtype : CHOLMOD_PATTERN;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  cholmod_factor* modified = nullptr;  // simplicial LDL^T copy of factor, once rows changed
  std::vector<int> position;           // A's index -> the factor's (permuted) index
  std::vector<double> path_entries;    // per permuted column: entries of L on its etree path
  std::vector<int> etree_parent;       // per permuted column: its elimination-tree parent, -1 at roots
  std::vector<int> column_entries;     // per permuted column: its entries in the analyzed factor
  std::optional<TreeSplit> tree_split;  // of the etree, for the modified factor's solves
  std::optional<SupernodalSplit> supernodal_split;  // of the supernodes, for the factor's own solves
  std::vector<int> row_mark;           // per permuted column: the last row_pattern call that took it
  int row_calls = 0;
  int n = 0;
  int nnz = 0;
  bool factorized = false;
  bool empty = false;  // a 0 x 0 system: nothing for CHOLMOD to do
  bool complex = false;

  explicit Impl(FactorUse use) {
    cholmod_start(&common);
    common.print = 0;
    common.error_handler = nullptr;
    // AMD, then METIS if AMD's fill is poor (CHOLMOD's default strategy), supernodal
    // when the factor is dense enough to profit from BLAS.
    common.supernodal = CHOLMOD_AUTO;
    common.final_ll = 1;  // LL^T: a non-positive pivot is reported (LDL^T would accept it)
    // Coarser supernodes than CHOLMOD's defaults (nrelax 4/16/48, zrelax 0.8/0.1/0.05): each
    // descendant update is two BLAS calls and two OpenMP regions, and mesh supernodes are small.
    // Measured in bench/abf_bench, two interleaved runs each: 1M grid 11.9-13.0 -> 10.7-10.8 s,
    // 1M hemisphere 12.1-15.2 -> 11.4 s, igea 6.5 -> 5.1 s, stanford-bunny 1.65 -> 1.2 s,
    // for a factor 11% larger (1M grid peak RSS 1.49 -> 1.66 GB).
    // A factor whose rows are modified keeps CHOLMOD's defaults: its simplicial copy, which
    // every modification and solve then streams, keeps each zero the coarser supernodes add.
    if (use == FactorUse::row_modifications) return;
    common.nrelax[0] = 8;
    common.nrelax[1] = 32;
    common.nrelax[2] = 96;
    common.zrelax[0] = 0.9;
    common.zrelax[1] = 0.2;
    common.zrelax[2] = 0.1;
  }
  ~Impl() {
    drop_modified();
    if (factor) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }

  // A fill-reducing permutation of a graph given as the upper-triangle pattern of its
  // adjacency (col_start, rows): AMD (fast, best on small meshes), and from dissection_from
  // nodes on also a nested dissection, keeping the one with less fill. With positions that
  // dissection is coordinate_dissection's when its fill is below kGeometricGain times AMD's
  // (1M-face grid: 0.82, hemisphere 0.79; METIS 0.81 and 0.71, in 3 s against under 1 s
  // for AMD and the dissection together), else METIS's.
  std::vector<int> order_graph(int nodes, std::vector<int>& col_start, std::vector<int>& rows,
                               const Eigen::MatrixXd& positions, int dissection_from) {
    constexpr double kGeometricGain = 0.9;
    cholmod_sparse g = csc_view(static_cast<size_t>(nodes), static_cast<size_t>(nodes), rows.size(), col_start.data(),
                                rows.data(), nullptr, 1, CHOLMOD_PATTERN);
    // The symbolic analysis of one ordering: its (postordered) permutation and fill.
    auto analyze_with = [&](int ordering, int* given) {
      common.nmethods = 1;
      common.method[0].ordering = ordering;
      cholmod_factor* symbolic = given ? cholmod_analyze_p(&g, given, nullptr, 0, &common)
                                       : cholmod_analyze(&g, &common);
      if (!symbolic) {
        check("analyze");
        throw mesh::SolverFailure("abf::SparseCholesky: CHOLMOD returned no node ordering");
      }
      const int* perm = static_cast<const int*>(symbolic->Perm);
      std::pair<std::vector<int>, double> result(std::vector<int>(perm, perm + nodes), common.lnz);
      cholmod_free_factor(&symbolic, &common);
      return result;
    };
    auto amd = analyze_with(CHOLMOD_AMD, nullptr);
    if (nodes < dissection_from) return amd.first;
    if (positions.rows() == nodes && positions.allFinite()) {  // NaN would break the median split
      std::vector<int> adjacency_start(nodes + 1, 0), adjacency(2 * rows.size());
      for (int j = 0; j < nodes; ++j)
        for (int p = col_start[j]; p < col_start[j + 1]; ++p)
          if (rows[p] != j) ++adjacency_start[rows[p] + 1], ++adjacency_start[j + 1];
      for (int v = 0; v < nodes; ++v) adjacency_start[v + 1] += adjacency_start[v];
      std::vector<int> fill(adjacency_start.begin(), adjacency_start.end() - 1);
      for (int j = 0; j < nodes; ++j)
        for (int p = col_start[j]; p < col_start[j + 1]; ++p)
          if (rows[p] != j) adjacency[fill[rows[p]]++] = j, adjacency[fill[j]++] = rows[p];
      std::vector<int> sets = coordinate_dissection(adjacency_start, adjacency, positions);
      std::vector<int> camd_perm(nodes);
      if (cholmod_camd(&g, nullptr, 0, sets.data(), camd_perm.data(), &common)) {
        auto geometric = analyze_with(CHOLMOD_GIVEN, camd_perm.data());
        if (geometric.second <= kGeometricGain * amd.second) return geometric.first;
      }
    }
    auto metis = metis_analysis(analyze_with);
    return metis.second < amd.second ? metis.first : amd.first;
  }

  // The node graph of A (one node per block of block_size unknowns), ordered.
  std::vector<int> order_nodes(const SymmetricSparse& A) {
    const int b = A.block_size, nodes = A.n / b;
    std::vector<int> col_start(nodes + 1, 0), rows;
    rows.reserve(A.row.size() / (b * b) + nodes);
    for (int j = 0; j < nodes; ++j) {
      for (int p = A.col_start[j * b]; p < A.col_start[j * b + 1]; ++p)
        if (A.row[p] % b == 0) rows.push_back(A.row[p] / b);
      col_start[j + 1] = static_cast<int>(rows.size());
    }
    return order_graph(nodes, col_start, rows, Eigen::MatrixXd(), kDissectionFromNodes);
  }

  // A CHOLMOD view of A's arrays (no copy). CHOLMOD does not write through it.
  cholmod_sparse view(const SymmetricSparse& A) {
    return csc_view(static_cast<size_t>(A.n), static_cast<size_t>(A.n), A.row.size(), A.col_start.data(), A.row.data(),
                    A.value.data(), 1, A.is_complex ? CHOLMOD_COMPLEX : CHOLMOD_REAL);
  }

  void drop_modified() {
    if (modified) cholmod_free_factor(&modified, &common);
  }

  // The etree path costs of the factor's pattern (fixed by analyze()): a rank-1 update
  // starting at column k touches every column on the path from k to its root.
  void compute_path_entries() {
    const int* perm = static_cast<const int*>(factor->Perm);
    position.assign(n, 0);
    for (int k = 0; k < n; ++k) position[perm[k]] = k;
    std::vector<int> parent(n, -1), count(n, 1);
    if (factor->is_super) {
      const int* super = static_cast<const int*>(factor->super);
      const int* pi = static_cast<const int*>(factor->pi);
      const int* rows = static_cast<const int*>(factor->s);
      for (size_t s = 0; s < factor->nsuper; ++s) {
        const int first = super[s], last = super[s + 1], nrows = pi[s + 1] - pi[s];
        for (int j = first; j < last; ++j) {
          count[j] = nrows - (j - first);
          parent[j] = j + 1 < last ? j + 1 : (nrows > last - first ? rows[pi[s] + (last - first)] : -1);
        }
      }
    } else {
      const int* p = static_cast<const int*>(factor->p);
      const int* rows = static_cast<const int*>(factor->i);
      const int* nz = static_cast<const int*>(factor->nz);
      for (int j = 0; j < n; ++j) {
        count[j] = nz[j];
        for (int q = p[j]; q < p[j] + nz[j]; ++q)
          if (rows[q] > j && (parent[j] < 0 || rows[q] < parent[j])) parent[j] = rows[q];
      }
    }
    path_entries.assign(n, 0.0);
    for (int j = n - 1; j >= 0; --j) path_entries[j] = count[j] + (parent[j] >= 0 ? path_entries[parent[j]] : 0.0);
    etree_parent = std::move(parent);
    column_entries = std::move(count);
    row_mark.assign(n, -1);
  }

  // The columns j < k of row k of L, from the (unpermuted) pattern of A's row: the union of
  // the etree paths from each such entry up to k (the row subtree).
  std::vector<int> row_pattern(int k, const std::vector<int>& a_row) {
    std::vector<int> out;
    const int call = ++row_calls;
    for (int w : a_row) {
      for (int j = position.at(w); j >= 0 && j < k && row_mark[j] != call; j = etree_parent[j]) {
        row_mark[j] = call;
        out.push_back(j);
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  // The splits of the solves are made when the factor is (the first modification, the
  // first factorization), so that solve() only reads: a const object may solve from several
  // threads at once.
  void split_modified_tree() {
    constexpr double kPieceEntries = 1e5;  // a subtree's task streams at least this many entries
    constexpr int kMaxPieces = 32;
    if (position.empty()) compute_path_entries();
    if (!tree_split) tree_split = split_tree(etree_parent, column_entries, kPieceEntries, kMaxPieces);
  }
  SupernodalColumns supernodal_columns() const {
    return {static_cast<int>(factor->nsuper), static_cast<const int*>(factor->super),
            static_cast<const int*>(factor->pi),    static_cast<const int*>(factor->px),
            static_cast<const int*>(factor->s),     static_cast<const double*>(factor->x)};
  }
  void split_supernodes_once() {
    // A subtree's task streams at least this many entries, so a factor splits only above
    // them: smaller ones solve in milliseconds, and CHOLMOD's kernels keep their results to
    // the bit (from 0.2M entries the split's other round-off sent spot's seam search down
    // another path, at 3 ABF++ solves a chart).
    constexpr double kPieceEntries = 1e6;
    constexpr int kMaxPieces = 32;
    if (supernodal_split || complex || !factor->is_super || !factor->is_ll) return;
    supernodal_split = split_supernodes(supernodal_columns(), kPieceEntries, kMaxPieces);
  }

  // x = A^-1 b by solve(y) in the factor's own order (y = P b; x = P^T y); nothing when solve
  // declines.
  template <typename Solve>
  std::optional<Eigen::VectorXd> in_factor_order(const Eigen::VectorXd& b, const cholmod_factor* L,
                                                 Solve solve) const {
    const int* perm = static_cast<const int*>(L->Perm);
    std::vector<double> y(n);
    for (int k = 0; k < n; ++k) y[k] = b(perm[k]);
    if (!solve(y)) return std::nullopt;
    Eigen::VectorXd x(n);
    for (int k = 0; k < n; ++k) x(perm[k]) = y[k];
    if (!x.allFinite()) throw mesh::SolverFailure("abf::SparseCholesky::solve: non-finite solution");
    return x;
  }

  // x = A^-1 b with the row-modified (simplicial LDL^T) factor, its etree's subtrees side by
  // side (abf/tree_solve.h).
  Eigen::VectorXd solve_modified(const Eigen::VectorXd& b) const {
    const LdlColumns L{static_cast<const int*>(modified->p), static_cast<const int*>(modified->i),
                       static_cast<const double*>(modified->x), static_cast<const int*>(modified->nz)};
    if (auto x = in_factor_order(b, modified, [&](std::vector<double>& y) { return tree_solve(*tree_split, L, y); }))
      return *x;
    // Rows restored with entries beyond the analyzed pattern grew the factor out of the
    // split's tree: solved whole, on one thread.
    const TreeSplit whole{{0}, {n - 1}, {}, std::vector<int>(n, -1)};
    return *in_factor_order(b, modified, [&](std::vector<double>& y) { return tree_solve(whole, L, y); });
  }

  // x = A^-1 b with the supernodal L L^T factor, its supernode tree's subtrees side by side
  // (abf/tree_solve.h); nothing when the factor is not supernodal or its tree does not split
  // (cholmod_solve then solves on one thread).
  std::optional<Eigen::VectorXd> solve_supernodes(const Eigen::VectorXd& b) const {
    if (!supernodal_split || supernodal_split->supernodes.first.size() < 2) return std::nullopt;
    return in_factor_order(b, factor, [&](std::vector<double>& y) {
      return supernodal_tree_solve(*supernodal_split, supernodal_columns(), y);
    });
  }

  // The factor rows are modified on: a simplicial LDL^T copy, made on first use.
  cholmod_factor* modifiable(const char* what) {
    if (!factorized || empty) throw std::logic_error(std::string("abf::SparseCholesky::") + what + ": no factorization");
    if (complex) throw std::invalid_argument(std::string("abf::SparseCholesky::") + what + ": real systems only");
    if (modified) return modified;
    modified = cholmod_copy_factor(factor, &common);
    if (!modified) check(what);
    cholmod_change_factor(CHOLMOD_REAL, 0, 0, 0, 1, modified, &common);
    check(what);
    split_modified_tree();
    return modified;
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
    throw mesh::SolverFailure(std::string("abf::SparseCholesky::") + what + ": CHOLMOD " + reason +
                               " (n = " + std::to_string(n) + ")");
  }
};

SparseCholesky::SparseCholesky(FactorUse use) : impl_(std::make_unique<Impl>(use)) {}
SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::analyzed() const { return impl_->factor != nullptr || impl_->empty; }

double SparseCholesky::factor_nonzeros() const { return impl_->empty ? 0.0 : impl_->common.lnz; }
double SparseCholesky::factor_flops() const { return impl_->empty ? 0.0 : impl_->common.fl; }

void SparseCholesky::analyze(const SymmetricSparse& A, const std::vector<int>& node_rank) {
  Impl& m = *impl_;
  m.drop_modified();
  m.path_entries.clear();
  m.position.clear();
  m.tree_split.reset();
  m.supernodal_split.reset();
  if (m.factor) cholmod_free_factor(&m.factor, &m.common);
  m.factorized = false;
  m.empty = false;
  m.n = A.n;
  m.nnz = A.nonzeros();
  if (static_cast<int>(A.col_start.size()) != A.n + 1 || A.col_start[A.n] != m.nnz)
    throw std::invalid_argument("abf::SparseCholesky::analyze: inconsistent matrix arrays");
  m.empty = A.n == 0;
  if (m.empty) return;
  if (A.block_size < 1 || A.n % A.block_size != 0)
    throw std::invalid_argument("abf::SparseCholesky::analyze: n is not a multiple of the block size");
  const int b = A.block_size, nodes = A.n / b;
  std::vector<int> node_perm;
  if (node_rank.empty()) {
    node_perm = m.order_nodes(A);
  } else {
    if (static_cast<int>(node_rank.size()) != nodes)
      throw std::invalid_argument("abf::SparseCholesky::analyze: node_rank size differs from the node count");
    node_perm.resize(nodes);
    std::iota(node_perm.begin(), node_perm.end(), 0);
    std::sort(node_perm.begin(), node_perm.end(), [&](int x, int y) { return node_rank[x] < node_rank[y]; });
  }
  // Each node's block stays together (ordering the expanded graph costs ~b^2 times more).
  std::vector<int> permutation(A.n);
  for (int k = 0; k < nodes; ++k)
    for (int t = 0; t < b; ++t) permutation[k * b + t] = node_perm[k] * b + t;
  cholmod_sparse s = m.view(A);
  m.complex = A.is_complex;
  m.common.nmethods = 1;
  m.common.method[0].ordering = CHOLMOD_GIVEN;
  m.factor = cholmod_analyze_p(&s, permutation.data(), nullptr, 0, &m.common);
  if (!m.factor) {
    m.check("analyze");
    throw mesh::SolverFailure("abf::SparseCholesky::analyze: CHOLMOD returned no factor");
  }
  m.check("analyze");
}

std::vector<int> fill_reducing_rank(int nodes, const Eigen::MatrixXi& edges, const Eigen::MatrixXd& positions,
                                    int dissection_from) {
  const LowerEdges lower = lower_edges(nodes, edges, "abf::fill_reducing_rank");
  std::vector<int> col_start(lower.start), rows(lower.edge.size());
  for (size_t q = 0; q < rows.size(); ++q)
    rows[q] = std::min(edges(lower.edge[q], 0), edges(lower.edge[q], 1));
  std::vector<int> rank(nodes);
  if (nodes == 0) return rank;
  SparseCholesky orderer;
  const std::vector<int> perm = orderer.impl_->order_graph(nodes, col_start, rows, positions, dissection_from);
  for (int k = 0; k < nodes; ++k) rank[perm[k]] = k;
  return rank;
}

std::vector<int> unknown_rank(const std::vector<int>& vertex_rank, const std::vector<int>& id, int unknowns) {
  if (vertex_rank.empty()) return {};
  if (vertex_rank.size() != id.size())
    throw std::invalid_argument("abf::unknown_rank: vertex_rank size differs from the vertex count");
  std::vector<int> rank(unknowns);
  for (size_t v = 0; v < id.size(); ++v)
    if (id[v] >= 0) rank[id[v]] = vertex_rank[v];
  return rank;
}

void SparseCholesky::factorize(const SymmetricSparse& A) {
  Impl& m = *impl_;
  if (A.n == 0 && m.empty) {
    m.factorized = true;
    return;
  }
  if (!m.factor) throw std::logic_error("abf::SparseCholesky::factorize: analyze() first");
  if (A.n != m.n || A.nonzeros() != m.nnz || A.is_complex != m.complex)
    throw std::invalid_argument("abf::SparseCholesky::factorize: pattern differs from analyze()");
  m.factorized = false;
  m.drop_modified();
  cholmod_sparse s = m.view(A);
  cholmod_factorize(&s, m.factor, &m.common);
  if (m.common.status == CHOLMOD_NOT_POSDEF)
    throw mesh::SolverFailure("abf::SparseCholesky::factorize: matrix not positive definite at column " +
                               std::to_string(m.factor->minor) + " of " + std::to_string(m.n));
  m.check("factorize");
  m.split_supernodes_once();
  m.factorized = true;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  Impl& m = *impl_;
  if (!m.factorized) throw mesh::SolverFailure("abf::SparseCholesky::solve: no factorization");
  const int doubles = m.complex ? 2 * m.n : m.n;
  if (b.size() != doubles) throw std::invalid_argument("abf::SparseCholesky::solve: rhs size differs from n");
  Eigen::VectorXd x(doubles);
  if (m.n == 0) return x;
  if (m.modified) return m.solve_modified(b);
  if (std::optional<Eigen::VectorXd> split = m.solve_supernodes(b)) return *split;
  cholmod_dense rhs{};
  rhs.nrow = static_cast<size_t>(m.n);
  rhs.ncol = 1;
  rhs.nzmax = static_cast<size_t>(m.n);
  rhs.d = static_cast<size_t>(m.n);
  rhs.x = const_cast<double*>(b.data());
  rhs.xtype = m.complex ? CHOLMOD_COMPLEX : CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* sol = cholmod_solve(CHOLMOD_A, m.factor, &rhs, &m.common);
  if (!sol) {
    m.check("solve");
    throw mesh::SolverFailure("abf::SparseCholesky::solve: CHOLMOD returned no solution");
  }
  const double* xs = static_cast<const double*>(sol->x);
  std::copy(xs, xs + doubles, x.data());
  cholmod_free_dense(&sol, &m.common);
  m.check("solve");
  if (!x.allFinite()) throw mesh::SolverFailure("abf::SparseCholesky::solve: non-finite solution");
  return x;
}

double SparseCholesky::modification_flops(int i) {
  Impl& m = *impl_;
  if (!m.factorized || m.empty || i < 0 || i >= m.n) return 0.0;
  if (m.path_entries.empty()) m.compute_path_entries();
  // A row change is a rank-2 update: two sweeps along the path, a multiply-add per entry.
  return 4.0 * m.path_entries[m.position[i]];
}

bool SparseCholesky::modified() const { return impl_->modified != nullptr; }

void SparseCholesky::set_identity_row(int i, const std::vector<int>& pattern) {
  Impl& m = *impl_;
  if (i < 0 || i >= m.n) throw std::invalid_argument("abf::SparseCholesky::set_identity_row: row out of range");
  cholmod_factor* L = m.modifiable("set_identity_row");
  if (m.position.empty()) m.compute_path_entries();
  const int k = m.position[i];
  // CHOLMOD would otherwise search every column before k for row k's entries.
  const std::vector<int> rows = m.row_pattern(k, pattern);
  const std::vector<int> start = {0, static_cast<int>(rows.size())};
  cholmod_sparse R = csc_view(static_cast<size_t>(m.n), 1, rows.size(), start.data(), rows.data(), nullptr, 0,
                              CHOLMOD_PATTERN);
  cholmod_rowdel(static_cast<size_t>(k), &R, L, &m.common);
  m.check("set_identity_row");
}

void SparseCholesky::restore_row(int i, const std::vector<int>& rows, const std::vector<double>& values) {
  Impl& m = *impl_;
  if (i < 0 || i >= m.n || rows.size() != values.size())
    throw std::invalid_argument("abf::SparseCholesky::restore_row: row out of range or sizes differ");
  cholmod_factor* L = m.modifiable("restore_row");
  if (m.position.empty()) m.compute_path_entries();
  std::vector<std::pair<int, double>> column;
  column.reserve(rows.size());
  for (size_t t = 0; t < rows.size(); ++t) column.push_back({m.position.at(rows[t]), values[t]});
  std::sort(column.begin(), column.end());
  std::vector<int> start = {0, static_cast<int>(column.size())}, index(column.size());
  std::vector<double> x(column.size());
  for (size_t t = 0; t < column.size(); ++t) index[t] = column[t].first, x[t] = column[t].second;
  cholmod_sparse R = csc_view(static_cast<size_t>(m.n), 1, column.size(), start.data(), index.data(), x.data(), 0,
                               CHOLMOD_REAL);
  cholmod_rowadd(static_cast<size_t>(m.position[i]), &R, L, &m.common);
  m.check("restore_row");
}

}  // namespace abf
