#include "abf/refine_parts.h"

#include <ceres/ceres.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <thread>

#include "abf/shared_progress.h"
#include "abf/sparse_cholesky.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/stopwatch.h"

namespace abf {
namespace {

using Clock = std::chrono::steady_clock;

class TriangleCost final : public ceres::SizedCostFunction<3, 2, 2, 2> {
 public:
  TriangleCost(const TriangleFrame& frame, double alpha, double w) : frame_(frame), alpha_(alpha), w_(w) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double q[6] = {parameters[0][0], parameters[0][1], parameters[1][0],
                         parameters[1][1], parameters[2][0], parameters[2][1]};
    if (jacobians == nullptr) return evaluate_triangle(frame_, q, alpha_, w_, residuals, nullptr);
    double jac[18];
    if (!evaluate_triangle(frame_, q, alpha_, w_, residuals, jac)) return false;
    for (int k = 0; k < 3; ++k) {
      if (jacobians[k] == nullptr) continue;
      for (int i = 0; i < 3; ++i) {
        jacobians[k][2 * i] = jac[6 * i + 2 * k];
        jacobians[k][2 * i + 1] = jac[6 * i + 2 * k + 1];
      }
    }
    return true;
  }

 private:
  TriangleFrame frame_;
  double alpha_, w_;
};

double signed_area(const double* q0, const double* q1, const double* q2) {
  return 0.5 * ((q1[0] - q0[0]) * (q2[1] - q0[1]) - (q2[0] - q0[0]) * (q1[1] - q0[1]));
}

// A face degenerate in 3D carries no energy, but its UV orientation is still guarded:
// a zero residual whose evaluation fails once the UV triangle is no longer ccw.
class OrientationGuard final : public ceres::SizedCostFunction<1, 2, 2, 2> {
 public:
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!(signed_area(parameters[0], parameters[1], parameters[2]) > 0.0)) return false;
    residuals[0] = 0.0;
    if (jacobians != nullptr) {
      for (int k = 0; k < 3; ++k)
        if (jacobians[k] != nullptr) jacobians[k][0] = jacobians[k][1] = 0.0;
    }
    return true;
  }
};

// Progress of one part's solve, in [0, 1] of the part, to report (abf::SharedProgress).
class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(const RefineOptions& options, std::function<bool(double)> report, bool* cancelled)
      : options_(options), report_(std::move(report)), cancelled_(cancelled) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    const double by_iterations =
        options_.max_iterations > 0 ? double(summary.iteration) / options_.max_iterations : 1.0;
    const double by_time = summary.cumulative_time_in_seconds / options_.max_seconds;
    const double fraction = std::clamp(std::max(by_iterations, by_time), 0.0, 1.0);
    if (!report_(fraction)) {
      *cancelled_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const RefineOptions& options_;
  std::function<bool(double)> report_;
  bool* cancelled_;
};

// Stops when the energy still to be gained, extrapolated geometrically from the decreases
// D_{k-1}, D_k of the last two (consecutive, accepted) steps, E_k - E* ~ D_k r / (1 - r)
// with r = D_k / D_{k-1} < 1, or D_k itself, is below tolerance * E_k. Ceres' own test (a step that
// lowers E by less than the tolerance) has to compute one more step, a sparse
// factorization, to find that out, and then drops it. 100K-face bumpy grid, trust region
// from 1e8: E 0.1090 -> 0.04898 -> 0.047853 (r = 0.019: 2.2e-5 = 4.7e-4 E to go; the third
// step, which Ceres' test would compute, gains 4.4e-4 E).
class ExtrapolatedConvergence final : public ceres::IterationCallback {
 public:
  explicit ExtrapolatedConvergence(double tolerance) : tolerance_(tolerance) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration == 0) return ceres::SOLVER_CONTINUE;
    if (!summary.step_is_successful || !(summary.cost_change > 0.0)) {
      // A step refused for changing E by less than the tolerance: at the optimum. One
      // refused for a flip (no finite cost) says nothing, nor about the rate.
      if (std::isfinite(summary.cost) && std::abs(summary.cost_change) < tolerance_ * summary.cost)
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      last_decrease_ = 0.0;
      return ceres::SOLVER_CONTINUE;
    }
    const double decrease = summary.cost_change, previous = last_decrease_;
    last_decrease_ = decrease;
    // Only shrinking decreases say the optimum is near: after steps refused for flips, the
    // damped steps that follow gain little, more with each step, while it is still far.
    if (!(previous > 0.0) || !(decrease < previous)) return ceres::SOLVER_CONTINUE;
    if (decrease < tolerance_ * summary.cost) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    const double rate = decrease / previous;
    const double to_go = decrease * rate / (1.0 - rate);
    return to_go < tolerance_ * summary.cost ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double tolerance_;
  double last_decrease_ = 0.0;
};

