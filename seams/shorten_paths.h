#pragma once
// Shorter seams of the same shape: the key-path exchange of Steiner-tree local search.
// A cut grown branch by branch, or a tree over shortest-path distances (steiner_tree.h),
// routes its inner paths through junctions that a shorter tree would not have: a branch
// added towards the cut of its time keeps that route after the branches beside it were
// pruned. Here each key path (a path of seam edges whose inner vertices have degree 2 in
// the cut graph, seams + fixed edges) whose removal splits the cut graph in two is
// replaced by the shortest path joining the two sides, when that one is shorter.
//
// Each exchange removes a path and adds one that meets the cut graph at its two ends only,
// so the cut graph keeps its number of components and of independent cycles: a cut into
// disks stays a cut into disks, with the same leaves (the cut's ends) and cycles.
//
// Given the surface, a key path on a cycle (its removal leaves the cut graph connected, as
// the loops that open a handle) is exchanged too: removed, it leaves its chart an annulus,
// and it is replaced by the shortest path across that annulus, from one of its boundary
// circles to the other, which makes the chart a disk again.
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"
#include "seams/shortest_paths.h"

namespace seams {

struct ShortenPathsOptions {
  int max_passes = 8;        // passes over all key paths; each pass sees the previous one's exchanges
  // A replacement must be shorter by this fraction of the old path's weight: equal routes
  // do not move on round-off.
  double min_gain = 1e-6;
  int max_exchanges = 1 << 30;  // stop after this many exchanges
};

struct ShortenPathsResult {
  std::vector<bool> is_seam_edge;  // #E
  double weight_before = 0.0;      // sum of the seam edges' weights
  double weight_after = 0.0;
  int exchanges = 0;
  int passes = 0;
  std::vector<int> last_removed;   // the edges of the last key path exchanged away
};

// The sum of graph's weights over the edges is_seam_edge (#E) lists.
double seam_weight(const EdgeGraph& graph, const std::vector<bool>& is_seam_edge);

// is_seam_edge: #E of graph, the cut's edges. is_fixed_edge: #E (or empty), edges that belong
// to the cut graph but never move and are never crossed (a mesh's boundary, seams that must
// stay); a fixed seam edge stays a seam edge.
// is_kept_vertex: #V (or empty), vertices that stay on the cut where they are on it (they end
// key paths, like junctions): the points of high curvature a seam must pass through.
// surface, topology: optional (both or neither), the mesh whose edges graph's are (graph =
// edge_graph over topology.EV): key paths on cycles are exchanged too.
// Throws InvalidInput when a vector's size does not match the graph's edges.
ShortenPathsResult shorten_paths(const EdgeGraph& graph, const std::vector<bool>& is_seam_edge,
                                 const std::vector<bool>& is_fixed_edge = {},
                                 const std::vector<bool>& is_kept_vertex = {},
                                 const ShortenPathsOptions& options = {},
                                 const mesh::TriMesh* surface = nullptr, const mesh::EdgeTopology* topology = nullptr);

}  // namespace seams
