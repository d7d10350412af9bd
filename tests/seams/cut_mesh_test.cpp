#include "seams/cut_mesh.h"

#include <gtest/gtest.h>

#include "seams/mesh/errors.h"
#include "seams/mesh/shapes.h"
#include "tests/seams/seams_test_models.h"

namespace seams {
namespace {

int find_edge(const mesh::EdgeTopology& topo, int a, int b) {
  for (int e = 0; e < topo.num_edges(); ++e)
    if ((topo.EV(e, 0) == a && topo.EV(e, 1) == b) || (topo.EV(e, 0) == b && topo.EV(e, 1) == a)) return e;
  return -1;
}

TEST(CutMesh, NoSeamsKeepsTheMesh) {
  const mesh::TriMesh m = mesh::make_icosphere(2);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const CutMesh cut = cut_mesh(m, topo, std::vector<bool>(topo.num_edges(), false));
  EXPECT_EQ(cut.mesh.num_vertices(), m.num_vertices());
  EXPECT_EQ(cut.split_vertices, 0);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(cut.to_original_vertex(cut.mesh.F(f, k)), m.F(f, k));
}

TEST(CutMesh, SlitFromTheBoundary) {
  // Grid 6 x 6: cut the row y = 0.5 from the left boundary x = 0 to x = 3/6.
  const int n = 6;
  mesh::TriMesh m = mesh::make_grid(n, n);
  m.N = m.V;
  m.UV.push_back(m.V.leftCols(2));
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const auto id = [&](int i, int j) { return j * (n + 1) + i; };
  std::vector<bool> seam(topo.num_edges(), false);
  for (int i = 0; i < 3; ++i) {
    const int e = find_edge(topo, id(i, 3), id(i + 1, 3));
    ASSERT_GE(e, 0);
    seam[e] = true;
  }
  const CutMesh cut = cut_mesh(m, topo, seam);
  // The boundary node and the two inner path nodes split, the tip does not.
  EXPECT_EQ(cut.split_vertices, 3);
  EXPECT_EQ(cut.mesh.num_vertices(), m.num_vertices() + 3);
  EXPECT_TRUE(seams_test::all_disks(cut.mesh, 1));
  const mesh::EdgeTopology after = mesh::build_edge_topology(cut.mesh.F, cut.mesh.num_vertices());
  int boundary_edges = 0;
  for (int e = 0; e < after.num_edges(); ++e) boundary_edges += after.is_boundary_edge(e);
  EXPECT_EQ(boundary_edges, 4 * n + 2 * 3);
  for (int v = 0; v < cut.mesh.num_vertices(); ++v) {
    const int o = cut.to_original_vertex(v);
    EXPECT_EQ(cut.mesh.V.row(v), m.V.row(o));
    EXPECT_EQ(cut.mesh.N.row(v), m.N.row(o));
    EXPECT_EQ(cut.mesh.UV[0].row(v), m.UV[0].row(o));
  }
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(cut.to_original_vertex(cut.mesh.F(f, k)), m.F(f, k));
}

TEST(CutMesh, ClosedLoopCutsInTwo) {
  // The equator of a UV sphere separates it into two disks.
  const mesh::TriMesh m = mesh::make_uv_sphere(8, 12);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  std::vector<bool> seam(topo.num_edges(), false);
  for (int e = 0; e < topo.num_edges(); ++e)
    seam[e] = std::abs(m.V(topo.EV(e, 0), 2)) < 1e-9 && std::abs(m.V(topo.EV(e, 1), 2)) < 1e-9;
  const CutMesh cut = cut_mesh(m, topo, seam);
  EXPECT_EQ(cut.split_vertices, 12);
  EXPECT_TRUE(seams_test::all_disks(cut.mesh, 2));
}

TEST(CutMesh, RejectsWrongSizes) {
  const mesh::TriMesh m = mesh::make_cube(1);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  EXPECT_THROW(cut_mesh(m, topo, std::vector<bool>(3, false)), mesh::InvalidInput);
  mesh::TriMesh bad = m;
  bad.N = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(cut_mesh(bad, topo, std::vector<bool>(topo.num_edges(), false)), mesh::InvalidInput);
}

}  // namespace
}  // namespace seams
