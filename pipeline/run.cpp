#include "pipeline/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <sstream>

#include <tbb/parallel_invoke.h>

#include "pipeline/bake_atlas.h"
#include "pipeline/uv_layout.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace pipeline {
namespace {

// The stages as RunOptions::on_stage and on_progress show them: each once, its fraction only
// forward, 1 at its end.
class StageReport {
 public:
  explicit StageReport(const RunOptions& options) : options_(options) {}
  void start(const std::string& stage) {
    finish();
    stage_ = stage;
    done_ = 0.0;
    if (options_.on_stage) options_.on_stage(stage);
  }
  void report(double fraction) {
    const std::lock_guard<std::mutex> lock(mutex_);
    fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
    if (stage_.empty() || !(fraction > done_)) return;
    done_ = fraction;
    if (options_.on_progress) options_.on_progress(fraction);
  }
  void finish() {
    report(1.0);
    stage_.clear();
  }
  // A solver's callback that also reports its fraction as [lo, hi] of the current stage;
  // `own` (the caller's, may be empty) as it was when nobody listens.
  std::function<bool(double)> part(const std::function<bool(double)>& own, double lo, double hi) {
    if (!options_.on_progress) return own;
    return [this, own, lo, hi](double fraction) {
      report(lo + (hi - lo) * std::clamp(fraction, 0.0, 1.0));
      return !own || own(fraction);
    };
  }

 private:
  const RunOptions& options_;
  std::mutex mutex_;
  std::string stage_;
  double done_ = 0.0;
};

// Times each stage into RunResult::times and reports the announced ones (StageReport).
class StageClock {
 public:
  StageClock(RunResult& result, const RunOptions& options) : result_(result), report_(options) {}
  // announce = false: a part of the stage reported now (refinement, a later round's search).
  void start(const std::string& stage, bool announce = true) {
    stop();
    stage_ = stage;
    begin_ = std::chrono::steady_clock::now();
    if (announce) report_.start(stage);
  }
  StageReport& report() { return report_; }
  // Stops timing and ends the reported stage.
  void end() {
    stop();
    report_.finish();
  }
  // A stage that runs again (the seams and flatten rounds) adds to its first entry.
  void stop() {
    if (stage_.empty()) return;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
    auto it = std::find_if(result_.times.begin(), result_.times.end(), [&](const StageTime& t) { return t.stage == stage_; });
    if (it == result_.times.end())
      result_.times.push_back({stage_, seconds});
    else
      it->seconds += seconds;
    stage_.clear();
  }

