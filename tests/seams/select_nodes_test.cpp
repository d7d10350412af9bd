#include "seams/select_nodes.h"

#include <gtest/gtest.h>

#include <cmath>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"

namespace seams {
namespace {

Selection select(const mesh::TriMesh& m, const SelectOptions& o = {}) {
  return select_nodes(m, mesh::build_edge_topology(m.F, m.num_vertices()), o);
}

TEST(SelectNodes, FlatInteriorNodesHaveC0AndCrOne) {
  const mesh::TriMesh m = mesh::make_grid(8, 6);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  for (double r : {0.0, 1.0, 2.5}) {
    SelectOptions o;
    o.r = r;
    const Selection s = select_nodes(m, topo, o);
    int interior = 0;
    for (int v = 0; v < m.num_vertices(); ++v) {
      if (topo.boundary_vertex[v]) {
        EXPECT_TRUE(std::isnan(s.C0(v)) && std::isnan(s.Cr(v))) << v;
        continue;
      }
      ++interior;
      EXPECT_NEAR(s.C0(v), 1.0, 1e-12) << v;
      // A planar region: whatever Mr(n) is, its border angles sum to 2 pi.
      EXPECT_NEAR(s.Cr(v), 1.0, 1e-12) << v << " r " << r;
    }
    EXPECT_EQ(interior, 7 * 5);
    EXPECT_EQ(s.num_selected, 0);
  }
}

TEST(SelectNodes, CubeCornersHaveThreeQuarters) {
  const mesh::TriMesh m = mesh::make_cube(3);
  const Selection s = select(m);
  int corners = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const bool corner = m.V.row(v).cwiseAbs().minCoeff() > 1 - 1e-12;
    if (corner) {
      ++corners;
      EXPECT_NEAR(s.C0(v), 0.75, 1e-12);
      EXPECT_TRUE(s.selected[v]);
    } else {
      EXPECT_NEAR(s.C0(v), 1.0, 1e-12) << v;  // edge and face nodes are flat
      EXPECT_FALSE(s.selected[v]);
    }
  }
  EXPECT_EQ(corners, 8);
  EXPECT_EQ(s.num_selected, 8);
}

TEST(SelectNodes, ConeApexMatchesClosedForm) {
  const int rings = 6, segments = 12;
  const double height = 1.0;
  const mesh::TriMesh m = mesh::make_open_cone(rings, segments, height);
  int apex = -1;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (m.V.row(v).isApprox(Eigen::RowVector3d(0, 0, height))) apex = v;
  ASSERT_GE(apex, 0);
  // Apex triangles of a regular cone: slant L = sqrt(1 + h^2), apex angle
  // 2 asin(sin(pi / s) / L). Any region bounded by a ring of the cone (r = 0: ring 1;
  // r = 1: R = L / rings reaches ring 1 only; r = 2.5: rings 1 and 2) sees the same
  // angles, because the cone is developable away from the apex.
  const double L = std::sqrt(1.0 + height * height);
  const double expected = segments * 2.0 * std::asin(std::sin(mesh::kPi / segments) / L) / (2.0 * mesh::kPi);
  for (double r : {0.0, 1.0, 2.5}) {
    SelectOptions o;
    o.r = r;
    const Selection s = select(m, o);
    EXPECT_NEAR(s.C0(apex), expected, 1e-12);
    EXPECT_NEAR(s.Cr(apex), expected, 1e-12) << "r " << r;
    EXPECT_TRUE(s.selected[apex]);
  }
}

TEST(SelectNodes, RegionCurvatureSeesBeyondTheOneRing) {
  // A cone flat enough that C0 sits in (C~0, C~00): the apex is a candidate, and
  // Cr equals C0 (developable), so it is selected only when C~r is above C0.
  const double height = 0.35;
  const mesh::TriMesh m = mesh::make_open_cone(6, 24, height);
  const double L = std::sqrt(1.0 + height * height);
  const double c0 = 24 * 2.0 * std::asin(std::sin(mesh::kPi / 24) / L) / (2.0 * mesh::kPi);
  ASSERT_GT(c0, 0.9);
  ASSERT_LT(c0, 0.95);
  SelectOptions o;
  EXPECT_EQ(select(m, o).num_selected, 0);  // Cr = C0 > 0.9
  o.cr_threshold = 0.95;
  EXPECT_EQ(select(m, o).num_selected, 1);
}

TEST(SelectNodes, RZeroGivesC0) {
  mesh::TriMesh m = mesh::make_icosphere(3);
  for (int v = 0; v < m.num_vertices(); ++v) m.V.row(v) *= 1.0 + 0.1 * std::sin(7.0 * v);
  SelectOptions o;
  o.r = 0.0;
  const Selection s = select(m, o);
  for (int v = 0; v < m.num_vertices(); ++v) EXPECT_NEAR(s.Cr(v), s.C0(v), 1e-12);
}

TEST(SelectNodes, SpikeTipsSelected) {
  const mesh::TriMesh m = mesh::make_spiky_sphere(3);
  const Selection s = select(m);
  // The six horn tips are the vertices farthest from the center.
  std::vector<int> order(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) order[v] = v;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return m.V.row(a).norm() > m.V.row(b).norm(); });
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(s.selected[order[i]]) << "tip " << i << " C0 " << s.C0(order[i]);
    EXPECT_LT(s.C0(order[i]), 0.9);
  }
}

