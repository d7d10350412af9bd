#include "abf/lscm.h"

#include "seams/geometry.h"

namespace abf {

Layout lscm(const seams::TriMesh& chart, const seams::EdgeTopology& topo, const LayoutOptions& options,
            const std::vector<int>& vertex_rank) {
  return angles_to_uv(chart, topo, seams::corner_angles(chart), options, vertex_rank);
}

Flattening lscm(const seams::TriMesh& cut_mesh, const AbfOptions& options) {
  AbfOptions lscm_options = options;
  lscm_options.method = Method::lscm;
  return flatten(cut_mesh, lscm_options);
}

}  // namespace abf
