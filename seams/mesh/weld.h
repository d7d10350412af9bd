#pragma once
// Welding: glTF and OBJ split vertices wherever UVs or normals differ; every stage
// works on the welded surface and writes results back through the maps kept here.
#include <Eigen/Core>

#include "seams/mesh/mesh.h"

namespace mesh {

struct WeldOptions {
  // Positions closer than relative_tolerance * bounding_box_diagonal are one vertex
  // (scale-free: the same welding at any unit). 0 welds bitwise-equal positions only.
  double relative_tolerance = 1e-7;
};

struct WeldResult {
  TriMesh mesh;                 // welded positions and F only (attributes stay on the input)
  Eigen::VectorXi to_welded;    // #V input -> welded vertex, -1 for vertices no face uses
  Eigen::VectorXi to_original;  // #V welded -> one input vertex with that position
  int merged_vertices = 0;      // input vertices used by faces minus welded vertices
  int unreferenced_vertices = 0;// input vertices no face uses (left out)
};

// Welds positions of the vertices that faces use. Unused vertices are left out, so
// they cannot change scale or packing. Precondition: finite positions.
WeldResult weld(const TriMesh& mesh, const WeldOptions& options = {});

}  // namespace mesh
