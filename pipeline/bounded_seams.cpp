#include "pipeline/bounded_seams.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "seams/compute_seams.h"
#include "seams/shortest_paths.h"
#include "seams/shorten_paths.h"

namespace pipeline {
namespace {

// Scores compare as equal within this relative tolerance, and ties go to the lower vertex
// or edge id: the choices must not flip on round-off (a model scaled by 1e4 rounds its
// cotangents differently).
constexpr double kTieTolerance = 1e-9;

bool better(double a, int ia, double b, int ib) {
  if (std::abs(a - b) > kTieTolerance * std::max(std::abs(a), std::abs(b))) return a > b;
  return ia < ib;
}

bool within(double energy, double target) { return energy <= target * (1 + kTieTolerance); }

// Edge lengths (x the options' factors) as compute_seams weighs them, so equal paths tie
// exactly at any scale.
seams::EdgeGraph length_graph(const PreparedSurface& prepared, const std::vector<double>& edge_factor) {
  return seams::edge_graph(prepared.surface.num_vertices(), prepared.topology.EV,
                           seams::quantized_edge_weights(prepared.surface, prepared.topology, edge_factor));
}

struct Branch {
  std::vector<int> edges;
  double length = 0.0;
  double absorbed = 0.0;  // curvature its vertices (junction excluded) concentrate
  int junction = -1;      // the vertex it ends at: a junction or a boundary vertex
};

// Leaf branches of the seam graph: from a seam vertex of degree 1 off the boundary along
// vertices of degree 2 to the first junction or boundary vertex. A path that ends in
// another leaf is a component's whole cut and is not listed.
std::vector<Branch> leaf_branches(const PreparedSurface& prepared, const seams::EdgeGraph& graph,
                                  const std::vector<bool>& seam, const abf::DistortionPrediction& p) {
  const auto& topo = prepared.topology;
  const int nv = prepared.surface.num_vertices();
  std::vector<int> degree(nv, 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (seam[e]) ++degree[topo.EV(e, 0)], ++degree[topo.EV(e, 1)];
  std::vector<Branch> out;
  for (int leaf = 0; leaf < nv; ++leaf) {
    if (degree[leaf] != 1 || topo.boundary_vertex[leaf]) continue;
    Branch b;
    int v = leaf, came = -1;
    bool ends_in_leaf = false;
    while (true) {
      int next_edge = -1;
      for (int k = graph.offsets(v); k < graph.offsets(v + 1); ++k)
        if (seam[graph.edges(k)] && graph.edges(k) != came) next_edge = graph.edges(k);
      b.edges.push_back(next_edge);
      b.length += graph.weights(next_edge);
      b.absorbed += p.absorbed(v);
      came = next_edge;
      v = seams::other_endpoint(graph, next_edge, v);
      if (topo.boundary_vertex[v] || degree[v] != 2) {
        ends_in_leaf = degree[v] == 1 && !topo.boundary_vertex[v];
        b.junction = v;
        break;
      }
    }
    if (!ends_in_leaf) out.push_back(std::move(b));
  }
  return out;
}

// Per-vertex excess a cut through it can remove: a seam holds u = 0, so what its
// neighbourhood loses is the energy of its log scale, 2 (e^2u + e^-2u) - 4, shared among
// each face's corners by area. Not the face's whole predicted excess: that also holds its
// chart's scale mismatch (E_f > 4 at u = 0 when the chart is scaled), which no branch
// removes, and which made the small basins of |u| right beside the cut (tiny path, tiny
// u) outrank the peaks of the regions that need a branch.
Eigen::VectorXd vertex_excess(const PreparedSurface& prepared, const abf::DistortionPrediction& p) {
  const auto& F = prepared.surface.F;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(prepared.surface.num_vertices());
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const double u = std::clamp(p.u(F(f, k)), -abf::kMaxLogScale, abf::kMaxLogScale);
      x(F(f, k)) += p.face_area(f) * (4 * std::cosh(2 * u) - 4.0) / 3;
    }
  return x;
}

struct Candidate {
  int peak = -1;
  double score = 0.0;
};

// Shortest paths from the fixed vertices (the cut and the boundary) over the graph.
seams::ShortestPaths paths_from_cut(const seams::EdgeGraph& graph, const std::vector<bool>& fixed) {
  std::vector<int> sources;
  for (int v = 0; v < static_cast<int>(fixed.size()); ++v)
    if (fixed[v]) sources.push_back(v);
  return seams::shortest_paths(graph, sources);
}

// Peaks of |u| ranked by the predicted excess their basin (the vertices whose steepest
// ascent of |u| ends there) holds per unit of length of their shortest path to the cut
// (paths: paths_from_cut of fixed), best first.
std::vector<Candidate> ranked_candidates(const PreparedSurface& prepared, const seams::EdgeGraph& graph, const std::vector<bool>& fixed,
                         const abf::DistortionPrediction& p, const seams::ShortestPaths& paths) {
  const int nv = prepared.surface.num_vertices();
  auto higher = [&](int a, int b) {  // a strictly above b in (|u|, -id) order
    const double ua = std::abs(p.u(a)), ub = std::abs(p.u(b));
    return ua != ub ? ua > ub : a < b;
  };
  std::vector<int> order;
  for (int v = 0; v < nv; ++v)
    if (!fixed[v]) order.push_back(v);
  std::sort(order.begin(), order.end(), higher);
  const Eigen::VectorXd excess = vertex_excess(prepared, p);
  std::vector<int> basin(nv, -1);
  std::vector<double> held(nv, 0.0);
  for (int v : order) {
    int up = v;
    for (int k = graph.offsets(v); k < graph.offsets(v + 1); ++k) {
      const int w = graph.neighbors(k);
      if (!fixed[w] && higher(w, up)) up = w;
    }
    basin[v] = up == v ? v : basin[up];
    held[basin[v]] += excess(v);
  }
  std::vector<Candidate> out;
  for (int v : order) {
    if (basin[v] != v || !std::isfinite(paths.distance(v)) || paths.distance(v) <= 0) continue;
    const double score = held[v] / paths.distance(v);
    if (score > 0) out.push_back({v, score});
  }
  std::sort(out.begin(), out.end(),
            [](const Candidate& a, const Candidate& b) { return better(a.score, a.peak, b.score, b.peak); });
  return out;
}

// The predictor solves of one search: at most options.max_predictions, and at most
// prediction_budget / faces (at least min_predictions).
int prediction_cap(const PreparedSurface& prepared, const BoundedSeamsOptions& options) {
  return std::max(1, std::min(options.max_predictions,
                              std::max(options.min_predictions,
                                       static_cast<int>(options.prediction_budget /
                                                        std::max(1, prepared.surface.num_faces())))));
}

// One search's state: the seams so far, their prediction and the solves spent.
struct Search {
  const PreparedSurface& prepared;
  const seams::EdgeGraph graph;
  abf::DistortionPredictor& predictor;
  const BoundedSeamsOptions& options;
  const int max_predictions;
  BoundedSeamsResult out;
  abf::DistortionPrediction current;

