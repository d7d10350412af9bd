#pragma once
// `texflat info`: what a model is made of, before any stage runs.
#include <string>
#include <vector>

#include "pipeline/prepare.h"

namespace pipeline {

struct ModelDescription {
  std::string file;
  int input_vertices = 0;      // as stored (glTF/OBJ split vertices at UV and normal seams)
  int vertices = 0;            // after welding positions
  int faces = 0;               // triangles read
  int primitives = 0;
  int uv_sets = 0;
  std::vector<std::string> materials;
  int degenerate_faces = 0;    // zero-area faces (dropped by the repair)
  int non_manifold_edges = 0;  // before repair
  int non_manifold_vertices = 0;
  int inconsistent_edges = 0;
  int components = 0;          // of the repaired surface
  int boundary_loops = 0;
  int genus = 0;               // summed over components
  std::vector<mesh::ComponentStats> component_list;
  std::vector<std::string> repairs;   // RepairReport::lines()
  std::vector<std::string> warnings;  // from loading
};

ModelDescription describe(const io::Model& model, const PreparedSurface& prepared);

// JSON text with the keys of issue 2 (vertices, faces, components, boundary_loops, genus,
// component_list, non_manifold_edges, degenerate_faces, ...).
std::string to_json(const ModelDescription& description);
// Human-readable lines.
std::string to_text(const ModelDescription& description);

}  // namespace pipeline