// E_d of the faces (with a frame) at params, area-weighted; infinite if one is flipped.
// With unit weights and w = 1 a triangle's residuals give |r|^2 / 2 = (SD - 4) / 4.
double faces_distortion(const mesh::TriMesh& mesh, const RefineCharts& charts, const std::vector<int>& faces,
                        const std::vector<double>& params) {
  double sum = 0.0, area = 0.0;
  for (int f : faces) {
    if (!charts.has_frame[f]) continue;
    const int i0 = mesh.F(f, 0), i1 = mesh.F(f, 1), i2 = mesh.F(f, 2);
    const double q[6] = {params[2 * i0], params[2 * i0 + 1], params[2 * i1],
                         params[2 * i1 + 1], params[2 * i2], params[2 * i2 + 1]};
    double r[3];
    if (!evaluate_triangle(charts.frames[f], q, 1.0, 1.0, r, nullptr)) return std::numeric_limits<double>::infinity();
    sum += charts.area3(f) * (4.0 + 2.0 * (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]));
    area += charts.area3(f);
  }
  return area > 0.0 ? sum / area : 4.0;
}

// Stops a part once its E_d is at or below RefineOptions::stop_distortion (the state it
// reads is the last accepted iterate: Solver::Options::update_state_every_iteration).
class DistortionReached final : public ceres::IterationCallback {
 public:
  DistortionReached(const mesh::TriMesh& mesh, const RefineCharts& charts, const std::vector<int>& faces,
                    const std::vector<double>& params, double bound)
      : mesh_(mesh), charts_(charts), faces_(faces), params_(params), bound_(bound) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0 && !summary.step_is_successful) return ceres::SOLVER_CONTINUE;  // state unchanged
    return distortion() <= bound_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double distortion() const { return faces_distortion(mesh_, charts_, faces_, params_); }

  const mesh::TriMesh& mesh_;
  const RefineCharts& charts_;
  const std::vector<int>& faces_;
  const std::vector<double>& params_;
  double bound_;
};

// The least-squares problem over the parameters (interleaved (u, v) per vertex, one
// 2-vector block per vertex). The cost functions live in a deque (allocated in chunks, not
// one per face: at 1M faces the Problem's construction and destruction took 1.3 s); the
// faces were checked before, so Ceres' per-block checks are skipped.
class RefineProblem {
 public:
  RefineProblem(const mesh::TriMesh& mesh, const RefineCharts& charts, double w, std::vector<double>& params,
                const std::vector<int>& faces)
      : problem_(problem_options()) {
    for (int f : faces) {
      double* b0 = &params[2 * mesh.F(f, 0)];
      double* b1 = &params[2 * mesh.F(f, 1)];
      double* b2 = &params[2 * mesh.F(f, 2)];
      if (b0 == b1 || b1 == b2 || b2 == b0) {
        ++unguarded_;  // a face on a repeated vertex has no area to keep (Ceres refuses it)
      } else if (charts.has_frame[f]) {
        problem_.AddResidualBlock(&triangle_costs_.emplace_back(charts.frames[f], charts.alpha[f], w), nullptr, b0,
                                  b1, b2);
      } else if (signed_area(b0, b1, b2) > 0.0) {
        problem_.AddResidualBlock(&orientation_guard_, nullptr, b0, b1, b2);
      } else {
        ++unguarded_;
      }
    }
    // Gauge: hold one vertex per chart fixed (the first vertex of its first face).
    std::vector<char> chart_pinned(charts.count, 0);
    for (int f : faces) {
      const int c = charts.of_face(f);
      if (chart_pinned[c]) continue;
      double* block = &params[2 * mesh.F(f, 0)];
      if (problem_.HasParameterBlock(block)) {
        problem_.SetParameterBlockConstant(block);
        chart_pinned[c] = 1;
      }
    }
  }

