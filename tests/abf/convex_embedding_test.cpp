#include "abf/convex_embedding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "abf/flatten.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace {

// A disk whose interior vertices are pulled towards random neighbours: needle and sliver
// triangles in 3D, as CAD tessellations have.
mesh::TriMesh needle_disk() {
  mesh::TriMesh m = mesh::make_hemisphere(12, 24);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  std::mt19937 random(7);
  std::uniform_real_distribution<double> t(0.90, 0.99);
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (topo.boundary_vertex[v] || topo.vertex_corner(v) < 0) continue;
    const std::vector<int> ring = mesh::one_ring_vertices(topo, m.F, v);
    m.V.row(v) += t(random) * (m.V.row(ring[v % ring.size()]) - m.V.row(v));
  }
  return m;
}

TEST(ConvexEmbedding, BoundaryOnACircleInteriorAtWeightedMeans) {
  const mesh::TriMesh m = needle_disk();
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  abf::LayoutOptions options;
  options.isometric_scale = false;
  const abf::Layout layout = abf::convex_embedding(m, topo, options);
  EXPECT_EQ(layout.flipped_triangles, 0);
  EXPECT_GT(layout.signed_area, 0.0);
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (topo.boundary_vertex[v]) {
      EXPECT_NEAR(layout.UV.row(v).norm(), 1.0, 1e-12);
      continue;
    }
    // Tutte's condition with weights 1 / |e|.
    Eigen::RowVector2d sum = Eigen::RowVector2d::Zero();
    double weight = 0.0;
    for (int u : mesh::one_ring_vertices(topo, m.F, v)) {
      const double w = 1.0 / (m.V.row(u) - m.V.row(v)).norm();
      sum += w * layout.UV.row(u);
      weight += w;
    }
    EXPECT_LT((sum / weight - layout.UV.row(v)).norm(), 1e-10);
  }
}

TEST(ConvexEmbedding, IsometricScaleAndNotADisk) {
  const mesh::TriMesh m = needle_disk();
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const abf::Layout layout = abf::convex_embedding(m, topo);
  EXPECT_NEAR(layout.signed_area, mesh::face_areas(m).sum(), 1e-9 * mesh::face_areas(m).sum());
  EXPECT_LE(layout.UV.colwise().minCoeff().maxCoeff(), 1e-12);  // lower-left corner at the origin

  const mesh::TriMesh closed = mesh::make_icosphere(1);
  EXPECT_THROW(abf::convex_embedding(closed, mesh::build_edge_topology(closed.F, closed.num_vertices())),
               mesh::InvalidInput);
}

}  // namespace
