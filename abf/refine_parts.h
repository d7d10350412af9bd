#pragma once
// The refinement's solves (abf/refine_lengths.h): the Ceres problem of a part of the charts,
// its convergence test and progress, and the parts solved side by side into one result.
#include <Eigen/Core>
#include <chrono>
#include <vector>

#include "abf/refine_energy.h"
#include "abf/refine_lengths.h"
#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace abf {

// The charts, each face's frame and area, and the area-normalized start.
struct RefineCharts {
  mesh::EdgeTopology topo;
  int count = 0;
  Eigen::VectorXi of_face;        // #F
  std::vector<int> of_vertex;     // #V, -1 for vertices no face uses
  std::vector<TriangleFrame> frames;      // #F, valid where has_frame
  std::vector<char> has_frame;    // #F, 0 for faces degenerate in 3D
  Eigen::VectorXd area3;          // #F, 3D areas (0 without a frame)
  std::vector<double> alpha;      // #F, sqrt(A_t / sum A): the residuals' weights
  Eigen::MatrixXd X;              // #V x 2, UV scaled per chart to UV area = 3D area
  int unscaled_charts = 0;        // charts with zero 3D or UV area, left as they were
};

// Refines params (interleaved (u, v) per vertex of mesh, the area-normalized start, in place)
// for RefineOptions, within options.max_seconds counted from start: each chart of 256 faces or
// more is its own Ceres problem, the smaller ones are bundled by start distortion into problems
// of about 256 faces, solved side by side (TBB). Fills result's iterations (of the part that
// ran the most), termination (the worst part's) and warnings. vertex_rank: as refine_lengths
// takes it.
void refine_parts(const mesh::TriMesh& mesh, const RefineCharts& charts, const RefineOptions& options,
                  const std::vector<int>& vertex_rank, std::chrono::steady_clock::time_point start,
                  std::vector<double>& params, RefineResult& result);

}  // namespace abf
