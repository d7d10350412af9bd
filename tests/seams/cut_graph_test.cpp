#include "seams/cut_graph.h"

#include <gtest/gtest.h>

#include "seams/cut_mesh.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "seams/steiner_tree.h"
#include "tests/seams/seams_test_models.h"

namespace seams {
namespace {

struct Case {
  mesh::TriMesh mesh;
  mesh::EdgeTopology topo;
  EdgeGraph graph;
};

Case make_case(const mesh::TriMesh& m) {
  Case c{m, mesh::build_edge_topology(m.F, m.num_vertices()), {}};
  Eigen::VectorXd w(c.topo.num_edges());
  for (int e = 0; e < c.topo.num_edges(); ++e)
    w(e) = (m.V.row(c.topo.EV(e, 0)) - m.V.row(c.topo.EV(e, 1))).norm();
  c.graph = edge_graph(m.num_vertices(), c.topo.EV, w);
  return c;
}

int total_genus(const Case& c) {
  int g = 0;
  for (const auto& s : mesh::component_stats(c.topo, c.mesh.F)) g += s.genus;
  return g;
}

void expect_disks_after_loops(const mesh::TriMesh& m, const std::vector<int>& terminals) {
  const Case c = make_case(m);
  std::vector<bool> keep(m.num_vertices(), false);
  for (int t : terminals) keep[t] = true;
  const SteinerTreeResult tree = steiner_tree(c.graph, terminals);
  const CutGraphResult cut = cut_graph(m.F, c.topo, c.graph, tree.in_tree, keep);
  EXPECT_EQ(cut.leftover_edges, 2 * total_genus(c));
  int nc = 0;
  mesh::face_components(c.topo, &nc);
  const CutMesh cm = cut_mesh(m, c.topo, cut.in_cut);
  EXPECT_TRUE(seams_test::all_disks(cm.mesh, nc));
  // The tree stays, the kept vertices stay on the cut.
  for (int e : tree.edges) EXPECT_TRUE(cut.in_cut[e]);
  std::vector<int> degree(m.num_vertices(), 0);
  for (int e = 0; e < c.topo.num_edges(); ++e)
    if (cut.in_cut[e]) {
      ++degree[c.topo.EV(e, 0)];
      ++degree[c.topo.EV(e, 1)];
    }
  for (int t : terminals) EXPECT_GT(degree[t], 0) << t;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (degree[v] == 1) {
      EXPECT_TRUE(keep[v]) << "unpruned leaf " << v;
    }
}

TEST(CutGraph, TorusGetsTwoLoops) {
  expect_disks_after_loops(mesh::make_torus(16, 24), {});
  expect_disks_after_loops(mesh::make_torus(16, 24), {7});
  expect_disks_after_loops(mesh::make_torus(16, 24), {7, 100, 250});
}

TEST(CutGraph, DoubleAndTripleTorus) {
  expect_disks_after_loops(mesh::make_multi_torus(2), {});
  expect_disks_after_loops(mesh::make_multi_torus(3, 16), {3, 40});
}

TEST(CutGraph, TorusWithHolesAndTwoComponents) {
  mesh::TriMesh torus = mesh::make_torus(12, 20);
  std::vector<int> faces;
  for (int f = 0; f < torus.num_faces(); ++f)
    if (f != 5 && f != 100) faces.push_back(f);  // two holes
  const mesh::TriMesh holed = mesh::submesh(torus, faces);
  const Case c = make_case(holed);
  std::vector<int> boundary;
  for (int v = 0; v < holed.num_vertices(); ++v)
    if (c.topo.boundary_vertex[v]) boundary.push_back(v);
  expect_disks_after_loops(holed, boundary);
  const mesh::TriMesh two = mesh::concatenate(mesh::make_multi_torus(2, 16), mesh::make_icosphere(2));
  const int first = mesh::make_multi_torus(2, 16).num_vertices();
  expect_disks_after_loops(two, {first, first + 30});
}

TEST(CutGraph, LoopsAreShortOnAThinTorus) {
  // Tube radius 0.1 around a circle of radius 1: the shortest loops are a meridian
  // (~2 pi 0.1) and a longitude (~2 pi 0.9 inner side), together well under 2 pi 1.2.
  const mesh::TriMesh m = mesh::make_torus(24, 64, 1.0, 0.1);
  const Case c = make_case(m);
  const CutGraphResult cut =
      cut_graph(m.F, c.topo, c.graph, std::vector<bool>(c.topo.num_edges(), false),
                std::vector<bool>(m.num_vertices(), false));
  EXPECT_EQ(cut.leftover_edges, 2);
  EXPECT_LT(cut.loop_length, 2 * mesh::kPi * (0.1 + 0.9) * 1.05);
  EXPECT_GT(cut.loop_length, 2 * mesh::kPi * (0.1 + 0.9) * 0.9);
}

TEST(CutGraph, RejectsATreeInTwoPieces) {
  const mesh::TriMesh m = mesh::make_torus(10, 12);
  const Case c = make_case(m);
  std::vector<bool> tree(c.topo.num_edges(), false);
  tree[0] = true;
  // An edge sharing no vertex with edge 0.
  for (int e = 1; e < c.topo.num_edges(); ++e) {
    const int a = c.topo.EV(e, 0), b = c.topo.EV(e, 1);
    if (a != c.topo.EV(0, 0) && a != c.topo.EV(0, 1) && b != c.topo.EV(0, 0) && b != c.topo.EV(0, 1)) {
      tree[e] = true;
      break;
    }
  }
  EXPECT_THROW(cut_graph(m.F, c.topo, c.graph, tree, std::vector<bool>(m.num_vertices(), false)), mesh::InvalidInput);
  EXPECT_THROW(cut_graph(m.F, c.topo, c.graph, std::vector<bool>(3, false), std::vector<bool>(m.num_vertices(), false)),
               mesh::InvalidInput);
}

}  // namespace
}  // namespace seams
