#pragma once
// Spanning-tree seams of Sheffer 2002, §3, for any topology: seams through the selected
// high-curvature nodes (select_nodes.h) joining them and every boundary loop with the
// shortest tree the paper's method gives, plus cut loops on handles, so that cutting
// along them (cut_mesh.h) leaves one topological disk per component.
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"
#include "seams/select_nodes.h"

namespace seams {

struct SeamOptions {
  SelectOptions select;               // node selection, §2
  bool reference_algorithm = false;   // literal all-pairs Dijkstra + Kruskal (§3.2-3.3), O(|S| E log V);
                                      // default: Mehlhorn's Voronoi MST, O(E log V), the same tree weight
  std::vector<int> extra_terminals;   // vertices joined to the tree besides S' (the pipeline's
                                      // distortion-driven terminals); ids of mesh vertices
  double boundary_weight = 1e-9;      // epsilon of §3.1 step 2.1: weight of boundary edges, x mean_edge_length
  // #E multipliers of the edges' 3D lengths in the tree's and the cut loops' weights (e.g.
  // visibility::seam_weight_factors, to route seams where nobody looks), each finite and > 0;
  // empty = plain lengths. The added terminals are chosen by plain lengths either way.
  std::vector<double> edge_factor;
};

struct SeamResult {
  std::vector<int> edges;             // seam edge ids (rows of EdgeTopology::EV), ascending; no boundary edges
  std::vector<bool> is_seam_edge;     // #E, true for the edges listed in `edges`
  double total_length = 0.0;          // sum of 3D lengths of `edges` (mesh units)
  int selected_nodes = 0;             // |S'| of §2 (selection.num_selected)
  int seam_edges = 0;                 // edges.size()
  int terminals = 0;                  // |S|: selected + boundary + added nodes
  std::vector<int> added_terminals;   // nodes added on closed genus-0 components with < 2 selected:
                                      // an approximate farthest-apart pair (a = farthest in space from
                                      // the component's first node, b = geodesically farthest from a),
                                      // or with one selected node the node geodesically farthest from it
  double steiner_weight = 0.0;        // MST weight of S over shortest-path distances (boundary edges
                                      // weigh epsilon); the Steiner part of the seams is never longer
  int genus_loop_edges = 0;           // seam edges added by the cut loops of components with genus > 0
  double genus_loop_length = 0.0;     // their total 3D length
  int loops = 0;                      // loop-closing edges: 2 * genus summed over components
  double seconds_select = 0.0;        // wall time of select_nodes
  double seconds_tree = 0.0;          // wall time of the Steiner tree and the cut loops
  double seconds_total = 0.0;         // wall time of the whole call
  Selection selection;                // per-node C0, Cr, selected
};

// Per-edge weights of the seam searches (the tree here, pipeline::bounded_seams' paths): the 3D
// length, times factor[e] when factor is not empty (#E), as a whole multiple of 2^-28 mean edge
// lengths, at least one such quantum. Throws InvalidInput for a factor of the wrong size or
// one not finite and > 0.
Eigen::VectorXd quantized_edge_weights(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo,
                                       const std::vector<double>& factor = {});

// Terminals S = S' + all boundary nodes (+ added_terminals); the seams are the tree of
// steiner_tree.h over the edge graph weighted by 3D length (x edge_factor; boundary edges epsilon),
// merged on components of genus > 0 with the cut loops of cut_graph.h, minus the
// boundary edges. Components are independent. Several boundary loops of one component
// are joined by the tree, so one boundary remains after cutting.
// Preconditions: mesh manifold and consistently oriented (mesh::repair),
// topo = build_edge_topology(mesh.F, mesh.num_vertices()).
// Throws InvalidInput when topo does not match mesh or an option is out of range.
SeamResult compute_seams(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SeamOptions& options = {});

}  // namespace seams
