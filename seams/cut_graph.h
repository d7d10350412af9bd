#pragma once
// Cut loops for genus g > 0 (the paper's future work, §5): a cut graph that contains a
// given tree and the mesh boundary and whose complement is one disk per component.
// Tree-cotree (Eppstein 2003; Erickson & Whittlesey 2005 greedy loops):
//  1. T = the given tree extended to a spanning tree by a shortest-path forest grown
//     from the tree's nodes (multi-source Dijkstra on graph's weights);
//  2. a maximum spanning tree C of the dual graph over the interior edges not in T,
//     each weighted by the length of the loop it closes, d(a) + w(e) + d(b);
//  3. the 2g edges in neither T nor C close the loops; cut = T + loops + boundary,
//     with leaves that are not kept vertices pruned repeatedly.
// On a component with genus g and b boundary loops the cut has cycle rank 2g + b and
// its complement is the union of the faces glued along C: one disk.
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"
#include "seams/shortest_paths.h"

namespace seams {

struct CutGraphResult {
  std::vector<bool> in_cut;     // #E: edges of the cut graph, boundary edges included
  std::vector<int> loop_edges;  // edges of in_cut neither in the input tree nor on the boundary, ascending
  int leftover_edges = 0;       // edges closing a loop: 2g summed over the components
  double loop_length = 0.0;     // sum of graph weights over loop_edges
  int components_cut = 0;       // components with genus > 0 (the only ones that get loops)
};

// graph: edge_graph over topo.EV (same edge ids) with the weights to measure loops by;
// tree_edge (#E): per component an empty set or one tree (connected, acyclic), e.g. a
// Steiner tree; keep_vertex (#V): vertices pruning must keep (terminals). A component
// of genus > 0 without tree edges is rooted at its first kept vertex, else its first
// vertex. Components of genus 0 get tree + boundary unchanged.
// Throws InvalidInput when sizes disagree or tree_edge is not a forest of one tree per
// component on a component of genus > 0.
CutGraphResult cut_graph(const Eigen::MatrixXi& F, const mesh::EdgeTopology& topo, const EdgeGraph& graph,
                         const std::vector<bool>& tree_edge, const std::vector<bool>& keep_vertex);

}  // namespace seams
