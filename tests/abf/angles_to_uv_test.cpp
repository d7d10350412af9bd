#include "abf/angles_to_uv.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace {

// A planar mesh, moved out of the xy plane by a rotation: its 3D angles are flat.
mesh::TriMesh tilted_disk() {
  mesh::TriMesh m = mesh::make_disk(6, 20);
  Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  m.V = (m.V * R.transpose()).eval();
  return m;
}

TEST(AnglesToUv, FlatAnglesReproduceTheMeshIsometrically) {
  const mesh::TriMesh m = tilted_disk();
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const abf::Layout l = abf::angles_to_uv(m, topo, mesh::corner_angles(m));
  // Every edge keeps its 3D length (area-matched scale, rigid otherwise).
  double worst = 0.0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    const double d3 = (m.V.row(topo.EV(e, 0)) - m.V.row(topo.EV(e, 1))).norm();
    const double d2 = (l.UV.row(topo.EV(e, 0)) - l.UV.row(topo.EV(e, 1))).norm();
    worst = std::max(worst, std::abs(d2 - d3) / d3);
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_NEAR(l.signed_area, mesh::face_areas(m).sum(), 1e-12);
  EXPECT_EQ(l.flipped_triangles, 0);
  EXPECT_NEAR(l.UV.colwise().minCoeff().norm(), 0.0, 1e-12);  // lower-left corner at the origin
  EXPECT_NE(l.pinned[0], l.pinned[1]);
  EXPECT_TRUE(topo.boundary_vertex[l.pinned[0]] && topo.boundary_vertex[l.pinned[1]]);
}

TEST(AnglesToUv, MirroredInputStillComesOutCounterClockwise) {
  // Mirroring the 3D mesh (and flipping its winding to keep it ccw) must not mirror UVs.
  mesh::TriMesh m = tilted_disk();
  m.V.col(2) *= -1.0;
  m.F.col(1).swap(m.F.col(2));
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const abf::Layout l = abf::angles_to_uv(m, topo, mesh::corner_angles(m));
  EXPECT_GT(l.signed_area, 0.0);
  EXPECT_EQ(l.flipped_triangles, 0);
}

TEST(AnglesToUv, WithoutScalingThePinsStayPut) {
  const mesh::TriMesh m = mesh::make_hemisphere(6, 18);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  abf::LayoutOptions options;
  options.isometric_scale = false;
  const abf::Layout l = abf::angles_to_uv(m, topo, mesh::corner_angles(m), options);
  EXPECT_NEAR((l.UV.row(l.pinned[0]) - Eigen::RowVector2d(0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((l.UV.row(l.pinned[1]) - Eigen::RowVector2d(1, 0)).norm(), 0.0, 1e-15);
  EXPECT_TRUE(l.UV.allFinite());
}

TEST(AnglesToUv, BadInputThrows) {
  const mesh::TriMesh m = mesh::make_disk(3, 8);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  EXPECT_THROW(abf::angles_to_uv(m, topo, Eigen::VectorXd::Ones(5)), mesh::InvalidInput);
  Eigen::VectorXd nan = mesh::corner_angles(m);
  nan(4) = std::nan("");
  EXPECT_THROW(abf::angles_to_uv(m, topo, nan), mesh::InvalidInput);
  const mesh::TriMesh closed = mesh::make_icosphere(1);
  const mesh::EdgeTopology closed_topo = mesh::build_edge_topology(closed.F, closed.num_vertices());
  EXPECT_THROW(abf::angles_to_uv(closed, closed_topo, mesh::corner_angles(closed)), mesh::InvalidInput);
}

}  // namespace