 private:
  RunResult& result_;
  StageReport report_;
  std::string stage_;
  std::chrono::steady_clock::time_point begin_;
};

mesh::TriMesh mesh_of_layout(const io::Model& model, const io::UvLayout& layout) {
  mesh::TriMesh m;
  m.V.resize(layout.source_vertex.size(), 3);
  for (int i = 0; i < layout.source_vertex.size(); ++i) m.V.row(i) = model.mesh.V.row(layout.source_vertex(i));
  if (model.mesh.C.rows() == model.mesh.V.rows()) {
    m.C.resize(layout.source_vertex.size(), model.mesh.C.cols());
    for (int i = 0; i < layout.source_vertex.size(); ++i) m.C.row(i) = model.mesh.C.row(layout.source_vertex(i));
  }
  m.F = layout.F;
  m.face_primitive = layout.face_primitive;
  return m;
}

double seam_length_of_edge(const PreparedSurface& prepared, int e) {
  const auto& topo = prepared.topology;
  return (prepared.surface.V.row(topo.EV(e, 0)) - prepared.surface.V.row(topo.EV(e, 1))).norm();
}

// The 3D length of the seams, each edge's x factor[e] when there are factors (what the
// searches minimize).
double seam_length(const PreparedSurface& prepared, const std::vector<bool>& is_seam_edge,
                   const std::vector<double>& factor = {}) {
  double length = 0.0;
  for (int e = 0; e < prepared.topology.num_edges(); ++e)
    if (is_seam_edge[e]) {
      const double l = seam_length_of_edge(prepared, e);
      length += factor.empty() ? l : l * factor[e];
    }
  return length;
}

// The cut along other seams: edges, counts and length of `cut.seams` follow them (the
// paper's selection and tree figures stay).
void use_seams(const PreparedSurface& prepared, const std::vector<bool>& is_seam_edge, CutSurface& cut) {
  const auto& topo = prepared.topology;
  seams::SeamResult& s = cut.seams;
  s.is_seam_edge = is_seam_edge;
  s.edges.clear();
  for (int e = 0; e < topo.num_edges(); ++e)
    if (is_seam_edge[e]) s.edges.push_back(e);
  s.total_length = seam_length(prepared, is_seam_edge);
  s.seam_edges = static_cast<int>(s.edges.size());
  cut.cut = seams::cut_mesh(prepared.surface, topo, is_seam_edge);
}

// The shortest seams topology needs: no curvature node selected; a closed genus-0
// component is opened by a short path from its vertex of largest angle defect, from which
// the search grows; handles get their loops and boundary loops are joined as
// compute_seams does.
std::vector<bool> topology_seams(const PreparedSurface& prepared, seams::SeamOptions options) {
  const auto& topo = prepared.topology;
  const auto& F = prepared.surface.F;
  options.select.c0_threshold = options.select.c00_threshold = options.select.cr_threshold = 1e-9;
  options.select.select_saddles = false;
  options.extra_terminals.clear();
  const Eigen::VectorXd defect = mesh::angle_defects(prepared.surface);
  const Eigen::VectorXi comp = mesh::face_components(topo);
  const std::vector<mesh::ComponentStats> stats = mesh::component_stats(topo, F);
  std::vector<int> peak(stats.size(), -1);
  for (int v = 0; v < prepared.surface.num_vertices(); ++v) {
    if (topo.vertex_corner(v) < 0) continue;
    const int c = comp(topo.vertex_corner(v) / 3);
    if (stats[c].genus == 0 && stats[c].boundary_loops == 0 && (peak[c] < 0 || defect(v) > defect(peak[c]))) peak[c] = v;
  }
  // One seam edge alone would cut nothing (its two ends stay whole), so the start runs to
  // the vertex two edges away of largest defect.
  for (int v : peak) {
    if (v < 0) continue;
    const std::vector<int> ring = mesh::one_ring_vertices(topo, F, v);
    int best = -1;
    for (int u : ring)
      for (int w : mesh::one_ring_vertices(topo, F, u))
        if (w != v && std::find(ring.begin(), ring.end(), w) == ring.end() && (best < 0 || defect(w) > defect(best)))
          best = w;
    if (best < 0) continue;  // every vertex next to v: compute_seams' farthest pair
    options.extra_terminals.push_back(v);
    options.extra_terminals.push_back(best);
  }
  return seams::compute_seams(prepared.surface, topo, options).is_seam_edge;
}


// a is the better search result: it reached its target and b did not, or both did (or both
// did not) and a's seams are shorter, by the searches' cost (ties, within round-off, go to b).
bool shorter(const PreparedSurface& prepared, const BoundedSeamsResult& a, const BoundedSeamsResult& b,
             const std::vector<double>& factor) {
  const bool ra = a.status == BoundedSeamsStatus::reached, rb = b.status == BoundedSeamsStatus::reached;
  if (ra != rb) return ra;
  const double la = seam_length(prepared, a.is_seam_edge, factor), lb = seam_length(prepared, b.is_seam_edge, factor);
  return la < lb * (1 - 1e-9);
}

double layout_energy(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV) {
  return 4.0 * abf::uv_metrics(mesh, UV).symmetric_dirichlet_mean;
}

// Predicted E_d that the search must reach so that the real one lands at `aim`. The real
// excess over isometry grows slower than the predicted one (the refinement trades the
// conformal map's area distortion for angles): real - 4 = scale (predicted - 4)^exponent.
double predictor_target(double aim, double scale, double exponent) {
  return 4.0 + std::pow(std::max(0.0, aim - 4.0) / scale, 1.0 / exponent);  // a bound below 4: isometry
}

// The refined excess over the predicted one to the power `exponent` (real - 4 = scale
// (predicted - 4)^exponent), measured chart by chart.
struct ExcessScales {
  // The charts' area-weighted median: a chart whose flattening failed (ABF++ not converging, a
  // convex embedding far from isometric) is off any such relation and must not make every
  // other chart cut to nothing.
  double median = 0.0;
  // The ratio of the area-weighted sums over the charts within `failed_energy` (the others are
  // cut for the next round): the charts' spread around their median, which the whole model's
  // E_d pays, included.
  double within = 0.0;
};

// `fallback` for both when no chart has a predicted excess.
ExcessScales chart_excess_scales(const RunResult& r, const Eigen::MatrixXd& uv, abf::DistortionPredictor& predictor,
                                 double exponent, double failed_energy, double fallback) {
  const abf::DistortionPrediction p = predictor.predict(r.seam_search.is_seam_edge);
  const mesh::TriMesh& mesh = r.cut.cut.mesh;  // faces in the surface's order
  const double k = abf::uv_metrics(mesh, uv).uv_scale;
  std::vector<double> area(p.charts, 0.0), predicted(p.charts, 0.0), real(p.charts, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int c = p.face_chart(f);
    const double a = p.face_area(f);
    if (!(a > 0)) continue;
    const auto d = abf::triangle_distortion(mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)), mesh.V.row(mesh.F(f, 2)),
                                            uv.row(mesh.F(f, 0)), uv.row(mesh.F(f, 1)), uv.row(mesh.F(f, 2)), k);
    if (!(d.s2 > 0) || !std::isfinite(d.s1)) continue;
    area[c] += a;
    predicted[c] += a * (p.face_energy(f) - 4.0);
    real[c] += a * (d.s1 * d.s1 + 1 / (d.s1 * d.s1) + d.s2 * d.s2 + 1 / (d.s2 * d.s2) - 4.0);
  }
  std::vector<std::pair<double, double>> scales;  // (scale, area)
  double total = 0.0, within_area = 0.0, within_predicted = 0.0, within_real = 0.0;
  for (int c = 0; c < p.charts; ++c) {
    if (!(area[c] > 0) || !(predicted[c] > 1e-9 * area[c])) continue;
    scales.push_back({std::max(0.0, real[c] / area[c]) / std::pow(predicted[c] / area[c], exponent), area[c]});
    total += area[c];
    if (4.0 + real[c] / area[c] > failed_energy) continue;
    within_area += area[c];
    within_predicted += predicted[c];
    within_real += std::max(0.0, real[c]);
  }
  if (scales.empty()) return {fallback, fallback};
  ExcessScales out;
  out.within = within_area > 0 ? (within_real / within_area) / std::pow(within_predicted / within_area, exponent) : fallback;
  std::sort(scales.begin(), scales.end());
  double below = 0.0;
  out.median = scales.back().first;
  for (const auto& [scale, a] : scales)
    if ((below += a) >= total / 2) {
      out.median = scale;
      break;
    }
  return out;
}

