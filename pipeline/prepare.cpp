#include "pipeline/prepare.h"

#include "seams/mesh/errors.h"

namespace pipeline {

PreparedSurface prepare_surface(const io::Model& model, const PrepareOptions& options) {
  PreparedSurface out;
  try {
    const mesh::WeldResult welded = mesh::weld(model.mesh, options.weld);
    out.welded_vertices = welded.mesh.num_vertices();
    out.merged_vertices = welded.merged_vertices;
    out.defects = mesh::manifold_report(welded.mesh.F, welded.mesh.num_vertices());
    mesh::RepairResult repaired = mesh::repair(welded.mesh, options.repair);
    out.surface = std::move(repaired.mesh);
    out.repairs = repaired.report;
    out.face_flipped = std::move(repaired.face_flipped);
    out.to_model_face = repaired.to_input_face;
    out.to_model_vertex.resize(out.surface.num_vertices());
    for (int v = 0; v < out.surface.num_vertices(); ++v)
      out.to_model_vertex(v) = welded.to_original(repaired.to_input_vertex(v));
    out.topology = mesh::build_edge_topology(out.surface.F, out.surface.num_vertices());
  } catch (const mesh::InvalidInput& e) {
    throw mesh::InvalidInput(model.source.string() + ": " + e.what());
  }
  return out;
}

}  // namespace pipeline
