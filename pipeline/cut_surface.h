#pragma once
// The seams stage on a prepared surface: spanning-tree seams, then the cut into disks.
#include "pipeline/prepare.h"
#include "seams/compute_seams.h"
#include "seams/cut_mesh.h"

namespace pipeline {

struct CutOptions {
  seams::SeamOptions seams;
  // When every component is already a disk, keep it whole (texflat flatten's default);
  // the full pipeline always cuts through the high-curvature nodes.
  bool skip_if_disks = false;
};

struct CutSurface {
  seams::SeamResult seams;   // empty edges when skipped
  seams::CutMesh cut;        // faces in the surface's order
  bool skipped = false;
  double seconds = 0.0;      // seams + cut
};

CutSurface cut_surface(const PreparedSurface& prepared, const CutOptions& options = {});

// True when every component has Euler characteristic 1 and one boundary loop.
bool all_disks(const mesh::EdgeTopology& topo, const Eigen::MatrixXi& F);

}  // namespace pipeline
