#include "seams/shorten_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "seams/cut_mesh.h"
#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace seams {
namespace {

// A 5 x 3 grid of unit squares without diagonals: vertex (i, j) is j * 6 + i.
int grid_vertex(int i, int j) { return j * 6 + i; }

struct Grid {
  EdgeGraph graph;
  std::vector<std::pair<int, int>> ends;  // per edge
  int edge(int a, int b) const {
    for (int e = 0; e < static_cast<int>(ends.size()); ++e)
      if ((ends[e].first == a && ends[e].second == b) || (ends[e].first == b && ends[e].second == a)) return e;
    return -1;
  }
  std::vector<bool> path(const std::vector<int>& vertices) const {
    std::vector<bool> seam(ends.size(), false);
    for (size_t k = 0; k + 1 < vertices.size(); ++k) seam[edge(vertices[k], vertices[k + 1])] = true;
    return seam;
  }
};

Grid make_grid_graph() {
  Grid g;
  for (int j = 0; j <= 3; ++j)
    for (int i = 0; i <= 5; ++i) {
      if (i < 5) g.ends.push_back({grid_vertex(i, j), grid_vertex(i + 1, j)});
      if (j < 3) g.ends.push_back({grid_vertex(i, j), grid_vertex(i, j + 1)});
    }
  Eigen::MatrixXi EV(g.ends.size(), 2);
  for (size_t e = 0; e < g.ends.size(); ++e) EV.row(e) << g.ends[e].first, g.ends[e].second;
  g.graph = edge_graph(24, EV, Eigen::VectorXd::Ones(EV.rows()));
  return g;
}

double weight(const EdgeGraph& g, const std::vector<bool>& seam) {
  double w = 0;
  for (size_t e = 0; e < seam.size(); ++e)
    if (seam[e]) w += g.weights(e);
  return w;
}

// The exchanges' searches end at the first vertex of the other side, a side told by what it is.
TEST(ShortestPaths, StopsAtTheFirstVertexItIsToldToStopAt) {
  const Grid g = make_grid_graph();
  ShortestPathOptions options;
  options.stop_at = [](int v) { return v % 6 == 3; };  // column 3
  const ShortestPaths sp = shortest_paths(g.graph, {grid_vertex(0, 1)}, options);
  ASSERT_FALSE(sp.settled.empty());
  EXPECT_EQ(sp.settled.back(), grid_vertex(3, 1));
  EXPECT_DOUBLE_EQ(sp.distance(grid_vertex(3, 1)), 3.0);
  for (int v : sp.settled) EXPECT_LE(sp.distance(v), 3.0);
  EXPECT_EQ(std::count_if(sp.settled.begin(), sp.settled.end(), options.stop_at), 1);
}

TEST(ShortenPaths, DetourBetweenTwoEndsGoesStraight) {
  const Grid g = make_grid_graph();
  // (0,0) up to (0,2), along to (5,2), down to (5,0): 9 edges for the 5 of the straight row.
  const std::vector<bool> detour = g.path({grid_vertex(0, 0), grid_vertex(0, 1), grid_vertex(0, 2), grid_vertex(1, 2),
                                           grid_vertex(2, 2), grid_vertex(3, 2), grid_vertex(4, 2), grid_vertex(5, 2),
                                           grid_vertex(5, 1), grid_vertex(5, 0)});
  const ShortenPathsResult r = shorten_paths(g.graph, detour);
  EXPECT_EQ(r.exchanges, 1);
  EXPECT_DOUBLE_EQ(r.weight_before, 9.0);
  EXPECT_DOUBLE_EQ(r.weight_after, 5.0);
  EXPECT_DOUBLE_EQ(weight(g.graph, r.is_seam_edge), 5.0);
  EXPECT_EQ(r.last_removed.size(), 9u);
}

TEST(ShortenPaths, KeptVertexStaysOnTheCut) {
  const Grid g = make_grid_graph();
  const std::vector<int> route = {grid_vertex(0, 0), grid_vertex(0, 1), grid_vertex(0, 2), grid_vertex(1, 2),
                                  grid_vertex(2, 2), grid_vertex(3, 2), grid_vertex(4, 2), grid_vertex(5, 2),
                                  grid_vertex(5, 1), grid_vertex(5, 0)};
  std::vector<bool> kept(24, false);
  kept[grid_vertex(2, 2)] = true;
  const ShortenPathsResult r = shorten_paths(g.graph, g.path(route), {}, kept);
  // (0,0) -> (2,2) is 4 edges whichever way, (2,2) -> (5,0) 5: nothing shorter through (2,2).
  EXPECT_DOUBLE_EQ(r.weight_after, 9.0);
  bool on_cut = false;
  for (size_t e = 0; e < g.ends.size(); ++e)
    if (r.is_seam_edge[e] && (g.ends[e].first == grid_vertex(2, 2) || g.ends[e].second == grid_vertex(2, 2))) on_cut = true;
  EXPECT_TRUE(on_cut);
}

TEST(ShortenPaths, FixedEdgesNeitherMoveNorAreCrossed) {
  const Grid g = make_grid_graph();
  // Fixed: the column i = 3 from j = 0 to 3 (a wall). The seam runs from (1,1) to (5,1) along
  // row 1 past the wall's vertex (3,1): its key paths end on the wall and are straight.
  std::vector<bool> fixed = g.path({grid_vertex(3, 0), grid_vertex(3, 1), grid_vertex(3, 2), grid_vertex(3, 3)});
  std::vector<bool> seam = g.path({grid_vertex(1, 1), grid_vertex(1, 2), grid_vertex(2, 2), grid_vertex(3, 2)});
  const ShortenPathsResult r = shorten_paths(g.graph, seam, fixed);
  // (1,1) -> the wall: 2 edges (to (3,1)) instead of 3.
  EXPECT_DOUBLE_EQ(r.weight_after, 2.0);
  for (size_t e = 0; e < g.ends.size(); ++e)
    if (fixed[e]) {
      EXPECT_FALSE(r.is_seam_edge[e]) << "fixed edge " << e << " listed as seam";
    }
}

TEST(ShortenPaths, AFixedSeamEdgeStaysASeamEdge) {
  const Grid g = make_grid_graph();
  const std::vector<int> route = {grid_vertex(0, 0), grid_vertex(0, 1), grid_vertex(0, 2), grid_vertex(1, 2),
                                  grid_vertex(2, 2), grid_vertex(3, 2), grid_vertex(4, 2), grid_vertex(5, 2),
                                  grid_vertex(5, 1), grid_vertex(5, 0)};
  std::vector<bool> fixed(g.ends.size(), false);
  const int kept_edge = g.edge(grid_vertex(2, 2), grid_vertex(3, 2));
  fixed[kept_edge] = true;
  const ShortenPathsResult r = shorten_paths(g.graph, g.path(route), fixed);
  EXPECT_TRUE(r.is_seam_edge[kept_edge]);
  EXPECT_DOUBLE_EQ(r.weight_before, 9.0);
  // (0,0) -> (2,2) and (3,2) -> (5,0) are as short as they can be: nothing moves.
  EXPECT_EQ(r.exchanges, 0);
  EXPECT_DOUBLE_EQ(r.weight_after, 9.0);
}

// On a sphere: the shortest paths from one terminal to the others (a star, a tree whose leaves
// are terminals) get shorter, and stay a tree through the terminals with no other leaves.
TEST(ShortenPaths, KeepsATreeWithItsLeaves) {
  const mesh::TriMesh m = mesh::make_icosphere(3);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  Eigen::VectorXd w(topo.num_edges());
  for (int e = 0; e < topo.num_edges(); ++e) w(e) = (m.V.row(topo.EV(e, 0)) - m.V.row(topo.EV(e, 1))).norm();
  const EdgeGraph g = edge_graph(m.num_vertices(), topo.EV, w);
  const std::vector<int> terminals = {0, 17, 101, 230, 402, 555};
  const ShortestPaths star = shortest_paths(g, {terminals[0]});
  std::vector<bool> seam(topo.num_edges(), false);
  for (int t : terminals)
    for (int v = t; star.pred_edge(v) >= 0; v = other_endpoint(g, star.pred_edge(v), v)) seam[star.pred_edge(v)] = true;
  const double before = weight(g, seam);
  std::vector<bool> kept(g.num_vertices, false);  // a terminal inside a path stays on it
  for (int t : terminals) kept[t] = true;
  const ShortenPathsResult r = shorten_paths(g, seam, {}, kept);
  EXPECT_DOUBLE_EQ(r.weight_before, before);
  EXPECT_GT(r.exchanges, 0);
  EXPECT_LT(r.weight_after, before * 0.99);
  EXPECT_DOUBLE_EQ(weight(g, r.is_seam_edge), r.weight_after);
  // A tree (no cycle, connected) whose leaves are among the terminals.
  mesh::DisjointSets sets(g.num_vertices);
  std::vector<int> degree(g.num_vertices, 0);
  int edges = 0, vertices = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (!r.is_seam_edge[e]) continue;
    EXPECT_TRUE(sets.unite(topo.EV(e, 0), topo.EV(e, 1))) << "cycle at edge " << e;
    ++degree[topo.EV(e, 0)], ++degree[topo.EV(e, 1)], ++edges;
  }
  for (int v = 0; v < g.num_vertices; ++v) {
    if (degree[v] > 0) ++vertices;
    if (degree[v] == 1) {
      EXPECT_NE(std::find(terminals.begin(), terminals.end(), v), terminals.end()) << v;
    }
  }
  EXPECT_EQ(edges, vertices - 1);
  for (int t : terminals) EXPECT_EQ(sets.find(t), sets.find(terminals[0]));
}

