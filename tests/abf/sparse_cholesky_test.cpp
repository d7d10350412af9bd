#include "abf/sparse_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <stdexcept>

#include "seams/errors.h"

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
  EXPECT_GT(cholesky.factor_nonzeros(), 0.0);
}

TEST(SparseCholesky, IndefiniteMatrixThrowsSolverFailure) {
  const Eigen::MatrixXi E = edges();
  abf::BlockPattern pattern = abf::block_pattern(4, E);
  for (int i = 0; i < 4; ++i) abf::add_node_block(pattern, i, (i == 2 ? -1.0 : 1.0) * Eigen::Matrix2d::Identity());
  abf::SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix);
  EXPECT_THROW(cholesky.factorize(pattern.matrix), seams::SolverFailure);
  EXPECT_THROW(cholesky.solve(Eigen::VectorXd::Ones(8)), seams::SolverFailure);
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

}  // namespace
