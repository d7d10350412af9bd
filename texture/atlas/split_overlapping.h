#pragma once
// Splits a flattened chart whose UV layout overlaps itself (a boundary that crosses itself,
// folded or flipped triangles) into pieces whose layouts do not overlap.
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace atlas {

struct OverlapSplitOptions {
  double tolerance = 1e-9;  // relative to the chart's UV bounding-box diagonal: two triangles
                            // overlap when their interiors intersect deeper than this, so
                            // triangles that share an edge or a vertex never count
};

struct OverlapSplitResult {
  std::vector<std::vector<int>> pieces;  // face ids of F; together exactly `faces`; each piece
                                         // connected through shared edges and free of
                                         // overlaps; one piece (= faces) when nothing overlaps
};

// Region growing in face order: a piece starts at the first face not yet taken and grows in
// breadth-first order through faces sharing an edge, taking a face only when its UV
// triangle overlaps none of the piece's faces (separating-axis test, candidates from a
// uniform grid over the chart's UV box, and for the faces around a vertex of many faces, such
// as a fan's centre, from the directions they cover around it, so that a fan of n faces takes
// n log n, not n^2); faces left over start the next piece. Triangles with zero UV area
// overlap nothing. Deterministic.
// F: #F x 3 vertex ids; UV: #V x 2 (any convention); faces: ids into F (one chart).
// Throws mesh::InvalidInput when a face id or vertex id is out of range.
OverlapSplitResult split_overlapping(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                                     const std::vector<int>& faces, const OverlapSplitOptions& options = {});

struct OverlapPairs {
  std::vector<std::pair<int, int>> pairs;  // (i, j), i < j: positions in `faces` of two faces
                                           // whose UV interiors overlap
  bool complete = true;                    // false: more than max_pairs, the list is cut short
};

// Every pair of faces of one chart whose UV interiors overlap (the test and the candidate
// search of split_overlapping). Throws as split_overlapping.
OverlapPairs overlapping_pairs(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, const std::vector<int>& faces,
                               size_t max_pairs, const OverlapSplitOptions& options = {});

}  // namespace atlas
