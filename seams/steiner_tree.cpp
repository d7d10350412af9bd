#include "seams/steiner_tree.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <tuple>

#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"

namespace seams {
namespace {

// Marks the shortest-path-tree chain from v up to its source. Chains are always marked
// to the top, so reaching a marked edge means the rest is marked already.
void mark_chain(const EdgeGraph& g, const ShortestPaths& sp, int v, std::vector<bool>& marked) {
  while (sp.pred_edge(v) >= 0 && !marked[sp.pred_edge(v)]) {
    const int e = sp.pred_edge(v);
    marked[e] = true;
    v = other_endpoint(g, e, v);
  }
}

// The union of paths may share edges or hold cycles (reference): keep a minimum
// spanning forest of it, then repeatedly drop leaves that are not terminals.
void tree_from_union(const EdgeGraph& g, const std::vector<bool>& is_terminal, std::vector<bool>& in_tree) {
  const int ne = static_cast<int>(g.EV.rows());
  std::vector<int> order;
  for (int e = 0; e < ne; ++e)
    if (in_tree[e]) order.push_back(e);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return g.weights(a) < g.weights(b); });
  mesh::DisjointSets sets(g.num_vertices);
  std::vector<int> degree(g.num_vertices, 0);
  for (int e : order) {
    if (sets.unite(g.EV(e, 0), g.EV(e, 1))) {
      ++degree[g.EV(e, 0)];
      ++degree[g.EV(e, 1)];
    } else {
      in_tree[e] = false;
    }
  }
  std::vector<int> leaves;
  for (int v = 0; v < g.num_vertices; ++v)
    if (degree[v] == 1 && !is_terminal[v]) leaves.push_back(v);
  while (!leaves.empty()) {
    const int v = leaves.back();
    leaves.pop_back();
    if (degree[v] != 1) continue;
    for (int i = g.offsets(v); i < g.offsets(v + 1); ++i) {
      const int e = g.edges(i);
      if (!in_tree[e]) continue;
      in_tree[e] = false;
      --degree[v];
      const int u = g.neighbors(i);
      if (--degree[u] == 1 && !is_terminal[u]) leaves.push_back(u);
      break;
    }
  }
}

void fast_tree(const EdgeGraph& g, const std::vector<int>& terms, std::vector<bool>& marked,
               SteinerTreeResult& out) {
  const ShortestPaths sp = shortest_paths(g, terms);
  struct Bridge {
    double weight;
    int edge;
  };
  std::vector<Bridge> bridges;
  const int ne = static_cast<int>(g.EV.rows());
  for (int e = 0; e < ne; ++e) {
    const int a = g.EV(e, 0), b = g.EV(e, 1);
    if (sp.source(a) < 0 || sp.source(b) < 0 || sp.source(a) == sp.source(b)) continue;
    bridges.push_back({sp.distance(a) + g.weights(e) + sp.distance(b), e});
  }
  std::sort(bridges.begin(), bridges.end(),
            [](const Bridge& x, const Bridge& y) { return std::tie(x.weight, x.edge) < std::tie(y.weight, y.edge); });
  mesh::DisjointSets sets(g.num_vertices);
  for (const Bridge& br : bridges) {
    const int a = g.EV(br.edge, 0), b = g.EV(br.edge, 1);
    if (!sets.unite(sp.source(a), sp.source(b))) continue;
    out.mst_weight += br.weight;
    ++out.paths;
    marked[br.edge] = true;
    mark_chain(g, sp, a, marked);
    mark_chain(g, sp, b, marked);
  }
}

void reference_tree(const EdgeGraph& g, const std::vector<int>& terms, std::vector<bool>& marked,
                    SteinerTreeResult& out) {
  // §3.2: T = S; take t out of T, shortest paths from t to all of T (early stop).
  struct Path {
    double weight;
    int from, to;  // indices into terms
  };
  std::vector<Path> paths;
  const int k = static_cast<int>(terms.size());
  for (int i = 0; i + 1 < k; ++i) {
    ShortestPathOptions opt;
    opt.targets.assign(terms.begin() + i + 1, terms.end());
    const ShortestPaths sp = shortest_paths(g, {terms[i]}, opt);
    for (int j = i + 1; j < k; ++j)
      if (sp.source(terms[j]) >= 0) paths.push_back({sp.distance(terms[j]), i, j});
  }
  // §3.3: Kruskal over the paths in nondecreasing weight.
  std::sort(paths.begin(), paths.end(), [](const Path& x, const Path& y) {
    return std::tie(x.weight, x.from, x.to) < std::tie(y.weight, y.from, y.to);
  });
  mesh::DisjointSets sets(k);
  std::vector<std::vector<int>> chosen(k);
  for (const Path& p : paths) {
    if (!sets.unite(p.from, p.to)) continue;
    out.mst_weight += p.weight;
    ++out.paths;
    chosen[p.from].push_back(terms[p.to]);
  }
  // Recover the chosen paths: the same deterministic Dijkstra from each start node.
  for (int i = 0; i < k; ++i) {
    if (chosen[i].empty()) continue;
    ShortestPathOptions opt;
    opt.targets = chosen[i];
    const ShortestPaths sp = shortest_paths(g, {terms[i]}, opt);
    for (int t : chosen[i]) {
      for (int v = t; sp.pred_edge(v) >= 0;) {
        const int e = sp.pred_edge(v);
        marked[e] = true;
        v = other_endpoint(g, e, v);
      }
    }
  }
}

}  // namespace

SteinerTreeResult steiner_tree(const EdgeGraph& graph, const std::vector<int>& terminals,
                               const SteinerTreeOptions& options) {
  const int n = graph.num_vertices;
  std::vector<bool> is_terminal(n, false);
  std::vector<int> terms;
  for (int t : terminals) {
    if (t < 0 || t >= n)
      throw mesh::InvalidInput("steiner_tree: terminal " + std::to_string(t) + " outside [0, " + std::to_string(n) + ")");
    if (!is_terminal[t]) terms.push_back(t);
    is_terminal[t] = true;
  }
  std::sort(terms.begin(), terms.end());
  SteinerTreeResult out;
  out.terminals = static_cast<int>(terms.size());
  const int ne = static_cast<int>(graph.EV.rows());
  out.in_tree.assign(ne, false);
  if (terms.size() >= 2) {
    if (options.reference_algorithm)
      reference_tree(graph, terms, out.in_tree, out);
    else
      fast_tree(graph, terms, out.in_tree, out);
    tree_from_union(graph, is_terminal, out.in_tree);
  }
  for (int e = 0; e < ne; ++e)
    if (out.in_tree[e]) {
      out.edges.push_back(e);
      out.tree_weight += graph.weights(e);
    }
  return out;
}

}  // namespace seams
