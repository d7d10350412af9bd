#include "seams/compute_seams.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "seams/cut_graph.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/stopwatch.h"
#include "seams/shortest_paths.h"
#include "seams/steiner_tree.h"

namespace seams {
namespace {

// Per component, the reached vertex farthest from the sweep's source (lowest id on ties).
std::vector<int> farthest_per_component(const ShortestPaths& sp, const std::vector<int>& vertex_comp, int nc) {
  std::vector<int> best(nc, -1);
  for (int v = 0; v < static_cast<int>(vertex_comp.size()); ++v) {
    const int c = vertex_comp[v];
    if (c < 0 || sp.source(v) < 0) continue;
    if (best[c] < 0 || sp.distance(v) > sp.distance(best[c])) best[c] = v;
  }
  return best;
}

void check_input(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SeamOptions& options) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  if (topo.num_faces() != nf || topo.num_vertices != nv)
    throw mesh::InvalidInput("compute_seams: topology has " + std::to_string(topo.num_faces()) + " faces and " +
                       std::to_string(topo.num_vertices) + " vertices, mesh " + std::to_string(nf) + " and " +
                       std::to_string(nv));
  if (!std::isfinite(options.boundary_weight) || options.boundary_weight <= 0.0 || options.boundary_weight > 1e-3)
    throw mesh::InvalidInput("compute_seams: boundary_weight must lie in (0, 1e-3], got " +
                       std::to_string(options.boundary_weight));
}

struct EdgeWeights {
  Eigen::VectorXd length;  // #E, 3D lengths
  Eigen::VectorXd weight;  // #E, quantized lengths (x factor), boundary edges epsilon
};

double edge_length(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, int e) {
  return (mesh.V.row(topo.EV(e, 0)) - mesh.V.row(topo.EV(e, 1))).norm();
}

EdgeWeights edge_weights(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, double boundary_weight,
                         const std::vector<double>& factor) {
  const int ne = topo.num_edges();
  EdgeWeights w{Eigen::VectorXd(ne), quantized_edge_weights(mesh, topo, factor)};
  const double quantum = std::ldexp(mesh::mean_edge_length(mesh), -28);
  const double epsilon = quantum * std::max(1.0, std::round(boundary_weight * mesh::mean_edge_length(mesh) / quantum));
  for (int e = 0; e < ne; ++e) {
    w.length(e) = edge_length(mesh, topo, e);
    if (topo.is_boundary_edge(e)) w.weight(e) = epsilon;
  }
  return w;
}

struct Components {
  int count = 0;
  std::vector<mesh::ComponentStats> stats;
  std::vector<int> of_vertex;  // #V, -1 for vertices no face uses
};

Components components(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo) {
  Components comps;
  const Eigen::VectorXi face_comp = mesh::face_components(topo, &comps.count);
  comps.stats = mesh::component_stats(topo, mesh.F);
  comps.of_vertex.assign(mesh.num_vertices(), -1);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (topo.vertex_corner(v) >= 0) comps.of_vertex[v] = face_comp(topo.vertex_corner(v) / 3);
  return comps;
}

struct Terminals {
  std::vector<bool> is_terminal;  // #V
  std::vector<int> list;          // in the order the tree is given them
  std::vector<int> per_comp, first_terminal, first_vertex;
  std::vector<int> added;         // SeamResult::added_terminals

  void add(int v) {
    is_terminal[v] = true;
    list.push_back(v);
  }
};

// S = S' + the boundary nodes + the extra terminals, in vertex order.
Terminals selected_terminals(const mesh::EdgeTopology& topo, const Components& comps, const Selection& selection,
                             const std::vector<int>& extra_terminals) {
  const int nv = topo.num_vertices, nc = comps.count;
  Terminals t{std::vector<bool>(nv, false), {}, std::vector<int>(nc, 0), std::vector<int>(nc, -1),
              std::vector<int>(nc, -1), {}};
  std::vector<bool> extra(nv, false);
  for (int v : extra_terminals) {
    if (v < 0 || v >= nv) throw mesh::InvalidInput("compute_seams: extra terminal " + std::to_string(v) + " out of range");
    extra[v] = true;
  }
  for (int v = 0; v < nv; ++v) {
    const int c = comps.of_vertex[v];
    if (c < 0) continue;
    if (t.first_vertex[c] < 0) t.first_vertex[c] = v;
    if (!selection.selected[v] && !topo.boundary_vertex[v] && !extra[v]) continue;
    t.add(v);
    if (t.per_comp[c]++ == 0) t.first_terminal[c] = v;
  }
  return t;
}

// Closed genus-0 components need two terminals for a non-empty cut. A double sweep
// approximates the farthest-apart pair: a = the node farthest in space from the
// component's first node (cheap, O(V)), b = the node geodesically farthest from a; with
// one selected node s, b = the node geodesically farthest from s.
void add_pair_terminals(const mesh::TriMesh& mesh, const Components& comps, const EdgeGraph& graph, Terminals& t) {
  const int nc = comps.count;
  std::vector<bool> needs_pair(nc, false);
  std::vector<int> far_node(nc, -1);
  for (int c = 0; c < nc; ++c)
    needs_pair[c] = comps.stats[c].genus == 0 && comps.stats[c].boundary_loops == 0 && t.per_comp[c] < 2;
  std::vector<double> far_dist(nc, -1.0);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const int c = comps.of_vertex[v];
    if (c < 0 || !needs_pair[c] || t.per_comp[c] > 0) continue;
    const double d = (mesh.V.row(v) - mesh.V.row(t.first_vertex[c])).squaredNorm();
    if (d > far_dist[c]) {
      far_dist[c] = d;
      far_node[c] = v;
    }
  }
  for (int c = 0; c < nc; ++c)
    if (far_node[c] >= 0) {
      t.add(far_node[c]);
      t.added.push_back(far_node[c]);
      t.first_terminal[c] = far_node[c];
    }
  std::vector<int> second_from;
  for (int c = 0; c < nc; ++c)
    if (needs_pair[c]) second_from.push_back(t.first_terminal[c]);
  if (second_from.empty()) return;
  const std::vector<int> b = farthest_per_component(shortest_paths(graph, second_from), comps.of_vertex, nc);
  for (int c = 0; c < nc; ++c)
    if (needs_pair[c] && !t.is_terminal[b[c]]) {
      t.add(b[c]);
      t.added.push_back(b[c]);
    }
}

