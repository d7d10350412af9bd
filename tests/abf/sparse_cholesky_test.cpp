#include "abf/sparse_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <stdexcept>
#include <thread>
#include <vector>

#include "seams/mesh/errors.h"

extern "C" int omp_get_max_active_levels() __attribute__((weak));

namespace {

// Dense symmetric matrix from the stored upper triangle.
Eigen::MatrixXd dense(const abf::SymmetricSparse& A) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(A.n, A.n);
  for (int j = 0; j < A.n; ++j)
    for (int p = A.col_start[j]; p < A.col_start[j + 1]; ++p) {
      EXPECT_LE(A.row[p], j);
      D(A.row[p], j) = D(j, A.row[p]) = A.value[p];
    }
  return D;
}

// A path 0-1-2-3 plus the chord 3-0 (given high node first), and an edge to a non-unknown.
Eigen::MatrixXi edges() {
  Eigen::MatrixXi E(5, 2);
  E << 0, 1, 2, 1, 2, 3, 3, 0, -1, 2;
  return E;
}

TEST(BlockPattern, AssemblesTheSameMatrixAsADenseRoute) {
  const Eigen::MatrixXi E = edges();
  abf::BlockPattern pattern = abf::block_pattern(4, E);
  EXPECT_EQ(pattern.matrix.n, 8);
  EXPECT_EQ(pattern.edge_pos(4, 0), -1);
  // 4 diagonal blocks (3 stored entries each) + 4 edge blocks (4 each).
  EXPECT_EQ(pattern.matrix.nonzeros(), 4 * 3 + 4 * 4);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(8, 8);
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix2d B;
    B << 10.0 + i, 0.5 * i, 0.5 * i, 20.0 + i;
    abf::add_node_block(pattern, i, B);
    expected.block<2, 2>(2 * i, 2 * i) += B;
  }
  for (int e = 0; e < 4; ++e) {
    Eigen::Matrix2d B;
    B << 1.0 + e, 2.0 + e, 3.0 + e, 4.0 + e;  // not symmetric: orientation matters
    abf::add_edge_block(pattern, E, e, B);
    expected.block<2, 2>(2 * E(e, 0), 2 * E(e, 1)) += B;
    expected.block<2, 2>(2 * E(e, 1), 2 * E(e, 0)) += B.transpose();
  }
  EXPECT_LT((dense(pattern.matrix) - expected).norm(), 1e-14);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(8, -1.0, 2.0);
  EXPECT_LT((abf::multiply(pattern.matrix, x) - expected * x).norm(), 1e-12);
}

TEST(BlockPattern, RejectsRepeatedAndOutOfRangeEdges) {
  Eigen::MatrixXi repeated(2, 2);
  repeated << 0, 1, 1, 0;
  EXPECT_THROW(abf::block_pattern(2, repeated), std::invalid_argument);
  Eigen::MatrixXi out_of_range(1, 2);
  out_of_range << 0, 5;
  EXPECT_THROW(abf::block_pattern(2, out_of_range), std::invalid_argument);
}

TEST(SparseCholesky, SolvesLikeADenseFactorizationAndRefactorizes) {
  const Eigen::MatrixXi E = edges();
  abf::BlockPattern pattern = abf::block_pattern(4, E);
  abf::SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix);
  EXPECT_TRUE(cholesky.analyzed());
  for (double shift : {1.0, 5.0}) {  // two numeric factorizations on one analysis
    std::fill(pattern.matrix.value.begin(), pattern.matrix.value.end(), 0.0);
    for (int i = 0; i < 4; ++i) abf::add_node_block(pattern, i, (4.0 + shift) * Eigen::Matrix2d::Identity());
    for (int e = 0; e < 4; ++e) {
      Eigen::Matrix2d B;
      B << -1.0, 0.3, -0.2, -1.0;
      abf::add_edge_block(pattern, E, e, B);
    }
    cholesky.factorize(pattern.matrix);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(8, 1.0, 8.0);
    const Eigen::VectorXd x = cholesky.solve(b);
    const Eigen::VectorXd expected = dense(pattern.matrix).llt().solve(b);
    EXPECT_LT((x - expected).norm(), 1e-12 * expected.norm());
  }
  // The 4-cycle a-b-c-d: eliminating a links b and d, then the path b-c-d fills nothing, so
  // L has 4 diagonal 2x2 blocks (3 entries each) and 5 off-diagonal ones (a-b, a-d, b-c, b-d,
  // c-d): 32 entries. Flops sum_j |L(:,j)|^2 over the 8 columns' counts 6,5,6,5,4,3,2,1: 152.
  EXPECT_DOUBLE_EQ(cholesky.factor_nonzeros(), 32.0);
  EXPECT_DOUBLE_EQ(cholesky.factor_flops(), 152.0);
}

