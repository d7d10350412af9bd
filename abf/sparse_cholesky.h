#pragma once
// Sparse symmetric positive-definite solves for all abf solvers (ABF++ Newton steps,
// layout, LSCM) and for the refine step: a small CHOLMOD wrapper plus the 2x2-block
// sparsity pattern those systems share.
//
// Usage: build the pattern once, analyze once (fill-reducing ordering + symbolic
// factorization), then per step overwrite SymmetricSparse::value, factorize, solve.
// CHOLMOD's status is translated to exceptions here (STYLE.md "Convert at the boundary").
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace abf {

// Upper triangle (row <= column) of a symmetric n x n matrix in compressed columns,
// 0-based int indices, rows sorted and unique within each column.
struct SymmetricSparse {
  int n = 0;
  std::vector<int> col_start;  // n + 1
  std::vector<int> row;        // nnz
  std::vector<double> value;   // nnz
  int nonzeros() const { return static_cast<int>(row.size()); }
};

// The pattern of a symmetric matrix with one 2x2 block per graph node (unknowns 2i, 2i+1)
// and one 2x2 block per graph edge {i, j}, both blocks full. Positions index
// SymmetricSparse::value, so a system is assembled by plain additions, in linear time.
struct BlockPattern {
  SymmetricSparse matrix;      // 2 * nodes unknowns
  // Node i: value[diag_pos(i,0)] is entry (2i, 2i); value[diag_pos(i,1)] is (2i, 2i+1)
  // and value[diag_pos(i,1) + 1] is (2i+1, 2i+1).
  Eigen::MatrixXi diag_pos;    // #nodes x 2
  // Edge e = {i, j} with i < j (the edge's lower node first): entries (2i, 2j), (2i+1, 2j)
  // at edge_pos(e,0), +1 and (2i, 2j+1), (2i+1, 2j+1) at edge_pos(e,1), +1.
  // Edges with an endpoint < 0 (not an unknown) get -1.
  Eigen::MatrixXi edge_pos;    // #edges x 2
};

// Pattern for `nodes` nodes and the given edges (#E x 2 node ids; ids < 0 mean "not an
// unknown" and the edge is skipped; an edge must not repeat or be a loop).
// Throws std::invalid_argument on ids >= nodes, loops or repeated edges. O(nodes + edges).
BlockPattern block_pattern(int nodes, const Eigen::MatrixXi& edges);

// Adds the 2x2 block B to the block of nodes (i, j) of edge e, where node i is edge row
// e's column 0 entry (edges(e,0)) and B maps node j's unknowns to node i's: the matrix
// gets A(2i+a, 2j+b) += B(a, b) and, by symmetry, A(2j+b, 2i+a) += B(a, b).
void add_edge_block(BlockPattern& pattern, const Eigen::MatrixXi& edges, int e,
                    const Eigen::Matrix2d& B);
// Adds the symmetric 2x2 block B to node i's diagonal block (uses B's upper triangle).
void add_node_block(BlockPattern& pattern, int i, const Eigen::Matrix2d& B);

// y = A x for the symmetric matrix whose upper triangle A stores (x has A.n entries).
Eigen::VectorXd multiply(const SymmetricSparse& A, const Eigen::VectorXd& x);

// CHOLMOD Cholesky factorization L L^T = P A P^T of a symmetric positive-definite matrix.
class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  // Fill-reducing ordering and symbolic factorization of A's pattern (values ignored).
  // Every later factorize() must pass a matrix with this same pattern.
  // Throws seams::SolverFailure on CHOLMOD errors (out of memory, ...).
  void analyze(const SymmetricSparse& A);
  // Numeric factorization of A (same pattern as analyze()). Throws seams::SolverFailure
  // when A is not positive definite (naming the failing column) or on CHOLMOD errors.
  void factorize(const SymmetricSparse& A);
  // x = A^{-1} b with the last factorization; b has n entries. Throws seams::SolverFailure
  // if nothing is factorized or the result is not finite.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  bool analyzed() const;
  // Nonzeros of the factor L (symbolic count after analyze()), for memory estimates.
  double factor_nonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace abf