// The Steiner tree over the terminals, merged with the cut loops where a component has
// genus > 0: the edges to cut (boundary edges included), #E.
std::vector<bool> cut_edges(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const EdgeGraph& graph,
                            const Components& comps, const Terminals& terminals, const Eigen::VectorXd& length,
                            bool reference_algorithm, SeamResult& out) {
  SteinerTreeOptions tree_options;
  tree_options.reference_algorithm = reference_algorithm;
  SteinerTreeResult tree = steiner_tree(graph, terminals.list, tree_options);
  out.terminals = tree.terminals;
  out.steiner_weight = tree.mst_weight;
  std::vector<bool> in_cut = std::move(tree.in_tree);
  bool any_genus = false;
  for (const auto& s : comps.stats) any_genus = any_genus || s.genus > 0;
  if (!any_genus) return in_cut;
  CutGraphResult cut = cut_graph(mesh.F, topo, graph, in_cut, terminals.is_terminal);
  out.genus_loop_edges = static_cast<int>(cut.loop_edges.size());
  for (int e : cut.loop_edges) out.genus_loop_length += length(e);
  out.loops = cut.leftover_edges;
  return std::move(cut.in_cut);
}

// The cut's interior edges are the seams.
void record_seams(const mesh::EdgeTopology& topo, const std::vector<bool>& in_cut, const Eigen::VectorXd& length,
                  SeamResult& out) {
  out.is_seam_edge.assign(topo.num_edges(), false);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (in_cut[e] && !topo.is_boundary_edge(e)) {
      out.is_seam_edge[e] = true;
      out.edges.push_back(e);
      out.total_length += length(e);
    }
  out.seam_edges = static_cast<int>(out.edges.size());
}

}  // namespace

// Weights are whole multiples of a quantum relative to the mean edge length, so path sums
// are exact and equal-length paths tie exactly: the same tree at any scale, position and
// rotation of the model (rounding would otherwise break the ties of symmetric meshes
// differently). A quantum of 2^-28 mean edge lengths keeps sums of up to 2^25 edges exact.
Eigen::VectorXd quantized_edge_weights(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo,
                                       const std::vector<double>& factor) {
  const int ne = topo.num_edges();
  if (!factor.empty() && static_cast<int>(factor.size()) != ne)
    throw mesh::InvalidInput("seam weights: " + std::to_string(factor.size()) + " edge factors for " +
                             std::to_string(ne) + " edges");
  const double quantum = std::ldexp(mesh::mean_edge_length(mesh), -28);
  Eigen::VectorXd w(ne);
  for (int e = 0; e < ne; ++e) {
    double length = edge_length(mesh, topo, e);
    if (!factor.empty()) {
      if (!(std::isfinite(factor[e]) && factor[e] > 0.0))
        throw mesh::InvalidInput("seam weights: edge " + std::to_string(e) + " has factor " + std::to_string(factor[e]) +
                                 ", expected finite and > 0");
      length *= factor[e];
    }
    w(e) = quantum * std::max(1.0, std::round(length / quantum));
  }
  return w;
}

SeamResult compute_seams(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SeamOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  check_input(mesh, topo, options);
  SeamResult out;
  out.selection = select_nodes(mesh, topo, options.select);
  out.selected_nodes = out.selection.num_selected;
  out.seconds_select = mesh::seconds_since(t_start);
  const auto t_tree = std::chrono::steady_clock::now();

  const EdgeWeights weights = edge_weights(mesh, topo, options.boundary_weight, options.edge_factor);
  const EdgeGraph graph = edge_graph(mesh.num_vertices(), topo.EV, weights.weight);
  const Components comps = components(mesh, topo);
  Terminals terminals = selected_terminals(topo, comps, out.selection, options.extra_terminals);
  if (options.edge_factor.empty()) {
    add_pair_terminals(mesh, comps, graph, terminals);
  } else {  // terminals by plain lengths, as without factors
    const EdgeWeights plain = edge_weights(mesh, topo, options.boundary_weight, {});
    add_pair_terminals(mesh, comps, edge_graph(mesh.num_vertices(), topo.EV, plain.weight), terminals);
  }
  out.added_terminals = terminals.added;
  const std::vector<bool> in_cut =
      cut_edges(mesh, topo, graph, comps, terminals, weights.length, options.reference_algorithm, out);
  out.seconds_tree = mesh::seconds_since(t_tree);

  record_seams(topo, in_cut, weights.length, out);
  out.seconds_total = mesh::seconds_since(t_start);
  return out;
}

}  // namespace seams
