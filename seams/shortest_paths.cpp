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

ShortestPaths shortest_paths(const EdgeGraph& graph, const std::vector<int>& sources,
                             const ShortestPathOptions& options) {
  const int n = graph.num_vertices;
  const auto check = [n](int v, const char* what) {
    if (v < 0 || v >= n)
      throw mesh::InvalidInput(std::string("shortest_paths: ") + what + " " + std::to_string(v) + " outside [0, " +
                         std::to_string(n) + ")");
  };
  ShortestPaths sp;
  sp.distance = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  sp.source = Eigen::VectorXi::Constant(n, -1);
  sp.pred_edge = Eigen::VectorXi::Constant(n, -1);
  double* dist = sp.distance.data();

  // Targets still to settle; a vertex listed twice counts once.
  std::vector<char> is_target;
  int targets_left = 0;
  if (!options.targets.empty()) {
    is_target.assign(n, 0);
    for (int t : options.targets) {
      check(t, "target");
      if (!is_target[t]) ++targets_left;
      is_target[t] = 1;
    }
  }

  // Indexed binary heap with decrease-key: at most one entry per vertex (a lazy heap
  // holds one per relaxation, about 3x more memory traffic on meshes). slot[v] is v's
  // heap position, -1 before it is reached, -2 once settled. Ties on distance go to
  // the smaller vertex id, so the order does not depend on the heap's history.
  std::vector<int> heap, slot(n, -1);
  const auto less = [dist](int a, int b) { return dist[a] < dist[b] || (dist[a] == dist[b] && a < b); };
  const auto sift_up = [&](int i) {
    const int v = heap[i];
    while (i > 0) {
      const int parent = (i - 1) / 2;
      if (!less(v, heap[parent])) break;
      heap[i] = heap[parent];
      slot[heap[i]] = i;
      i = parent;
    }
    heap[i] = v;
    slot[v] = i;
  };
  const auto sift_down = [&](int i) {
    const int v = heap[i], size = static_cast<int>(heap.size());
    while (true) {
      int child = 2 * i + 1;
      if (child >= size) break;
      if (child + 1 < size && less(heap[child + 1], heap[child])) ++child;
      if (!less(heap[child], v)) break;
      heap[i] = heap[child];
      slot[heap[i]] = i;
      i = child;
    }
    heap[i] = v;
    slot[v] = i;
  };
  for (int s : sources) {
    check(s, "source");
    if (sp.source(s) >= 0) continue;
    dist[s] = 0.0;
    sp.source(s) = s;
    heap.push_back(s);
    sift_up(static_cast<int>(heap.size()) - 1);
  }
  sp.settled.reserve(options.targets.empty() ? n : 64);
  const int* offsets = graph.offsets.data();
  const int* neighbors = graph.neighbors.data();
  const int* edges = graph.edges.data();
  const double* weights = graph.weights.data();
  while (!heap.empty()) {
    const int v = heap.front();
    slot[v] = -2;
    heap.front() = heap.back();
    heap.pop_back();
    if (!heap.empty()) sift_down(0);
    sp.settled.push_back(v);
    if (targets_left > 0 && is_target[v] && --targets_left == 0) break;
    const double d = dist[v];
    for (int i = offsets[v]; i < offsets[v + 1]; ++i) {
      const int u = neighbors[i];
      if (slot[u] == -2) continue;
      const double du = d + weights[edges[i]];
      if (du < dist[u]) {
        dist[u] = du;
        sp.source(u) = sp.source(v);
        sp.pred_edge(u) = edges[i];
        if (slot[u] < 0) {
          heap.push_back(u);
          sift_up(static_cast<int>(heap.size()) - 1);
        } else {
          sift_up(slot[u]);
        }
      }
    }
  }
  return sp;
}

}  // namespace seams
