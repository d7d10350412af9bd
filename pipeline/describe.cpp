#include "pipeline/describe.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include "pipeline/surface_counts_json.h"

namespace pipeline {

ModelDescription describe(const io::Model& model, const PreparedSurface& prepared) {
  ModelDescription d;
  d.file = model.source.string();
  d.input_vertices = model.mesh.num_vertices();
  d.vertices = prepared.welded_vertices;
  d.faces = model.mesh.num_faces();
  d.primitives = static_cast<int>(model.primitives.size());
  d.uv_sets = static_cast<int>(model.mesh.UV.size());
  d.materials = model.materials;
  d.degenerate_faces = prepared.repairs.degenerate_faces;
  d.non_manifold_edges = prepared.defects.non_manifold_edges;
  d.non_manifold_vertices = prepared.defects.non_manifold_vertices;
  d.inconsistent_edges = prepared.defects.inconsistent_edges;
  d.component_list = mesh::component_stats(prepared.topology, prepared.surface.F);
  d.components = static_cast<int>(d.component_list.size());
  for (const auto& c : d.component_list) {
    d.boundary_loops += c.boundary_loops;
    d.genus += c.genus;
  }
  d.repairs = prepared.repairs.lines();
  d.warnings = model.warnings;
  return d;
}

nlohmann::json surface_counts_json(const SurfaceCounts& c) {
  return {{"file", c.file}, {"vertices", c.vertices}, {"faces", c.faces},
          {"components", c.components}, {"boundary_loops", c.boundary_loops}, {"genus", c.genus}};
}

std::string to_json(const ModelDescription& d) {
  nlohmann::json j = surface_counts_json({.file = d.file, .vertices = d.vertices, .faces = d.faces,
                                          .components = d.components, .boundary_loops = d.boundary_loops,
                                          .genus = d.genus});
  j["input_vertices"] = d.input_vertices;
  j["primitives"] = d.primitives;
  j["uv_sets"] = d.uv_sets;
  j["materials"] = d.materials;
  j["non_manifold_edges"] = d.non_manifold_edges;
  j["non_manifold_vertices"] = d.non_manifold_vertices;
  j["inconsistent_edges"] = d.inconsistent_edges;
  j["degenerate_faces"] = d.degenerate_faces;
  j["component_list"] = nlohmann::json::array();
  for (const auto& c : d.component_list)
    j["component_list"].push_back({{"vertices", c.vertices}, {"edges", c.edges}, {"faces", c.faces},
                                   {"boundary_loops", c.boundary_loops},
                                   {"euler_characteristic", c.euler_characteristic}, {"genus", c.genus}});
  j["repairs"] = d.repairs;
  j["warnings"] = d.warnings;
  return j.dump(2);
}

std::string to_text(const ModelDescription& d) {
  std::ostringstream out;
  out << d.file << "\n"
      << "  vertices            " << d.vertices << " welded (" << d.input_vertices << " stored)\n"
      << "  faces               " << d.faces << " in " << d.primitives << " primitives\n"
      << "  components          " << d.components << "\n"
      << "  boundary loops      " << d.boundary_loops << "\n"
      << "  genus               " << d.genus << "\n"
      << "  non-manifold edges  " << d.non_manifold_edges << " (vertices " << d.non_manifold_vertices << ")\n"
      << "  inconsistent edges  " << d.inconsistent_edges << "\n"
      << "  degenerate faces    " << d.degenerate_faces << "\n"
      << "  UV sets             " << d.uv_sets << "\n"
      << "  materials           " << d.materials.size() << "\n";
  for (const auto& r : d.repairs) out << "  repair: " << r << "\n";
  for (const auto& w : d.warnings) out << "  warning: " << w << "\n";
  return out.str();
}

}  // namespace pipeline