// A torus cut into a disk by the tube circle at u = 0 and the outer equator: with the surface,
// the equator's loop is exchanged for the shortest loop across the annulus the tube circle
// alone leaves, the inner equator, and the cut still opens the torus into one disk.
TEST(ShortenPaths, ALoopAroundAHandleTakesTheShortestWayAround) {
  constexpr int kRings = 24, kSegments = 12;
  constexpr double R = 1.0, r = 0.35;
  const mesh::TriMesh m = mesh::make_torus(kRings, kSegments, R, r);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  Eigen::VectorXd w(topo.num_edges());
  for (int e = 0; e < topo.num_edges(); ++e) w(e) = (m.V.row(topo.EV(e, 0)) - m.V.row(topo.EV(e, 1))).norm();
  const EdgeGraph g = edge_graph(m.num_vertices(), topo.EV, w);
  auto vertex = [](int i, int j) { return (i % kRings) * kSegments + j % kSegments; };
  std::vector<bool> seam(topo.num_edges(), false);
  auto add = [&](int a, int b) {
    for (int k = g.offsets(a); k < g.offsets(a + 1); ++k)
      if (g.neighbors(k) == b) seam[g.edges(k)] = true;
  };
  for (int j = 0; j < kSegments; ++j) add(vertex(0, j), vertex(0, j + 1));  // the tube circle
  for (int i = 0; i < kRings; ++i) add(vertex(i, 0), vertex(i + 1, 0));     // the outer equator
  const double tube = kSegments * 2 * r * std::sin(mesh::kPi / kSegments);
  const double outer = kRings * 2 * (R + r) * std::sin(mesh::kPi / kRings);
  const double inner = kRings * 2 * (R - r) * std::sin(mesh::kPi / kRings);
  ASSERT_NEAR(weight(g, seam), tube + outer, 1e-12);

  EXPECT_EQ(shorten_paths(g, seam).exchanges, 0);  // without the surface, loops stay
  const ShortenPathsResult s = shorten_paths(g, seam, {}, {}, {}, &m, &topo);
  EXPECT_EQ(s.exchanges, 1);
  EXPECT_NEAR(s.weight_after, tube + inner, 1e-9);
  const CutMesh cut = cut_mesh(m, topo, s.is_seam_edge);
  const std::vector<mesh::ComponentStats> stats =
      mesh::component_stats(mesh::build_edge_topology(cut.mesh.F, cut.mesh.num_vertices()), cut.mesh.F);
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].boundary_loops, 1);
  EXPECT_EQ(stats[0].euler_characteristic, 1);  // a disk
}

TEST(ShortenPaths, RejectsWrongSizes) {
  const Grid g = make_grid_graph();
  EXPECT_THROW(shorten_paths(g.graph, std::vector<bool>(3, false)), mesh::InvalidInput);
  EXPECT_THROW(shorten_paths(g.graph, std::vector<bool>(g.ends.size(), false), std::vector<bool>(2, false)),
               mesh::InvalidInput);
  EXPECT_THROW(shorten_paths(g.graph, std::vector<bool>(g.ends.size(), false), {}, std::vector<bool>(2, false)),
               mesh::InvalidInput);
  const mesh::TriMesh m = mesh::make_icosphere(1);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  EXPECT_THROW(shorten_paths(g.graph, std::vector<bool>(g.ends.size(), false), {}, {}, {}, &m, &topo),
               mesh::InvalidInput);  // another surface's edges
  EXPECT_THROW(shorten_paths(g.graph, std::vector<bool>(g.ends.size(), false), {}, {}, {}, &m, nullptr),
               mesh::InvalidInput);
}

}  // namespace
}  // namespace seams
