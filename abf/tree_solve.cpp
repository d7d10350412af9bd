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

// A simplicial LDL^T factor's node is one column.
struct ColumnNodes {
  const LdlColumns& L;
  int first(int k) const { return k; }
  int end(int k) const { return k + 1; }
  // Column k's forward substitution and diagonal; send(row, value) subtracts from a row below.
  template <typename Send>
  void forward(int k, double* y, Eigen::VectorXd&, Send send) const {
    const double yk = y[k];
    if (yk == 0.0) return;
    const int begin = L.p[k], end = L.p[k] + L.nz[k];
    for (int q = begin + 1; q < end; ++q) send(L.i[q], L.x[q] * yk);
    y[k] = yk / L.x[begin];
  }
  // Back substitution of column k from its (already solved) ancestors.
  void backward(int k, double* y, Eigen::VectorXd&) const {
    double s = y[k];
    const int begin = L.p[k], end = L.p[k] + L.nz[k];
    for (int q = begin + 1; q < end; ++q) s -= L.x[q] * y[L.i[q]];
    y[k] = s;
  }
};

// A supernodal L L^T factor's node is one supernode's dense block: its diagonal block's
// columns and the rows below them.
struct SupernodeNodes {
  const SupernodalColumns& L;
  int first(int k) const { return L.super[k]; }
  int end(int k) const { return L.super[k + 1]; }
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
  };
  template <typename Send>
  void forward(int k, double* y, Eigen::VectorXd& t, Send send) const {
    const Block b(L, k);
    Eigen::Map<Eigen::VectorXd> own(y + b.first, b.columns);
    b.values.topRows(b.columns).triangularView<Eigen::Lower>().solveInPlace(own);
    if (b.rows == b.columns) return;
    t.noalias() = b.values.bottomRows(b.rows - b.columns) * own;
    for (int i = 0; i < b.rows - b.columns; ++i) send(b.row[b.columns + i], t(i));
  }
  void backward(int k, double* y, Eigen::VectorXd& t) const {
    const Block b(L, k);
    Eigen::Map<Eigen::VectorXd> own(y + b.first, b.columns);
    if (b.rows > b.columns) {
      t.resize(b.rows - b.columns);
      for (int i = 0; i < b.rows - b.columns; ++i) t(i) = y[b.row[b.columns + i]];
      own.noalias() -= b.values.bottomRows(b.rows - b.columns).transpose() * t;
    }
    b.values.topRows(b.columns).transpose().triangularView<Eigen::Upper>().solveInPlace(own);
  }
};

// The solve both factor kinds share, over the nodes of `tree`: the subtrees' forward
// substitutions side by side (rows beyond a subtree's columns summed into its own slots of
// the top's columns), the sums added in subtree order, the top forward and back, then the
// subtrees' back substitutions side by side. False when an entry reaches a row neither in
// its subtree nor in the top.
template <typename Nodes>
bool split_solve(const TreeSplit& tree, const std::vector<int>& column_slot, int top_columns, const Nodes& nodes,
                 double* y) {
  const int pieces = static_cast<int>(tree.first.size());
  const size_t tops = static_cast<size_t>(top_columns);
  std::vector<double> top_sums(static_cast<size_t>(pieces) * tops, 0.0);
  std::atomic<bool> within{true};
  tbb::parallel_for(0, pieces, [&](int p) {
    const int end = nodes.end(tree.last[p]);  // the subtree's columns end here
    double* sums = top_sums.data() + p * tops;
    bool ok = true;
    Eigen::VectorXd t;
    for (int k = tree.first[p]; k <= tree.last[p] && ok; ++k)
      nodes.forward(k, y, t, [&](int r, double value) {
        if (r < end) y[r] -= value;
        else if (column_slot[r] >= 0) sums[column_slot[r]] -= value;
        else ok = false;
      });
    if (!ok) within = false;
  });
  if (!within) return false;
  for (int k : tree.top)
    for (int j = nodes.first(k); j < nodes.end(k); ++j) {
      double s = 0.0;
      for (int p = 0; p < pieces; ++p) s += top_sums[p * tops + column_slot[j]];
      y[j] += s;
    }
  Eigen::VectorXd t;
  for (int k : tree.top) nodes.forward(k, y, t, [&](int r, double value) { y[r] -= value; });
  for (auto it = tree.top.rbegin(); it != tree.top.rend(); ++it) nodes.backward(*it, y, t);
  tbb::parallel_for(0, pieces, [&](int p) {
    Eigen::VectorXd u;
    for (int k = tree.last[p]; k >= tree.first[p]; --k) nodes.backward(k, y, u);
  });
  return true;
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
  return split_solve(split, split.top_slot, static_cast<int>(split.top.size()), ColumnNodes{L}, y.data());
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

bool supernodal_tree_solve(const SupernodalSplit& split, const SupernodalColumns& L, std::vector<double>& y) {
  return split_solve(split.supernodes, split.column_slot, split.top_columns, SupernodeNodes{L}, y.data());
}

}  // namespace abf
