#pragma once
// Edge topology of a manifold, consistently oriented triangle mesh, built once from F.
//
// Halfedges are corners (mesh.h): halfedge c = 3f+k runs F(f,k) -> F(f,(k+1)%3).
// Meshes that are not manifold or not consistently oriented go through
// mesh::repair (repair.h) first; build_edge_topology refuses them.
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"

namespace mesh {

struct EdgeTopology {
  Eigen::MatrixXi EV;             // #E x 2 edge endpoints
  Eigen::MatrixXi FE;             // #F x 3, FE(f,k) = edge of halfedge 3f+k: F(f,k) -> F(f,(k+1)%3)
  Eigen::MatrixXi EF;             // #E x 2; EF(e,0) is the face whose halfedge runs EV(e,0) -> EV(e,1),
                                  // EF(e,1) the other face or -1 on the boundary
  Eigen::VectorXi twin;           // 3F, the opposite halfedge across the edge, -1 on the boundary
  Eigen::VectorXi vertex_corner;  // #V, an outgoing halfedge of v; on the boundary the one whose
                                  // edge is a boundary edge (start of the ccw rotation); -1 if unused
  std::vector<bool> boundary_vertex;  // #V
  int num_vertices = 0;

  int num_edges() const { return static_cast<int>(EV.rows()); }
  int num_faces() const { return static_cast<int>(FE.rows()); }
  bool is_boundary_edge(int e) const { return EF(e, 1) < 0; }
};

// Builds the topology. Throws InvalidInput naming the edge or vertex when an edge has
// more than two faces, two faces traverse an edge the same way, or a vertex's faces
// form more than one fan (run mesh::repair first).
EdgeTopology build_edge_topology(const Eigen::MatrixXi& F, int num_vertices);

// Outgoing halfedges of v in counter-clockwise order, starting at vertex_corner(v).
std::vector<int> one_ring_corners(const EdgeTopology& topo, int v);

// Neighbour vertices of v in the same order as one_ring_corners, plus, for a boundary
// vertex, the last neighbour closing the open fan.
std::vector<int> one_ring_vertices(const EdgeTopology& topo, const Eigen::MatrixXi& F, int v);

// Boundary loops as vertex sequences, each following the boundary halfedges in order.
std::vector<std::vector<int>> boundary_loops(const EdgeTopology& topo, const Eigen::MatrixXi& F);

// Connected component id per face (#F), ids 0..n-1 in order of first face.
Eigen::VectorXi face_components(const EdgeTopology& topo, int* num_components = nullptr);

struct ComponentStats {
  int vertices = 0, edges = 0, faces = 0, boundary_loops = 0;
  int euler_characteristic = 0;  // V - E + F
  int genus = 0;                 // (2 - chi - boundary_loops) / 2
};
// Per-component counts, in face_components order.
std::vector<ComponentStats> component_stats(const EdgeTopology& topo, const Eigen::MatrixXi& F);

// Counts of defects that build_edge_topology refuses, for reports (any F).
struct ManifoldReport {
  int non_manifold_edges = 0;    // edges with more than two faces
  int inconsistent_edges = 0;    // two-face edges traversed the same way by both faces
  int non_manifold_vertices = 0; // vertices whose faces form more than one fan
};
ManifoldReport manifold_report(const Eigen::MatrixXi& F, int num_vertices);

}  // namespace mesh
