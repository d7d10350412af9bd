#include "abf/tree_solve.h"

#include <tbb/parallel_for.h>

#include <Eigen/Core>

#include <algorithm>
#include <atomic>
#include <queue>
#include <utility>

namespace abf {
namespace {

// Children of each column, as offsets into one list.
void children_of(const std::vector<int>& parent, std::vector<int>& start, std::vector<int>& child) {
  const int n = static_cast<int>(parent.size());
  start.assign(n + 1, 0);
  for (int j = 0; j < n; ++j)
    if (parent[j] >= 0) ++start[parent[j] + 1];
  for (int j = 0; j < n; ++j) start[j + 1] += start[j];
  child.resize(start[n]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int j = 0; j < n; ++j)
    if (parent[j] >= 0) child[fill[parent[j]]++] = j;
}

// Whether the tree is postordered: each column's children's subtrees (size columns ending at
// each child) tile the columns just before it, from its own subtree's first column on, and
// the roots' subtrees tile all columns.
bool postordered(const std::vector<int>& parent, const std::vector<int>& size, const std::vector<int>& start,
                 const std::vector<int>& child) {
  const int n = static_cast<int>(size.size());
  int next_root = 0;
  for (int j = 0; j < n; ++j) {
    if (parent[j] >= 0) continue;
    if (j - size[j] + 1 != next_root) return false;
    next_root = j + 1;
  }
  if (next_root != n) return false;
  for (int j = 0; j < n; ++j) {
    int next = j - size[j] + 1;  // the first column the next child's subtree must take
    for (int k = start[j]; k < start[j + 1]; ++k) {
      if (child[k] - size[child[k]] + 1 != next) return false;
      next = child[k] + 1;
    }
    if (next != j) return false;
  }
  return true;
}

// Forward substitution and the diagonal over the columns first..last of one subtree: rows
// inside it are updated in y, rows above it (the top) summed into top_sum. False when an
// entry reaches a row outside the top (a factor whose pattern left the split's tree).
bool forward_piece(const LdlColumns& L, int first, int last, const std::vector<int>& top_slot, double* y,
                   double* top_sum) {
  for (int j = first; j <= last; ++j) {
    const double yj = y[j];
    if (yj == 0.0) continue;
    const int begin = L.p[j], end = L.p[j] + L.nz[j];
    for (int q = begin + 1; q < end; ++q) {
      const int r = L.i[q];
      if (r <= last) {
        y[r] -= L.x[q] * yj;
      } else {
        if (top_slot[r] < 0) return false;
        top_sum[top_slot[r]] -= L.x[q] * yj;
      }
    }
    y[j] = yj / L.x[begin];
  }
  return true;
}

// The top's own forward substitution and diagonal (every row it reaches is in the top).
void forward_top(const LdlColumns& L, const std::vector<int>& top, double* y) {
  for (int j : top) {
    const double yj = y[j];
    const int begin = L.p[j], end = L.p[j] + L.nz[j];
    for (int q = begin + 1; q < end; ++q) y[L.i[q]] -= L.x[q] * yj;
    y[j] = yj / L.x[begin];
  }
}

// Back substitution of column j from its (already solved) ancestors.
inline void backward_column(const LdlColumns& L, int j, double* y) {
  double s = y[j];
  const int begin = L.p[j], end = L.p[j] + L.nz[j];
  for (int q = begin + 1; q < end; ++q) s -= L.x[q] * y[L.i[q]];
  y[j] = s;
}

// One supernode's dense block: its diagonal block's columns and the rows below them.
struct Block {
  int first, columns, rows;  // first column; columns; all rows (the diagonal block's included)
  const int* row;            // its row indices
  Eigen::Map<const Eigen::MatrixXd> values;
  Block(const SupernodalColumns& L, int k)
      : first(L.super[k]),
        columns(L.super[k + 1] - L.super[k]),
        rows(L.pi[k + 1] - L.pi[k]),
        row(L.s + L.pi[k]),
        values(L.x + L.px[k], rows, columns) {}
  auto diagonal() const { return values.topRows(columns).triangularView<Eigen::Lower>(); }
  auto diagonal_transposed() const { return values.topRows(columns).transpose().triangularView<Eigen::Upper>(); }
  auto below() const { return values.bottomRows(rows - columns); }
};

// Forward substitution of one supernode: its own columns solved in y, what it sends to the
// rows below handed to send(row, value).
template <typename Send>
void forward_block(const Block& b, double* y, Eigen::VectorXd& t, Send send) {
  Eigen::Map<Eigen::VectorXd> own(y + b.first, b.columns);
  b.diagonal().solveInPlace(own);
  if (b.rows == b.columns) return;
  t.noalias() = b.below() * own;
  for (int i = 0; i < b.rows - b.columns; ++i) send(b.row[b.columns + i], t(i));
}

// Back substitution of one supernode from its (already solved) rows below.
void backward_block(const Block& b, double* y, Eigen::VectorXd& t) {
  Eigen::Map<Eigen::VectorXd> own(y + b.first, b.columns);
  if (b.rows > b.columns) {
    t.resize(b.rows - b.columns);
    for (int i = 0; i < b.rows - b.columns; ++i) t(i) = y[b.row[b.columns + i]];
    own.noalias() -= b.below().transpose() * t;
  }
  b.diagonal_transposed().solveInPlace(own);
}

}  // namespace

TreeSplit split_tree(const std::vector<int>& parent, const std::vector<int>& entries, double piece_entries,
                     int max_pieces) {
  const int n = static_cast<int>(parent.size());
  TreeSplit split;
  split.top_slot.assign(n, -1);
  if (n == 0) return split;
  std::vector<int> size(n, 1);
  std::vector<double> work(entries.begin(), entries.end());
  bool ascending = true;  // every parent after its child, as sizes summed in column order need
  for (int j = 0; j < n; ++j) {
    const int q = parent[j];
    if (q >= 0 && q <= j) ascending = false;
    if (q > j) size[q] += size[j], work[q] += work[j];
  }
  double total = 0.0;
  for (int j = 0; j < n; ++j)
    if (parent[j] < 0) total += work[j];
  std::vector<int> start, child;
  children_of(parent, start, child);  // each column's children ascending
  if (!ascending || !postordered(parent, size, start, child)) {
    split.first = {0};
    split.last = {n - 1};
    return split;
  }
  const double limit = std::max(piece_entries, total / std::max(1, max_pieces));
  std::priority_queue<std::pair<double, int>> pieces;  // (work, -root): ties to the lower column
  for (int j = 0; j < n; ++j)
    if (parent[j] < 0) pieces.push({work[j], -j});
  double top_work = 0.0;
  while (!pieces.empty() && pieces.top().first > limit) {
    const int j = -pieces.top().second;
    if (top_work + entries[j] > 0.1 * total) break;
    pieces.pop();
    split.top.push_back(j);
    top_work += entries[j];
    for (int k = start[j]; k < start[j + 1]; ++k) pieces.push({work[child[k]], -child[k]});
  }
  std::vector<int> roots;
  for (; !pieces.empty(); pieces.pop()) roots.push_back(-pieces.top().second);
  std::sort(roots.begin(), roots.end());
  for (int r : roots) {
    split.first.push_back(r - size[r] + 1);
    split.last.push_back(r);
  }
  std::sort(split.top.begin(), split.top.end());
  for (size_t t = 0; t < split.top.size(); ++t) split.top_slot[split.top[t]] = static_cast<int>(t);
  return split;
}

bool tree_solve(const TreeSplit& split, const LdlColumns& L, std::vector<double>& y) {
  const int pieces = static_cast<int>(split.first.size());
  const size_t tops = split.top.size();
  std::vector<double> top_sums(static_cast<size_t>(pieces) * tops, 0.0);
  double* v = y.data();
  std::atomic<bool> within{true};
  tbb::parallel_for(0, pieces, [&](int k) {
    if (!forward_piece(L, split.first[k], split.last[k], split.top_slot, v, top_sums.data() + k * tops))
      within = false;
  });
  if (!within) return false;
  for (size_t t = 0; t < tops; ++t) {
    double s = 0.0;
    for (int k = 0; k < pieces; ++k) s += top_sums[k * tops + t];
    v[split.top[t]] += s;
  }
  forward_top(L, split.top, v);
  for (auto it = split.top.rbegin(); it != split.top.rend(); ++it) backward_column(L, *it, v);
  tbb::parallel_for(0, pieces, [&](int k) {
    for (int j = split.last[k]; j >= split.first[k]; --j) backward_column(L, j, v);
  });
  return true;
}

SupernodalSplit split_supernodes(const SupernodalColumns& L, double piece_entries, int max_pieces) {
  const int ns = L.supernodes;
  const int n = ns > 0 ? L.super[ns] : 0;
  std::vector<int> supernode_of(n);
  for (int k = 0; k < ns; ++k)
    for (int j = L.super[k]; j < L.super[k + 1]; ++j) supernode_of[j] = k;
  std::vector<int> parent(ns, -1), entries(ns);
  for (int k = 0; k < ns; ++k) {
    const int columns = L.super[k + 1] - L.super[k], rows = L.pi[k + 1] - L.pi[k];
    entries[k] = columns * rows;
    if (rows > columns) parent[k] = supernode_of[L.s[L.pi[k] + columns]];
  }
  SupernodalSplit split;
  split.supernodes = split_tree(parent, entries, piece_entries, max_pieces);
  split.column_slot.assign(n, -1);
  for (int k : split.supernodes.top)
    for (int j = L.super[k]; j < L.super[k + 1]; ++j) split.column_slot[j] = split.top_columns++;
  return split;
}

void supernodal_tree_solve(const SupernodalSplit& split, const SupernodalColumns& L, std::vector<double>& y) {
  const TreeSplit& tree = split.supernodes;
  const int pieces = static_cast<int>(tree.first.size());
  const size_t tops = static_cast<size_t>(split.top_columns);
  std::vector<double> top_sums(static_cast<size_t>(pieces) * tops, 0.0);
  double* v = y.data();
  tbb::parallel_for(0, pieces, [&](int p) {
    const int end = L.super[tree.last[p] + 1];  // the piece's columns end here; rows beyond are the top's
    double* sums = top_sums.data() + p * tops;
    Eigen::VectorXd t;
    for (int k = tree.first[p]; k <= tree.last[p]; ++k)
      forward_block(Block(L, k), v, t, [&](int r, double value) {
        if (r < end) v[r] -= value;
        else sums[split.column_slot[r]] -= value;
      });
  });
  for (int k : tree.top)
    for (int j = L.super[k]; j < L.super[k + 1]; ++j) {
      double s = 0.0;
      for (int p = 0; p < pieces; ++p) s += top_sums[p * tops + split.column_slot[j]];
      v[j] += s;
    }
  Eigen::VectorXd t;
  for (int k : tree.top) forward_block(Block(L, k), v, t, [&](int r, double value) { v[r] -= value; });
  for (auto it = tree.top.rbegin(); it != tree.top.rend(); ++it) backward_block(Block(L, *it), v, t);
  tbb::parallel_for(0, pieces, [&](int p) {
    Eigen::VectorXd u;
    for (int k = tree.last[p]; k >= tree.first[p]; --k) backward_block(Block(L, k), v, u);
  });
}

}  // namespace abf