// A grid Laplacian plus identity, as SymmetricSparse (upper triangle), with its dense form.
abf::SymmetricSparse grid_matrix(int side, Eigen::MatrixXd& D) {
  const int n = side * side;
  D = Eigen::MatrixXd::Zero(n, n);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const int i = y * side + x;
      D(i, i) += 1.0 + 0.01 * i;
      for (int j : {x + 1 < side ? i + 1 : -1, y + 1 < side ? i + side : -1}) {
        if (j < 0) continue;
        const double w = 1.0 + 0.1 * ((i + j) % 7);
        D(i, i) += w, D(j, j) += w, D(i, j) -= w, D(j, i) -= w;
      }
    }
  abf::SymmetricSparse A;
  A.n = n;
  A.col_start.assign(n + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= j; ++i)
      if (D(i, j) != 0.0) A.row.push_back(i), A.value.push_back(D(i, j));
    A.col_start[j + 1] = A.nonzeros();
  }
  return A;
}

TEST(SparseCholesky, RowModificationsSolveLikeTheModifiedMatrix) {
  Eigen::MatrixXd D;
  abf::SymmetricSparse A = grid_matrix(9, D);
  abf::SparseCholesky cholesky;
  cholesky.analyze(A);
  cholesky.factorize(A);
  EXPECT_FALSE(cholesky.modified());
  EXPECT_GT(cholesky.modification_flops(40), 0.0);
  EXPECT_LT(cholesky.modification_flops(40), cholesky.factor_flops());
  // Rows 40, 41 and 3 become the identity's; then 41 comes back with its old column.
  Eigen::MatrixXd M = D;
  for (int i : {40, 41, 3}) {
    std::vector<int> pattern;
    for (int j = 0; j < 81; ++j)
      if (D(i, j) != 0.0) pattern.push_back(j);
    cholesky.set_identity_row(i, pattern);
    M.row(i).setZero();
    M.col(i).setZero();
    M(i, i) = 1.0;
  }
  EXPECT_TRUE(cholesky.modified());
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(81, -2.0, 3.0);
  Eigen::VectorXd expected = M.llt().solve(b);
  EXPECT_LT((cholesky.solve(b) - expected).norm(), 1e-10 * expected.norm());
  std::vector<int> rows;
  std::vector<double> values;
  for (int r = 0; r < 81; ++r)
    if (D(r, 41) != 0.0 && r != 40 && r != 3) rows.push_back(r), values.push_back(D(r, 41));
  cholesky.restore_row(41, rows, values);
  for (int r : rows) M(r, 41) = M(41, r) = D(r, 41);
  expected = M.llt().solve(b);
  EXPECT_LT((cholesky.solve(b) - expected).norm(), 1e-10 * expected.norm());
  // Removed again (its row pattern is found a second time), then restored again.
  std::vector<int> pattern41;
  for (int j = 0; j < 81; ++j)
    if (D(41, j) != 0.0) pattern41.push_back(j);
  cholesky.set_identity_row(41, pattern41);
  cholesky.restore_row(41, rows, values);
  EXPECT_LT((cholesky.solve(b) - expected).norm(), 1e-10 * expected.norm());
  // A new factorization drops the modifications.
  cholesky.factorize(A);
  EXPECT_FALSE(cholesky.modified());
  expected = D.llt().solve(b);
  EXPECT_LT((cholesky.solve(b) - expected).norm(), 1e-10 * expected.norm());
}

