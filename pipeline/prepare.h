#pragma once
// From a loaded model to the surface the stages work on: welded, repaired, with maps back
// to the model's vertices and faces.
#include <Eigen/Core>

#include "seams/mesh/repair.h"
#include "seams/mesh/topology.h"
#include "seams/mesh/weld.h"
#include "texture/io/load_model.h"

namespace pipeline {

struct PrepareOptions {
  mesh::WeldOptions weld;
  mesh::RepairOptions repair;
};

struct PreparedSurface {
  mesh::TriMesh surface;          // welded + repaired: manifold, consistently oriented
  mesh::EdgeTopology topology;    // of surface, built once
  Eigen::VectorXi to_model_vertex; // #V surface -> a vertex of Model::mesh at that position
  Eigen::VectorXi to_model_face;   // #F surface -> face of Model::mesh (same corners, maybe re-wound)
  std::vector<bool> face_flipped;  // #F surface, winding reversed by the repair
  int welded_vertices = 0;         // vertices after welding, before repair
  int merged_vertices = 0;         // model vertices merged by welding
  mesh::ManifoldReport defects;   // of the welded mesh, before repair
  mesh::RepairReport repairs;
};

// Throws mesh::InvalidInput (with the model's file name) when nothing usable is left.
PreparedSurface prepare_surface(const io::Model& model, const PrepareOptions& options = {});

}  // namespace pipeline
