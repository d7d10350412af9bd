#include "seams/compute_seams.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "seams/cut_mesh.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "tests/seams/seams_test_models.h"

namespace seams {
namespace {

struct SeamRun {
  SeamResult seams;
  CutMesh cut;
  int components = 0;
};

SeamRun run(const mesh::TriMesh& m, const SeamOptions& o = {}) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  SeamRun r;
  r.seams = compute_seams(m, topo, o);
  r.cut = cut_mesh(m, topo, r.seams.is_seam_edge);
  mesh::face_components(topo, &r.components);
  return r;
}

// The invariants every result satisfies.
void expect_seams_valid(const mesh::TriMesh& m, const SeamRun& r) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  EXPECT_TRUE(seams_test::all_disks(r.cut.mesh, r.components));
  EXPECT_EQ(r.seams.seam_edges, static_cast<int>(r.seams.edges.size()));
  double len = 0;
  for (int e : r.seams.edges) {
    EXPECT_TRUE(r.seams.is_seam_edge[e]);
    EXPECT_FALSE(topo.is_boundary_edge(e));
    len += (m.V.row(topo.EV(e, 0)) - m.V.row(topo.EV(e, 1))).norm();
  }
  EXPECT_NEAR(len, r.seams.total_length, 1e-9 * (1 + len));
  // Weights are quantized to 2^-28 mean edge lengths (compute_seams.cpp): 1e-8 covers the rounding.
  // The Steiner part (seams minus the cut loops) is never above the MST weight.
  EXPECT_LE(r.seams.total_length - r.seams.genus_loop_length, r.seams.steiner_weight * (1 + 1e-8) + 1e-12);
  // Every selected node ends on the boundary of the cut mesh.
  const mesh::EdgeTopology after = mesh::build_edge_topology(r.cut.mesh.F, r.cut.mesh.num_vertices());
  std::vector<bool> on_boundary(m.num_vertices(), false);
  for (int v = 0; v < r.cut.mesh.num_vertices(); ++v)
    if (after.boundary_vertex[v]) on_boundary[r.cut.to_original_vertex(v)] = true;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (r.seams.selection.selected[v]) {
      EXPECT_TRUE(on_boundary[v]) << "selected node " << v;
    }
}

void expect_shape(const char* name, const mesh::TriMesh& m, int expected_loops) {
  SCOPED_TRACE(name);
  const SeamRun fast = run(m);
  expect_seams_valid(m, fast);
  EXPECT_EQ(fast.seams.loops, expected_loops);
  SeamOptions o;
  o.reference_algorithm = true;
  const SeamRun ref = run(m, o);
  expect_seams_valid(m, ref);
  EXPECT_NEAR(fast.seams.steiner_weight, ref.seams.steiner_weight, 1e-9 * (1e-300 + ref.seams.steiner_weight));
  EXPECT_EQ(fast.seams.terminals, ref.seams.terminals);
}

TEST(ComputeSeams, GeneratedShapesBecomeDisks) {
  expect_shape("icosphere", mesh::make_icosphere(3), 0);
  expect_shape("cube", mesh::make_cube(4), 0);
  expect_shape("tetrahedron", mesh::make_tetrahedron(), 0);
  expect_shape("spiky sphere", mesh::make_spiky_sphere(3), 0);
  expect_shape("torus", mesh::make_torus(16, 32), 2);
  expect_shape("double torus", mesh::make_multi_torus(2), 4);
  expect_shape("disk with holes", mesh::make_disk(8, 32, 3), 0);
  expect_shape("hemisphere", mesh::make_hemisphere(8, 24), 0);
  expect_shape("open cylinder", mesh::make_open_cylinder(6, 20), 0);
  expect_shape("open cone", mesh::make_open_cone(6, 20), 0);
  expect_shape("bumpy grid", mesh::make_grid(20, 20, 0.2, 3), 0);
  expect_shape("two components", mesh::concatenate(mesh::make_cube(3), mesh::make_torus(10, 16)), 2);
  expect_shape("three components", mesh::concatenate(mesh::make_icosphere(2), mesh::concatenate(mesh::make_disk(4, 16, 2), mesh::make_multi_torus(2, 16))), 4);
}

