#include "pipeline/prepare.h"

#include "seams/errors.h"

namespace pipeline {

PreparedSurface prepare_surface(const texture::Model& model, const PrepareOptions& options) {
  PreparedSurface out;
  try {
    const seams::WeldResult welded = seams::weld(model.mesh, options.weld);
    out.welded_vertices = welded.mesh.num_vertices();
    out.merged_vertices = welded.merged_vertices;
    out.defects = seams::manifold_report(welded.mesh.F, welded.mesh.num_vertices());
    seams::RepairResult repaired = seams::repair(welded.mesh, options.repair);
    out.surface = std::move(repaired.mesh);
    out.repairs = repaired.report;
    out.face_flipped = std::move(repaired.face_flipped);
    out.to_model_face = repaired.to_input_face;
    out.to_model_vertex.resize(out.surface.num_vertices());
    for (int v = 0; v < out.surface.num_vertices(); ++v)
      out.to_model_vertex(v) = welded.to_original(repaired.to_input_vertex(v));
    out.topology = seams::build_edge_topology(out.surface.F, out.surface.num_vertices());
  } catch (const seams::InvalidInput& e) {
    throw seams::InvalidInput(model.source.string() + ": " + e.what());
  }
  return out;
}

}  // namespace pipeline
