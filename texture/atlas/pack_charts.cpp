#include "texture/atlas/pack_charts.h"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "texture/atlas/min_area_box.h"
#include "texture/atlas/place_charts.h"
#include "texture/atlas/separate_overlaps.h"
#include "texture/atlas/snap_to_float.h"
#include "texture/atlas/split_at_neck.h"
#include "texture/atlas/split_overlapping.h"

namespace atlas {
namespace {

struct Chart {
  std::vector<int> faces;     // ids into cut_mesh.F, sorted
  std::vector<int> vertices;  // local vertex -> cut_mesh vertex
  PlaceChart place;           // unit texel density, minimum-area box aligned
  double area = 0.0;          // of q
  double side = 0.0;          // the longer side of its box (of q)
  double square_waste = 0.0;  // side^2 - area: what it leaves empty in a square
  bool splittable = true;     // false once split_at_neck found no cut
  bool piece = false;         // part of a split component: vertices are copied per fan
};

// Output vertices of a chart: per corner 3 fi + k of F (local faces), the id of its vertex
// copy, and per copy its local vertex. Without `fans` one copy per local vertex; with it, one
// per fan of faces joined through edges around the vertex, so that a piece cut out of a chart
// never pinches two fans into one vertex.
std::vector<int> corner_copies(const Eigen::MatrixXi& F, int vertices, bool fans, std::vector<int>& copy_vertex) {
  const int nc = 3 * static_cast<int>(F.rows());
  std::vector<int> copy(nc);
  copy_vertex.clear();
  if (!fans) {
    for (int c = 0; c < nc; ++c) copy[c] = F(c / 3, c % 3);
    copy_vertex.resize(vertices);
    std::iota(copy_vertex.begin(), copy_vertex.end(), 0);
    return copy;
  }
  // Roots only name the groups: ids are handed out in corner order.
  mesh::DisjointSets groups(nc);
  auto unite = [&](int a, int b) { groups.unite(a, b); };
  std::vector<std::tuple<int, int, int>> edges;  // (lower, upper, corner of the edge's start)
  for (int c = 0; c < nc; ++c) {
    const int a = F(c / 3, c % 3), b = F(c / 3, (c + 1) % 3);
    edges.emplace_back(std::min(a, b), std::max(a, b), c);
  }
  std::sort(edges.begin(), edges.end());
  auto next = [](int c) { return 3 * (c / 3) + (c + 1) % 3; };
  for (size_t e = 0; e + 1 < edges.size(); ++e) {
    const auto& [a, b, c] = edges[e];
    const auto& [a2, b2, d] = edges[e + 1];
    if (a != a2 || b != b2) continue;
    // Corners at the same vertex across the shared edge.
    if (F(c / 3, c % 3) == F(d / 3, d % 3)) {
      unite(c, d), unite(next(c), next(d));
    } else {
      unite(c, next(d)), unite(next(c), d);
    }
    ++e;
  }
  std::vector<int> id_of_root(nc, -1);
  for (int c = 0; c < nc; ++c) {
    int& id = id_of_root[groups.find(c)];
    if (id < 0) {
      id = static_cast<int>(copy_vertex.size());
      copy_vertex.push_back(F(c / 3, c % 3));
    }
    copy[c] = id;
  }
  return copy;
}

// The edges of F used an odd number of times, as (lower, upper) vertex pairs in increasing
// order: the edges are grouped by their lower vertex in one counting pass, and only each
// vertex's few are sorted.
Eigen::MatrixXi odd_edges(const Eigen::MatrixXi& F, int vertices) {
  std::vector<int> first(vertices + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++first[std::min(F(f, k), F(f, (k + 1) % 3)) + 1];
  for (int v = 0; v < vertices; ++v) first[v + 1] += first[v];
  std::vector<int> upper(first[vertices]);
  std::vector<int> next(first.begin(), first.end() - 1);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      upper[next[std::min(a, b)]++] = std::max(a, b);
    }
  std::vector<std::pair<int, int>> odd;
  for (int v = 0; v < vertices; ++v) {
    const auto begin = upper.begin() + first[v], end = upper.begin() + first[v + 1];
    std::sort(begin, end);
    for (auto e = begin; e != end;) {
      const auto run = std::find_if(e, end, [&](int w) { return w != *e; });
      if ((run - e) % 2 == 1) odd.emplace_back(v, *e);
      e = run;
    }
  }
  Eigen::MatrixXi out(static_cast<Eigen::Index>(odd.size()), 2);
  for (size_t e = 0; e < odd.size(); ++e) out.row(static_cast<Eigen::Index>(e)) << odd[e].first, odd[e].second;
  return out;
}

// The points whose convex hull is the chart's: with a traced boundary (triangles that do not
// overlap, each interior vertex inside its own faces), its vertices; else every point.
std::vector<Eigen::Vector2d> hull_candidates(const std::vector<Eigen::Vector2d>& q, const Eigen::MatrixXi& boundary) {
  if (boundary.rows() == 0) return q;
  std::vector<Eigen::Vector2d> out;
  out.reserve(2 * static_cast<size_t>(boundary.rows()));
  for (Eigen::Index e = 0; e < boundary.rows(); ++e) out.push_back(q[boundary(e, 0)]), out.push_back(q[boundary(e, 1)]);
  return out;
}

// trace_boundary: the chart's triangles do not overlap (split_overlapping ran), so its
// footprint may be traced from its boundary.
Chart make_chart(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, std::vector<int> faces,
                 bool rotate, bool trace_boundary, std::vector<int>& local) {
  Chart ch;
  ch.faces = std::move(faces);
  ch.place.F.resize(static_cast<Eigen::Index>(ch.faces.size()), 3);
  double area_uv = 0.0, area3d = 0.0;
  for (size_t i = 0; i < ch.faces.size(); ++i) {
    const int f = ch.faces[i];
    for (int k = 0; k < 3; ++k) {
      const int v = cut_mesh.F(f, k);
      if (local[v] < 0) {
        local[v] = static_cast<int>(ch.vertices.size());
        ch.vertices.push_back(v);
      }
      ch.place.F(static_cast<Eigen::Index>(i), k) = local[v];
    }
    area3d += mesh::triangle_area(cut_mesh.V.row(cut_mesh.F(f, 0)).transpose(), cut_mesh.V.row(cut_mesh.F(f, 1)).transpose(),
                                   cut_mesh.V.row(cut_mesh.F(f, 2)).transpose());
    area_uv += std::abs(mesh::signed_area_2d(UV.row(cut_mesh.F(f, 0)).transpose(), UV.row(cut_mesh.F(f, 1)).transpose(),
                                              UV.row(cut_mesh.F(f, 2)).transpose()));
  }
  for (int v : ch.vertices) local[v] = -1;
  if (trace_boundary) ch.place.boundary = odd_edges(ch.place.F, static_cast<int>(ch.vertices.size()));
  // One texel density for all charts: each chart's UV area becomes its 3D area. A chart
  // without UV or 3D area keeps its UV scale.
  const double k = (area_uv > 0.0 && area3d > 0.0) ? std::sqrt(area3d / area_uv) : 1.0;
  std::vector<Eigen::Vector2d>& q = ch.place.q;
  q.resize(ch.vertices.size());
  for (size_t i = 0; i < ch.vertices.size(); ++i) q[i] = k * UV.row(ch.vertices[i]).transpose();
  if (rotate) {
    const Eigen::Rotation2Dd rot(-min_area_box_angle(hull_candidates(q, ch.place.boundary)));
    for (Eigen::Vector2d& p : q) p = rot * p;
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Eigen::Vector2d& p : q) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  ch.side = (hi - lo).maxCoeff();
  ch.area = k * k * area_uv;
  ch.square_waste = ch.side * ch.side - ch.area;
  return ch;
}

// The `count` charts that leave the most of their square boxes empty, most first, among those
// that may be split and waste at least min_waste.
std::vector<int> most_wasteful(const std::vector<Chart>& charts, double min_waste, int count) {
  std::vector<int> order;
  for (size_t c = 0; c < charts.size(); ++c) {
    if (charts[c].splittable && charts[c].faces.size() >= 2 && charts[c].square_waste >= min_waste)
      order.push_back(static_cast<int>(c));
  }
  const size_t kept = std::min(order.size(), static_cast<size_t>(std::max(count, 0)));
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(kept), order.end(), [&](int a, int b) {
    return charts[a].square_waste > charts[b].square_waste || (charts[a].square_waste == charts[b].square_waste && a < b);
  });
  order.resize(kept);
  return order;
}

double chart_area(const std::vector<Chart>& charts) {
  double area = 0.0;
  for (const Chart& ch : charts) area += ch.area;
  return area;
}

double utilization_of(const std::vector<Chart>& charts, double scale, int resolution) {
  return chart_area(charts) * scale * scale / (static_cast<double>(resolution) * resolution);
}

// The scale at which the charts reach a utilization (its inverse); 0 for utilization <= 0.
double scale_of(const std::vector<Chart>& charts, double utilization, int resolution) {
  const double area = chart_area(charts);
  return utilization > 0.0 && area > 0.0 ? resolution * std::sqrt(utilization / area) : 0.0;
}

// One neck cut: the chart it split and each piece's first face and face count (faces are
// sorted, so the two name a chart: a piece cut again leaves a smaller one with that face).
struct NeckCut {
  Chart parent;
  std::vector<std::pair<int, size_t>> pieces;
  double length = 0.0;
};

// The charts with `cut` undone, or empty when a piece was cut again since.
std::vector<Chart> undo_cut(const std::vector<Chart>& charts, const NeckCut& cut) {
  std::vector<Chart> out;
  size_t found = 0, at = charts.size();
  for (const Chart& ch : charts) {
    const std::pair<int, size_t> name(ch.faces.front(), ch.faces.size());
    if (std::find(cut.pieces.begin(), cut.pieces.end(), name) != cut.pieces.end()) {
      at = std::min(at, out.size());
      ++found;
      continue;
    }
    out.push_back(ch);
  }
  if (found != cut.pieces.size()) return {};
  out.insert(out.begin() + static_cast<std::ptrdiff_t>(at), cut.parent);
  return out;
}

// Neck cuts the kept packing does not need, undone newest first: a cut goes when the
// packing without it (coarse estimate, `estimate(charts, needed)`, which may answer 0 for
// anything below needed) still reaches the target, or loses less utilization than its
// length is worth. Returns the neck pieces removed.
template <class Estimate>
int prune_neck_cuts(std::vector<Chart>& charts, const std::vector<NeckCut>& cuts, double utilization, double target,
                    double worth_per_length, Estimate estimate) {
  int removed = 0;
  for (auto it = cuts.rbegin(); it != cuts.rend(); ++it) {
    std::vector<Chart> trial = undo_cut(charts, *it);
    if (trial.empty()) continue;
    const double needed = std::min(target, utilization - worth_per_length * it->length);
    const double u = estimate(trial, needed);
    if (u < 0) return removed;  // cancelled
    if (u >= needed) {
      charts = std::move(trial);
      utilization = u;
      removed += static_cast<int>(it->pieces.size()) - 1;
    }
  }
  return removed;
}

// Replaces charts[c] by the pieces of its neck cut, recorded in cuts; false (and the chart
// marked unsplittable) when it has no admissible cut.
bool cut_chart_at_neck(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const PackOptions& options,
                       NeckSplitResult cut, std::vector<int>& local, int c, std::vector<Chart>& charts,
                       std::vector<NeckCut>& cuts) {
  if (cut.pieces.size() < 2) return false;
  std::vector<Chart> pieces;
  cuts.push_back({charts[c], {}, cut.cut_length});
  for (std::vector<int>& piece : cut.pieces) {
    cuts.back().pieces.emplace_back(piece.front(), piece.size());
    pieces.push_back(make_chart(cut_mesh, UV, std::move(piece), options.allow_rotation, options.split_overlapping, local));
    pieces.back().piece = true;
  }
  charts.erase(charts.begin() + c);
  charts.insert(charts.begin() + c, pieces.begin(), pieces.end());
  return true;
}

// Throws mesh::InvalidInput for options out of range, UV not #V x 2, vertex ids out of
// range or non-finite UVs.
void check_inputs(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const PackOptions& options) {
  const int nv = cut_mesh.num_vertices(), nf = cut_mesh.num_faces();
  if (options.resolution < 8) {
    throw mesh::InvalidInput("pack_charts: resolution = " + std::to_string(options.resolution) +
                              ", expected >= 8");
  }
  if (options.padding < 0 || options.padding > options.resolution / 4) {
    throw mesh::InvalidInput("pack_charts: padding = " + std::to_string(options.padding) +
                              ", expected 0.." + std::to_string(options.resolution / 4));
  }
  if (options.orientations < 4 || options.orientations % 4 != 0) {
    throw mesh::InvalidInput("pack_charts: orientations = " + std::to_string(options.orientations) +
                              ", expected a positive multiple of 4");
  }
  if (!(options.target_utilization >= 0.0 && options.target_utilization <= 1.0) || options.max_splits < 0) {
    throw mesh::InvalidInput("pack_charts: target_utilization = " + std::to_string(options.target_utilization) +
                              ", max_splits = " + std::to_string(options.max_splits) +
                              ", expected in [0, 1] and >= 0");
  }
  if (!(options.texel_density >= 0.0) || !std::isfinite(options.texel_density)) {
    throw mesh::InvalidInput("pack_charts: texel_density = " + std::to_string(options.texel_density) +
                              ", expected a finite value >= 0");
  }
  if (!(options.min_split_waste >= 0.0) || !(options.min_gain_per_seam >= 0.0) || options.split_patience < 1) {
    throw mesh::InvalidInput("pack_charts: min_split_waste = " + std::to_string(options.min_split_waste) +
                              ", min_gain_per_seam = " + std::to_string(options.min_gain_per_seam) +
                              ", split_patience = " + std::to_string(options.split_patience) +
                              ", expected >= 0, >= 0 and >= 1");
  }
  bool fractions_ok = !options.neck_piece_fractions.empty();
  for (double f : options.neck_piece_fractions) fractions_ok = fractions_ok && f > 0.0 && f <= 0.5;
  if (options.neck_charts < 1 || !fractions_ok) {
    throw mesh::InvalidInput("pack_charts: neck_charts = " + std::to_string(options.neck_charts) +
                              " and " + std::to_string(options.neck_piece_fractions.size()) +
                              " neck_piece_fractions, expected >= 1 and a non-empty list in (0, 0.5]");
  }
  if (!(options.scale_tolerance > 0.0 && options.scale_tolerance < 0.5)) {
    throw mesh::InvalidInput("pack_charts: scale_tolerance = " +
                              std::to_string(options.scale_tolerance) + ", expected in (0, 0.5)");
  }
  if (UV.rows() != nv || UV.cols() != 2) {
    throw mesh::InvalidInput("pack_charts: UV is " + std::to_string(UV.rows()) + "x" +
                              std::to_string(UV.cols()) + ", expected " + std::to_string(nv) +
                              "x2");
  }
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = cut_mesh.F(f, k);
      if (v < 0 || v >= nv) {
        throw mesh::InvalidInput("pack_charts: face " + std::to_string(f) + " has vertex " +
                                  std::to_string(v) + " out of range");
      }
      if (!UV.row(v).allFinite()) {
        throw mesh::InvalidInput("pack_charts: vertex " + std::to_string(v) + " of face " +
                                  std::to_string(f) + " has a non-finite UV");
      }
    }
  }
}