TEST(SparseCholesky, IndefiniteMatrixThrowsSolverFailure) {
  const Eigen::MatrixXi E = edges();
  abf::BlockPattern pattern = abf::block_pattern(4, E);
  for (int i = 0; i < 4; ++i) abf::add_node_block(pattern, i, (i == 2 ? -1.0 : 1.0) * Eigen::Matrix2d::Identity());
  abf::SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix);
  EXPECT_THROW(cholesky.factorize(pattern.matrix), mesh::SolverFailure);
  EXPECT_THROW(cholesky.solve(Eigen::VectorXd::Ones(8)), mesh::SolverFailure);
}

TEST(SparseCholesky, EmptySystemAndMismatchedPattern) {
  abf::SparseCholesky empty;
  const abf::BlockPattern none = abf::block_pattern(0, Eigen::MatrixXi(0, 2));
  empty.analyze(none.matrix);
  empty.factorize(none.matrix);
  EXPECT_EQ(empty.solve(Eigen::VectorXd(0)).size(), 0);

  abf::BlockPattern small = abf::block_pattern(1, Eigen::MatrixXi(0, 2));
  abf::add_node_block(small, 0, Eigen::Matrix2d::Identity());
  abf::SparseCholesky cholesky;
  cholesky.analyze(small.matrix);
  EXPECT_THROW(cholesky.factorize(abf::block_pattern(4, edges()).matrix), std::invalid_argument);
}

// The real 2n x 2n form of a Hermitian matrix: entry h becomes the block [re -im; im re].
Eigen::MatrixXd real_form(const abf::SymmetricSparse& H) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(2 * H.n, 2 * H.n);
  for (int j = 0; j < H.n; ++j)
    for (int p = H.col_start[j]; p < H.col_start[j + 1]; ++p) {
      const int i = H.row[p];
      const std::complex<double> h(H.value[2 * p], H.value[2 * p + 1]);
      Eigen::Matrix2d B;
      B << h.real(), -h.imag(), h.imag(), h.real();
      D.block<2, 2>(2 * i, 2 * j) = B;
      if (i != j) D.block<2, 2>(2 * j, 2 * i) = B.transpose();  // conj(h)
    }
  return D;
}

TEST(HermitianPattern, SolvesLikeTheRealTwoByTwoForm) {
  const Eigen::MatrixXi E = edges();
  abf::HermitianPattern pattern = abf::hermitian_pattern(4, E);
  EXPECT_TRUE(pattern.matrix.is_complex);
  EXPECT_EQ(pattern.matrix.n, 4);
  EXPECT_EQ(pattern.matrix.nonzeros(), 4 + 4);
  EXPECT_EQ(pattern.edge_pos[4], -1);
  for (int i = 0; i < 4; ++i) abf::add_node_value(pattern, i, 6.0 + i);
  for (int e = 0; e < 4; ++e) abf::add_edge_value(pattern, E, e, {-1.0, 0.25 * (e + 1)});
  // Edge 1 is given high node first: the stored (1, 2) entry is the conjugate.
  const int p = pattern.edge_pos[1];
  EXPECT_DOUBLE_EQ(pattern.matrix.value[2 * p + 1], -0.5);

  abf::SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix);
  cholesky.factorize(pattern.matrix);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(8, -2.0, 3.0);  // (re, im) pairs
  const Eigen::VectorXd z = cholesky.solve(b);
  const Eigen::VectorXd expected = real_form(pattern.matrix).llt().solve(b);
  EXPECT_LT((z - expected).norm(), 1e-12 * expected.norm());
  EXPECT_THROW(cholesky.solve(Eigen::VectorXd::Ones(4)), std::invalid_argument);
  EXPECT_THROW(abf::multiply(pattern.matrix, Eigen::VectorXd::Ones(4)), std::invalid_argument);
}

