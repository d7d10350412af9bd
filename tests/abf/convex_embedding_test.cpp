#include "abf/convex_embedding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "abf/flatten.h"
#include "seams/errors.h"
#include "seams/geometry.h"
#include "seams/shapes.h"
#include "seams/topology.h"

namespace {

// A disk whose interior vertices are pulled towards random neighbours: needle and sliver
// triangles in 3D, as CAD tessellations have.
seams::TriMesh needle_disk() {
  seams::TriMesh m = seams::make_hemisphere(12, 24);
  const seams::EdgeTopology topo = seams::build_edge_topology(m.F, m.num_vertices());
  std::mt19937 random(7);
  std::uniform_real_distribution<double> t(0.90, 0.99);
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (topo.boundary_vertex[v] || topo.vertex_corner(v) < 0) continue;
    const std::vector<int> ring = seams::one_ring_vertices(topo, m.F, v);
    m.V.row(v) += t(random) * (m.V.row(ring[v % ring.size()]) - m.V.row(v));
  }
  return m;
}

TEST(ConvexEmbedding, BoundaryOnACircleInteriorAtWeightedMeans) {
  const seams::TriMesh m = needle_disk();
  const seams::EdgeTopology topo = seams::build_edge_topology(m.F, m.num_vertices());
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
    for (int u : seams::one_ring_vertices(topo, m.F, v)) {
      const double w = 1.0 / (m.V.row(u) - m.V.row(v)).norm();
      sum += w * layout.UV.row(u);
      weight += w;
    }
    EXPECT_LT((sum / weight - layout.UV.row(v)).norm(), 1e-10);
  }
}

TEST(ConvexEmbedding, IsometricScaleAndNotADisk) {
  const seams::TriMesh m = needle_disk();
  const seams::EdgeTopology topo = seams::build_edge_topology(m.F, m.num_vertices());
  const abf::Layout layout = abf::convex_embedding(m, topo);
  EXPECT_NEAR(layout.signed_area, seams::face_areas(m).sum(), 1e-9 * seams::face_areas(m).sum());
  EXPECT_LE(layout.UV.colwise().minCoeff().maxCoeff(), 1e-12);  // lower-left corner at the origin

  const seams::TriMesh closed = seams::make_icosphere(1);
  EXPECT_THROW(abf::convex_embedding(closed, seams::build_edge_topology(closed.F, closed.num_vertices())),
               seams::InvalidInput);
}

}  // namespace
