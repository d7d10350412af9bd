#include "seams/steiner_tree.h"

#include <gtest/gtest.h>

#include <random>

#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace seams {
namespace {

EdgeGraph mesh_graph(const mesh::TriMesh& m) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  Eigen::VectorXd w(topo.num_edges());
  for (int e = 0; e < topo.num_edges(); ++e) w(e) = (m.V.row(topo.EV(e, 0)) - m.V.row(topo.EV(e, 1))).norm();
  return edge_graph(m.num_vertices(), topo.EV, w);
}

// The result is a forest whose leaves are terminals and in which terminals that the
// graph connects are connected.
void expect_valid_tree(const EdgeGraph& g, const std::vector<int>& terminals, const SteinerTreeResult& r) {
  mesh::DisjointSets tree(g.num_vertices), graph(g.num_vertices);
  std::vector<int> degree(g.num_vertices, 0);
  double w = 0;
  for (int e : r.edges) {
    EXPECT_TRUE(tree.unite(g.EV(e, 0), g.EV(e, 1))) << "cycle at edge " << e;
    ++degree[g.EV(e, 0)];
    ++degree[g.EV(e, 1)];
    w += g.weights(e);
  }
  EXPECT_NEAR(w, r.tree_weight, 1e-12 * (1 + w));
  for (int e = 0; e < g.EV.rows(); ++e) graph.unite(g.EV(e, 0), g.EV(e, 1));
  std::vector<bool> is_terminal(g.num_vertices, false);
  for (int t : terminals) is_terminal[t] = true;
  for (int v = 0; v < g.num_vertices; ++v)
    if (degree[v] == 1) {
      EXPECT_TRUE(is_terminal[v]) << "non-terminal leaf " << v;
    }
  for (int a : terminals)
    for (int b : terminals)
      if (graph.find(a) == graph.find(b)) {
        EXPECT_EQ(tree.find(a), tree.find(b)) << a << " " << b;
      }
  EXPECT_LE(r.tree_weight, r.mst_weight * (1 + 1e-12));
}

TEST(SteinerTree, PathGraph) {
  Eigen::MatrixXi EV(4, 2);
  EV << 0, 1, 1, 2, 2, 3, 3, 4;
  Eigen::VectorXd w(4);
  w << 1, 2, 3, 4;
  const EdgeGraph g = edge_graph(5, EV, w);
  for (bool ref : {false, true}) {
    SteinerTreeOptions o;
    o.reference_algorithm = ref;
    const SteinerTreeResult r = steiner_tree(g, {0, 3, 3}, o);
    EXPECT_EQ(r.terminals, 2);
    EXPECT_DOUBLE_EQ(r.mst_weight, 6.0);
    EXPECT_EQ(r.edges, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(r.paths, 1);
  }
}

TEST(SteinerTree, StarBeatsPairwisePathsButMstWeightIsThePapers) {
  // Three terminals around a hub: pairwise distances 2, MST weight 4, the union of its
  // two paths shares the hub edge and weighs 3 (hub edges weigh 1 each).
  Eigen::MatrixXi EV(3, 2);
  EV << 0, 3, 1, 3, 2, 3;
  const EdgeGraph g = edge_graph(4, EV, Eigen::VectorXd::Ones(3));
  for (bool ref : {false, true}) {
    SteinerTreeOptions o;
    o.reference_algorithm = ref;
    const SteinerTreeResult r = steiner_tree(g, {0, 1, 2}, o);
    EXPECT_DOUBLE_EQ(r.mst_weight, 4.0);
    EXPECT_DOUBLE_EQ(r.tree_weight, 3.0);
    EXPECT_EQ(r.edges.size(), 3u);
  }
}

TEST(SteinerTree, FastEqualsReferenceOnRandomMeshes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.35, 0.35);
  int cases = 0;
  for (int trial = 0; trial < 40; ++trial) {
    mesh::TriMesh m;
    switch (trial % 4) {
      case 0: m = mesh::make_grid(12 + trial % 5, 9, 0.3, 2); break;
      case 1: m = mesh::make_icosphere(2); break;
      case 2: m = mesh::make_torus(10, 14); break;
      default: m = mesh::concatenate(mesh::make_icosphere(1), mesh::make_disk(4, 12, 2)); break;
    }
    const double h = 1.0 / std::sqrt(static_cast<double>(m.num_faces()));
    for (int v = 0; v < m.num_vertices(); ++v)
      for (int k = 0; k < 3; ++k) m.V(v, k) += h * jitter(rng);
    const EdgeGraph g = mesh_graph(m);
    std::uniform_int_distribution<int> pick(0, m.num_vertices() - 1);
    const int k = 2 + trial % 17;
    std::vector<int> terminals;
    for (int i = 0; i < k; ++i) terminals.push_back(pick(rng));
    const SteinerTreeResult fast = steiner_tree(g, terminals);
    SteinerTreeOptions o;
    o.reference_algorithm = true;
    const SteinerTreeResult ref = steiner_tree(g, terminals, o);
    EXPECT_NEAR(fast.mst_weight, ref.mst_weight, 1e-9 * ref.mst_weight) << "trial " << trial;
    EXPECT_EQ(fast.paths, ref.paths);
    EXPECT_EQ(fast.terminals, ref.terminals);
    expect_valid_tree(g, terminals, fast);
    expect_valid_tree(g, terminals, ref);
    ++cases;
  }
  EXPECT_EQ(cases, 40);
}

TEST(SteinerTree, EqualWeightsStillAgree) {
  // Unit weights everywhere: many ties, the weights must still agree exactly.
  const mesh::TriMesh m = mesh::make_grid(10, 10);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const EdgeGraph g = edge_graph(m.num_vertices(), topo.EV, Eigen::VectorXd::Ones(topo.num_edges()));
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, m.num_vertices() - 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<int> terminals;
    for (int i = 0; i < 3 + trial; ++i) terminals.push_back(pick(rng));
    SteinerTreeOptions o;
    o.reference_algorithm = true;
    const SteinerTreeResult ref = steiner_tree(g, terminals, o);
    const SteinerTreeResult fast = steiner_tree(g, terminals);
    EXPECT_EQ(fast.mst_weight, ref.mst_weight);
    expect_valid_tree(g, terminals, fast);
  }
}

TEST(SteinerTree, FewTerminalsGiveNoTree) {
  const EdgeGraph g = mesh_graph(mesh::make_icosphere(1));
  EXPECT_TRUE(steiner_tree(g, {}).edges.empty());
  const SteinerTreeResult one = steiner_tree(g, {5, 5});
  EXPECT_TRUE(one.edges.empty());
  EXPECT_EQ(one.terminals, 1);
  EXPECT_EQ(one.mst_weight, 0.0);
  EXPECT_THROW(steiner_tree(g, {g.num_vertices}), mesh::InvalidInput);
}

TEST(EdgeGraph, RejectsBadInput) {
  Eigen::MatrixXi EV(1, 2);
  EV << 0, 2;
  EXPECT_THROW(edge_graph(2, EV, Eigen::VectorXd::Ones(1)), mesh::InvalidInput);
  EV << 0, 1;
  EXPECT_THROW(edge_graph(2, EV, Eigen::VectorXd::Constant(1, -1.0)), mesh::InvalidInput);
  EXPECT_THROW(edge_graph(2, EV, Eigen::VectorXd::Ones(2)), mesh::InvalidInput);
}

}  // namespace
}  // namespace seams