// Edges of a side x side triangulated grid of nodes.
Eigen::MatrixXi grid_edges(int side) {
  std::vector<std::array<int, 2>> list;
  auto node = [&](int x, int y) { return y * side + x; };
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      if (x + 1 < side) list.push_back({node(x, y), node(x + 1, y)});
      if (y + 1 < side) list.push_back({node(x + 1 < side ? x + 1 : x, y + 1), node(x, y)});
    }
  Eigen::MatrixXi E(list.size(), 2);
  for (size_t e = 0; e < list.size(); ++e) E.row(e) << list[e][0], list[e][1];
  return E;
}

// A diagonally dominant 2x2-block system on the graph.
abf::BlockPattern grid_system(int nodes, const Eigen::MatrixXi& E) {
  abf::BlockPattern pattern = abf::block_pattern(nodes, E);
  for (int i = 0; i < nodes; ++i) {
    Eigen::Matrix2d B;
    B << 5.0, 0.5, 0.5, 6.0;
    abf::add_node_block(pattern, i, B);
  }
  for (int e = 0; e < E.rows(); ++e) {
    Eigen::Matrix2d B;
    B << -1.0, 0.2, -0.1, -1.0;
    if (E(e, 0) >= 0) abf::add_edge_block(pattern, E, e, B);
  }
  return pattern;
}

// The ordering computed on the node graph and expanded to 2x2 blocks: a supernodal-size
// grid system solves to its residual with near-linear fill.
TEST(SparseCholesky, LargeBlockSystemMatchesItsResidual) {
  const int side = 320;  // 102,400 nodes: 204,800 unknowns
  const Eigen::MatrixXi E = grid_edges(side);
  abf::BlockPattern pattern = grid_system(side * side, E);
  abf::SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix);
  cholesky.factorize(pattern.matrix);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(pattern.matrix.n, -1.0, 1.0);
  const Eigen::VectorXd x = cholesky.solve(b);
  EXPECT_LT((abf::multiply(pattern.matrix, x) - b).norm(), 1e-10 * b.norm());
  // Fill stays near-linear (nested dissection / AMD on a 2D grid), far below dense.
  EXPECT_LT(cholesky.factor_nonzeros(), 80.0 * pattern.matrix.n);
}

// One order of the whole graph, restricted to a subset (the interior, as ABF++ does with
// the layout's order): the same solution, and fill close to the subset's own ordering
// (25% more on this small AMD-ordered grid; on the 100K and 1M benchmark disks, between 5%
// less and 1% more).
TEST(SparseCholesky, SharedRankRestrictedToASubsetKeepsTheFill) {
  const int side = 160;
  const Eigen::MatrixXi E = grid_edges(side);
  const std::vector<int> rank = abf::fill_reducing_rank(side * side, E);
  std::vector<int> sorted = rank;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < side * side; ++k) ASSERT_EQ(sorted[k], k);  // a permutation

  std::vector<int> id(side * side, -1);
  int interior = 0;
  for (int y = 1; y + 1 < side; ++y)
    for (int x = 1; x + 1 < side; ++x) id[y * side + x] = interior++;
  const Eigen::MatrixXi sub_edges = abf::unknown_edges(E, id);
  abf::BlockPattern pattern = grid_system(interior, sub_edges);
  const std::vector<int> sub_rank = abf::unknown_rank(rank, id, interior);
  ASSERT_EQ(static_cast<int>(sub_rank.size()), interior);

  abf::SparseCholesky own, shared;
  own.analyze(pattern.matrix);
  shared.analyze(pattern.matrix, sub_rank);
  EXPECT_LT(shared.factor_nonzeros(), 1.3 * own.factor_nonzeros());
  own.factorize(pattern.matrix);
  shared.factorize(pattern.matrix);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(pattern.matrix.n, -1.0, 1.0);
  EXPECT_LT((shared.solve(b) - own.solve(b)).norm(), 1e-10 * own.solve(b).norm());
  EXPECT_THROW(shared.analyze(pattern.matrix, std::vector<int>(3, 0)), std::invalid_argument);
  EXPECT_TRUE(abf::unknown_rank({}, id, interior).empty());
}