// One chart per component of faces joined through shared vertices, a component whose layout
// overlaps itself separated first (its extra pieces counted in overlap_pieces).
std::vector<Chart> initial_charts(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const PackOptions& options,
                                  std::vector<int>& local, int& overlap_pieces) {
  std::vector<std::vector<int>> components = mesh::vertex_connected_faces(cut_mesh);

  // Each component's layers are separated on its own, side by side.
  std::vector<std::vector<std::vector<int>>> component_pieces(components.size());
  tbb::parallel_for(0, static_cast<int>(components.size()), [&](int c) {
    if (options.split_overlapping)
      component_pieces[c] = separate_overlaps(cut_mesh, UV, components[c]).pieces;
    else
      component_pieces[c].push_back(std::move(components[c]));
  });
  std::vector<Chart> charts;
  for (std::vector<std::vector<int>>& pieces : component_pieces) {
    overlap_pieces += static_cast<int>(pieces.size()) - 1;
    const bool split = pieces.size() > 1;
    for (std::vector<int>& piece : pieces) {
      charts.push_back(make_chart(cut_mesh, UV, std::move(piece), options.allow_rotation, options.split_overlapping, local));
      charts.back().piece = split;
    }
  }
  return charts;
}

// UV, F, face_chart and to_input_vertex of the placed charts.
void emit_charts(const std::vector<Chart>& best_charts, const PlaceResult& best, int orientations, int resolution,
                 PackResult& result) {
  const int nv = static_cast<int>(result.to_input_vertex.size());
  // Vertices: the first copy of a vertex keeps its id, later ones (other charts, other fans)
  // are appended.
  std::vector<bool> claimed(nv, false);
  std::vector<Eigen::Vector2d> extra_uv;
  std::vector<int> extra_source, copy_vertex;
  for (size_t c = 0; c < best_charts.size(); ++c) {
    const Chart& ch = best_charts[c];
    const std::vector<int> copy =
        corner_copies(ch.place.F, static_cast<int>(ch.vertices.size()), ch.piece, copy_vertex);
    std::vector<int> id(copy_vertex.size());
    for (size_t i = 0; i < copy_vertex.size(); ++i) {
      const int local_vertex = copy_vertex[i], v = ch.vertices[local_vertex];
      const Eigen::Vector2d t = placed_point(ch.place.q[local_vertex], best.placements[c], best.scale,
                                             orientations) / static_cast<double>(resolution);
      if (!claimed[v]) {
        claimed[v] = true;
        id[i] = v;
        result.UV.row(v) = t.transpose();
      } else {
        id[i] = nv + static_cast<int>(extra_uv.size());
        extra_uv.push_back(t);
        extra_source.push_back(v);
      }
    }
    for (int fi = 0; fi < ch.place.F.rows(); ++fi) {
      const int f = ch.faces[fi];
      result.face_chart[f] = static_cast<int>(c);
      result.face_page[f] = best.placements[c].page;
      for (int k = 0; k < 3; ++k) result.F(f, k) = id[copy[3 * fi + k]];
    }
  }
  if (!extra_uv.empty()) {
    const int total = nv + static_cast<int>(extra_uv.size());
    result.UV.conservativeResize(total, 2);
    result.to_input_vertex.conservativeResize(total);
    for (size_t i = 0; i < extra_uv.size(); ++i) {
      result.UV.row(nv + i) = extra_uv[i].transpose();
      result.to_input_vertex[nv + i] = extra_source[i];
    }
  }
}

