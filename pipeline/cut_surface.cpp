#include "pipeline/cut_surface.h"

#include <chrono>

namespace pipeline {

bool all_disks(const mesh::EdgeTopology& topo, const Eigen::MatrixXi& F) {
  for (const auto& c : mesh::component_stats(topo, F))
    if (c.euler_characteristic != 1 || c.boundary_loops != 1) return false;
  return true;
}

CutSurface cut_surface(const PreparedSurface& prepared, const CutOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  CutSurface out;
  const auto& topo = prepared.topology;
  if (options.skip_if_disks && all_disks(topo, prepared.surface.F)) {
    out.skipped = true;
    out.seams.is_seam_edge.assign(topo.num_edges(), false);
  } else {
    out.seams = seams::compute_seams(prepared.surface, topo, options.seams);
  }
  out.cut = seams::cut_mesh(prepared.surface, topo, out.seams.is_seam_edge);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace pipeline
