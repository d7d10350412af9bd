#pragma once
// Nested dissection of a mesh graph by its vertex positions: a fast stand-in for METIS's
// node bisection when a graph has coordinates (on a 500K-vertex graph on this project's
// machine METIS takes 3 s, a fifth of a 1M-face ABF++ run; this 0.4-0.7 s).
//
// Each part is split at the median of the coordinate axis giving the smallest separator;
// the vertices of the upper half that touch the lower half form the separator, numbered
// after both halves, and the halves are split again down to `leaf_size` vertices. The result is a constraint set
// per vertex (children before their separator) for a constrained minimum-degree ordering
// (CAMD), which orders within each set. Any ordering is correct; a poor one only adds fill,
// which SparseCholesky's callers compare against AMD's and METIS's.
#include <Eigen/Core>
#include <vector>

namespace abf {

// adjacency: CSR of a symmetric graph without self loops (neighbours of node i are
// adjacency[start[i] .. start[i+1])); positions: #nodes x 3 (or 2), finite.
// Returns constraint sets in [0, number of sets), one per node.
std::vector<int> coordinate_dissection(const std::vector<int>& start, const std::vector<int>& adjacency,
                                       const Eigen::MatrixXd& positions, int leaf_size = 128);

}  // namespace abf