  abf::DistortionPrediction predict(const std::vector<bool>& seam) {
    ++out.predictions;
    return predictor.predict(seam);
  }
  bool reached() const { return within(current.energy, options.target_energy); }

  std::vector<bool> boundary_edges() const {
    const auto& topo = prepared.topology;
    std::vector<bool> out(topo.num_edges(), false);
    for (int e = 0; e < topo.num_edges(); ++e) out[e] = topo.is_boundary_edge(e);
    return out;
  }
  // Boundary and unused vertices and the vertices on seam.
  std::vector<bool> fixed_vertices(const std::vector<bool>& seam) const {
    const auto& topo = prepared.topology;
    std::vector<bool> fixed(prepared.surface.num_vertices(), false);
    for (int v = 0; v < prepared.surface.num_vertices(); ++v)
      fixed[v] = topo.boundary_vertex[v] || topo.vertex_corner(v) < 0;
    for (int e = 0; e < topo.num_edges(); ++e)
      if (seam[e]) fixed[topo.EV(e, 0)] = fixed[topo.EV(e, 1)] = true;
    return fixed;
  }
};

// Adds the paths of the best candidates (at most batch, none scoring below half the best's).
// Paths follow one shortest-path forest: one that meets another runs on along it, so the
// added edges stay a forest hanging off the cut.
void add_branches(Search& s, const std::vector<Candidate>& candidates, const seams::ShortestPaths& paths, int batch) {
  for (int i = 0; i < batch && candidates[i].score >= 0.5 * candidates[0].score; ++i) {
    for (int v = candidates[i].peak; paths.pred_edge(v) >= 0; v = seams::other_endpoint(s.graph, paths.pred_edge(v), v))
      s.out.is_seam_edge[paths.pred_edge(v)] = true;
    ++s.out.added_branches;
  }
}

// Grow: the branches removing most excess per unit length, a few per prediction (one,
// then half as many as this growth has added), so that a model needing many takes few
// solves, and growth again after re-routing starts small.
void grow(Search& s) {
  const int added_before = s.out.added_branches;
  std::vector<bool> fixed;                    // the cut as it stands (fixed_vertices)
  std::optional<seams::ShortestPaths> paths;  // from it
  while (!s.reached()) {
    if (s.out.added_branches >= s.options.max_added_branches) {
      s.out.status = BoundedSeamsStatus::branch_cap;
      break;
    }
    if (s.out.predictions >= s.max_predictions) {
      s.out.status = BoundedSeamsStatus::prediction_cap;
      break;
    }
    if (!paths) {
      fixed = s.fixed_vertices(s.out.is_seam_edge);
      paths = paths_from_cut(s.graph, fixed);
    }
    const std::vector<Candidate> candidates = ranked_candidates(s.prepared, s.graph, fixed, s.current, *paths);
    if (candidates.empty()) {
      s.out.status = BoundedSeamsStatus::no_candidate;
      break;
    }
    const int batch = std::min({1 + (s.out.added_branches - added_before) / 2, s.options.max_added_branches - s.out.added_branches,
                                static_cast<int>(candidates.size())});
    add_branches(s, candidates, *paths, batch);
    // The paths from the grown cut need its seams only: they are found beside its prediction.
    tbb::parallel_invoke([&] { s.current = s.predict(s.out.is_seam_edge); },
                         [&] {
                           fixed = s.fixed_vertices(s.out.is_seam_edge);
                           paths = paths_from_cut(s.graph, fixed);
                         });
  }
}

// The leaf branches not refused alone, in order of length saved per curvature absorbed.
std::vector<Branch> prunable_branches(const Search& s, const std::vector<bool>& refused) {
  std::vector<Branch> branches = leaf_branches(s.prepared, s.graph, s.out.is_seam_edge, s.current);
  branches.erase(std::remove_if(branches.begin(), branches.end(),
                                [&](const Branch& b) { return refused[b.edges.front()]; }),
                 branches.end());
  auto worth = [](const Branch& b) { return b.length / (b.absorbed + 1e-12); };
  std::sort(branches.begin(), branches.end(), [&](const Branch& a, const Branch& b) {
    return better(worth(a), a.edges.front(), worth(b), b.edges.front());
  });
  return branches;
}

// Whether removing b from trial leaves its junction, off the boundary, with no seam edge: b and
// the branches removed with it were a component's whole cut.
bool empties_junction(const Search& s, const std::vector<bool>& trial, const Branch& b) {
  const int j = b.junction;
  if (s.prepared.topology.boundary_vertex[j]) return false;
  for (int k = s.graph.offsets(j); k < s.graph.offsets(j + 1); ++k)
    if (trial[s.graph.edges(k)] && s.graph.edges(k) != b.edges.back()) return false;
  return true;
}

// Prune: leaf branches in order of length saved per curvature absorbed, tried in groups
// (half of those left, halved on refusal down to one), each group kept out when the
// prediction stays within the target; a branch refused alone is not tried again.
void prune(Search& s) {
  std::vector<bool> refused(s.prepared.topology.num_edges(), false);  // leaf edges of branches refused alone
  int refused_in_row = 0;
  int group = std::numeric_limits<int>::max();
  while (s.out.predictions < s.max_predictions) {
    const std::vector<Branch> branches = prunable_branches(s, refused);
    if (branches.empty()) break;
    group = std::min(group, std::max(1, static_cast<int>(branches.size()) / 2));
    std::vector<bool> trial = s.out.is_seam_edge;
    int removed = 0, first = -1;
    for (int i = 0; i < static_cast<int>(branches.size()) && removed < group; ++i) {
      if (empties_junction(s, trial, branches[i])) continue;
      for (int e : branches[i].edges) trial[e] = false;
      if (removed++ == 0) first = i;
    }
    if (removed == 0) break;
    abf::DistortionPrediction p = s.predict(trial);
    if (within(p.energy, s.options.target_energy)) {
      s.out.is_seam_edge = std::move(trial);
      s.current = std::move(p);
      s.out.pruned_branches += removed;
    } else if (group > 1) {
      group /= 2;
    } else {
      refused[branches[first].edges.front()] = true;
      if (++refused_in_row >= s.options.max_refused_prunes) break;
      continue;
    }
    refused_in_row = 0;
  }
}

// Every exchange at once (seams/shorten_paths.h), then growth and pruning to the target
// again: kept when the seams end shorter. Rounds while they do.
void regrow_shortened(Search& s) {
  const std::vector<bool> fixed = s.boundary_edges();
  for (int round = 0; round < s.options.regrow_rounds && s.out.predictions < s.max_predictions; ++round) {
    seams::ShortenPathsResult shorter = seams::shorten_paths(s.graph, s.out.is_seam_edge, fixed, s.options.kept_vertices, {},
                                                              &s.prepared.surface, &s.prepared.topology);
    if (shorter.exchanges == 0) return;
    const double weight_before = shorter.weight_before;
    const BoundedSeamsResult saved = s.out;
    const abf::DistortionPrediction saved_current = s.current;
    s.out.is_seam_edge = std::move(shorter.is_seam_edge);
    s.out.shortened_paths += shorter.exchanges;
    s.current = s.predict(s.out.is_seam_edge);
    if (!s.reached()) {
      grow(s);
      if (s.reached() && s.options.prune) prune(s);
    }
    if (!s.reached() || !(seams::seam_weight(s.graph, s.out.is_seam_edge) < weight_before * (1 - kTieTolerance))) {
      const int predictions = s.out.predictions;
      s.out = saved;
      s.out.predictions = predictions;
      s.current = saved_current;
      return;
    }
  }
}

// Shorten: the key-path exchange (seams/shorten_paths.h) re-routes the inner paths that
// growth and pruning left, in groups like the pruning (all exchanges, halved on refusal
// down to one); a path whose exchange alone is refused stays where it is.
void shorten_in_groups(Search& s) {
  std::vector<bool> frozen = s.boundary_edges();  // and the paths refused alone
  seams::ShortenPathsOptions options;
  int refused_in_row = 0;
  while (s.out.predictions < s.max_predictions) {
    seams::ShortenPathsResult shorter =
        seams::shorten_paths(s.graph, s.out.is_seam_edge, frozen, s.options.kept_vertices, options,
                             &s.prepared.surface, &s.prepared.topology);
    if (shorter.exchanges == 0) break;
    options.max_exchanges = shorter.exchanges;
    abf::DistortionPrediction p = s.predict(shorter.is_seam_edge);
    if (within(p.energy, s.options.target_energy)) {
      s.out.is_seam_edge = std::move(shorter.is_seam_edge);
      s.current = std::move(p);
      s.out.shortened_paths += shorter.exchanges;
      refused_in_row = 0;
    } else if (shorter.exchanges > 1) {
      options.max_exchanges = shorter.exchanges / 2;
    } else {
      for (int e : shorter.last_removed) frozen[e] = true;
      if (++refused_in_row >= s.options.max_refused_prunes) break;
    }
  }
}

void shorten(Search& s) {
  regrow_shortened(s);
  shorten_in_groups(s);
}

}  // namespace
std::string to_string(BoundedSeamsStatus status) {
  switch (status) {
    case BoundedSeamsStatus::reached: return "reached";
    case BoundedSeamsStatus::branch_cap: return "branch cap";
    case BoundedSeamsStatus::prediction_cap: return "prediction cap";
    case BoundedSeamsStatus::no_candidate: return "no candidate";
  }
  return "unknown";
}

BoundedSeamsResult bounded_seams(const PreparedSurface& prepared, const std::vector<bool>& start,
                                 abf::DistortionPredictor& predictor, const BoundedSeamsOptions& options) {
  Search s{prepared, length_graph(prepared, options.edge_factor), predictor, options, prediction_cap(prepared, options), {}, {}};
  s.out.is_seam_edge = start;
  s.current = s.predict(s.out.is_seam_edge);
  s.out.start_energy = s.current.energy;
  s.out.target_energy = options.target_energy;
  grow(s);
  if (options.prune && s.reached()) prune(s);
  if (options.shorten && s.reached()) shorten(s);
  if (s.reached()) s.out.status = BoundedSeamsStatus::reached;
  s.out.predicted_energy = s.current.energy;
  return std::move(s.out);
}

}  // namespace pipeline
