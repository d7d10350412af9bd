#include "seams/shorten_paths.h"

#include <algorithm>
#include <string>

#include "seams/mesh/errors.h"

namespace seams {
namespace {

// The cut graph: seam edges and fixed edges (a seam edge may be fixed too: it stays), with
// each vertex's degree in it.
struct Cut {
  const EdgeGraph& graph;
  std::vector<bool> seam, fixed, kept;
  std::vector<int> degree, fixed_degree;

  Cut(const EdgeGraph& g, const std::vector<bool>& s, const std::vector<bool>& f, const std::vector<bool>& k)
      : graph(g), seam(s), fixed(f.empty() ? std::vector<bool>(s.size(), false) : f),
        kept(k.empty() ? std::vector<bool>(g.num_vertices, false) : k),
        degree(g.num_vertices, 0), fixed_degree(g.num_vertices, 0) {
    for (int e = 0; e < static_cast<int>(seam.size()); ++e) {
      if (!in_cut(e)) continue;
      for (int k = 0; k < 2; ++k) {
        ++degree[g.EV(e, k)];
        if (fixed[e]) ++fixed_degree[g.EV(e, k)];
      }
    }
  }
  bool in_cut(int e) const { return seam[e] || fixed[e]; }
  bool movable(int e) const { return seam[e] && !fixed[e]; }
  bool is_key(int v) const { return degree[v] != 2 || fixed_degree[v] > 0 || kept[v]; }
  void set_seam(int e, bool on) {
    seam[e] = on;
    const int d = on ? 1 : -1;
    degree[graph.EV(e, 0)] += d;
    degree[graph.EV(e, 1)] += d;
  }
};

struct KeyPath {
  std::vector<int> edges;
  std::vector<int> vertices;  // edges.size() + 1, from one key vertex to the other
  double weight = 0.0;
};

// The seam edge at v other than `came` (v has degree 2 in the cut and no fixed edge).
int next_seam_edge(const Cut& cut, int v, int came) {
  const EdgeGraph& g = cut.graph;
  for (int k = g.offsets(v); k < g.offsets(v + 1); ++k)
    if (cut.movable(g.edges(k)) && g.edges(k) != came) return g.edges(k);
  return -1;
}

KeyPath walk_key_path(const Cut& cut, int start, int first_edge, std::vector<bool>& visited) {
  KeyPath p;
  p.vertices.push_back(start);
  int v = start, e = first_edge;
  while (e >= 0 && !visited[e]) {
    visited[e] = true;
    p.edges.push_back(e);
    p.weight += cut.graph.weights(e);
    v = other_endpoint(cut.graph, e, v);
    p.vertices.push_back(v);
    if (cut.is_key(v)) break;
    e = next_seam_edge(cut, v, e);
  }
  return p;
}

// Every key path, heaviest first (ties: the smaller first edge id).
std::vector<KeyPath> key_paths(const Cut& cut) {
  const EdgeGraph& g = cut.graph;
  std::vector<bool> visited(cut.seam.size(), false);
  std::vector<KeyPath> out;
  for (int v = 0; v < g.num_vertices; ++v) {
    if (cut.degree[v] == 0 || !cut.is_key(v)) continue;
    for (int k = g.offsets(v); k < g.offsets(v + 1); ++k)
      if (cut.movable(g.edges(k)) && !visited[g.edges(k)]) out.push_back(walk_key_path(cut, v, g.edges(k), visited));
  }
  std::sort(out.begin(), out.end(), [](const KeyPath& a, const KeyPath& b) {
    if (a.weight != b.weight) return a.weight > b.weight;
    return a.edges.front() < b.edges.front();
  });
  return out;
}

// The path is still a key path of the cut: its edges are seams, its ends key vertices and
// its inner vertices not (an earlier exchange may have joined one).
bool intact(const Cut& cut, const KeyPath& p) {
  if (p.vertices.size() < 2 || !cut.is_key(p.vertices.front()) || !cut.is_key(p.vertices.back())) return false;
  for (int e : p.edges)
    if (!cut.movable(e)) return false;
  for (size_t i = 1; i + 1 < p.vertices.size(); ++i)
    if (cut.is_key(p.vertices[i])) return false;
  return true;
}

// The vertices of the cut graph's component holding `start`, each marked `label`.
std::vector<int> side(const Cut& cut, int start, char label, std::vector<char>& mark) {
  const EdgeGraph& g = cut.graph;
  std::vector<int> out{start};
  mark[start] = label;
  for (size_t i = 0; i < out.size(); ++i) {
    const int v = out[i];
    for (int k = g.offsets(v); k < g.offsets(v + 1); ++k) {
      const int w = g.neighbors(k);
      if (cut.in_cut(g.edges(k)) && mark[w] != label) {
        mark[w] = label;
        out.push_back(w);
      }
    }
  }
  return out;
}

// The shortest path from `from` to `to` lighter than `limit` whose inner vertices are off
// the cut; its edges, or empty.
std::vector<int> joining_path(const Cut& cut, const std::vector<int>& from, const std::vector<int>& to, char to_label,
                              const std::vector<char>& mark, double limit) {
  ShortestPathOptions options;
  options.targets = to;
  options.first_target_only = true;
  options.max_distance = limit;
  const ShortestPaths sp = shortest_paths(cut.graph, from, options);
  if (sp.settled.empty()) return {};
  const int t = sp.settled.back();
  if (mark[t] != to_label || !(sp.distance(t) < limit)) return {};
  std::vector<int> edges;
  for (int v = t; sp.pred_edge(v) >= 0; v = other_endpoint(cut.graph, sp.pred_edge(v), v)) {
    if (v != t && cut.degree[v] > 0) return {};  // would touch the cut inside: not an exchange
    if (cut.fixed[sp.pred_edge(v)]) return {};
    edges.push_back(sp.pred_edge(v));
  }
  return edges;
}

// Replaces p by a shorter path joining the two sides its removal leaves, if there is one.
bool exchange(Cut& cut, const KeyPath& p, double min_gain, std::vector<char>& mark) {
  for (int e : p.edges) cut.set_seam(e, false);
  const std::vector<int> a = side(cut, p.vertices.front(), 1, mark);
  std::vector<int> joined;
  if (mark[p.vertices.back()] != 1) {
    const std::vector<int> b = side(cut, p.vertices.back(), 2, mark);
    const bool a_smaller = a.size() <= b.size();
    joined = joining_path(cut, a_smaller ? a : b, a_smaller ? b : a, a_smaller ? 2 : 1, mark, p.weight * (1 - min_gain));
    for (int v : b) mark[v] = 0;
  }
  for (int v : a) mark[v] = 0;
  for (int e : joined.empty() ? p.edges : joined) cut.set_seam(e, true);
  return !joined.empty();
}

}  // namespace

double seam_weight(const EdgeGraph& g, const std::vector<bool>& seam) {
  double w = 0.0;
  for (int e = 0; e < static_cast<int>(seam.size()); ++e)
    if (seam[e]) w += g.weights(e);
  return w;
}

ShortenPathsResult shorten_paths(const EdgeGraph& graph, const std::vector<bool>& is_seam_edge,
                                 const std::vector<bool>& is_fixed_edge, const std::vector<bool>& is_kept_vertex,
                                 const ShortenPathsOptions& options) {
  const size_t ne = graph.EV.rows();
  if (is_seam_edge.size() != ne || (!is_fixed_edge.empty() && is_fixed_edge.size() != ne))
    throw mesh::InvalidInput("shorten_paths: " + std::to_string(is_seam_edge.size()) + " seam and " +
                             std::to_string(is_fixed_edge.size()) + " fixed flags for " + std::to_string(ne) + " edges");
  if (!is_kept_vertex.empty() && is_kept_vertex.size() != static_cast<size_t>(graph.num_vertices))
    throw mesh::InvalidInput("shorten_paths: " + std::to_string(is_kept_vertex.size()) + " kept flags for " +
                             std::to_string(graph.num_vertices) + " vertices");
  Cut cut(graph, is_seam_edge, is_fixed_edge, is_kept_vertex);
  ShortenPathsResult out;
  out.weight_before = seam_weight(graph, cut.seam);
  std::vector<char> mark(graph.num_vertices, 0);
  for (bool changed = true; changed && out.passes < options.max_passes;) {
    changed = false;
    ++out.passes;
    for (const KeyPath& p : key_paths(cut)) {
      if (out.exchanges >= options.max_exchanges) break;
      if (intact(cut, p) && exchange(cut, p, options.min_gain, mark)) {
        ++out.exchanges;
        out.last_removed = p.edges;
        changed = true;
      }
    }
    if (out.exchanges >= options.max_exchanges) break;
  }
  out.weight_after = seam_weight(graph, cut.seam);
  out.is_seam_edge = std::move(cut.seam);
  return out;
}

}  // namespace seams
