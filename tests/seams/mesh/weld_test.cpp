#include "seams/mesh/weld.h"

#include <gtest/gtest.h>

#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace mesh {
namespace {

// Every face gets its own three vertices, as a non-indexed glTF stores them.
TriMesh soup(const TriMesh& m, double jitter = 0.0) {
  TriMesh s;
  s.V.resize(3 * m.num_faces(), 3);
  s.F.resize(m.num_faces(), 3);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      s.V.row(3 * f + k) = m.V.row(m.F(f, k)).array() + jitter * ((f * 7 + k * 3) % 5 - 2);
      s.F(f, k) = 3 * f + k;
    }
  return s;
}

TEST(Weld, TriangleSoupBecomesClosedSphere) {
  const TriMesh sphere = make_icosphere(2);  // 320 faces, 162 vertices
  const WeldResult w = weld(soup(sphere));
  EXPECT_EQ(w.mesh.num_vertices(), 162);
  EXPECT_EQ(w.merged_vertices, 960 - 162);
  const EdgeTopology topo = build_edge_topology(w.mesh.F, w.mesh.num_vertices());
  const auto stats = component_stats(topo, w.mesh.F);
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].genus, 0);
  EXPECT_EQ(stats[0].boundary_loops, 0);
}

TEST(Weld, ToleranceIsRelativeToSize) {
  const TriMesh sphere = make_icosphere(1);
  for (double scale : {1e-4, 1.0, 1e4}) {
    TriMesh s = soup(sphere, 1e-9);  // jitter far below 1e-7 of the diagonal
    s.V *= scale;
    EXPECT_EQ(weld(s).mesh.num_vertices(), 42) << "scale " << scale;
    s.V.array() += 1e6 * scale;
    EXPECT_EQ(weld(s).mesh.num_vertices(), 42) << "translated, scale " << scale;
  }
  WeldOptions exact;
  exact.relative_tolerance = 0;
  EXPECT_GT(weld(soup(sphere, 1e-9), exact).mesh.num_vertices(), 42);  // jittered copies stay apart
  EXPECT_EQ(weld(soup(sphere), exact).mesh.num_vertices(), 42);
}

TEST(Weld, MapsAndUnreferencedVertices) {
  TriMesh m = make_grid(2, 2);
  m.V.conservativeResize(m.V.rows() + 2, 3);
  m.V.row(9) << 100, 100, 100;  // far away and unused: must not affect the tolerance
  m.V.row(10) << -1000, 0, 0;
  const WeldResult w = weld(m);
  EXPECT_EQ(w.mesh.num_vertices(), 9);
  EXPECT_EQ(w.unreferenced_vertices, 2);
  EXPECT_EQ(w.to_welded(9), -1);
  for (int v = 0; v < 9; ++v) {
    EXPECT_EQ(w.to_original(w.to_welded(v)), v);
    EXPECT_EQ(w.mesh.V.row(w.to_welded(v)), m.V.row(v));
  }
}

}  // namespace
}  // namespace mesh
