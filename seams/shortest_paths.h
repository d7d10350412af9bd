#pragma once
// Shortest paths on the vertex-edge graph of a mesh (or any undirected edge list):
// the one Dijkstra shared by node selection fallbacks, Steiner trees and cut loops.
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <vector>

namespace seams {

// Compressed adjacency of an undirected graph given as an edge list.
struct EdgeGraph {
  int num_vertices = 0;
  Eigen::VectorXi offsets;    // #V+1; the neighbours of v are entries offsets(v) .. offsets(v+1)-1
  Eigen::VectorXi neighbors;  // 2E neighbour vertex per entry
  Eigen::VectorXi edges;      // 2E edge id (row of EV) per entry
  Eigen::MatrixXi EV;         // #E x 2 endpoints (copy of the input)
  Eigen::VectorXd weights;    // #E edge weights, finite and >= 0
};

// Builds the adjacency of EV (#E x 2, vertex ids in [0, num_vertices)) with per-edge
// weights (#E). Throws InvalidInput naming the edge for an out-of-range endpoint or a
// negative or non-finite weight.
EdgeGraph edge_graph(int num_vertices, const Eigen::MatrixXi& EV, const Eigen::VectorXd& weights);

struct ShortestPathOptions {
  // Stop as soon as every listed vertex is settled (the paper's early stop, §3.2 step
  // 3.5); empty = settle every reachable vertex.
  std::vector<int> targets;
  // With targets: stop as soon as the first of them is settled (the nearest target).
  bool first_target_only = false;
  // Settle no vertex farther than this from the sources.
  double max_distance = std::numeric_limits<double>::infinity();
  // Optional: stop as soon as a vertex for which this is true is settled (a target given by
  // what it is rather than listed).
  std::function<bool(int v)> stop_at;
};

struct ShortestPaths {
  Eigen::VectorXd distance;  // #V distance to the nearest source, +inf where not reached
  Eigen::VectorXi source;    // #V the nearest source (its Voronoi region), -1 where not reached
  Eigen::VectorXi pred_edge; // #V last edge of the shortest path, -1 at sources / not reached
  std::vector<int> settled;  // vertices in the order they were settled (nondecreasing distance)
  // With targets, only settled vertices hold final values; others may be tentative.
};

// Multi-source Dijkstra with an indexed binary heap, O(E log V). All sources start at
// distance 0; equal distances settle the smaller vertex id first and a vertex keeps the
// first strictly shortest path found, so the result is deterministic. With several
// sources this is the Voronoi partition of Mehlhorn (1988). Throws InvalidInput for a
// source or target out of range.
ShortestPaths shortest_paths(const EdgeGraph& graph, const std::vector<int>& sources,
                             const ShortestPathOptions& options = {});

// The other endpoint of edge e from vertex v.
inline int other_endpoint(const EdgeGraph& graph, int e, int v) {
  return graph.EV(e, 0) == v ? graph.EV(e, 1) : graph.EV(e, 0);
}

}  // namespace seams
