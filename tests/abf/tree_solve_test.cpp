// Solves with a row-modified factor, its elimination tree's subtrees side by side
// (abf/tree_solve.h, SparseCholesky's modified solves).
#include "abf/tree_solve.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <Eigen/Core>
#include <vector>

#include "abf/sparse_cholesky.h"

namespace {

TEST(TreeSplit, SubtreesTileTheColumnsBelowTheTop) {
  // Columns 0, 1 under 2; 3, 4 under 5; 2 and 5 under the root 6 (postordered).
  const std::vector<int> parent = {2, 2, 6, 5, 5, 6, -1};
  const std::vector<int> entries = {10, 10, 10, 10, 10, 10, 1};
  const abf::TreeSplit split = abf::split_tree(parent, entries, 1.0, 4);
  EXPECT_EQ(split.first, (std::vector<int>{0, 3}));
  EXPECT_EQ(split.last, (std::vector<int>{2, 5}));
  EXPECT_EQ(split.top, (std::vector<int>{6}));
  EXPECT_EQ(split.top_slot, (std::vector<int>{-1, -1, -1, -1, -1, -1, 0}));
  // Small enough: one subtree per root, no top.
  const abf::TreeSplit whole = abf::split_tree(parent, entries, 1000.0, 4);
  EXPECT_EQ(whole.first, (std::vector<int>{0}));
  EXPECT_EQ(whole.last, (std::vector<int>{6}));
  EXPECT_TRUE(whole.top.empty());
  // Not postordered (column 2's subtree {0, 2} is not consecutive): solved whole.
  const abf::TreeSplit unordered = abf::split_tree({2, 3, 3, -1}, {10, 10, 10, 1}, 1.0, 4);
  EXPECT_EQ(unordered.first, (std::vector<int>{0}));
  EXPECT_EQ(unordered.last, (std::vector<int>{3}));
  EXPECT_TRUE(unordered.top.empty());
}

// A side x side grid Laplacian plus a small diagonal (upper triangle), and its edges.
abf::SymmetricSparse grid_laplacian(int side, Eigen::MatrixXi& edges) {
  const int n = side * side;
  std::vector<std::vector<std::pair<int, double>>> above(n);  // column j: (row i < j, value)
  std::vector<double> diagonal(n, 1e-3);
  std::vector<std::pair<int, int>> list;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const int i = y * side + x;
      for (int j : {x + 1 < side ? i + 1 : -1, y + 1 < side ? i + side : -1, x + 1 < side && y + 1 < side ? i + side + 1 : -1}) {
        if (j < 0) continue;
        const double w = 1.0 + 0.1 * ((i + j) % 7);
        above[j].push_back({i, -w});
        diagonal[i] += w, diagonal[j] += w;
        list.push_back({i, j});
      }
    }
  abf::SymmetricSparse A;
  A.n = n;
  A.col_start.assign(n + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (const auto& [i, v] : above[j]) A.row.push_back(i), A.value.push_back(v);
    A.row.push_back(j), A.value.push_back(diagonal[j]);
    A.col_start[j + 1] = A.nonzeros();
  }
  edges.resize(list.size(), 2);
  for (size_t e = 0; e < list.size(); ++e) edges.row(e) << list[e].first, list[e].second;
  return A;
}

TEST(TreeSolve, ModifiedFactorSolvesTheModifiedMatrixAlikeOnAnyThreadCount) {
  const int side = 160;  // 25,600 unknowns: a tree split into several subtrees
  Eigen::MatrixXi edges;
  abf::SymmetricSparse A = grid_laplacian(side, edges);
  const int n = A.n;
  abf::SparseCholesky cholesky(abf::SparseCholesky::FactorUse::row_modifications);
  cholesky.analyze(A, abf::fill_reducing_rank(n, edges, Eigen::MatrixXd(), 1000));
  cholesky.factorize(A);
  // Every 97th unknown becomes a Dirichlet row (identity), as a seam's vertices do.
  abf::SymmetricSparse M = A;
  std::vector<bool> fixed(n, false);
  for (int i = 0; i < n; i += 97) fixed[i] = true;
  for (int i = 0; i < n; i += 97) {
    std::vector<int> pattern;
    for (int e = 0; e < edges.rows(); ++e)
      if (edges(e, 0) == i || edges(e, 1) == i) pattern.push_back(edges(e, 0) == i ? edges(e, 1) : edges(e, 0));
    cholesky.set_identity_row(i, pattern);
  }
  for (int j = 0; j < n; ++j)
    for (int p = M.col_start[j]; p < M.col_start[j + 1]; ++p) {
      const int i = M.row[p];
      if (i == j) M.value[p] = fixed[j] ? 1.0 : M.value[p];
      else if (fixed[i] || fixed[j]) M.value[p] = 0.0;
    }
  ASSERT_TRUE(cholesky.modified());
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Eigen::VectorXd x = cholesky.solve(b);
  EXPECT_LT((abf::multiply(M, x) - b).norm(), 1e-9 * b.norm());
  abf::SparseCholesky fresh;
  fresh.analyze(M);
  fresh.factorize(M);
  const Eigen::VectorXd expected = fresh.solve(b);
  EXPECT_LT((x - expected).norm(), 1e-9 * expected.norm());
  // On one thread the subtrees run one after the other: the same sums, bit for bit.
  Eigen::VectorXd alone;
  tbb::task_arena one(1);
  one.execute([&] { alone = cholesky.solve(b); });
  EXPECT_EQ(alone, x);
}

