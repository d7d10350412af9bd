#include "abf/lscm.h"

#include "seams/mesh/geometry.h"

namespace abf {

Layout lscm(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, const LayoutOptions& options,
            const std::vector<int>& vertex_rank) {
  return angles_to_uv(chart, topo, mesh::corner_angles(chart), options, vertex_rank);
}

Flattening lscm(const mesh::TriMesh& cut_mesh, const AbfOptions& options) {
  AbfOptions lscm_options = options;
  lscm_options.method = Method::lscm;
  return flatten(cut_mesh, lscm_options);
}

}  // namespace abf