void count_added_seams(const mesh::TriMesh& cut_mesh, PackResult& result) {
  const int nf = cut_mesh.num_faces();
  // Seam length the splits added: interior edges of cut_mesh between two charts.
  std::vector<std::tuple<int, int, int>> edges;  // (lower vertex, upper vertex, face)
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = cut_mesh.F(f, k), b = cut_mesh.F(f, (k + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b), f);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t e = 0; e + 1 < edges.size(); ++e) {
    const auto& [a, b, f] = edges[e];
    const auto& [a2, b2, g] = edges[e + 1];
    if (a != a2 || b != b2) continue;
    if (result.face_chart[f] != result.face_chart[g]) {
      ++result.added_seam_edges;
      result.added_seam_length += (cut_mesh.V.row(a) - cut_mesh.V.row(b)).norm();
    }
    ++e;
  }
}

void snap_and_measure(PackResult& result) {
  const int nf = static_cast<int>(result.F.rows());
  // The atlas as the file will hold it (float UVs), every face keeping its orientation.
  result.float_repairs = snap_uv_to_float(result.F, result.UV, -1).repaired;

  double uv_area = 0.0;
  for (int f = 0; f < nf; ++f) {
    uv_area += std::abs(mesh::signed_area_2d(result.UV.row(result.F(f, 0)).transpose(),
                                              result.UV.row(result.F(f, 1)).transpose(),
                                              result.UV.row(result.F(f, 2)).transpose()));
  }
  result.utilization = uv_area;
}

