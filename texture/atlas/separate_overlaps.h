#pragma once
// Splits a flattened chart whose UV layout overlaps itself into pieces that do not, along
// the shortest cut that separates the overlapping layers: a chart that wraps around lays
// two parts of the surface over one region of the plane, and the minimum cut between the
// two (3D edge lengths as capacities) is far shorter than the ragged border that region
// growing (split_overlapping) leaves.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"
#include "texture/atlas/split_overlapping.h"

namespace atlas {

struct SeparateOptions {
  int max_cuts = 8;           // minimum cuts per chart at most; then region growing
  int pairs_per_face = 8;     // overlapping face pairs listed at most per face (plus 1024);
                              // beyond, region growing splits the chart
  OverlapSplitOptions overlap;
};

enum class SeparateStatus {
  no_overlap,    // one piece: the chart
  cut,           // minimum cuts separated every overlapping pair
  region_grown,  // some piece was split by region growing (layers not two-colourable,
                 // too many pairs or cuts)
};
std::string to_string(SeparateStatus status);

struct SeparateResult {
  std::vector<std::vector<int>> pieces;  // face ids of mesh.F, each sorted, together exactly
                                         // `faces`; each edge-connected and overlap-free
  int cuts = 0;                          // minimum cuts made
  SeparateStatus status = SeparateStatus::no_overlap;
};

// Lists the chart's overlapping face pairs; groups the overlapping faces into layers (faces
// joined through shared edges stay in one layer, faces that overlap go to opposite layers);
// and cuts the chart by a minimum s-t cut over its faces (Boykov-Kolmogorov max flow), one
// layer on each side. Each side's edge-connected components become pieces, and a piece that
// still overlaps itself is cut again. Deterministic. Throws as split_overlapping for ids out
// of range.
SeparateResult separate_overlaps(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const std::vector<int>& faces,
                                 const SeparateOptions& options = {});

}  // namespace atlas