// Above 200K nodes with positions, the coordinate dissection stands in for METIS: on a
// bumpy grid its fill is METIS's to within a few percent, and far below AMD's.
TEST(SparseCholesky, CoordinateDissectionMatchesMetisFillOnAGrid) {
  const int side = 450;  // 202,500 nodes
  const Eigen::MatrixXi E = grid_edges(side);
  Eigen::MatrixXd positions(side * side, 3);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      positions.row(y * side + x) << x, y, 0.3 * std::sin(0.1 * x) * std::cos(0.07 * y);
  const std::vector<int> geometric = abf::fill_reducing_rank(side * side, E, positions);
  const std::vector<int> metis = abf::fill_reducing_rank(side * side, E);  // AMD or METIS
  std::vector<int> sorted = geometric;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < side * side; ++k) ASSERT_EQ(sorted[k], k);

  abf::BlockPattern pattern = grid_system(side * side, E);
  abf::SparseCholesky by_geometry, by_metis;
  by_geometry.analyze(pattern.matrix, geometric);
  by_metis.analyze(pattern.matrix, metis);
  EXPECT_LT(by_geometry.factor_nonzeros(), 1.05 * by_metis.factor_nonzeros());
}

// A lower dissection_from tries METIS on a small grid, where it beats AMD; orderings taken
// side by side (seam searches, charts) equal the one taken alone.
TEST(SparseCholesky, DissectionOrderingsSideBySideEqualTheOneTakenAlone) {
  const int side = 100;
  const Eigen::MatrixXi E = grid_edges(side);
  const std::vector<int> alone = abf::fill_reducing_rank(side * side, E, Eigen::MatrixXd(), 1000);
  abf::BlockPattern pattern = grid_system(side * side, E);
  abf::SparseCholesky by_amd, by_dissection;
  by_amd.analyze(pattern.matrix, abf::fill_reducing_rank(side * side, E));
  by_dissection.analyze(pattern.matrix, alone);
  EXPECT_LT(by_dissection.factor_nonzeros(), 0.95 * by_amd.factor_nonzeros());

  std::vector<std::vector<int>> ranks(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int k = 0; k < 2; ++k) ranks[2 * t + k] = abf::fill_reducing_rank(side * side, E, Eigen::MatrixXd(), 1000);
    });
  for (auto& thread : threads) thread.join();
  for (const auto& rank : ranks) EXPECT_EQ(rank, alone);
}

// The library leaves the process's OpenMP settings alone: only pipeline::tune_process, which
// an application calls itself, serializes CHOLMOD's OpenMP regions.
TEST(SparseCholesky, LeavesTheProcesssOpenMpSettingsAlone) {
  if (omp_get_max_active_levels == nullptr) GTEST_SKIP() << "no OpenMP runtime";
  const int levels = omp_get_max_active_levels();
  ASSERT_GT(levels, 0);  // nothing in this test program has tuned the process
  const Eigen::MatrixXi E = edges();
  abf::BlockPattern pattern = abf::block_pattern(4, E);
  for (int i = 0; i < 4; ++i) abf::add_node_block(pattern, i, 5.0 * Eigen::Matrix2d::Identity());
  abf::SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix);
  cholesky.factorize(pattern.matrix);
  EXPECT_EQ(cholesky.solve(Eigen::VectorXd::Constant(8, 5.0)), Eigen::VectorXd::Ones(8));
  EXPECT_EQ(omp_get_max_active_levels(), levels);
}

}  // namespace
