#pragma once
// Sparse symmetric positive-definite solves for all abf solvers (ABF++ Newton steps,
// layout, LSCM) and for the refine step: a small CHOLMOD wrapper plus the 2x2-block
// sparsity pattern those systems share.
//
// Usage: build the pattern once, analyze once (fill-reducing ordering + symbolic
// factorization), then per step overwrite SymmetricSparse::value, factorize, solve.
// CHOLMOD's status is translated to exceptions here (STYLE.md "Convert at the boundary").
//
// Two kinds of systems: real ones with 2x2 blocks per graph node (ABF++ multipliers), and
// complex Hermitian ones with one entry per node (the layout: its real 2x2 blocks all have
// the form [a -b; b a], so z = u + i v halves the factorization's flops). The fill-reducing
// ordering is always computed on the node graph, never on the expanded unknowns.
#include <Eigen/Core>
#include <complex>
#include <memory>
#include <vector>

namespace abf {

// Upper triangle (row <= column) of a symmetric (real) or Hermitian (complex) n x n matrix
// in compressed columns, 0-based int indices, rows sorted and unique within each column.
struct SymmetricSparse {
  int n = 0;                   // unknowns (complex ones when is_complex)
  bool is_complex = false;     // value holds (real, imaginary) pairs: 2 doubles per entry
  int block_size = 1;          // unknowns per graph node, the unit of the fill-reducing
                               // ordering (2 for BlockPattern); n is a multiple of it and
                               // every node block is stored in full
  std::vector<int> col_start;  // n + 1
  std::vector<int> row;        // nnz
  std::vector<double> value;   // nnz, or 2 nnz when is_complex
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

// The graph edges between unknowns: row e is (id[EV(e,0)], id[EV(e,1)]) when both mesh
// vertices are unknowns (id >= 0), else (-1, -1). id maps mesh vertices to unknowns.
Eigen::MatrixXi unknown_edges(const Eigen::MatrixXi& EV, const std::vector<int>& id);

// Adds the 2x2 block B to the block of nodes (i, j) of edge e, where node i is edge row
// e's column 0 entry (edges(e,0)) and B maps node j's unknowns to node i's: the matrix
// gets A(2i+a, 2j+b) += B(a, b) and, by symmetry, A(2j+b, 2i+a) += B(a, b).
void add_edge_block(BlockPattern& pattern, const Eigen::MatrixXi& edges, int e,
                    const Eigen::Matrix2d& B);
// Adds the symmetric 2x2 block B to node i's diagonal block (uses B's upper triangle).
void add_node_block(BlockPattern& pattern, int i, const Eigen::Matrix2d& B);

// The pattern of a Hermitian matrix with one complex unknown per graph node and one entry
// per graph edge (same edge rules as block_pattern).
struct HermitianPattern {
  SymmetricSparse matrix;      // is_complex, n = nodes
  std::vector<int> diag_pos;   // node i: entry index of (i, i)
  std::vector<int> edge_pos;   // edge e: entry index of its (lower, higher) node pair; -1 if skipped
};
HermitianPattern hermitian_pattern(int nodes, const Eigen::MatrixXi& edges);
// H(edges(e,0), edges(e,1)) += z and, by Hermitian symmetry, H(edges(e,1), edges(e,0)) += conj(z).
void add_edge_value(HermitianPattern& pattern, const Eigen::MatrixXi& edges, int e, std::complex<double> z);
// H(i, i) += value (a Hermitian diagonal is real).
void add_node_value(HermitianPattern& pattern, int i, double value);

// y = A x for the real symmetric matrix whose upper triangle A stores (x has A.n entries).
Eigen::VectorXd multiply(const SymmetricSparse& A, const Eigen::VectorXd& x);

// A fill-reducing order of a graph's nodes: rank[node] is its position (AMD, and from
// dissection_from nodes also a nested dissection, keeping the one with less fill: coordinate_dissection's
// when positions (#nodes rows) are given and it beats AMD clearly, else METIS's). Computed once per chart on the graph of
// all its vertices and shared by every system on a subset of them (ABF++ multipliers on the
// interior vertices, the layout on all but two): removing nodes from a nested-dissection
// order keeps its separators, and on a 1M-face mesh an ordering costs about 1 s (3 s with
// METIS) against a 6 s factorization. Same edge rules as block_pattern. A system solved and
// modified many times over (abf::DistortionPredictor's) repays the dissections on smaller
// graphs: it passes a lower dissection_from.
constexpr int kDissectionFromNodes = 200000;
std::vector<int> fill_reducing_rank(int nodes, const Eigen::MatrixXi& edges,
                                    const Eigen::MatrixXd& positions = Eigen::MatrixXd(),
                                    int dissection_from = kDissectionFromNodes);
// vertex_rank restricted to the unknowns (id maps mesh vertices to unknowns, -1 for none):
// rank[id[v]] = vertex_rank[v]. Empty when vertex_rank is empty.
std::vector<int> unknown_rank(const std::vector<int>& vertex_rank, const std::vector<int>& id, int unknowns);

// CHOLMOD Cholesky factorization L L^H = P A P^T of a symmetric or Hermitian positive-definite
// matrix. Complex systems take and return vectors of 2n doubles, (real, imaginary) interleaved:
// the same memory as the real 2x2-block form's (u_i, v_i) pairs.
class SparseCholesky {
 public:
  // row_modifications: for a factor mostly moved by row modifications (a rank-2 update per
  // changed row) and solved many times in between.
  enum class FactorUse { solves, row_modifications };
  explicit SparseCholesky(FactorUse use = FactorUse::solves);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  // Fill-reducing ordering of A's node graph (A.n / A.block_size nodes) and symbolic
  // factorization of A's pattern (values ignored). node_rank, when given, is that ordering
  // (distinct values, nodes taken in increasing rank; see unknown_rank); otherwise it is
  // computed as fill_reducing_rank does. Every later factorize() must pass a matrix with
  // this same pattern. Throws mesh::SolverFailure on CHOLMOD errors (out of memory, ...).
  void analyze(const SymmetricSparse& A, const std::vector<int>& node_rank = {});
  // Numeric factorization of A (same pattern as analyze()). Throws mesh::SolverFailure
  // when A is not positive definite (naming the failing column) or on CHOLMOD errors.
  void factorize(const SymmetricSparse& A);
  // x = A^{-1} b with the last factorization; b has n entries (2n for a complex A). Throws mesh::SolverFailure
  // if nothing is factorized or the result is not finite.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  // Row modifications of the last factorization (CHOLMOD's Modify module), for real
  // systems: row and column i of A become the identity's, or take new values back. Each is
  // a rank-2 update along the elimination tree, far cheaper than a new factorization when
  // few rows change (a Dirichlet vertex added to or removed from a Poisson problem). The
  // first one after factorize() works on a simplicial LDL^T copy of the factor, which
  // solve() then uses until the next factorize(). Indices are A's own (not permuted).
  // Estimated floating-point operations of modifying row i, comparable to factor_flops()
  // (0 until a factorization exists).
  double modification_flops(int i);
  // Whether rows were modified since the last factorize() (solve() uses the modified copy).
  bool modified() const;
  // Row and column i become those of the identity (A(i,i) = 1, the rest of both 0).
  // pattern: the columns of row i in the analyzed pattern of A (a superset will do).
  void set_identity_row(int i, const std::vector<int>& pattern);
  // Row and column i, now the identity's, take the values of column i of the new A: rows
  // and values list its nonzeros (the diagonal included; rows whose own row is the
  // identity's must not appear).
  void restore_row(int i, const std::vector<int>& rows, const std::vector<double>& values);

  bool analyzed() const;
  // Nonzeros of the factor L (symbolic count after analyze()), for memory estimates.
  double factor_nonzeros() const;
  // Floating-point operations of one numeric factorization (CHOLMOD's count after analyze()).
  double factor_flops() const;

 private:
  friend std::vector<int> fill_reducing_rank(int nodes, const Eigen::MatrixXi& edges,
                                             const Eigen::MatrixXd& positions, int dissection_from);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace abf