TEST(ComputeSeams, SmoothSphereGetsTheFarthestPair) {
  const mesh::TriMesh m = mesh::make_icosphere(4);
  const SeamRun r = run(m);
  EXPECT_EQ(r.seams.selected_nodes, 0);
  ASSERT_EQ(r.seams.added_terminals.size(), 2u);
  const int a = r.seams.added_terminals[0], b = r.seams.added_terminals[1];
  // Nearly antipodal: geodesic distance close to pi on the unit sphere.
  EXPECT_GT((m.V.row(a) - m.V.row(b)).norm(), 1.99);
  EXPECT_GT(r.seams.total_length, 3.0);
  EXPECT_LT(r.seams.total_length, 1.15 * mesh::kPi);
  EXPECT_TRUE(seams_test::all_disks(r.cut.mesh, 1));
}

TEST(ComputeSeams, OneSelectedNodeGetsItsFarthestNode) {
  mesh::TriMesh m = mesh::make_icosphere(3);
  m.V.row(0) *= 1.6;  // one spike
  const SeamRun r = run(m);
  ASSERT_EQ(r.seams.selected_nodes, 1);
  ASSERT_TRUE(r.seams.selection.selected[0]);
  ASSERT_EQ(r.seams.added_terminals.size(), 1u);
  EXPECT_LT(m.V.row(r.seams.added_terminals[0]).dot(m.V.row(0).normalized()), -0.95);
  EXPECT_TRUE(seams_test::all_disks(r.cut.mesh, 1));
}

TEST(ComputeSeams, BoundaryLoopsAreJoined) {
  const mesh::TriMesh m = mesh::make_disk(10, 40, 4);  // 5 boundary loops, flat: no nodes selected
  const SeamRun r = run(m);
  EXPECT_EQ(r.seams.selected_nodes, 0);
  EXPECT_GE(r.seams.seam_edges, 4);
  EXPECT_TRUE(seams_test::all_disks(r.cut.mesh, 1));
  // A single-loop flat disk needs no seam at all.
  const SeamRun plain = run(mesh::make_disk(6, 24));
  EXPECT_EQ(plain.seams.seam_edges, 0);
  EXPECT_EQ(plain.seams.total_length, 0.0);
}

TEST(ComputeSeams, GenusLoopsOnATorus) {
  const mesh::TriMesh m = mesh::make_torus(20, 40);
  const SeamRun r = run(m);
  EXPECT_EQ(r.seams.loops, 2);
  EXPECT_GT(r.seams.genus_loop_edges, 0);
  EXPECT_GT(r.seams.genus_loop_length, 0.0);
  EXPECT_LE(r.seams.genus_loop_length, r.seams.total_length + 1e-12);
}

TEST(ComputeSeams, ScaleInvariant) {
  mesh::TriMesh m = mesh::make_spiky_sphere(3);
  const SeamRun a = run(m);
  m.V *= 1e3;
  const SeamRun b = run(m);
  EXPECT_EQ(a.seams.edges, b.seams.edges);
  EXPECT_NEAR(b.seams.total_length, 1e3 * a.seams.total_length, 1e-6 * b.seams.total_length);
}

TEST(ComputeSeams, RejectsMismatchedTopologyAndOptions) {
  const mesh::TriMesh m = mesh::make_cube(1);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  EXPECT_THROW(compute_seams(mesh::make_icosphere(1), topo), mesh::InvalidInput);
  SeamOptions o;
  o.boundary_weight = 0;
  EXPECT_THROW(compute_seams(m, topo, o), mesh::InvalidInput);
}

TEST(ComputeSeams, SharedModelsBecomeDisks) {
  const auto models = seams_test::data_models();
  ASSERT_FALSE(models.empty());
  for (const auto& path : models) {
    SCOPED_TRACE(path);
    const mesh::TriMesh m = seams_test::load_clean(path);
    const mesh::ManifoldReport defects = mesh::manifold_report(m.F, m.num_vertices());
    if (defects.non_manifold_edges + defects.inconsistent_edges + defects.non_manifold_vertices > 0) {
      // A repair defect, not a seams one: reported, not hidden.
      std::printf("[ seams ] %-24s SKIPPED: repair left %d non-manifold edges, %d inconsistent, %d vertices\n",
                  std::filesystem::path(path).filename().c_str(), defects.non_manifold_edges,
                  defects.inconsistent_edges, defects.non_manifold_vertices);
      continue;
    }
    const SeamRun r = run(m);
    expect_seams_valid(m, r);
    std::printf("[ seams ] %-24s faces %7d selected %5d terminals %5d seam edges %6d loops %2d length/diag %.3f  %.3f s\n",
                std::filesystem::path(path).filename().c_str(), m.num_faces(), r.seams.selected_nodes,
                r.seams.terminals, r.seams.seam_edges, r.seams.loops,
                r.seams.total_length / mesh::bounding_box_diagonal(m), r.seams.seconds_total);
  }
}

}  // namespace
}  // namespace seams