// Per-edge factors per face corner (edge F(f,k) -> F(f,k+1)): the atlas's cut mesh keeps the
// surface's faces and corners.
Eigen::MatrixXd corner_weights(const mesh::EdgeTopology& topo, const std::vector<double>& factor) {
  Eigen::MatrixXd w(topo.num_faces(), 3);
  for (int f = 0; f < topo.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) w(f, k) = factor[topo.FE(f, k)];
  return w;
}

// The packing options of the atlas stage (without its progress).
atlas::PackOptions pack_options(const RunOptions& options, const RunResult& r) {
  atlas::PackOptions pack = options.pack;
  pack.progress = {};
  if (!r.seam_factor.empty()) pack.neck_edge_weight = corner_weights(r.prepared.topology, r.seam_factor);
  return pack;
}

// A round's layout packed as the atlas stage packs it: its seams with the cuts the packer adds
// (where the layout overlaps itself, and at necks for utilization), and what they cost.
struct PackedRound {
  atlas::PackResult packing;
  std::vector<bool> is_seam_edge;  // #E of prepared.topology
  double cost = 0.0;
};

PackedRound pack_round(const RunOptions& options, const RunResult& r, const Eigen::MatrixXd& uv) {
  PackedRound out;
  out.packing = atlas::pack_charts(r.cut.cut.mesh, uv, pack_options(options, r));
  out.is_seam_edge = atlas_seam_edges(r.prepared, r.cut.seams.is_seam_edge, out.packing);
  out.cost = seam_length(r.prepared, out.is_seam_edge, r.seam_factor);
  return out;
}

// One round's cut and layout, kept while a later round tries shorter seams.
struct KeptRound {
  CutSurface cut;
  BoundedSeamsResult search;
  abf::Flattening flattening;
  std::optional<abf::RefineResult> refinement;
  Eigen::MatrixXd uv;
  double energy = 0.0;
  double cost = 0.0;             // of its seams, with the atlas's cuts when packed
  atlas::PackResult packing;     // empty when not packed
};

KeptRound keep_round(const RunResult& r, const Eigen::MatrixXd& uv, double cost, const atlas::PackResult& packing) {
  return {r.cut, r.seam_search, r.flattening, r.refinement, uv, r.layout_distortion, cost, packing};
}