// Every packing of one pack_charts call: the placement options, the neck-cut round that the
// progress reports, and the packings' scale iterations and cancellation summed.
class Packer {
 public:
  explicit Packer(const PackOptions& options) : options_(options) {
    place.resolution = options.resolution;
    place.padding = options.padding;
    place.orientations = options.allow_rotation ? options.orientations : 1;
    place.scale_tolerance = options.scale_tolerance;
    place.progress = [this](double f) {
      return !options_.progress || options_.progress((round + f) / (1 + options_.max_splits));
    };
  }
  Packer(const Packer&) = delete;
  Packer& operator=(const Packer&) = delete;

  PlaceResult pack(const std::vector<Chart>& cs) {
    std::vector<PlaceChart> pcs;
    pcs.reserve(cs.size());
    for (const Chart& ch : cs) pcs.push_back(ch.place);
    PlaceResult r = place_charts(pcs, place);
    iterations += r.iterations;
    cancelled = cancelled || r.cancelled;
    return r;
  }
  // The coarse estimate of the charts' utilization, or 0 when it is below `needed` (told by
  // one packing: only a packing above it counts).
  double estimate_above(const std::vector<Chart>& cs, double needed) {
    place.min_scale = scale_of(cs, needed, options_.resolution);
    const PlaceResult r = pack(cs);
    place.min_scale = 0.0;
    return utilization_of(cs, r.scale, options_.resolution);
  }

