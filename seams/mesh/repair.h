#pragma once
// Repairs that make a welded mesh manifold and consistently oriented, each counted.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"

namespace mesh {

struct RepairOptions {
  bool drop_degenerate_faces = true;  // zero-area faces (geometry.h, kDegenerateRatio)
  bool drop_duplicate_faces = true;   // faces on the same three vertices, either winding
  bool split_non_manifold = true;     // else throw InvalidInput on a non-manifold edge/vertex
  bool orient_consistently = true;    // flip faces per component to agree with the majority
};

struct RepairReport {
  int degenerate_faces = 0;           // dropped
  int duplicate_faces = 0;            // dropped
  int non_manifold_edges = 0;         // edges with > 2 faces, separated into manifold sheets
  int non_manifold_vertices = 0;      // vertices split into one copy per fan
  int flipped_faces = 0;              // faces re-oriented
  int non_orientable_cuts = 0;        // edges cut because no consistent orientation exists
  int detached_faces = 0;             // faces cut loose where sheets met around both ends of an edge
  int unreferenced_vertices = 0;      // vertices no remaining face uses, left out
  bool any() const;
  std::vector<std::string> lines() const;  // "dropped 4 degenerate faces", ... for logs and reports
};

struct RepairResult {
  TriMesh mesh;                 // manifold, consistently oriented; V and F only
  Eigen::VectorXi to_input_face;    // #F' -> face of the input
  Eigen::VectorXi to_input_vertex;  // #V' -> vertex of the input
  std::vector<bool> face_flipped;   // #F', true where the winding was reversed
  RepairReport report;
};

// Throws InvalidInput when no non-degenerate face is left, or for non-finite positions,
// or (split_non_manifold off) for non-manifold input.
RepairResult repair(const TriMesh& welded, const RepairOptions& options = {});

}  // namespace mesh
