#include "seams/mesh/repair.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "seams/mesh/errors.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace mesh {
namespace {

std::vector<ComponentStats> stats_of(const TriMesh& m) {
  return component_stats(build_edge_topology(m.F, m.num_vertices()), m.F);
}

void add_face(TriMesh& m, int a, int b, int c) {
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << a, b, c;
}

int add_vertex(TriMesh& m, double x, double y, double z) {
  m.V.conservativeResize(m.V.rows() + 1, 3);
  m.V.row(m.V.rows() - 1) << x, y, z;
  return static_cast<int>(m.V.rows()) - 1;
}

TEST(Repair, CleanMeshUnchanged) {
  const TriMesh m = make_torus(8, 6);
  const RepairResult r = repair(m);
  EXPECT_FALSE(r.report.any());
  EXPECT_EQ(r.mesh.F, m.F);
  EXPECT_EQ(r.mesh.V, m.V);
}

TEST(Repair, DropsDegenerateFaces) {
  TriMesh m = make_grid(3, 3);  // 16 vertices, 18 faces
  add_face(m, 0, 1, 2);         // collinear
  add_face(m, 5, 5, 6);         // repeated index
  const int twin = add_vertex(m, m.V(7, 0), m.V(7, 1), m.V(7, 2));
  add_face(m, 7, twin, 3);      // two corners at one position
  const RepairResult r = repair(m);
  EXPECT_EQ(r.report.degenerate_faces, 3);
  EXPECT_EQ(r.mesh.num_faces(), 18);
  EXPECT_EQ(r.mesh.num_vertices(), 16);
  EXPECT_EQ(r.report.unreferenced_vertices, 1);
}

TEST(Repair, DropsDuplicatesGivingClosedCube) {
  TriMesh m = make_cube(1);
  add_face(m, m.F(0, 0), m.F(0, 1), m.F(0, 2));
  add_face(m, m.F(3, 1), m.F(3, 2), m.F(3, 0));
  add_face(m, m.F(5, 0), m.F(5, 2), m.F(5, 1));  // reversed
  const RepairResult r = repair(m);
  EXPECT_EQ(r.report.duplicate_faces, 3);
  EXPECT_EQ(r.mesh.num_faces(), 12);
  const auto s = stats_of(r.mesh);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].genus, 0);
  EXPECT_EQ(s[0].boundary_loops, 0);
}

TEST(Repair, ReorientsInconsistentFaces) {
  TriMesh m = make_grid(4, 4);  // 32 faces
  int flipped = 0;
  for (int f = 0; f < m.num_faces(); f += 5, ++flipped) std::swap(m.F(f, 1), m.F(f, 2));
  EXPECT_EQ(flipped, 7);
  const RepairResult r = repair(m);
  EXPECT_EQ(r.report.flipped_faces, 7);
  EXPECT_EQ(r.mesh.F, make_grid(4, 4).F);  // the majority winding is kept
  EXPECT_EQ(r.report.non_manifold_vertices, 0);
}

TEST(Repair, SplitsBowtieIntoTwoDisks) {
  TriMesh a = make_grid(2, 2), b = make_grid(2, 2);
  b.V.col(0).array() += 2.0;
  b.V.col(1).array() += 2.0;
  TriMesh m = concatenate(a, b);
  // Weld b's corner (0,0) onto a's corner (8): one shared vertex.
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) == 9) m.F(f, k) = 8;
  EXPECT_EQ(manifold_report(m.F, m.num_vertices()).non_manifold_vertices, 1);
  const RepairResult r = repair(m);
  EXPECT_EQ(r.report.non_manifold_vertices, 1);
  const auto s = stats_of(r.mesh);
  ASSERT_EQ(s.size(), 2u);
  for (const auto& c : s) {
    EXPECT_EQ(c.boundary_loops, 1);
    EXPECT_EQ(c.euler_characteristic, 1);
  }
}

TEST(Repair, CutsNonManifoldEdgeFinBecomesOwnSheet) {
  TriMesh m = make_grid(4, 4);  // 25 vertices, 32 faces
  const int tip = add_vertex(m, 0.5, 0.5, 1.0);
  add_face(m, 6, 7, tip);  // edge (6,7) is interior: now 3 faces
  const RepairResult r = repair(m);
  EXPECT_EQ(r.report.non_manifold_edges, 1);
  EXPECT_EQ(r.mesh.num_faces(), 33);
  const auto s = stats_of(r.mesh);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].faces, 32);
  EXPECT_EQ(s[1].faces, 1);
}

TEST(Repair, MoebiusStripIsCutIntoADisk) {
  TriMesh m;
  const int n = 24;
  m.V.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * 3.14159265358979 * i / n;
    for (int s = 0; s < 2; ++s) {
      const double w = (s == 0 ? -0.3 : 0.3);
      m.V.row(2 * i + s) << (1 + w * std::cos(t / 2)) * std::cos(t), (1 + w * std::cos(t / 2)) * std::sin(t),
          w * std::sin(t / 2);
    }
  }
  m.F.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    int c = 2 * (i + 1), d = 2 * (i + 1) + 1;
    if (i == n - 1) {  // the half twist: the strip closes on its other side
      c = 1;
      d = 0;
    }
    m.F.row(2 * i) << a, c, d;
    m.F.row(2 * i + 1) << a, d, b;
  }
  const RepairResult r = repair(m);
  EXPECT_GE(r.report.non_orientable_cuts, 1);
  const auto s = stats_of(r.mesh);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].boundary_loops, 1);
  EXPECT_EQ(s[0].euler_characteristic, 1);
}

TEST(Repair, RefusesNonFiniteAndAllDegenerate) {
  TriMesh m = make_grid(2, 2);
  m.V(4, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(repair(m), InvalidInput);
  TriMesh flat;
  flat.V = Eigen::MatrixXd::Zero(3, 3);
  flat.F.resize(1, 3);
  flat.F << 0, 1, 2;
  EXPECT_THROW(repair(flat), InvalidInput);
}

}  // namespace
}  // namespace mesh