  PlaceOptions place;
  int round = 0;
  int iterations = 0;
  bool cancelled = false;

 private:
  const PackOptions& options_;
};

// The best packing of the neck-cut rounds, by coarse estimate.
struct NeckRounds {
  std::vector<Chart> charts;
  std::vector<NeckCut> cuts;
  double estimate = 0.0;  // coarse utilization
  int neck_pieces = 0;
};

// One candidate of a neck-cut round: the charts after the cut, and the cut.
struct NeckTrial {
  std::vector<Chart> charts;
  std::vector<NeckCut> cuts;
  double estimate = 0.0;
};

bool same_pieces(const NeckCut& a, const NeckCut& b) { return a.pieces == b.pieces; }

// The candidate cuts of a round: each of the neck_charts most wasteful charts cut at its neck
// with each of neck_piece_fractions, distinct cuts only, most wasteful chart and first
// fraction first. A chart with no cut at all is marked unsplittable.
std::vector<NeckTrial> neck_trials(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const PackOptions& options,
                                   std::vector<int>& local, std::vector<Chart>& charts, const std::vector<NeckCut>& cuts,
                                   double total_area) {
  const std::vector<int> wasteful = most_wasteful(charts, options.min_split_waste * total_area, options.neck_charts);
  // Each chart's cuts at every fraction come from one set of sweeps; the charts side by side.
  std::vector<std::vector<NeckSplitResult>> splits(wasteful.size());
  NeckSplitOptions neck;
  if (options.neck_edge_weight.size() > 0) neck.edge_weight = &options.neck_edge_weight;
  tbb::parallel_for(0, static_cast<int>(wasteful.size()), [&](int i) {
    splits[i] = split_at_neck(cut_mesh, UV, charts[wasteful[i]].faces, neck, options.neck_piece_fractions);
  });
  std::vector<NeckTrial> trials;
  for (size_t i = 0; i < wasteful.size(); ++i) {
    const int c = wasteful[i];
    bool any = false;
    for (NeckSplitResult& split : splits[i]) {
      NeckTrial trial{charts, cuts, 0.0};
      if (!cut_chart_at_neck(cut_mesh, UV, options, std::move(split), local, c, trial.charts, trial.cuts)) continue;
      any = true;
      bool repeated = false;
      for (const NeckTrial& t : trials) repeated = repeated || same_pieces(t.cuts.back(), trial.cuts.back());
      if (!repeated) trials.push_back(std::move(trial));
    }
    if (!any) charts[c].splittable = false;
  }
  return trials;
}

