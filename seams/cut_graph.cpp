#include "seams/cut_graph.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <tuple>

#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"

namespace seams {
namespace {

// Interior edges of cut components outside T, by decreasing loop length through T: those
// that join two faces' trees form the maximum spanning dual tree; the others are marked in
// in_cut. Returns their count.
int close_loops(const mesh::EdgeTopology& topo, const EdgeGraph& graph, const ShortestPaths& sp,
                const std::vector<bool>& in_T, const std::vector<bool>& cut_comp, const Eigen::VectorXi& face_comp,
                std::vector<bool>& in_cut) {
  const int ne = topo.num_edges(), nf = topo.num_faces();
  int leftover = 0;
  struct Dual {
    double loop;
    int edge;
  };
  std::vector<Dual> dual;
  for (int e = 0; e < ne; ++e) {
    if (in_T[e] || topo.is_boundary_edge(e) || !cut_comp[face_comp(topo.EF(e, 0))]) continue;
    dual.push_back({sp.distance(graph.EV(e, 0)) + graph.weights(e) + sp.distance(graph.EV(e, 1)), e});
  }
  std::sort(dual.begin(), dual.end(),
            [](const Dual& x, const Dual& y) { return std::tie(y.loop, x.edge) < std::tie(x.loop, y.edge); });
  mesh::DisjointSets faces(nf);
  for (const Dual& d : dual) {
    if (faces.unite(topo.EF(d.edge, 0), topo.EF(d.edge, 1))) continue;
    ++leftover;  // closes a loop
    in_cut[d.edge] = true;
  }
  return leftover;
}

// Removes, repeatedly, cut leaves at vertices not kept (only T's extension edges can be such).
void prune_free_leaves(const EdgeGraph& graph, const std::vector<bool>& keep_vertex, std::vector<bool>& in_cut) {
  const int ne = static_cast<int>(in_cut.size()), nv = graph.num_vertices;
  std::vector<int> degree(nv, 0);
  for (int e = 0; e < ne; ++e)
    if (in_cut[e]) {
      ++degree[graph.EV(e, 0)];
      ++degree[graph.EV(e, 1)];
    }
  std::vector<int> leaves;
  for (int v = 0; v < nv; ++v)
    if (degree[v] == 1 && !keep_vertex[v]) leaves.push_back(v);
  while (!leaves.empty()) {
    const int v = leaves.back();
    leaves.pop_back();
    if (degree[v] != 1) continue;
    for (int i = graph.offsets(v); i < graph.offsets(v + 1); ++i) {
      const int e = graph.edges(i);
      if (!in_cut[e]) continue;
      in_cut[e] = false;
      --degree[v];
      const int u = graph.neighbors(i);
      if (--degree[u] == 1 && !keep_vertex[u]) leaves.push_back(u);
      break;
    }
  }
}

}  // namespace

CutGraphResult cut_graph(const Eigen::MatrixXi& F, const mesh::EdgeTopology& topo, const EdgeGraph& graph,
                         const std::vector<bool>& tree_edge, const std::vector<bool>& keep_vertex) {
  const int ne = topo.num_edges(), nv = topo.num_vertices, nf = topo.num_faces();
  if (graph.EV.rows() != ne || graph.num_vertices != nv || static_cast<int>(tree_edge.size()) != ne ||
      static_cast<int>(keep_vertex.size()) != nv || F.rows() != nf)
    throw mesh::InvalidInput("cut_graph: sizes disagree (topology " + std::to_string(ne) + " edges, " +
                       std::to_string(nv) + " vertices; graph " + std::to_string(graph.EV.rows()) + " edges; tree " +
                       std::to_string(tree_edge.size()) + "; keep " + std::to_string(keep_vertex.size()) + ")");
  CutGraphResult out;
  out.in_cut.assign(ne, false);
  for (int e = 0; e < ne; ++e) out.in_cut[e] = tree_edge[e] || topo.is_boundary_edge(e);

  int nc = 0;
  const Eigen::VectorXi face_comp = mesh::face_components(topo, &nc);
  const std::vector<mesh::ComponentStats> stats = mesh::component_stats(topo, F);
  std::vector<bool> cut_comp(nc, false);
  for (int c = 0; c < nc; ++c) cut_comp[c] = stats[c].genus > 0;
  out.components_cut = static_cast<int>(std::count(cut_comp.begin(), cut_comp.end(), true));
  if (out.components_cut == 0) return out;

  std::vector<int> vertex_comp(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (topo.vertex_corner(v) >= 0) vertex_comp[v] = face_comp(topo.vertex_corner(v) / 3);
  const auto edge_comp = [&](int e) { return face_comp(topo.EF(e, 0)); };

  // 1. Roots: the tree's nodes, else a kept vertex, else the first vertex.
  std::vector<int> sources;
  std::vector<int> root_of_comp(nc, -1);
  for (int e = 0; e < ne; ++e)
    if (tree_edge[e] && cut_comp[edge_comp(e)]) {
      root_of_comp[edge_comp(e)] = graph.EV(e, 0);
      sources.push_back(graph.EV(e, 0));
      sources.push_back(graph.EV(e, 1));
    }
  for (int pass = 0; pass < 2; ++pass)
    for (int v = 0; v < nv; ++v) {
      const int c = vertex_comp[v];
      if (c < 0 || !cut_comp[c] || root_of_comp[c] >= 0 || (pass == 0 && !keep_vertex[v])) continue;
      root_of_comp[c] = v;
      sources.push_back(v);
    }
  const ShortestPaths sp = shortest_paths(graph, sources);
  std::vector<bool> in_T(ne, false);
  std::vector<int> T_edges(nc, 0);
  for (int e = 0; e < ne; ++e)
    if (tree_edge[e] && cut_comp[edge_comp(e)]) in_T[e] = true;
  for (int v = 0; v < nv; ++v)
    if (sp.pred_edge(v) >= 0) in_T[sp.pred_edge(v)] = true;
  for (int e = 0; e < ne; ++e)
    if (in_T[e]) ++T_edges[edge_comp(e)];
  for (int c = 0; c < nc; ++c)
    if (cut_comp[c] && T_edges[c] != stats[c].vertices - 1)
      throw mesh::InvalidInput("cut_graph: tree edges of component " + std::to_string(c) +
                         " are not one tree (spanning tree has " + std::to_string(T_edges[c]) + " edges for " +
                         std::to_string(stats[c].vertices) + " vertices)");

  // 2. Maximum spanning dual tree over interior edges not in T, by loop length; 3. the
  // edges left close the loops.
  out.leftover_edges = close_loops(topo, graph, sp, in_T, cut_comp, face_comp, out.in_cut);
  for (int e = 0; e < ne; ++e)
    if (in_T[e]) out.in_cut[e] = true;
  prune_free_leaves(graph, keep_vertex, out.in_cut);
  for (int e = 0; e < ne; ++e)
    if (out.in_cut[e] && !tree_edge[e] && !topo.is_boundary_edge(e)) {
      out.loop_edges.push_back(e);
      out.loop_length += graph.weights(e);
    }
  return out;
}

}  // namespace seams
