#pragma once
// Cuts one flattened chart in two (or a few) along its narrowest neck, so that its pieces
// fill a square atlas better than the chart alone. Pieces keep their UVs: nothing is
// flattened again; the vertices on the cut are shared by two pieces (the packer duplicates
// them).
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"

namespace atlas {

struct NeckSplitOptions {
  double min_piece_area = 0.2;  // fraction of the chart's UV area each side of the cut keeps
                                // at least (in (0, 0.5])
  int directions = 8;           // cut directions tried, evenly over 180 degrees starting
                                // across the chart's principal (longest) axis
  double cut_weight = 1.0;      // price of the cut's length per sqrt(chart area), against the
                                // pieces' square boxes per chart area
  // The line's staircase of edges is then replaced by the shortest cut between the faces
  // farther than this from the line (a fraction of the chart's extent across it); 0 keeps
  // the staircase.
  double band = 0.05;
  // Optional, not owned: #F x 3 cost factors of the edges (chart_sweep.h's sweep_chart), so
  // that the cut's price is its length x weight (e.g. seams where nobody looks); null = 1.
  const Eigen::MatrixXd* edge_weight = nullptr;
};

struct NeckSplitResult {
  std::vector<std::vector<int>> pieces;  // face ids of mesh.F, sorted; together exactly
                                         // `faces`, each connected through shared edges;
                                         // empty when no admissible cut exists
  double cut_length = 0.0;               // 3D length of the edges the cut opens (model units),
                                         // unweighted
};

// Sweeps a line across the chart in each direction: faces whose UV centroid lies before the
// line form one side. Among positions where each side keeps at least min_piece_area of the
// area, the one with the lowest score wins: the squares around the two sides (side = the
// longer side of each side's box along the sweep) per chart area, plus cut_weight x the cut's
// 3D length x edge_weight (interior edges between the sides) per sqrt(chart area) — short
// cuts across narrow necks that leave compact pieces. Ties go to the first direction, then
// the first position. Within `band` of the chosen line the cut is then a minimum cut (its cost never
// exceeds the line's). Each side's edge-connected components become pieces.
// Deterministic.
// mesh: V #V x 3, F #F x 3; UV: #V x 2 (the chart's flattening, any convention); faces: one
// chart's face ids. Throws mesh::InvalidInput for a face or vertex id out of range or
// min_piece_area outside (0, 0.5], directions < 1, cut_weight < 0, band outside [0, 0.5] or an
// edge_weight not #F x 3.
NeckSplitResult split_at_neck(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                              const std::vector<int>& faces, const NeckSplitOptions& options = {});

// The same for each of min_piece_areas (options.min_piece_area unused), from one set of
// sweeps: result j is what options with min_piece_area = min_piece_areas[j] gives.
std::vector<NeckSplitResult> split_at_neck(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                                           const std::vector<int>& faces, const NeckSplitOptions& options,
                                           const std::vector<double>& min_piece_areas);

}  // namespace atlas