namespace seams {
namespace {

// The paper's Fig. 6 (cow, 5803 faces, r = 1: 98 nodes, 326 seam edges): horns, ears,
// hooves and tail are selected. cow.obj has y up, the head towards +x, the tail at -x.
TEST(ComputeSeams, CowFeaturesAreSelected) {
  const std::string path = test_support::model_file("cow.obj").string();
  const mesh::TriMesh m = seams_test::load_clean(path);
  const SeamRun r = run(m);
  std::printf("[ seams ] cow r = 1: %d faces, %d selected nodes (paper 98), %d seam edges (paper 326), "
              "length %.4g, Steiner weight %.4g\n",
              m.num_faces(), r.seams.selected_nodes, r.seams.seam_edges, r.seams.total_length,
              r.seams.steiner_weight);
  EXPECT_NEAR(r.seams.selected_nodes, 98, 15);
  EXPECT_NEAR(r.seams.seam_edges, 326, 50);
  const double near = 0.03 * mesh::bounding_box_diagonal(m);
  const auto extreme = [&](auto key, auto keep) {
    int best = -1;
    for (int v = 0; v < m.num_vertices(); ++v)
      if (keep(m.V.row(v)) && (best < 0 || key(m.V.row(v)) > key(m.V.row(best)))) best = v;
    return best;
  };
  const auto selected_near = [&](int v) {
    for (int u = 0; u < m.num_vertices(); ++u)
      if (r.seams.selection.selected[u] && (m.V.row(u) - m.V.row(v)).norm() < near) return true;
    return false;
  };
  using Row = Eigen::RowVector3d;
  const auto any = [](const Row&) { return true; };
  const int tail = extreme([](const Row& p) { return -p.x(); }, any);
  const int horn_l = extreme([](const Row& p) { return p.y(); }, [](const Row& p) { return p.z() > 0; });
  const int horn_r = extreme([](const Row& p) { return p.y(); }, [](const Row& p) { return p.z() < 0; });
  const int ear_l = extreme([](const Row& p) { return p.z(); }, [](const Row& p) { return p.x() > 3.5; });
  const int ear_r = extreme([](const Row& p) { return -p.z(); }, [](const Row& p) { return p.x() > 3.5; });
  EXPECT_TRUE(r.seams.selection.selected[tail]);
  EXPECT_TRUE(selected_near(horn_l));
  EXPECT_TRUE(selected_near(horn_r));
  EXPECT_TRUE(selected_near(ear_l));
  EXPECT_TRUE(selected_near(ear_r));
  for (int sx : {-1, 1})
    for (int sz : {-1, 1}) {
      const int hoof = extreme([](const Row& p) { return -p.y(); },
                               [&](const Row& p) { return p.x() * sx > 0 && p.z() * sz > 0; });
      EXPECT_TRUE(selected_near(hoof)) << "hoof " << sx << " " << sz;
    }
  // Fast against the paper's literal algorithm on the same model.
  SeamOptions o;
  o.reference_algorithm = true;
  const SeamRun ref = run(m, o);
  EXPECT_NEAR(r.seams.steiner_weight, ref.seams.steiner_weight, 1e-9 * ref.seams.steiner_weight);
  expect_seams_valid(m, ref);
}

TEST(ComputeSeams, RabbitAndCatFastEqualsReference) {
  for (const char* name : {"rabbit.off", "cat.off", "kitten.off"}) {
    const std::string path = test_support::model_file(name).string();
    SCOPED_TRACE(name);
    const mesh::TriMesh m = seams_test::load_clean(path);
    SeamOptions o;
    o.reference_algorithm = true;
    const SeamRun fast = run(m), ref = run(m, o);
    EXPECT_NEAR(fast.seams.steiner_weight, ref.seams.steiner_weight, 1e-9 * ref.seams.steiner_weight);
    EXPECT_EQ(fast.seams.selected_nodes, ref.seams.selected_nodes);
    expect_seams_valid(m, ref);
  }
}

}  // namespace
}  // namespace seams