  ceres::Problem& problem() { return problem_; }
  int unguarded() const { return unguarded_; }  // faces without a residual block

 private:
  static ceres::Problem::Options problem_options() {
    ceres::Problem::Options options;
    options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    options.disable_all_safety_checks = true;
    return options;
  }

  std::deque<TriangleCost> triangle_costs_;
  OrientationGuard orientation_guard_;  // stateless, shared
  ceres::Problem problem_;
  int unguarded_ = 0;
};

// Levenberg-Marquardt (or dogleg, options.strategy) with sparse normal Cholesky in the given
// vertex order.
ceres::Solver::Options solver_options(const RefineOptions& options, ceres::Problem& problem,
                                      const std::vector<int>& rank, std::vector<double>& params,
                                      std::vector<std::string>& warnings) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type =
      options.strategy == RefineStrategy::dogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  } else {
    so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    warnings.push_back("refine_lengths: Ceres has no SuiteSparse, used Eigen's sparse Cholesky");
  }
  // Ceres factorizes J^T J in an order its CAMD computes with the groups as constraints
  // (groups in order, minimum degree within each): give it the nested-dissection order ABF++
  // uses, which has less fill on large meshes than the AMD order Ceres computes by default
  // (about 18% fewer factor nonzeros on the 1M-face grid; refinement 55.5 s -> 48.3 s
  // there, 5 steps). Runs of kRanksPerGroup consecutive ranks share a group: with one
  // vertex per group CAMD took 4 of the 5.8 s of Ceres' preprocessing at 1M faces; 256 per
  // group: 1.7 s, the same energies to 7 digits, factorization times within the noise.
  constexpr int kRanksPerGroup = 256;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  std::vector<double*> blocks;
  problem.GetParameterBlocks(&blocks);
  for (double* block : blocks) {
    const auto v = static_cast<size_t>(block - params.data()) / 2;
    ordering->AddElementToGroup(block, rank[v] / kRanksPerGroup);
  }
  so.linear_solver_ordering = ordering;
  so.max_num_iterations = options.max_iterations;
  // The initial trust-region radius R damps the first step by 1/R of J^T J's Jacobi-scaled
  // diagonal. A chart's smoothest deformations have a curvature of a few times 1/#vertices
  // there, so with Ceres' default R = 1e4 a large chart moved only its stiffer modes until R
  // had grown past #vertices: 1M-face grid 5 steps to E = 0.047690, from R = #vertices 2
  // (0.047713); 100K: 3 steps (0.047870) -> 2 (0.047881). Meshes under 1e4 vertices keep
  // 1e4: hard charts that use all 50 steps end lower from it (spot with the paper's seams
  // only: L2 stretch 8.7 from 1e4, 10.8 from 3e4, 11.2 from 1e8).
  so.initial_trust_region_radius = std::max(1e4, double(problem.NumParameterBlocks()));
  so.max_solver_time_in_seconds = options.max_seconds;
  // Ceres' own test (one step's decrease below the tolerance) is ExtrapolatedConvergence's,
  // which does not stop on the small decreases of the damped steps after refused ones.
  so.function_tolerance = 1e-6 * options.relative_tolerance;
  so.num_threads = options.threads > 0 ? options.threads
                                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  return so;
}

RefineTermination termination_of(const ceres::Solver::Summary& summary, bool cancelled,
                                  const RefineOptions& options) {
  switch (summary.termination_type) {
    case ceres::CONVERGENCE: return RefineTermination::converged;
    case ceres::NO_CONVERGENCE:
      return summary.iterations.size() > static_cast<size_t>(options.max_iterations)
                 ? RefineTermination::max_iterations
                 : RefineTermination::max_seconds;
    case ceres::USER_SUCCESS: return cancelled ? RefineTermination::cancelled : RefineTermination::converged;
    case ceres::USER_FAILURE:
    case ceres::FAILURE: return RefineTermination::failed;
  }
  return RefineTermination::failed;
}