// The trial a round keeps, by coarse estimates: the shortest that reaches the target, else the
// most utilization gained per length; -1 when none gains enough for its length. Trials are
// tried shortest first, so the first to reach the target ends the search.
int pick_trial(std::vector<NeckTrial>& trials, double current, double cut_since_best, double total_area,
               double fine_over_coarse, const PackOptions& options, Packer& packer) {
  std::vector<int> order(trials.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return trials[a].cuts.back().length < trials[b].cuts.back().length; });
  int pick = -1;
  double pick_score = -std::numeric_limits<double>::infinity();
  for (int t : order) {
    const double length = trials[t].cuts.back().length;
    const double needed = current + options.min_gain_per_seam * (cut_since_best + length) / std::sqrt(total_area);
    const double u = packer.estimate_above(trials[t].charts, needed);
    if (packer.cancelled) return -1;
    trials[t].estimate = u;
    if (!(u > needed)) continue;
    if (u * fine_over_coarse >= options.target_utilization) return t;
    const double score = (u - current) / std::max(length, 1e-300);
    if (pick < 0 || score > pick_score) {
      pick = t;
      pick_score = score;
    }
  }
  return pick;
}

// Rounds of one neck cut each, while the estimate is short of the target and cuts keep paying
// for their length (PackOptions::min_gain_per_seam). Each round compares its candidates by
// coarse estimates: the shortest that reaches the target, else the most utilization gained
// per length; when none gains, the first is kept for the next rounds to build on.
NeckRounds cut_necks(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const PackOptions& options,
                     std::vector<int>& local, std::vector<Chart> charts, double estimate, double fine_over_coarse,
                     Packer& packer) {
  NeckRounds best{charts, {}, estimate, 0};
  const double total_area = chart_area(charts);
  std::vector<NeckCut> cuts;
  int neck_pieces = 0, since_best = 0;
  double cut_since_best = 0.0;  // neck-cut length (model units) since the best packing
  for (int split = 0; !packer.cancelled && split < options.max_splits && since_best < options.split_patience &&
                      best.estimate * fine_over_coarse < options.target_utilization;
       ++split) {
    std::vector<NeckTrial> trials = neck_trials(cut_mesh, UV, options, local, charts, cuts, total_area);
    if (trials.empty()) {
      if (most_wasteful(charts, options.min_split_waste * total_area, 1).empty()) break;
      continue;
    }
    packer.round = split + 1;
    const int pick = pick_trial(trials, best.estimate, cut_since_best, total_area, fine_over_coarse, options, packer);
    if (packer.cancelled) break;
    const bool gained = pick >= 0;
    NeckTrial& chosen = trials[gained ? pick : 0];
    charts = std::move(chosen.charts);
    cuts = std::move(chosen.cuts);
    neck_pieces += static_cast<int>(cuts.back().pieces.size()) - 1;
    cut_since_best += cuts.back().length;
    if (gained) {
      best = {charts, cuts, chosen.estimate, neck_pieces};
      cut_since_best = 0.0;
      since_best = 0;
    } else {
      ++since_best;
    }
  }
  return best;
}