TEST(SelectNodes, SaddlesOnlyWithTheOption) {
  // z = a sin(2 pi x) sin(2 pi y) has a saddle at (0.5, 0.5).
  const int n = 16;
  const mesh::TriMesh m = mesh::make_grid(n, n, 0.6, 1);
  const int center = (n / 2) * (n + 1) + n / 2;
  ASSERT_TRUE(m.V.row(center).head<2>().isApprox(Eigen::RowVector2d(0.5, 0.5)));
  SelectOptions o;
  const Selection plain = select(m, o);
  ASSERT_GT(plain.C0(center), 1.0 / o.c0_threshold);
  EXPECT_FALSE(plain.selected[center]);
  EXPECT_EQ(plain.saddles_selected, 0);
  o.select_saddles = true;
  const Selection with = select(m, o);
  EXPECT_TRUE(with.selected[center]);
  EXPECT_GE(with.saddles_selected, 1);
  EXPECT_EQ(with.num_selected, plain.num_selected + with.saddles_selected);
}

TEST(SelectNodes, TetrahedronSelectsAllFour) {
  const Selection s = select(mesh::make_tetrahedron());
  EXPECT_EQ(s.num_selected, 4);
  for (int v = 0; v < 4; ++v) EXPECT_NEAR(s.C0(v), 0.5, 1e-12);  // three 60-degree angles
}

TEST(SelectNodes, ScaleInvariant) {
  mesh::TriMesh m = mesh::make_spiky_sphere(3);
  const Selection a = select(m);
  m.V *= 1e-4;
  const Selection b = select(m);
  EXPECT_EQ(a.selected, b.selected);
  for (int v = 0; v < m.num_vertices(); ++v) EXPECT_NEAR(a.Cr(v), b.Cr(v), 1e-9);
}

TEST(SelectNodes, RejectsBadOptionsAndTopology) {
  const mesh::TriMesh m = mesh::make_cube(1);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  SelectOptions o;
  o.r = -1;
  EXPECT_THROW(select_nodes(m, topo, o), mesh::InvalidInput);
  o = {};
  o.c00_threshold = 0.5;
  EXPECT_THROW(select_nodes(m, topo, o), mesh::InvalidInput);
  const mesh::TriMesh other = mesh::make_icosphere(1);
  EXPECT_THROW(select_nodes(other, topo), mesh::InvalidInput);
}

}  // namespace
}  // namespace seams