TEST(TreeSolve, RowRestoredBeyondThePatternIsSolvedWhole) {
  // A row restored with an entry the analyzed pattern lacks (a far vertex) grows the factor
  // out of the tree the solves were split on: the solve notices and runs whole.
  const int side = 160;
  Eigen::MatrixXi edges;
  const abf::SymmetricSparse A = grid_laplacian(side, edges);
  const int n = A.n, i0 = side * (side / 2) + 3, far = n - 5;
  abf::SparseCholesky cholesky(abf::SparseCholesky::FactorUse::row_modifications);
  cholesky.analyze(A, abf::fill_reducing_rank(n, edges, Eigen::MatrixXd(), 1000));
  cholesky.factorize(A);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  std::vector<int> rows;
  std::vector<double> values;
  double diagonal = 0.0;
  for (int j = 0; j < n; ++j)  // column i0 of A (its upper part is row i0's, by symmetry)
    for (int p = A.col_start[j]; p < A.col_start[j + 1]; ++p) {
      if (j == i0 && A.row[p] == i0) diagonal = A.value[p];
      else if (j == i0) rows.push_back(A.row[p]), values.push_back(A.value[p]);
      else if (A.row[p] == i0) rows.push_back(j), values.push_back(A.value[p]);
    }
  std::vector<int> pattern = rows;
  cholesky.set_identity_row(i0, pattern);
  cholesky.solve(b);  // splits the modified factor's tree
  rows.push_back(i0), values.push_back(diagonal + 1e-4);
  rows.push_back(far), values.push_back(-1e-4);  // dominated by the 1e-3 on the diagonal
  cholesky.restore_row(i0, rows, values);
  // M: A with the new entry (column far, row i0) and the larger diagonal.
  abf::SymmetricSparse M;
  M.n = n;
  M.col_start.assign(n + 1, 0);
  bool inserted = false;
  for (int j = 0; j < n; ++j) {
    for (int p = A.col_start[j]; p < A.col_start[j + 1]; ++p) {
      if (j == far && !inserted && A.row[p] > i0) {  // rows ascend, the diagonal last
        M.row.push_back(i0), M.value.push_back(-1e-4);
        inserted = true;
      }
      M.row.push_back(A.row[p]);
      M.value.push_back(A.row[p] == j && j == i0 ? diagonal + 1e-4 : A.value[p]);
    }
    M.col_start[j + 1] = M.nonzeros();
  }
  ASSERT_EQ(M.nonzeros(), A.nonzeros() + 1);
  abf::SparseCholesky fresh;
  fresh.analyze(M);
  fresh.factorize(M);
  const Eigen::VectorXd expected = fresh.solve(b);
  const Eigen::VectorXd x = cholesky.solve(b);
  EXPECT_LT((abf::multiply(M, x) - b).norm(), 1e-9 * b.norm());
  EXPECT_LT((x - expected).norm(), 1e-9 * expected.norm());
}

TEST(TreeSolve, SupernodalFactorSolvesAlikeOnAnyThreadCount) {
  const int side = 240;  // 57,600 unknowns: a supernodal factor whose tree splits
  Eigen::MatrixXi edges;
  const abf::SymmetricSparse A = grid_laplacian(side, edges);
  abf::SparseCholesky cholesky;
  cholesky.analyze(A, abf::fill_reducing_rank(A.n, edges, Eigen::MatrixXd(), 1000));
  cholesky.factorize(A);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.n, -1.0, 2.0);
  const Eigen::VectorXd x = cholesky.solve(b);
  EXPECT_LT((abf::multiply(A, x) - b).norm(), 1e-9 * b.norm());
  Eigen::VectorXd alone;
  tbb::task_arena one(1);
  one.execute([&] { alone = cholesky.solve(b); });
  EXPECT_EQ(alone, x);
}

}  // namespace
