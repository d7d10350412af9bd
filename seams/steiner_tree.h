#pragma once
// Minimal spanning tree of terminal nodes over shortest-path distances (Sheffer 2002,
// §3.1-3.3), i.e. the 2-approximate Steiner tree of Kou-Markowsky-Berman, in two
// implementations with the same tree weight:
//  - reference: the paper literally, a Dijkstra from each terminal to the later ones
//    with early stop (§3.2), then Kruskal over all |S|^2/2 paths (§3.3): O(|S| E log V).
//  - fast (default): Mehlhorn (1988), one multi-source Dijkstra (Voronoi regions of the
//    terminals) and Kruskal over the region-crossing edges: O(E log V). Its MST over the
//    crossing edges has the same weight as the MST of the complete distance graph.
// Either way the union of the chosen paths is made a tree (Kruskal over the union, so
// shared edges and cycles go) and non-terminal leaves are pruned.
#include <Eigen/Core>
#include <vector>

#include "seams/shortest_paths.h"

namespace seams {

struct SteinerTreeOptions {
  bool reference_algorithm = false;  // literal all-pairs Dijkstra + Kruskal (small inputs only)
};

struct SteinerTreeResult {
  std::vector<int> edges;       // edge ids (rows of graph.EV) of the final forest, ascending
  std::vector<bool> in_tree;    // #E, true for the edges listed in `edges`
  double mst_weight = 0.0;      // weight of the MST of the terminals over shortest-path distances
                                // (sum of the chosen paths' weights), summed over components
  double tree_weight = 0.0;     // sum of weights of `edges`; <= mst_weight
  int terminals = 0;            // distinct terminals
  int paths = 0;                // MST arcs chosen: terminals - (components holding terminals)
};

// Terminals are vertex ids of graph (duplicates ignored). Terminals in different
// connected components give one tree per component (a forest). Throws InvalidInput for
// a terminal out of range.
SteinerTreeResult steiner_tree(const EdgeGraph& graph, const std::vector<int>& terminals,
                               const SteinerTreeOptions& options = {});

}  // namespace seams
