#include "seams/shortest_paths.h"

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "seams/mesh/errors.h"

namespace seams {

EdgeGraph edge_graph(int num_vertices, const Eigen::MatrixXi& EV, const Eigen::VectorXd& weights) {
  if (num_vertices < 0) throw mesh::InvalidInput("edge_graph: negative vertex count");
  if (EV.rows() > 0 && EV.cols() != 2) throw mesh::InvalidInput("edge_graph: EV must be #E x 2");
  if (weights.size() != EV.rows())
    throw mesh::InvalidInput("edge_graph: " + std::to_string(weights.size()) + " weights for " +
                       std::to_string(EV.rows()) + " edges");
  EdgeGraph g;
  g.num_vertices = num_vertices;
  g.EV = EV;
  g.weights = weights;
  const int ne = static_cast<int>(EV.rows());
  g.offsets = Eigen::VectorXi::Zero(num_vertices + 1);
  for (int e = 0; e < ne; ++e) {
    for (int k = 0; k < 2; ++k)
      if (EV(e, k) < 0 || EV(e, k) >= num_vertices)
        throw mesh::InvalidInput("edge_graph: edge " + std::to_string(e) + " has endpoint " +
                           std::to_string(EV(e, k)) + " outside [0, " + std::to_string(num_vertices) + ")");
    if (!std::isfinite(weights(e)) || weights(e) < 0)
      throw mesh::InvalidInput("edge_graph: edge " + std::to_string(e) + " has weight " + std::to_string(weights(e)));
    ++g.offsets(EV(e, 0) + 1);
    ++g.offsets(EV(e, 1) + 1);
  }
  for (int v = 0; v < num_vertices; ++v) g.offsets(v + 1) += g.offsets(v);
  g.neighbors.resize(2 * ne);
  g.edges.resize(2 * ne);
  Eigen::VectorXi fill = g.offsets.head(num_vertices);
  for (int e = 0; e < ne; ++e) {
    const int a = EV(e, 0), b = EV(e, 1);
    g.neighbors(fill(a)) = b;
    g.edges(fill(a)++) = e;
    g.neighbors(fill(b)) = a;
    g.edges(fill(b)++) = e;
  }
  return g;
}

namespace {

void check_vertex(int n, int v, const char* what) {
  if (v < 0 || v >= n)
    throw mesh::InvalidInput(std::string("shortest_paths: ") + what + " " + std::to_string(v) + " outside [0, " +
                       std::to_string(n) + ")");
}

// Targets still to settle; a vertex listed twice counts once.
int mark_targets(const std::vector<int>& targets, int n, std::vector<char>& is_target) {
  int targets_left = 0;
  if (!targets.empty()) {
    is_target.assign(n, 0);
    for (int t : targets) {
      check_vertex(n, t, "target");
      if (!is_target[t]) ++targets_left;
      is_target[t] = 1;
    }
  }
  return targets_left;
}

// Indexed binary heap with decrease-key: at most one entry per vertex (a lazy heap
// holds one per relaxation, about 3x more memory traffic on meshes). slot[v] is v's
// heap position, -1 before it is reached, -2 once settled. Ties on distance go to
// the smaller vertex id, so the order does not depend on the heap's history.
class VertexHeap {
 public:
  VertexHeap(int n, const double* dist) : slot_(n, -1), dist_(dist) {}

  bool empty() const { return heap_.empty(); }
  bool settled(int v) const { return slot_[v] == -2; }
  void push(int v) {
    heap_.push_back(v);
    sift_up(static_cast<int>(heap_.size()) - 1);
  }
  // v's distance went down: v enters the heap or moves up in it.
  void decreased(int v) {
    if (slot_[v] < 0) push(v);
    else sift_up(slot_[v]);
  }
  // Removes the closest vertex and marks it settled.
  int pop() {
    const int v = heap_.front();
    slot_[v] = -2;
    heap_.front() = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) sift_down(0);
    return v;
  }

 private:
  bool less(int a, int b) const { return dist_[a] < dist_[b] || (dist_[a] == dist_[b] && a < b); }
  void sift_up(int i) {
    const int v = heap_[i];
    while (i > 0) {
      const int parent = (i - 1) / 2;
      if (!less(v, heap_[parent])) break;
      heap_[i] = heap_[parent];
      slot_[heap_[i]] = i;
      i = parent;
    }
    heap_[i] = v;
    slot_[v] = i;
  }
  void sift_down(int i) {
    const int v = heap_[i], size = static_cast<int>(heap_.size());
    while (true) {
      int child = 2 * i + 1;
      if (child >= size) break;
      if (child + 1 < size && less(heap_[child + 1], heap_[child])) ++child;
      if (!less(heap_[child], v)) break;
      heap_[i] = heap_[child];
      slot_[heap_[i]] = i;
      i = child;
    }
    heap_[i] = v;
    slot_[v] = i;
  }

  std::vector<int> heap_, slot_;
  const double* dist_;
};

void seed_sources(const std::vector<int>& sources, int n, ShortestPaths& sp, VertexHeap& heap) {
  for (int s : sources) {
    check_vertex(n, s, "source");
    if (sp.source(s) >= 0) continue;
    sp.distance(s) = 0.0;
    sp.source(s) = s;
    heap.push(s);
  }
}

// Relaxes the edges of the settled vertex v.
void relax_edges(const EdgeGraph& graph, int v, ShortestPaths& sp, VertexHeap& heap) {
  double* dist = sp.distance.data();
  const int* offsets = graph.offsets.data();
  const int* neighbors = graph.neighbors.data();
  const int* edges = graph.edges.data();
  const double* weights = graph.weights.data();
  const double d = dist[v];
  for (int i = offsets[v]; i < offsets[v + 1]; ++i) {
    const int u = neighbors[i];
    if (heap.settled(u)) continue;
    const double du = d + weights[edges[i]];
    if (du < dist[u]) {
      dist[u] = du;
      sp.source(u) = sp.source(v);
      sp.pred_edge(u) = edges[i];
      heap.decreased(u);
    }
  }
}

}  // namespace

ShortestPaths shortest_paths(const EdgeGraph& graph, const std::vector<int>& sources,
                             const ShortestPathOptions& options) {
  const int n = graph.num_vertices;
  ShortestPaths sp;
  sp.distance = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  sp.source = Eigen::VectorXi::Constant(n, -1);
  sp.pred_edge = Eigen::VectorXi::Constant(n, -1);

  std::vector<char> is_target;
  int targets_left = mark_targets(options.targets, n, is_target);
  VertexHeap heap(n, sp.distance.data());
  seed_sources(sources, n, sp, heap);
  sp.settled.reserve(options.targets.empty() && !options.stop_at ? n : 64);
  while (!heap.empty()) {
    const int v = heap.pop();
    if (sp.distance(v) > options.max_distance) break;
    sp.settled.push_back(v);
    if (targets_left > 0 && is_target[v] && (options.first_target_only || --targets_left == 0)) break;
    if (options.stop_at && options.stop_at(v)) break;
    relax_edges(graph, v, sp, heap);
  }
  return sp;
}

}  // namespace seams
