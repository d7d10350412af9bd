#include "seams/shorten_paths.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>

#include "seams/mesh/errors.h"

namespace seams {
namespace {

// The cut graph: seam edges and fixed edges (a seam edge may be fixed too: it stays), with
// each vertex's degree in it and the connected component of the cut it was last in.
struct Cut {
  const EdgeGraph& graph;
  std::vector<bool> seam, fixed, kept;
  std::vector<int> degree, fixed_degree;
  // Exchanges keep each component's vertices together (a path that leaves one is replaced by
  // one joining the same two sides), so the ids stay valid for the vertices in the cut.
  std::vector<int> component;

  Cut(const EdgeGraph& g, const std::vector<bool>& s, const std::vector<bool>& f, const std::vector<bool>& k)
      : graph(g), seam(s), fixed(f.empty() ? std::vector<bool>(s.size(), false) : f),
        kept(k.empty() ? std::vector<bool>(g.num_vertices, false) : k),
        degree(g.num_vertices, 0), fixed_degree(g.num_vertices, 0), component(g.num_vertices, -1) {
    for (int e = 0; e < static_cast<int>(seam.size()); ++e) {
      if (!in_cut(e)) continue;
      for (int k = 0; k < 2; ++k) {
        ++degree[g.EV(e, k)];
        if (fixed[e]) ++fixed_degree[g.EV(e, k)];
      }
    }
    label_components();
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

 private:
  void label_components() {
    int next = 0;
    std::vector<int> stack;
    for (int start = 0; start < graph.num_vertices; ++start) {
      if (degree[start] == 0 || component[start] >= 0) continue;
      component[start] = next;
      stack.push_back(start);
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (int k = graph.offsets(v); k < graph.offsets(v + 1); ++k) {
          const int w = graph.neighbors(k);
          if (in_cut(graph.edges(k)) && component[w] < 0) {
            component[w] = next;
            stack.push_back(w);
          }
        }
      }
      ++next;
    }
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

// The two sides of the cut that removing a key path leaves, explored one vertex at a time
// each from the path's ends (marked 1 and 2) until one side is complete (the one of fewer
// vertices; the front's on a tie) or the two meet (the path lay on a cycle): the work is that
// of the smaller side, not of the whole cut.
struct Sides {
  std::vector<int> front{}, back{};  // the vertices marked from each end
  bool cycle = false;
  bool front_complete = false;       // else the back's side is complete (when not a cycle)
};

Sides explore_sides(const Cut& cut, int front, int back, std::vector<char>& mark) {
  Sides s;
  s.front.push_back(front);
  mark[front] = 1;
  if (mark[back] == 1) {
    s.cycle = true;
    return s;
  }
  s.back.push_back(back);
  mark[back] = 2;
  const EdgeGraph& g = cut.graph;
  // One vertex of a side: false when it meets the other side.
  auto step = [&](std::vector<int>& side, size_t i, char label) {
    const int v = side[i];
    for (int k = g.offsets(v); k < g.offsets(v + 1); ++k) {
      const int w = g.neighbors(k);
      if (!cut.in_cut(g.edges(k)) || mark[w] == label) continue;
      if (mark[w] != 0) return false;
      mark[w] = label;
      side.push_back(w);
    }
    return true;
  };
  for (size_t i = 0;; ++i) {
    if (i == s.front.size()) {
      s.front_complete = true;
      return s;
    }
    if (!step(s.front, i, 1)) break;
    if (i == s.back.size()) return s;
    if (!step(s.back, i, 2)) break;
  }
  s.cycle = true;
  return s;
}

// The shortest path lighter than `limit` from the complete side `from` (marked from_label) to
// the rest of its cut component, whose inner vertices are off the cut; its edges, or empty.
std::vector<int> joining_path(const Cut& cut, const std::vector<int>& from, char from_label,
                              const std::vector<char>& mark, double limit) {
  // The other side's end is marked even when the path left it outside the cut (a leaf).
  const int component = cut.component[from.front()];
  const char to_label = from_label == 1 ? 2 : 1;
  auto other_side = [&](int v) {
    return mark[v] == to_label || (cut.degree[v] > 0 && cut.component[v] == component && mark[v] != from_label);
  };
  ShortestPathOptions options;
  options.stop_at = other_side;
  options.max_distance = limit;
  const ShortestPaths sp = shortest_paths(cut.graph, from, options);
  if (sp.settled.empty()) return {};
  const int t = sp.settled.back();
  if (!other_side(t) || !(sp.distance(t) < limit)) return {};
  std::vector<int> edges;
  for (int v = t; sp.pred_edge(v) >= 0; v = other_endpoint(cut.graph, sp.pred_edge(v), v)) {
    if (v != t && cut.degree[v] > 0) return {};  // would touch the cut inside: not an exchange
    if (cut.fixed[sp.pred_edge(v)]) return {};
    edges.push_back(sp.pred_edge(v));
  }
  return edges;
}

struct Surface {
  const mesh::TriMesh* mesh = nullptr;
  const mesh::EdgeTopology* topo = nullptr;
};

// Halfedge h = 3f + k runs F(f,k) -> F(f,(k+1)%3) in face f; it is also corner k of f.
int next_halfedge(int h) { return 3 * (h / 3) + (h % 3 + 1) % 3; }
int prev_halfedge(int h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }

// Per-call arrays of Crossing, cleared after each use from the lists of what was set.
struct Scratch {
  std::vector<char> circle;     // 3F: the boundary circle (1, 2) of the wedge a corner is in
  std::vector<double> distance; // #V
  std::vector<int> pred_edge;   // #V
  std::vector<int> corners, reached;
  // #E, per first edge of a cycle's key path: it found no shorter way around. Walking an
  // annulus's circles costs its boundary, so such a loop is not tried again in the later
  // passes (on models of many holes each pass would walk them all again).
  std::vector<char> no_crossing;
};

// Across the annulus that removing p from the cut leaves (p lay on a cycle): the shortest path
// lighter than limit from a vertex of one boundary circle to one of the other whose inner
// vertices are off the cut, as edges of the surface; empty when there is none or the chart on
// p's sides is no annulus. A vertex of the cut is on a circle through its wedge (the fan of
// its corners between two cut edges) that the path leaves or enters by.
class Crossing {
 public:
  Crossing(const Cut& cut, const Surface& s, Scratch& scratch)
      : cut_(cut), topo_(*s.topo), F_(s.mesh->F), x_(scratch) {
    if (x_.circle.empty()) {
      x_.circle.assign(3 * F_.rows(), 0);
      x_.no_crossing.assign(topo_.num_edges(), 0);
      x_.distance.assign(cut.graph.num_vertices, std::numeric_limits<double>::infinity());
      x_.pred_edge.assign(cut.graph.num_vertices, -1);
    }
  }
  ~Crossing() {
    for (int c : x_.corners) x_.circle[c] = 0;
    for (int v : x_.reached) {
      x_.distance[v] = std::numeric_limits<double>::infinity();
      x_.pred_edge[v] = -1;
    }
    x_.corners.clear();
    x_.reached.clear();
  }

  std::vector<int> path(const KeyPath& p, double limit) {
    // The two sides of p now form one fan at each of its ends; the circle through the fan at
    // its first vertex and the one through the fan at its last differ exactly when the
    // chart is an annulus (else p lay between two charts, now one).
    const int first = wedge_start(leaving(p.edges.front(), p.vertices.front()));
    const int last = wedge_start(leaving(p.edges.back(), p.vertices.back()));
    if (first < 0 || last < 0) return {};
    std::vector<int> wedges[2];  // per circle: the boundary halfedge each wedge starts at
    if (!walk_circle(first, 1, last, wedges[0]) || !walk_circle(last, 2, first, wedges[1])) return {};
    const int from = wedges[0].size() <= wedges[1].size() ? 0 : 1;
    return shortest_crossing(wedges[from], static_cast<char>(2 - from), limit);
  }

 private:
  int edge_of(int h) const { return topo_.FE(h / 3, h % 3); }
  bool cut_at(int h) const { return topo_.twin(h) < 0 || cut_.in_cut(edge_of(h)); }
  int origin(int h) const { return F_(h / 3, h % 3); }

  // The boundary halfedge that starts the wedge of h's origin holding h's face (rotating
  // clockwise from h to the wedge's cut edge), or -1 when the vertex has no cut edge.
  int wedge_start(int h) const {
    for (int g = h, steps = 0; steps <= 3 * F_.rows(); ++steps) {
      if (cut_at(g)) return g;
      g = next_halfedge(topo_.twin(g));
      if (g == h) return -1;
    }
    return -1;
  }

  // Walks the boundary circle from boundary halfedge start (its chart on the left), labelling
  // each wedge's corners; false when it meets `other` (one circle only) or does not close.
  bool walk_circle(int start, char label, int other, std::vector<int>& wedges) {
    int h = start;
    do {
      if (h == other || x_.circle[h] != 0) return false;
      wedges.push_back(label_wedge(h, label));
      int q = next_halfedge(h);
      while (!cut_at(q)) q = next_halfedge(topo_.twin(q));
      h = q;
    } while (h != start);
    return true;
  }

  // Labels the corners of the wedge that starts at boundary halfedge h; returns h.
  int label_wedge(int h, char label) {
    int g = h;
    while (true) {
      x_.circle[g] = label;
      x_.corners.push_back(g);
      const int in = prev_halfedge(g);
      if (cut_at(in)) break;
      g = topo_.twin(in);
    }
    return h;
  }

  // The halfedge of e that leaves x.
  int leaving(int e, int x) const {
    const int f = topo_.EF(e, topo_.EV(e, 0) == x ? 0 : 1);
    for (int k = 0; k < 3; ++k)
      if (topo_.FE(f, k) == e) return 3 * f + k;
    return -1;
  }

  // A Dijkstra of its own, not shortest_paths: a vertex of the cut is left or reached through
  // one of its wedges (the circle of the edge's face), where shortest_paths knows vertices only.
  std::vector<int> shortest_crossing(const std::vector<int>& sources, char target, double limit) {
    struct Entry {
      double d;
      int v;
      bool operator>(const Entry& o) const { return d > o.d || (d == o.d && v > o.v); }
    };
    // Targets are entries with v = -1 - (halfedge into the target's wedge).
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
    // The path extended by halfedge h to distance d: on to a vertex off the cut, or ending at
    // one of the target circle.
    auto offer = [&](int h, double d) {
      const int e = edge_of(h);
      if (!(d < limit)) return;
      const int w = origin(next_halfedge(h));
      if (cut_.degree[w] > 0) {
        if (x_.circle[next_halfedge(h)] == target) heap.push({d, -1 - h});
        return;
      }
      if (!(d < x_.distance[w])) return;
      if (!std::isfinite(x_.distance[w])) x_.reached.push_back(w);
      x_.distance[w] = d;
      x_.pred_edge[w] = e;
      heap.push({d, w});
    };
    for (int h : sources) {
      // The wedge's corners: h and its rotations; the edges leaving inside it.
      for (int g = h;;) {
        if (!cut_at(g)) offer(g, cut_.graph.weights(edge_of(g)));
        const int in = prev_halfedge(g);
        if (cut_at(in)) break;
        g = topo_.twin(in);
      }
    }
    const EdgeGraph& g = cut_.graph;
    while (!heap.empty()) {
      const Entry top = heap.top();
      heap.pop();
      if (top.v < 0) return path_to(-1 - top.v);
      if (top.d > x_.distance[top.v]) continue;
      for (int k = g.offsets(top.v); k < g.offsets(top.v + 1); ++k) {
        const int e = g.edges(k);
        offer(leaving(e, top.v), top.d + g.weights(e));
      }
    }
    return {};
  }

  std::vector<int> path_to(int h) const {
    std::vector<int> edges{edge_of(h)};
    for (int v = origin(h); cut_.degree[v] == 0; v = other_endpoint(cut_.graph, x_.pred_edge[v], v))
      edges.push_back(x_.pred_edge[v]);
    return edges;
  }

  const Cut& cut_;
  const mesh::EdgeTopology& topo_;
  const Eigen::MatrixXi& F_;
  Scratch& x_;
};

// Replaces p by a shorter path joining the two sides its removal leaves, or, when p lies on
// a cycle and the surface is known, by a shorter path across the annulus it leaves.
bool exchange(Cut& cut, const KeyPath& p, double min_gain, std::vector<char>& mark, const Surface& surface,
              Scratch& scratch) {
  for (int e : p.edges) cut.set_seam(e, false);
  const Sides sides = explore_sides(cut, p.vertices.front(), p.vertices.back(), mark);
  std::vector<int> joined;
  if (!sides.cycle) {
    joined = joining_path(cut, sides.front_complete ? sides.front : sides.back, sides.front_complete ? 1 : 2, mark,
                          p.weight * (1 - min_gain));
  } else if (surface.mesh != nullptr && (scratch.no_crossing.empty() || !scratch.no_crossing[p.edges.front()])) {
    joined = Crossing(cut, surface, scratch).path(p, p.weight * (1 - min_gain));
    scratch.no_crossing[p.edges.front()] = joined.empty();
  }
  for (const std::vector<int>* side : {&sides.front, &sides.back})
    for (int v : *side) mark[v] = 0;
  for (int e : joined.empty() ? p.edges : joined) cut.set_seam(e, true);
  for (int e : joined)
    for (int k = 0; k < 2; ++k) cut.component[cut.graph.EV(e, k)] = cut.component[p.vertices.front()];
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
                                 const ShortenPathsOptions& options, const mesh::TriMesh* surface,
                                 const mesh::EdgeTopology* topology) {
  const size_t ne = graph.EV.rows();
  if (is_seam_edge.size() != ne || (!is_fixed_edge.empty() && is_fixed_edge.size() != ne))
    throw mesh::InvalidInput("shorten_paths: " + std::to_string(is_seam_edge.size()) + " seam and " +
                             std::to_string(is_fixed_edge.size()) + " fixed flags for " + std::to_string(ne) + " edges");
  if (!is_kept_vertex.empty() && is_kept_vertex.size() != static_cast<size_t>(graph.num_vertices))
    throw mesh::InvalidInput("shorten_paths: " + std::to_string(is_kept_vertex.size()) + " kept flags for " +
                             std::to_string(graph.num_vertices) + " vertices");
  if ((surface == nullptr) != (topology == nullptr) ||
      (topology != nullptr && (topology->num_edges() != static_cast<int>(ne) ||
                               surface->num_faces() != topology->num_faces())))
    throw mesh::InvalidInput("shorten_paths: the surface and its topology must come together and match the graph");
  Cut cut(graph, is_seam_edge, is_fixed_edge, is_kept_vertex);
  const Surface on{surface, topology};
  Scratch scratch;  // allocated by the first cycle's exchange
  ShortenPathsResult out;
  out.weight_before = seam_weight(graph, cut.seam);
  std::vector<char> mark(graph.num_vertices, 0);
  for (bool changed = true; changed && out.passes < options.max_passes;) {
    changed = false;
    ++out.passes;
    for (const KeyPath& p : key_paths(cut)) {
      if (out.exchanges >= options.max_exchanges) break;
      if (intact(cut, p) && exchange(cut, p, options.min_gain, mark, on, scratch)) {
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