// The neck-cut rounds' best packed at full resolution, without the cuts it does not need when
// the full packing still reaches the target; the unsplit packing when that is no worse.
void pack_cut_charts(const PackOptions& options, NeckRounds& cut, double fine_over_coarse, const PlaceResult& unsplit,
                     const std::vector<Chart>& unsplit_charts, Packer& packer, PlaceResult& best) {
  std::vector<Chart> pruned = cut.charts;
  const int removed = prune_neck_cuts(pruned, cut.cuts, cut.estimate, options.target_utilization / fine_over_coarse,
                                      options.min_gain_per_seam / std::sqrt(chart_area(unsplit_charts)),
                                      [&](const std::vector<Chart>& cs, double needed) {
                                        const double u = packer.estimate_above(cs, needed);
                                        return packer.cancelled ? -1.0 : u;
                                      });
  packer.place.estimate_only = false;
  packer.place.initial_scale = 0.0;
  bool removed_kept = false;  // the pruned packing was packed in full and kept
  if (!packer.cancelled && removed > 0) {
    PlaceResult fine = packer.pack(pruned);
    if (!packer.cancelled && utilization_of(pruned, fine.scale, options.resolution) >= options.target_utilization) {
      best = std::move(fine);
      cut.charts = std::move(pruned);
      cut.neck_pieces -= removed;
      removed_kept = true;
    }
  }
  if (!packer.cancelled && !removed_kept) best = packer.pack(cut.charts);
  // Refined, the cut packing may still lose to the unsplit one: keep the better.
  if (!packer.cancelled && utilization_of(cut.charts, best.scale, options.resolution) <=
                               utilization_of(unsplit_charts, unsplit.scale, options.resolution)) {
    best = unsplit;
    cut.charts = unsplit_charts;
    cut.neck_pieces = 0;
  }
}

// When the full packing of the cut charts falls short of the target that their coarse
// estimate promised (the unsplit charts' fine-over-coarse ratio does not hold for the cut
// ones), the rounds run once more judged by the cut charts' own ratio, and their packing
// is kept when it packs better.
void recut_below_target(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const PackOptions& options,
                        std::vector<int>& local, const std::vector<Chart>& charts, double estimate,
                        double fine_over_coarse, const PlaceResult& unsplit, Packer& packer, NeckRounds& kept,
                        PlaceResult& best) {
  if (packer.cancelled || kept.neck_pieces == 0 || !(kept.estimate > 0)) return;
  const double got = utilization_of(kept.charts, best.scale, options.resolution);
  const double ratio = got / kept.estimate;
  if (got >= options.target_utilization || !(ratio < fine_over_coarse)) return;
  packer.place.estimate_only = true;
  packer.place.initial_scale = unsplit.scale;
  NeckRounds again = cut_necks(cut_mesh, UV, options, local, charts, estimate, ratio, packer);
  if (packer.cancelled || !(again.estimate > kept.estimate)) return;
  PlaceResult placed = unsplit;
  pack_cut_charts(options, again, ratio, unsplit, charts, packer, placed);
  if (!packer.cancelled && utilization_of(again.charts, placed.scale, options.resolution) > got) {
    kept = std::move(again);
    best = std::move(placed);
  }
}

// Texels of a page's side that a chart's box can use: the padding on both sides, and a texel
// each for the footprint's conservative cover.
double page_room(const PackOptions& options) { return options.resolution - 2.0 * options.padding - 2.0; }

