#include "seams/compute_seams.h"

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

}  // namespace

SeamResult compute_seams(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SeamOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  const int nv = mesh.num_vertices(), nf = mesh.num_faces(), ne = topo.num_edges();
  if (topo.num_faces() != nf || topo.num_vertices != nv)
    throw mesh::InvalidInput("compute_seams: topology has " + std::to_string(topo.num_faces()) + " faces and " +
                       std::to_string(topo.num_vertices) + " vertices, mesh " + std::to_string(nf) + " and " +
                       std::to_string(nv));
  if (!std::isfinite(options.boundary_weight) || options.boundary_weight <= 0.0 || options.boundary_weight > 1e-3)
    throw mesh::InvalidInput("compute_seams: boundary_weight must lie in (0, 1e-3], got " +
                       std::to_string(options.boundary_weight));

  SeamResult out;
  out.selection = select_nodes(mesh, topo, options.select);
  out.selected_nodes = out.selection.num_selected;
  out.seconds_select = mesh::seconds_since(t_start);
  const auto t_tree = std::chrono::steady_clock::now();

  // Weights are whole multiples of a quantum relative to the mean edge length, so path sums
  // are exact and equal-length paths tie exactly: the same tree at any scale, position and
  // rotation of the model (rounding would otherwise break the ties of symmetric meshes
  // differently). A quantum of 2^-28 mean edge lengths keeps sums of up to 2^25 edges exact.
  Eigen::VectorXd length(ne), weight(ne);
  const double quantum = std::ldexp(mesh::mean_edge_length(mesh), -28);
  const double epsilon = quantum * std::max(1.0, std::round(options.boundary_weight * mesh::mean_edge_length(mesh) / quantum));
  for (int e = 0; e < ne; ++e) {
    length(e) = (mesh.V.row(topo.EV(e, 0)) - mesh.V.row(topo.EV(e, 1))).norm();
    weight(e) = topo.is_boundary_edge(e) ? epsilon : quantum * std::max(1.0, std::round(length(e) / quantum));
  }
  const EdgeGraph graph = edge_graph(nv, topo.EV, weight);

  int nc = 0;
  const Eigen::VectorXi face_comp = mesh::face_components(topo, &nc);
  const std::vector<mesh::ComponentStats> stats = mesh::component_stats(topo, mesh.F);
  std::vector<int> vertex_comp(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (topo.vertex_corner(v) >= 0) vertex_comp[v] = face_comp(topo.vertex_corner(v) / 3);

  std::vector<bool> is_terminal(nv, false), extra(nv, false);
  for (int v : options.extra_terminals) {
    if (v < 0 || v >= nv) throw mesh::InvalidInput("compute_seams: extra terminal " + std::to_string(v) + " out of range");
    extra[v] = true;
  }
  std::vector<int> terminals, per_comp(nc, 0), first_terminal(nc, -1), first_vertex(nc, -1);
  for (int v = 0; v < nv; ++v) {
    const int c = vertex_comp[v];
    if (c < 0) continue;
    if (first_vertex[c] < 0) first_vertex[c] = v;
    if (!out.selection.selected[v] && !topo.boundary_vertex[v] && !extra[v]) continue;
    is_terminal[v] = true;
    terminals.push_back(v);
    if (per_comp[c]++ == 0) first_terminal[c] = v;
  }

  // Closed genus-0 components need two terminals for a non-empty cut. A double sweep
  // approximates the farthest-apart pair: a = the node farthest in space from the
  // component's first node (cheap, O(V)), b = the node geodesically farthest from a; with
  // one selected node s, b = the node geodesically farthest from s.
  std::vector<bool> needs_pair(nc, false);
  std::vector<int> far_node(nc, -1);
  for (int c = 0; c < nc; ++c)
    needs_pair[c] = stats[c].genus == 0 && stats[c].boundary_loops == 0 && per_comp[c] < 2;
  std::vector<double> far_dist(nc, -1.0);
  for (int v = 0; v < nv; ++v) {
    const int c = vertex_comp[v];
    if (c < 0 || !needs_pair[c] || per_comp[c] > 0) continue;
    const double d = (mesh.V.row(v) - mesh.V.row(first_vertex[c])).squaredNorm();
    if (d > far_dist[c]) {
      far_dist[c] = d;
      far_node[c] = v;
    }
  }
  for (int c = 0; c < nc; ++c)
    if (far_node[c] >= 0) {
      is_terminal[far_node[c]] = true;
      terminals.push_back(far_node[c]);
      out.added_terminals.push_back(far_node[c]);
      first_terminal[c] = far_node[c];
    }
  std::vector<int> second_from;
  for (int c = 0; c < nc; ++c)
    if (needs_pair[c]) second_from.push_back(first_terminal[c]);
  if (!second_from.empty()) {
    const std::vector<int> b = farthest_per_component(shortest_paths(graph, second_from), vertex_comp, nc);
    for (int c = 0; c < nc; ++c)
      if (needs_pair[c] && !is_terminal[b[c]]) {
        is_terminal[b[c]] = true;
        terminals.push_back(b[c]);
        out.added_terminals.push_back(b[c]);
      }
  }

  SteinerTreeOptions tree_options;
  tree_options.reference_algorithm = options.reference_algorithm;
  SteinerTreeResult tree = steiner_tree(graph, terminals, tree_options);
  out.terminals = tree.terminals;
  out.steiner_weight = tree.mst_weight;

  std::vector<bool> in_cut = std::move(tree.in_tree);
  bool any_genus = false;
  for (const auto& s : stats) any_genus = any_genus || s.genus > 0;
  if (any_genus) {
    CutGraphResult cut = cut_graph(mesh.F, topo, graph, in_cut, is_terminal);
    in_cut = std::move(cut.in_cut);
    out.genus_loop_edges = static_cast<int>(cut.loop_edges.size());
    for (int e : cut.loop_edges) out.genus_loop_length += length(e);
    out.loops = cut.leftover_edges;
  }
  out.seconds_tree = mesh::seconds_since(t_tree);

  out.is_seam_edge.assign(ne, false);
  for (int e = 0; e < ne; ++e)
    if (in_cut[e] && !topo.is_boundary_edge(e)) {
      out.is_seam_edge[e] = true;
      out.edges.push_back(e);
      out.total_length += length(e);
    }
  out.seam_edges = static_cast<int>(out.edges.size());
  out.seconds_total = mesh::seconds_since(t_start);
  return out;
}

}  // namespace seams
