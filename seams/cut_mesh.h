#pragma once
// Opens a mesh along seam edges (Sheffer 2002, §3.3 "split the mesh, duplicating each
// interior mesh edge which corresponds to an arc in the MST").
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace seams {

struct CutMesh {
  // The cut mesh: faces keep their order and corners (corner c of the cut mesh is
  // corner c of the input), vertices are split into one copy per wedge (a maximal fan
  // of corners around a vertex not crossed by a seam edge). Per-vertex attributes
  // (N, UV sets, C) are copied from the original vertex, face_primitive as is.
  mesh::TriMesh mesh;
  Eigen::VectorXi to_original_vertex;  // #V' -> vertex of the input mesh
  int split_vertices = 0;              // #V' minus the input vertices that faces use
};

// is_seam_edge: #E flags over topo's edges (SeamResult::is_seam_edge); flags on
// boundary edges change nothing. Vertices no face uses are left out.
// Preconditions: topo = build_edge_topology(mesh.F, mesh.num_vertices()).
// Throws InvalidInput when the sizes of topo, is_seam_edge or a per-vertex attribute do
// not match.
CutMesh cut_mesh(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const std::vector<bool>& is_seam_edge);

}  // namespace seams