// How one part's solve ended.
struct PartSolve {
  bool ran = false;  // false: nothing to solve (no residual, or max_iterations 0)
  int iterations = 0;
  RefineTermination termination = RefineTermination::converged;
  std::string message;  // Ceres' message when it failed
};

// Runs Ceres on one part's problem (params are updated in place) within the seconds left
// of the call; its progress goes to report (may be empty).
PartSolve solve(const RefineOptions& options, ceres::Problem& problem, const std::vector<int>& rank,
                std::vector<double>& params, double seconds_left, std::function<bool(double)> report,
                std::vector<std::string>& warnings, DistortionReached* reached) {
  ceres::Solver::Options so = solver_options(options, problem, rank, params, warnings);
  so.max_solver_time_in_seconds = seconds_left;
  bool cancelled = false;
  ExtrapolatedConvergence convergence(options.relative_tolerance);
  so.callbacks.push_back(&convergence);
  if (reached) {
    so.update_state_every_iteration = true;
    so.callbacks.push_back(reached);
  }
  std::unique_ptr<ProgressCallback> callback;
  if (report) {
    callback = std::make_unique<ProgressCallback>(options, std::move(report), &cancelled);
    so.callbacks.push_back(callback.get());
  }
  std::string why;
  if (!so.IsValid(&why)) throw mesh::SolverFailure("refine_lengths: Ceres options: " + why);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  PartSolve out;
  out.ran = true;
  out.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  out.termination = termination_of(summary, cancelled, options);
  if (out.termination == RefineTermination::failed) out.message = summary.message;
  return out;
}

// Worse endings rank higher: the call reports its worst part's.
int severity(RefineTermination t) {
  switch (t) {
    case RefineTermination::converged: return 0;
    case RefineTermination::max_iterations: return 1;
    case RefineTermination::max_seconds: return 2;
    case RefineTermination::cancelled: return 3;
    case RefineTermination::refused_flipped_input:
    case RefineTermination::failed: return 4;
  }
  return 4;
}

// The parts' solves as one: the longest solve's iterations, the worst ending, and a
// warning for the parts that failed or stopped at a limit.
void merge_solves(const std::vector<PartSolve>& solves, RefineResult& result) {
  int failed = 0, stopped = 0;
  std::string message;
  for (const PartSolve& p : solves) {
    if (!p.ran) continue;
    result.iterations = std::max(result.iterations, p.iterations);
    if (severity(p.termination) > severity(result.termination)) result.termination = p.termination;
    if (p.termination == RefineTermination::failed && failed++ == 0) message = p.message;
    if (p.termination == RefineTermination::max_iterations || p.termination == RefineTermination::max_seconds)
      ++stopped;
  }
  if (failed > 0)
    result.warnings.push_back("refine_lengths: Ceres failed: " + message +
                              (failed > 1 ? " (" + std::to_string(failed) + " charts)" : ""));
  if (stopped > 0 && result.termination != RefineTermination::failed)
    result.warnings.push_back("refine_lengths: " + (stopped > 1 ? std::to_string(stopped) + " charts " : std::string()) +
                              "stopped at " + to_string(result.termination) + " after " +
                              (stopped > 1 ? "up to " : "") + std::to_string(result.iterations) +
                              " iterations, not converged");
}

// Charts of fewer faces than this are solved in bundles of about this many faces, charts of
// similar start distortion together: bundles keep the Ceres set-ups few on a model of
// thousands of tiny charts. A part converges by its own measure, so a chart far from its
// optimum (e.g. a convex embedding) keeps only its own bundle iterating, each step
// factorizing that bundle's system, not every small chart's.
constexpr size_t kBundleFaces = 256;

// The components of fewer than kBundleFaces faces in bundles: in order of their start E_d
// (ties: first face), each bundle closed once it holds kBundleFaces faces.
std::vector<std::vector<int>> bundles(const mesh::TriMesh& mesh, const RefineCharts& charts,
                                      const std::vector<double>& params, std::vector<std::vector<int>> small) {
  std::vector<double> start(small.size());
  tbb::parallel_for(size_t{0}, small.size(), [&](size_t i) { start[i] = faces_distortion(mesh, charts, small[i], params); });
  std::vector<size_t> order(small.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return start[a] < start[b]; });
  std::vector<std::vector<int>> out;
  for (size_t i : order) {
    if (out.empty() || out.back().size() >= kBundleFaces) out.emplace_back();
    out.back().insert(out.back().end(), small[i].begin(), small[i].end());
  }
  for (std::vector<int>& b : out) std::sort(b.begin(), b.end());
  return out;
}

