#pragma once
// The cube cut into its six sides as charts (a cut mesh), with isometric planar UVs per side.
#include <Eigen/Core>

#include "seams/mesh/mesh.h"

namespace test_support {

// mesh::make_cube(subdivisions) split by face normal direction; per side the vertices are
// duplicated (one per position and side), the UVs an orientation-preserving projection.
void cut_cube(int subdivisions, mesh::TriMesh& cut, Eigen::MatrixXd& UV);

}  // namespace test_support