// PackOptions::texel_density, or less when a face would not fit one page at it: no cut can
// split a face, so the density the pages can take is set by the longest edge (a triangle fits
// the square on its longest edge).
double page_density(const std::vector<Chart>& charts, const PackOptions& options) {
  double longest = 0.0;
  for (const Chart& ch : charts)
    for (int f = 0; f < ch.place.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        longest = std::max(longest, (ch.place.q[ch.place.F(f, k)] - ch.place.q[ch.place.F(f, (k + 1) % 3)]).norm());
  return longest > 0.0 ? std::min(options.texel_density, page_room(options) / longest) : options.texel_density;
}

// The charts whose longer box side would not fit one page at `density`, the longest first,
// each cut in two at its neck (pieces of at least kPagePieceArea of it), until every chart
// fits or the cuts run out: max_splits, or 8 cuts per page the charts' area needs when that is
// more (a curved surface's pieces come out as strips, each needing cuts of its own). Returns
// the pieces the cuts added.
int cut_to_pages(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const PackOptions& options,
                 double density, std::vector<int>& local, std::vector<Chart>& charts) {
  constexpr double kPagePieceArea = 0.3;  // halves, roughly: the fewest cuts that fit a long chart
  const double room = page_room(options);
  const double page_area = room * room / (density * density);
  const int budget = std::max(options.max_splits, 8 * static_cast<int>(std::ceil(chart_area(charts) / page_area)));
  NeckSplitOptions neck;
  neck.min_piece_area = kPagePieceArea;
  if (options.neck_edge_weight.size() > 0) neck.edge_weight = &options.neck_edge_weight;
  int pieces = 0;
  for (int split = 0; split < budget; ++split) {
    int c = -1;
    double widest = room / density;
    for (size_t i = 0; i < charts.size(); ++i)
      if (charts[i].splittable && charts[i].side > widest) widest = charts[i].side, c = static_cast<int>(i);
    if (c < 0) break;
    const size_t before = charts.size();
    std::vector<NeckCut> cuts;  // cut_chart_at_neck's record, which no round here undoes
    if (!cut_chart_at_neck(cut_mesh, UV, options, split_at_neck(cut_mesh, UV, charts[c].faces, neck), local, c, charts,
                           cuts)) {
      charts[c].splittable = false;
      continue;
    }
    pieces += static_cast<int>(charts.size() - before);
  }
  return pieces;
}

// The result before any chart is placed: identity vertices, the input faces, no charts.
PackResult empty_result(const mesh::TriMesh& cut_mesh) {
  PackResult result;
  result.UV = Eigen::MatrixXd::Zero(cut_mesh.num_vertices(), 2);
  result.F = cut_mesh.F;
  result.to_input_vertex.resize(cut_mesh.num_vertices());
  std::iota(result.to_input_vertex.begin(), result.to_input_vertex.end(), 0);
  result.face_chart = Eigen::VectorXi::Constant(cut_mesh.num_faces(), -1);
  result.face_page = Eigen::VectorXi::Zero(cut_mesh.num_faces());
  return result;
}

}  // namespace

PackResult pack_charts(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV,
                       const PackOptions& options) {
  check_inputs(cut_mesh, UV, options);
  PackResult result = empty_result(cut_mesh);
  if (cut_mesh.num_faces() == 0) return result;
  std::vector<int> local(cut_mesh.num_vertices(), -1);
  std::vector<Chart> charts = initial_charts(cut_mesh, UV, options, local, result.overlap_pieces);
  // Pages at a fixed density: the neck cuts, which trade seams for the use of one square, do
  // not apply; a chart larger than a page is cut until it fits.
  const bool paged = options.texel_density > 0.0;
  const double density = paged ? page_density(charts, options) : 0.0;
  const int page_pieces = paged ? cut_to_pages(cut_mesh, UV, options, density, local, charts) : 0;

  // The unsplit charts at full resolution; then, when utilization is short of the target,
  // rounds of one cut each, compared by their coarse scale estimates (cheap); the best round
  // is packed at full resolution at the end.
  Packer packer(options);
  packer.place.pages = paged;
  packer.place.initial_scale = density;
  PlaceResult best = packer.pack(charts);
  const PlaceResult unsplit = best;
  NeckRounds kept{charts, {}, 0.0, page_pieces};
  if (!packer.cancelled && !paged && options.max_splits > 0 &&
      utilization_of(charts, best.scale, options.resolution) < options.target_utilization) {
    packer.place.estimate_only = true;
    packer.place.initial_scale = best.scale;
    const double estimate = utilization_of(charts, packer.pack(charts).scale, options.resolution);
    // The coarse bitmap packs looser or tighter than the full one: judge the target on the
    // estimates scaled by their ratio for the unsplit charts.
    const double fine_over_coarse = estimate > 0 ? utilization_of(charts, best.scale, options.resolution) / estimate : 1.0;
    kept = cut_necks(cut_mesh, UV, options, local, charts, estimate, fine_over_coarse, packer);
    if (!packer.cancelled && kept.neck_pieces > 0)
      pack_cut_charts(options, kept, fine_over_coarse, unsplit, charts, packer, best);
    recut_below_target(cut_mesh, UV, options, local, charts, estimate, fine_over_coarse, unsplit, packer, kept, best);
  }
  result.scale_iterations = packer.iterations;
  if (packer.cancelled) {
    result.cancelled = true;
    result.UV.resize(0, 2);
    return result;
  }
  result.texel_density = best.scale;
  result.pages = best.pages;
  result.neck_pieces = kept.neck_pieces;
  result.charts = static_cast<int>(kept.charts.size());
  emit_charts(kept.charts, best, packer.place.orientations, options.resolution, result);
  count_added_seams(cut_mesh, result);
  snap_and_measure(result);
  result.utilization /= result.pages;
  if (options.progress) options.progress(1.0);
  return result;
}

}  // namespace atlas