// The faces of each part: each component of at least kBundleFaces faces (charts joined
// through shared vertices, so that no two parts share a parameter), then the bundles of the
// smaller ones; largest first (ties: lower first face), the order they start in.
std::vector<std::vector<int>> solve_parts(const mesh::TriMesh& mesh, const RefineCharts& charts,
                                          const std::vector<double>& params) {
  std::vector<std::vector<int>> parts, small;
  for (std::vector<int>& c : mesh::vertex_connected_faces(mesh)) (c.size() >= kBundleFaces ? parts : small).push_back(std::move(c));
  for (std::vector<int>& b : bundles(mesh, charts, params, std::move(small))) parts.push_back(std::move(b));
  std::stable_sort(parts.begin(), parts.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  return parts;
}

// One part: its problem (faces without a residual counted in unguarded) solved within the
// call's time limit.
PartSolve solve_part(const mesh::TriMesh& mesh, const RefineCharts& charts, const RefineOptions& options,
                     const std::vector<int>& rank, Clock::time_point start, const std::vector<int>& faces,
                     std::function<bool(double)> report, std::vector<double>& params, int& unguarded,
                     std::vector<std::string>& warnings) {
  RefineProblem problem(mesh, charts, options.length_weight, params, faces);
  unguarded = problem.unguarded();
  if (options.max_iterations == 0 || problem.problem().NumResidualBlocks() == 0) return {};
  const double seconds_left = options.max_seconds - mesh::seconds_since(start);
  if (seconds_left <= 0.0) return {true, 0, RefineTermination::max_seconds, {}};
  std::optional<DistortionReached> reached;
  if (options.stop_distortion > 0.0) reached.emplace(mesh, charts, faces, params, options.stop_distortion);
  return solve(options, problem.problem(), rank, params, seconds_left, std::move(report), warnings,
               reached ? &*reached : nullptr);
}

}  // namespace

// Each part solved on its own, side by side (TBB; the parts share no parameter), largest
// first: a part converges by its own measure, so easy charts stop after a few steps instead
// of taking as many as the hardest chart needs, and each step factorizes one part's system,
// not the whole model's.
void refine_parts(const mesh::TriMesh& mesh, const RefineCharts& charts, const RefineOptions& options,
                  const std::vector<int>& vertex_rank, Clock::time_point start, std::vector<double>& params,
                  RefineResult& result) {
  const std::vector<std::vector<int>> parts = solve_parts(mesh, charts, params);
  std::vector<int> rank;
  if (options.max_iterations > 0)
    rank = vertex_rank.empty() ? fill_reducing_rank(mesh.num_vertices(), charts.topo.EV, mesh.V) : vertex_rank;
  const size_t n = parts.size();
  std::vector<PartSolve> solves(n);
  std::vector<int> unguarded(n, 0);
  std::vector<std::vector<std::string>> warnings(n);
  SharedProgress progress(options.progress, static_cast<int>(n));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const double share = static_cast<double>(parts[i].size()) / mesh.num_faces();
      solves[i] = solve_part(mesh, charts, options, rank, start, parts[i], progress.part(static_cast<int>(i), share),
                             params, unguarded[i], warnings[i]);
    }
  }, tbb::simple_partitioner());
  for (const std::vector<std::string>& w : warnings)
    for (const std::string& line : w)
      if (std::find(result.warnings.begin(), result.warnings.end(), line) == result.warnings.end())
        result.warnings.push_back(line);
  const int faces_unguarded = std::accumulate(unguarded.begin(), unguarded.end(), 0);
  if (faces_unguarded > 0)
    result.warnings.push_back("refine_lengths: " + std::to_string(faces_unguarded) +
                              " faces degenerate in 3D with zero UV area (or a repeated vertex) are not orientation-guarded");
  if (options.max_iterations == 0) result.termination = RefineTermination::max_iterations;
  merge_solves(solves, result);
}

}  // namespace abf
