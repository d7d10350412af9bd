#include "tests/support/cut_cube.h"

#include <Eigen/Geometry>
#include <vector>

#include "seams/mesh/shapes.h"

namespace test_support {

void cut_cube(int subdivisions, mesh::TriMesh& cut, Eigen::MatrixXd& UV) {
  const mesh::TriMesh cube = mesh::make_cube(subdivisions);
  cut.V.resize(3 * cube.num_faces(), 3);
  cut.F.resize(cube.num_faces(), 3);
  UV.resize(3 * cube.num_faces(), 2);
  std::vector<int> id(cube.num_vertices() * 6, -1);
  int nv = 0;
  for (int f = 0; f < cube.num_faces(); ++f) {
    const Eigen::Vector3d p0 = cube.V.row(cube.F(f, 0)), p1 = cube.V.row(cube.F(f, 1)),
                          p2 = cube.V.row(cube.F(f, 2));
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0).normalized();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const int side = 2 * axis + (n[axis] > 0);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int k = 0; k < 3; ++k) {
      const int v = cube.F(f, k);
      int& slot = id[v * 6 + side];
      if (slot < 0) {
        slot = nv++;
        cut.V.row(slot) = cube.V.row(v);
        // Orientation-preserving projection: (a, b, axis) is right-handed.
        UV.row(slot) << cube.V(v, a), (n[axis] > 0 ? 1.0 : -1.0) * cube.V(v, b);
      }
      cut.F(f, k) = slot;
    }
  }
  cut.V.conservativeResize(nv, 3);
  UV.conservativeResize(nv, 2);
}

}  // namespace test_support