void restore_round(KeptRound kept, RunResult& r, Eigen::MatrixXd& uv) {
  r.packing = std::move(kept.packing);
  r.cut = std::move(kept.cut);
  r.seam_search = std::move(kept.search);
  r.flattening = std::move(kept.flattening);
  r.refinement = std::move(kept.refinement);
  uv = std::move(kept.uv);
  r.layout_distortion = kept.energy;
  r.bound_met = true;
}

}  // namespace

std::string to_string(BakeMode mode) {
  switch (mode) {
    case BakeMode::automatic: return "auto";
    case BakeMode::none: return "none";
    case BakeMode::checker: return "checker";
    case BakeMode::vertex_colors: return "vertex-colors";
    case BakeMode::transfer: return "transfer";
  }
  return "unknown";
}

BakeMode parse_bake_mode(const std::string& text, const std::string& what) {
  for (BakeMode mode : {BakeMode::automatic, BakeMode::checker, BakeMode::vertex_colors, BakeMode::transfer, BakeMode::none})
    if (to_string(mode) == text) return mode;
  throw mesh::InvalidInput(what + ": '" + text + "' is not a bake mode");
}

namespace {

void count_search(RunResult& r, const BoundedSeamsResult& search) {
  r.added_branches += search.added_branches;
  r.pruned_branches += search.pruned_branches;
  r.shortened_paths += search.shortened_paths;
  r.predictions += search.predictions;
}

// The first search: from the paper's tree and (small meshes) from the topology alone.
void search_from_two_starts(const RunOptions& options, const seams::SeamOptions& seam_options,
                            const BoundedSeamsOptions& search, RunResult& r,
                            const std::vector<int>& rank, std::optional<abf::DistortionPredictor>& predictor) {
  // Two starts, the shorter result kept: the paper's tree pruned (and grown where needed),
  // and the cut topology alone grown branch by branch. The two searches are independent
  // (each with its own predictor) and run side by side. Large meshes, where each
  // prediction costs more, take the paper's tree alone.
  const bool two_starts = r.prepared.surface.num_faces() <= options.two_starts_max_faces;
  BoundedSeamsResult from_tree, from_topology;
  tbb::parallel_invoke(
      [&] {
        predictor.emplace(r.prepared.surface, r.prepared.topology, rank);
        from_tree = bounded_seams(r.prepared, r.cut.seams.is_seam_edge, *predictor, search);
      },
      [&] {
        if (!two_starts) return;
        abf::DistortionPredictor second(r.prepared.surface, r.prepared.topology, rank);
        from_topology = bounded_seams(r.prepared, topology_seams(r.prepared, seam_options), second, search);
      });
  count_search(r, from_tree);
  r.seam_start = "paper tree";
  r.seam_search = std::move(from_tree);
  if (two_starts) {
    count_search(r, from_topology);
    if (shorter(r.prepared, from_topology, r.seam_search, r.seam_factor)) {
      r.seam_search = std::move(from_topology);
      r.seam_start = "topology";
    }
  }
  use_seams(r.prepared, r.seam_search.is_seam_edge, r.cut);
}

// One ABF++ + refinement pass over the current cut (round r.flatten_rounds + 1 of at most
// `rounds`); returns its UVs and records the round.
// stop_distortion: RefineOptions::stop_distortion of its refinement.
Eigen::MatrixXd flatten_round(const RunOptions& options, int rounds, double stop_distortion, abf::ChartCache& charts,
                              RunResult& r, StageClock& clock) {
  const double lo = static_cast<double>(r.flatten_rounds) / rounds, hi = (r.flatten_rounds + 1.0) / rounds;
  const double mid = options.refine ? (lo + hi) / 2 : hi;
  clock.start("flatten", r.flatten_rounds == 0);
  abf::AbfOptions flatten = options.flatten;
  flatten.progress = clock.report().part(options.flatten.progress, lo, mid);
  r.flattening = abf::flatten(r.cut.cut.mesh, flatten, &charts);
  r.reused_charts += r.flattening.reused_charts;
  r.flatten_solves += r.flattening.components - r.flattening.reused_charts;
  ++r.flatten_rounds;
  Eigen::MatrixXd uv = r.flattening.UV;
  r.refinement.reset();
  if (options.refine) {
    clock.start("refine", false);
    abf::RefineOptions refine = options.refine_options;
    refine.progress = clock.report().part(options.refine_options.progress, mid, hi);
    refine.stop_distortion = stop_distortion;
    // A refinement that only needs to reach the aim (no later round calibrates on how far
    // below it a part could go) takes the strategy that gets there with fewer factorizations.
    if (stop_distortion > 0.0) refine.strategy = abf::RefineStrategy::dogleg;
    r.refinement = abf::refine_lengths(r.cut.cut.mesh, uv, refine, r.flattening.vertex_rank);
    uv = r.refinement->UV;
  }
  r.layout_distortion = layout_energy(r.cut.cut.mesh, uv);
  r.rounds.push_back({r.seam_search.predicted_energy, r.seam_search.target_energy, r.layout_distortion,
                      r.cut.seams.seam_edges, r.flattening.components - r.flattening.reused_charts});
  return uv;
}

void add_flatten_warnings(const RunOptions& options, bool bounded, RunResult& r) {
  if (bounded && !r.bound_met) {
    std::ostringstream w;
    w << "bound not met: E_d " << r.layout_distortion << " > " << options.max_distortion << " after "
      << r.flatten_rounds << " rounds (seam search: " << to_string(r.seam_search.status) << ")";
    r.warnings.push_back(w.str());
  }
  for (const auto& w : r.flattening.warnings) r.warnings.push_back("flatten: " + w);
  if (r.refinement)
    for (const auto& w : r.refinement->warnings) r.warnings.push_back("refine: " + w);
}

// The search's options for a predicted target that lands the real E_d at `aim`.
BoundedSeamsOptions search_options(const RunOptions& options, const RunResult& r, double aim, double excess_scale) {
  BoundedSeamsOptions search = options.seam_search;
  search.target_energy = predictor_target(aim, excess_scale, options.predictor_exponent);
  search.edge_factor = r.seam_factor;
  search.kept_vertices = r.cut.seams.selection.selected;
  return search;
}

// Visibility, the seam weights and the paper's tree (the search's start); returns the cut's
// options the tree was made with.
CutOptions paper_tree(const RunOptions& options, RunResult& r) {
  r.visibility = visibility::edge_visibility(r.prepared.surface, r.prepared.topology, options.hide.visibility);
  r.seam_factor = visibility::seam_weight_factors(r.visibility.V, options.hide);
  CutOptions cut_options = options.cut;
  cut_options.skip_if_disks = false;
  cut_options.seams.edge_factor = r.seam_factor;
  r.cut = cut_surface(r.prepared, cut_options);
  r.paper_seam_edges = r.cut.seams.seam_edges;
  r.paper_seam_length = r.cut.seams.total_length;
  r.max_distortion = std::max(0.0, options.max_distortion);
  return cut_options;
}

// What the model's size allows the rounds.
struct RoundPlan {
  bool bounded = false;
  bool pack_rounds = false;  // each round packed as the atlas will pack it
  double aim = 4.0;          // of calibrated rounds
  double first_aim = 4.0;
  bool one_round = false;     // above second_round_max_faces: no round follows the first
  bool met_is_final = false;  // a round within the bound is the last
  int max_rounds = 1;         // cut + flatten + refine rounds at most
};

RoundPlan round_plan(const RunOptions& options, const RunResult& r) {
  const int faces = r.prepared.surface.num_faces();
  RoundPlan plan;
  plan.bounded = options.max_distortion > 0;
  plan.pack_rounds = faces <= options.atlas_round_max_faces;
  // Calibrated rounds aim a little below the bound: the predictor's error is not constant.
  plan.aim = 4.0 + 0.92 * (options.max_distortion - 4.0);
  // Above second_round_max_faces no later round can correct a miss: the one search aims lower,
  // by the predictor's spread.
  plan.one_round = faces > options.second_round_max_faces;
  plan.first_aim = plan.one_round ? 4.0 + options.single_round_aim * (options.max_distortion - 4.0) : plan.aim;
  // Where a round within the bound is the last (no pruning round follows), its refinement
  // stops at the aim: a lower E_d would not shorten the seams.
  plan.met_is_final = plan.bounded && (plan.one_round || faces > options.pruning_round_max_faces);
  if (plan.bounded && !plan.one_round)
    plan.max_rounds = std::max({1, options.max_rounds, options.max_rounds_unmet,
                                plan.pack_rounds ? options.max_atlas_rounds : 0});
  return plan;
}

// Whether the round just made (r, with `best` the shortest within the bound so far) is
// followed by another; atlas_cuts: its atlas cut charts it flattened as one; unimproved: the
// rounds so far within the bound that ended no shorter than the best before them.
bool another_round(const RunOptions& options, const RoundPlan& plan, const RunResult& r, bool have_best,
                   bool atlas_cuts, int unimproved) {
  const int max_met = plan.pack_rounds ? options.max_atlas_rounds : options.max_rounds;
  if (r.flatten_rounds >= (have_best ? max_met : options.max_rounds_unmet)) return false;
  if (options.max_unimproved_rounds > 0 && unimproved >= options.max_unimproved_rounds) return false;
  if (plan.one_round || (r.bound_met && plan.met_is_final)) return false;
  if (!r.bound_met && have_best) return false;  // pruning overshot: the round before stands
  // Within the bound and close to it: little seam left to save (closer on the models small
  // enough for atlas rounds, where a round costs little), unless the atlas cut the charts:
  // a round from its cuts may prune what they relieve.
  const double close = plan.pack_rounds ? 0.8 : 0.6;
  if (r.bound_met && !atlas_cuts && r.layout_distortion >= 4.0 + close * (options.max_distortion - 4.0)) return false;
  return r.seam_search.predicted_energy > 4.0 && r.layout_distortion > 4.0;
}

// The predictor's excess scale recalibrated on the round just made: the whole model's ratio,
// unless a few failed charts inflate it beyond the median chart's; after a calibrated round
// that still missed the bound, beyond what the charts not cut again pay (the median alone
// missed it once already).
double calibrated_scale(const RunOptions& options, const RunResult& r, const Eigen::MatrixXd& uv,
                        abf::DistortionPredictor& predictor, double excess_scale) {
  const double predicted_excess = r.seam_search.predicted_energy - 4.0;
  const double failed_energy = failed_chart_energy(options.max_distortion, options.failed_charts);
  const ExcessScales charts_say =
      chart_excess_scales(r, uv, predictor, options.predictor_exponent, failed_energy, excess_scale);
  const bool calibrated_miss = !r.bound_met && r.flatten_rounds >= 2;
  return std::min((r.layout_distortion - 4.0) / std::pow(predicted_excess, options.predictor_exponent),
                  calibrated_miss ? std::max(charts_say.median, charts_say.within) : charts_say.median);
}

// The next round's seams, searched from `start` (the round's solved seams, or with the atlas's
// cuts) with failed charts cut first.
void search_next_round(const RunOptions& options, const RoundPlan& plan, const Eigen::MatrixXd& uv,
                       double excess_scale, std::vector<bool> start, abf::DistortionPredictor& predictor,
                       RunResult& r) {
  const FailedChartSplit split = split_failed_charts(r.prepared, r.cut.cut, uv, options.max_distortion, start,
                                                     options.failed_charts);
  r.split_failed_charts += split.split_charts;
  // The start was re-routed by the round before: regrowing it again costs many predictions
  // and has not given shorter seams; the exchanges in groups still run, within a smaller
  // budget (what a search moves from such a start, it finds early; its last trials are
  // refusals).
  BoundedSeamsOptions later = search_options(options, r, plan.aim, excess_scale);
  later.regrow_rounds = 0;
  later.max_predictions = std::min(later.max_predictions, options.later_round_predictions);
  r.seam_search = bounded_seams(r.prepared, start, predictor, later);
  count_search(r, r.seam_search);
  use_seams(r.prepared, r.seam_search.is_seam_edge, r.cut);
}

// Rounds compare by what the searches minimize: length, weighted when hiding seams, of the
// seams and, where more rounds may follow, of the cuts the atlas adds to them.
double round_cost(const RunResult& r, const std::optional<PackedRound>& packed) {
  if (packed) return packed->cost;
  return r.seam_factor.empty() ? r.cut.seams.total_length : seam_length(r.prepared, r.cut.seams.is_seam_edge, r.seam_factor);
}

// The cuts of the atlas that rounds started from and the final seams kept.
double adopted_length(const RunResult& r, const std::vector<bool>& adopted) {
  double length = 0.0;
  for (size_t e = 0; e < adopted.size(); ++e)
    if (adopted[e] && r.cut.seams.is_seam_edge[e]) length += seam_length_of_edge(r.prepared, static_cast<int>(e));
  return length;
}

// Prepare, seams to the bound, ABF++ and refinement: fills r up to r.flat_uv.
void flatten_stages(const io::Model& model, const RunOptions& options, RunResult& r, StageClock& clock) {
  for (const auto& w : model.warnings) r.warnings.push_back("load: " + w);
  clock.start("prepare");
  r.prepared = prepare_surface(model, options.prepare);
  for (const auto& line : r.prepared.repairs.lines()) r.warnings.push_back("repair: " + line);

  clock.start("seams");
  const RoundPlan plan = round_plan(options, r);
  // The predictor's order (METIS on large meshes) is found beside the paper's tree.
  CutOptions cut_options;
  std::vector<int> rank;
  tbb::parallel_invoke([&] { cut_options = paper_tree(options, r); },
                       [&] { if (plan.bounded) rank = abf::prediction_rank(r.prepared.surface, r.prepared.topology); });
  std::optional<abf::DistortionPredictor> predictor;
  double excess_scale = options.predictor_scale;
  if (plan.bounded)
    search_from_two_starts(options, cut_options.seams, search_options(options, r, plan.first_aim, excess_scale), r,
                           rank, predictor);

  abf::ChartCache charts;  // each round re-solves only the charts its new seams changed
  Eigen::MatrixXd uv;
  std::optional<KeptRound> best;  // the shortest round within the bound so far
  double last_cost = 0.0;
  std::vector<bool> adopted(r.prepared.topology.num_edges(), false);  // atlas cuts rounds started from
  int unimproved = 0;  // rounds within the bound no shorter than the best before them
  while (true) {
    // The predictor's factorizations would only add to the peak memory of the flattening and
    // refinement (the whole command's peak): it is built again when another round searches.
    predictor.reset();
    uv = flatten_round(options, plan.max_rounds, plan.met_is_final ? plan.aim : 0.0, charts, r, clock);
    if (!plan.bounded) break;
    r.bound_met = r.layout_distortion <= options.max_distortion;
    std::optional<PackedRound> packed;
    if (plan.pack_rounds) {
      clock.start("pack", false);
      packed = pack_round(options, r, uv);
    }
    last_cost = round_cost(r, packed);
    if (r.bound_met && best && !(last_cost < best->cost)) ++unimproved;
    const bool atlas_cuts = packed && packed->packing.charts > r.flattening.components;
    r.packing = packed ? std::move(packed->packing) : atlas::PackResult{};
    if (r.bound_met && (!best || last_cost < best->cost)) best = keep_round(r, uv, last_cost, r.packing);
    if (!another_round(options, plan, r, best.has_value(), atlas_cuts, unimproved)) break;
    clock.start("seams", false);
    predictor.emplace(r.prepared.surface, r.prepared.topology, rank);
    excess_scale = calibrated_scale(options, r, uv, *predictor, excess_scale);
    const std::vector<bool> solved = r.seam_search.is_seam_edge;
    // A round within the bound prunes what the atlas's cuts relieve; one above it adds seams
    // first, which change the cuts the atlas needs.
    std::vector<bool> start = packed && r.bound_met ? packed->is_seam_edge : solved;
    for (size_t e = 0; e < start.size(); ++e) adopted[e] = adopted[e] || (start[e] && !solved[e]);
    search_next_round(options, plan, uv, excess_scale, std::move(start), *predictor, r);
    if (r.seam_search.is_seam_edge == solved) break;
  }
  if (best && (!r.bound_met || best->cost < last_cost)) restore_round(std::move(*best), r, uv);
  r.adopted_atlas_cut_length += adopted_length(r, adopted);
  add_flatten_warnings(options, plan.bounded, r);
  r.flat_uv = uv;
}

// The charts at options.texels_per_unit on pages of options.max_page_resolution^2.
atlas::PackResult pack_pages(const mesh::TriMesh& mesh, const Eigen::MatrixXd& uv, const RunOptions& options,
                             atlas::PackOptions pack, RunResult& r) {
  pack.resolution = options.max_page_resolution;
  pack.texel_density = options.texels_per_unit;
  r.atlas_resolution = pack.resolution;
  atlas::PackResult packed = atlas::pack_charts(mesh, uv, pack);
  if (packed.texel_density < options.texels_per_unit * (1.0 - pack.scale_tolerance))
    r.warnings.push_back("pack: a face or a chart without a neck to cut is larger than one " +
                         std::to_string(pack.resolution) + "^2 page at " + std::to_string(options.texels_per_unit) +
                         " texels per unit; made " + std::to_string(packed.texel_density));
  return packed;
}

// pack_charts at options.pack.resolution, or at the size options.texels_per_unit asks for
// (the first packing then reports the first half of the stage, the second the rest).
atlas::PackResult pack_atlas(const mesh::TriMesh& mesh, const Eigen::MatrixXd& uv, const RunOptions& options,
                             RunResult& r, StageReport& report) {
  atlas::PackOptions pack = options.pack;
  if (!r.seam_factor.empty()) pack.neck_edge_weight = corner_weights(r.prepared.topology, r.seam_factor);
  const bool twice = options.texels_per_unit > 0.0;
  pack.progress = report.part(options.pack.progress, 0.0, twice ? 0.5 : 1.0);
  atlas::PackResult packed = atlas::pack_charts(mesh, uv, pack);
  r.atlas_resolution = pack.resolution;
  if (!(options.texels_per_unit > 0.0) || !(packed.texel_density > 0.0)) return packed;
  const double wanted = pack.resolution * options.texels_per_unit / packed.texel_density;
  const int size = static_cast<int>(std::max(std::ceil(wanted / 4.0) * 4.0, 64.0));
  pack.progress = report.part(options.pack.progress, 0.5, 1.0);
  // A lightmap set has no materials of its own to put pages in: one page.
  const bool pages = options.uv_set == 0;
  if (size > options.max_page_resolution && pages) return pack_pages(mesh, uv, options, std::move(pack), r);
  const int made = std::min(size, options.max_page_resolution);
  if (made != static_cast<int>(std::ceil(wanted / 4.0) * 4.0))
    r.warnings.push_back("pack: " + std::to_string(options.texels_per_unit) + " texels per unit ask for a " +
                         std::to_string(static_cast<long long>(std::ceil(wanted))) + "^2 atlas; made " +
                         std::to_string(made) + "^2" + (pages ? "" : " (lightmap mode: one page)"));
  if (made == pack.resolution) return packed;
  pack.resolution = made;
  r.atlas_resolution = made;
  return atlas::pack_charts(mesh, uv, pack);
}

}  // namespace

