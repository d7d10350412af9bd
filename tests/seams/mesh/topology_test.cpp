#include "seams/mesh/topology.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"

namespace mesh {
namespace {

struct Expected {
  int components, boundary_loops, genus, euler;
};

void expect_topology(const TriMesh& m, const Expected& e) {
  const EdgeTopology topo = build_edge_topology(m.F, m.num_vertices());
  const auto stats = component_stats(topo, m.F);
  ASSERT_EQ(static_cast<int>(stats.size()), e.components);
  int loops = 0, genus = 0, chi = 0;
  for (const auto& s : stats) {
    loops += s.boundary_loops;
    genus += s.genus;
    chi += s.euler_characteristic;
  }
  EXPECT_EQ(loops, e.boundary_loops);
  EXPECT_EQ(genus, e.genus);
  EXPECT_EQ(chi, e.euler);
  EXPECT_EQ(static_cast<int>(boundary_loops(topo, m.F).size()), e.boundary_loops);
  // Euler's formula for the whole mesh from the raw counts.
  EXPECT_EQ(m.num_vertices() - topo.num_edges() + m.num_faces(), e.euler);
}

TEST(Topology, Tetrahedron) { expect_topology(make_tetrahedron(), {1, 0, 0, 2}); }
TEST(Topology, Cube) { expect_topology(make_cube(3), {1, 0, 0, 2}); }
TEST(Topology, UvSphere) { expect_topology(make_uv_sphere(12, 16), {1, 0, 0, 2}); }
TEST(Topology, Icosphere) { expect_topology(make_icosphere(2), {1, 0, 0, 2}); }
TEST(Topology, SpikySphere) { expect_topology(make_spiky_sphere(3), {1, 0, 0, 2}); }
TEST(Topology, Torus) { expect_topology(make_torus(16, 12), {1, 0, 1, 0}); }
TEST(Topology, Genus2) { expect_topology(make_multi_torus(2, 12), {1, 0, 2, -2}); }
TEST(Topology, Genus3) { expect_topology(make_multi_torus(3, 12), {1, 0, 3, -4}); }
TEST(Topology, Disk) { expect_topology(make_disk(5, 12), {1, 1, 0, 1}); }
TEST(Topology, DiskWithHoles) { expect_topology(make_disk(9, 0, 3), {1, 4, 0, -2}); }
TEST(Topology, Cylinder) { expect_topology(make_open_cylinder(4, 12), {1, 2, 0, 0}); }
TEST(Topology, ConeAndHemisphere) {
  expect_topology(make_open_cone(4, 12), {1, 1, 0, 1});
  expect_topology(make_hemisphere(6, 12), {1, 1, 0, 1});
}
TEST(Topology, TwoComponents) { expect_topology(concatenate(make_cube(2), make_torus(12, 8)), {2, 0, 1, 2}); }

double signed_volume(const TriMesh& m) {
  double volume = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

TEST(Topology, ClosedShapesFaceOutward) {
  // Divergence theorem: the signed volume of an outward, ccw-wound closed mesh is positive.
  for (const TriMesh& m : {make_tetrahedron(), make_cube(2), make_uv_sphere(8, 8), make_icosphere(1), make_torus(8, 8),
                           make_multi_torus(2, 8), make_spiky_sphere(2)})
    EXPECT_GT(signed_volume(m), 0.0);
  EXPECT_NEAR(signed_volume(make_uv_sphere(32, 64)), 4.0 / 3.0 * kPi, 0.02);
  EXPECT_NEAR(signed_volume(make_cube(3)), 8.0, 1e-12);
}

TEST(Topology, OneRingIsOrderedAndComplete) {
  const TriMesh m = make_icosphere(1);
  const EdgeTopology topo = build_edge_topology(m.F, m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) {
    const auto ring = one_ring_vertices(topo, m.F, v);
    ASSERT_GE(ring.size(), 5u);
    // Consecutive neighbours share a face with v, ccw: (v, ring[i], ring[i+1]) is a face.
    const auto corners = one_ring_corners(topo, v);
    for (size_t i = 0; i < corners.size(); ++i) {
      const int f = corners[i] / 3, k = corners[i] % 3;
      EXPECT_EQ(m.F(f, k), v);
      EXPECT_EQ(m.F(f, (k + 1) % 3), ring[i]);
      EXPECT_EQ(m.F(f, (k + 2) % 3), ring[(i + 1) % ring.size()]);
    }
  }
}

TEST(Topology, BoundaryVertexRingIsOpenFan) {
  const TriMesh m = make_grid(3, 3);
  const EdgeTopology topo = build_edge_topology(m.F, m.num_vertices());
  EXPECT_TRUE(topo.boundary_vertex[1]);
  EXPECT_FALSE(topo.boundary_vertex[5]);
  const auto corner_ring = one_ring_corners(topo, 1);
  const auto vertex_ring = one_ring_vertices(topo, m.F, 1);
  EXPECT_EQ(vertex_ring.size(), corner_ring.size() + 1);
  EXPECT_LT(topo.twin(corner_ring.front()), 0);  // starts on the boundary
  const auto loops = boundary_loops(topo, m.F);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 12u);
}

TEST(Topology, EdgeFaceConsistency) {
  const TriMesh m = make_torus(10, 7);
  const EdgeTopology topo = build_edge_topology(m.F, m.num_vertices());
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int f = topo.EF(e, 0);
    bool found = false;
    for (int k = 0; k < 3; ++k)
      if (topo.FE(f, k) == e) {
        found = true;
        EXPECT_EQ(m.F(f, k), topo.EV(e, 0));
        EXPECT_EQ(m.F(f, (k + 1) % 3), topo.EV(e, 1));
      }
    EXPECT_TRUE(found);
  }
}

TEST(Topology, RefusesNonManifoldAndInconsistent) {
  TriMesh fin = make_grid(2, 2);
  fin.V.conservativeResize(fin.V.rows() + 1, 3);
  fin.V.row(fin.V.rows() - 1) << 0.5, 0.5, 1.0;
  fin.F.conservativeResize(fin.F.rows() + 1, 3);
  fin.F.row(fin.F.rows() - 1) << 4, 1, 9;  // on interior edge (1,4)
  EXPECT_THROW(build_edge_topology(fin.F, fin.num_vertices()), InvalidInput);
  EXPECT_EQ(manifold_report(fin.F, fin.num_vertices()).non_manifold_edges, 1);

  TriMesh flipped = make_grid(2, 2);
  std::swap(flipped.F(0, 1), flipped.F(0, 2));
  EXPECT_THROW(build_edge_topology(flipped.F, flipped.num_vertices()), InvalidInput);
  EXPECT_EQ(manifold_report(flipped.F, flipped.num_vertices()).inconsistent_edges, 2);

  Eigen::MatrixXi bowtie(2, 3);
  bowtie << 0, 1, 2, 0, 3, 4;
  EXPECT_EQ(manifold_report(bowtie, 5).non_manifold_vertices, 1);
  EXPECT_THROW(build_edge_topology(bowtie, 5), InvalidInput);
  Eigen::MatrixXi out_of_range(1, 3);
  out_of_range << 0, 1, 7;
  EXPECT_THROW(build_edge_topology(out_of_range, 3), InvalidInput);
  Eigen::MatrixXi repeated(2, 3);
  repeated << 0, 1, 1, 0, 1, 2;
  EXPECT_EQ(manifold_report(repeated, 3).non_manifold_edges, 0);  // the degenerate face is left out
  EXPECT_THROW(build_edge_topology(repeated, 3), InvalidInput);
}

}  // namespace
}  // namespace mesh
