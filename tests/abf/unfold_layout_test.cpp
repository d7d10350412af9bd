#include "abf/unfold_layout.h"

#include <gtest/gtest.h>

#include <cmath>

#include "abf/flatten.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/topology.h"

namespace {

// A flat strip of 1 x n unit squares, two triangles each.
mesh::TriMesh strip(int n) {
  mesh::TriMesh m;
  m.V.resize(2 * (n + 1), 3);
  for (int i = 0; i <= n; ++i) m.V.row(2 * i) << i, 0, 0, m.V.row(2 * i + 1) << i, 1, 0;
  m.F.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = a + 1, c = a + 2, d = a + 3;
    m.F.row(2 * i) << a, c, d;
    m.F.row(2 * i + 1) << a, d, b;
  }
  return m;
}

}  // namespace

TEST(UnfoldLayout, ExactAnglesGiveTheTriangulationUpToSimilarity) {
  const mesh::TriMesh m = strip(1000);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const abf::Layout layout = abf::unfold_layout(m, topo, mesh::corner_angles(m));
  EXPECT_EQ(layout.flipped_triangles, 0);
  // Isometric scale, origin at the lower left: the strip itself, up to a rotation.
  const Eigen::Vector2d extent = layout.UV.colwise().maxCoeff() - layout.UV.colwise().minCoeff();
  EXPECT_NEAR(std::max(extent.x(), extent.y()), 1000.0, 1e-6);
  EXPECT_NEAR(std::min(extent.x(), extent.y()), 1.0, 1e-6);
}

TEST(UnfoldLayout, FlattenLaysOutAStripTooLongToFactor) {
  // 1 x 50,000: the least-squares layout's matrix is not positive definite in rounding
  // (flatten exited "SparseCholesky::factorize: matrix not positive definite").
  const mesh::TriMesh m = strip(50000);
  const abf::Flattening flat = abf::flatten(m);
  EXPECT_EQ(flat.flipped_triangles, 0);
  const Eigen::Vector2d extent = flat.UV.colwise().maxCoeff() - flat.UV.colwise().minCoeff();
  EXPECT_NEAR(extent.x() * extent.y(), 50000.0, 1.0);  // straight, not curled
  EXPECT_NEAR(mesh::face_areas(m).sum(), 50000.0, 1e-6);
}