std::vector<bool> atlas_seam_edges(const PreparedSurface& prepared, const std::vector<bool>& seams,
                                   const atlas::PackResult& packing) {
  const mesh::EdgeTopology& topo = prepared.topology;
  std::vector<bool> out = seams;
  out.resize(topo.num_edges(), false);
  const Eigen::VectorXi& chart = packing.face_chart;
  if (chart.size() != topo.num_faces()) return out;
  for (int e = 0; e < topo.num_edges(); ++e)
    if (!topo.is_boundary_edge(e) && chart(topo.EF(e, 0)) != chart(topo.EF(e, 1))) out[e] = true;
  return out;
}

RunResult flatten_to_bound(const io::Model& model, const RunOptions& options) {
  RunResult r;
  StageClock clock(r, options);
  flatten_stages(model, options, r, clock);
  clock.end();
  return r;
}

RunResult run(const io::Model& model, const RunOptions& options) {
  check_uv_set(model, options);
  if (options.max_page_resolution < 64 || options.max_page_resolution > 16384)
    throw mesh::InvalidInput(model.source.filename().string() + ": max_page_resolution " +
                             std::to_string(options.max_page_resolution) + " is outside 64 .. 16384");
  RunResult r;
  StageClock clock(r, options);
  flatten_stages(model, options, r, clock);
  const Eigen::MatrixXd& uv = r.flat_uv;
  clock.start("pack");
  // The rounds packed their layouts already, unless the atlas's size depends on the packing.
  if (r.packing.UV.rows() == 0 || options.texels_per_unit > 0.0) {
    r.packing = pack_atlas(r.cut.cut.mesh, uv, options, r, clock.report());
  } else {
    r.atlas_resolution = options.pack.resolution;
  }
  r.atlas_cut = atlas_cut(r.cut.cut, r.packing);
  r.layout = uv_layout(model, r.prepared, r.atlas_cut, r.packing.UV);
  r.pages = r.packing.pages;
  if (r.pages > 1) r.layout.face_page = r.packing.face_page;
  r.layout_mesh = mesh_of_layout(model, r.layout);
  r.metrics = abf::uv_metrics(r.atlas_cut.mesh, r.packing.UV, /*v_up=*/false);
  if (r.metrics.flipped_triangles > 0)
    r.warnings.push_back(std::to_string(r.metrics.flipped_triangles) + " flipped triangles in the atlas");

  clock.start("bake");
  bake_atlas(model, options, r);
  clock.end();
  return r;
}

}  // namespace pipeline
