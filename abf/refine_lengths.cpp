#include "abf/refine_lengths.h"

#include <ceres/ceres.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <thread>
#include <unordered_map>

#include "abf/boundary_overlap.h"
#include "abf/refine_energy.h"
#include "abf/shared_progress.h"
#include "abf/sparse_cholesky.h"
#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/stopwatch.h"
#include "seams/mesh/topology.h"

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

void check_input(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const RefineOptions& o) {
  const std::string fn = "refine_lengths: ";
  if (!(o.length_weight >= 0.0 && o.length_weight <= 1.0))
    throw mesh::InvalidInput(fn + "length_weight " + std::to_string(o.length_weight) +
                              " outside [0, 1]");
  if (o.max_iterations < 0)
    throw mesh::InvalidInput(fn + "max_iterations " + std::to_string(o.max_iterations) + " < 0");
  if (!(o.max_seconds > 0.0))
    throw mesh::InvalidInput(fn + "max_seconds " + std::to_string(o.max_seconds) + " not > 0");
  if (!(o.relative_tolerance >= 0.0 && o.relative_tolerance < 1.0))
    throw mesh::InvalidInput(fn + "relative_tolerance " + std::to_string(o.relative_tolerance) +
                              " outside [0, 1)");
  if (o.threads < 0) throw mesh::InvalidInput(fn + "threads " + std::to_string(o.threads) + " < 0");
  if (mesh.V.cols() != 3 || mesh.F.cols() != 3)
    throw mesh::InvalidInput(fn + "mesh V must be #V x 3 and F #F x 3");
  if (UV.rows() != mesh.V.rows() || UV.cols() != 2)
    throw mesh::InvalidInput(fn + "UV is " + std::to_string(UV.rows()) + " x " +
                              std::to_string(UV.cols()) + ", expected " +
                              std::to_string(mesh.V.rows()) + " x 2");
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= mesh.num_vertices())
        throw mesh::InvalidInput(fn + "face " + std::to_string(f) + " has vertex index " +
                                  std::to_string(mesh.F(f, k)) + " outside [0, " +
                                  std::to_string(mesh.num_vertices()) + ")");
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (!mesh.V.row(v).allFinite())
        throw mesh::InvalidInput(fn + "vertex " + std::to_string(v) + " has a non-finite position");
      if (!UV.row(v).allFinite())
        throw mesh::InvalidInput(fn + "vertex " + std::to_string(v) + " has a non-finite UV");
    }
}

}  // namespace

std::string to_string(RefineTermination termination) {
  switch (termination) {
    case RefineTermination::converged: return "converged";
    case RefineTermination::max_iterations: return "max_iterations";
    case RefineTermination::max_seconds: return "max_seconds";
    case RefineTermination::cancelled: return "cancelled";
    case RefineTermination::refused_flipped_input: return "refused_flipped_input";
    case RefineTermination::failed: return "failed";
  }
  return "failed";
}

TriangleResiduals refine_triangle_residuals(const Eigen::Matrix3d& P,
                                            const Eigen::Matrix<double, 3, 2>& Q,
                                            double sqrt_weight, double w) {
  TriangleResiduals out;
  TriangleFrame frame;
  if (!triangle_frame(P.row(0).transpose(), P.row(1).transpose(), P.row(2).transpose(), &frame))
    return out;
  const double q[6] = {Q(0, 0), Q(0, 1), Q(1, 0), Q(1, 1), Q(2, 0), Q(2, 1)};
  double r[3], jac[18];
  if (!evaluate_triangle(frame, q, sqrt_weight, w, r, jac)) return out;
  out.valid = true;
  out.residuals = Eigen::Vector3d(r[0], r[1], r[2]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) out.jacobian(i, j) = jac[6 * i + j];
  return out;
}

namespace {

void check_vertex_rank(const mesh::TriMesh& mesh, const std::vector<int>& vertex_rank) {
  if (!vertex_rank.empty() && static_cast<int>(vertex_rank.size()) != mesh.num_vertices())
    throw mesh::InvalidInput("refine_lengths: vertex_rank has " + std::to_string(vertex_rank.size()) +
                              " entries for " + std::to_string(mesh.num_vertices()) + " vertices");
}

double uv_area(const mesh::TriMesh& mesh, const Eigen::MatrixXd& X, int f) {
  return mesh::signed_area_2d(X.row(mesh.F(f, 0)).transpose(), X.row(mesh.F(f, 1)).transpose(),
                               X.row(mesh.F(f, 2)).transpose());
}

// The charts, each face's frame and area, and the area-normalized start.
struct Charts {
  mesh::EdgeTopology topo;
  int count = 0;
  Eigen::VectorXi of_face;        // #F
  std::vector<int> of_vertex;     // #V, -1 for vertices no face uses
  std::vector<TriangleFrame> frames;      // #F, valid where has_frame
  std::vector<char> has_frame;    // #F, 0 for faces degenerate in 3D
  Eigen::VectorXd area3;          // #F, 3D areas (0 without a frame)
  std::vector<double> alpha;      // #F, sqrt(A_t / sum A): the residuals' weights
  Eigen::MatrixXd X;              // #V x 2, UV scaled per chart to UV area = 3D area
  int unscaled_charts = 0;        // charts with zero 3D or UV area, left as they were
};

// Per-face frames and 3D areas, the charts (connected components of faces).
Charts face_frames(const mesh::TriMesh& mesh) {
  const int nf = mesh.num_faces();
  Charts charts;
  charts.topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
  charts.of_face = mesh::face_components(charts.topo, &charts.count);
  charts.frames.resize(nf);
  charts.has_frame.assign(nf, 0);
  charts.area3.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2)).transpose();
    charts.has_frame[f] = triangle_frame(p0, p1, p2, &charts.frames[f]);
    charts.area3(f) = charts.has_frame[f] ? mesh::triangle_area(p0, p1, p2) : 0.0;
  }
  const double total_area = charts.area3.sum();
  charts.alpha.assign(nf, 0.0);
  for (int f = 0; f < nf; ++f)
    if (charts.has_frame[f]) charts.alpha[f] = std::sqrt(charts.area3(f) / total_area);
  charts.of_vertex.assign(mesh.num_vertices(), -1);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) charts.of_vertex[mesh.F(f, k)] = charts.of_face(f);
  return charts;
}

// Per-chart uniform scale about the chart's vertex centroid to UV area = 3D area.
void normalize_areas(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, Charts& charts) {
  const int nv = mesh.num_vertices(), num_charts = charts.count;
  std::vector<double> chart_area3(num_charts, 0.0), chart_area_uv(num_charts, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    chart_area3[charts.of_face(f)] += charts.area3(f);
    if (charts.has_frame[f]) chart_area_uv[charts.of_face(f)] += uv_area(mesh, UV, f);
  }
  std::vector<double> scale(num_charts, 1.0);
  Eigen::MatrixXd centroid = Eigen::MatrixXd::Zero(num_charts, 2);
  std::vector<int> chart_vertices(num_charts, 0);
  for (int v = 0; v < nv; ++v) {
    if (charts.of_vertex[v] < 0) continue;
    centroid.row(charts.of_vertex[v]) += UV.row(v);
    ++chart_vertices[charts.of_vertex[v]];
  }
  for (int c = 0; c < num_charts; ++c) {
    centroid.row(c) /= std::max(chart_vertices[c], 1);
    if (chart_area3[c] > 0.0 && chart_area_uv[c] > 0.0)
      scale[c] = std::sqrt(chart_area3[c] / chart_area_uv[c]);
    else
      ++charts.unscaled_charts;
  }
  charts.X = UV;
  for (int v = 0; v < nv; ++v) {
    const int c = charts.of_vertex[v];
    if (c >= 0) charts.X.row(v) = centroid.row(c) + scale[c] * (UV.row(v) - centroid.row(c));
  }
}

// Faces with a frame whose normalized det J is at or below kMinAreaRatio.
int count_flips(const mesh::TriMesh& mesh, const Charts& charts, const Eigen::MatrixXd& Y) {
  int flips = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (charts.has_frame[f] && !(uv_area(mesh, Y, f) / charts.area3(f) > kMinAreaRatio)) ++flips;
  return flips;
}

// E at the interleaved (u, v) parameters; infinite where a triangle is flipped.
double energy_of(const mesh::TriMesh& mesh, const Charts& charts, double w, const std::vector<double>& p) {
  double sum = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (!charts.has_frame[f]) continue;
    const int i0 = mesh.F(f, 0), i1 = mesh.F(f, 1), i2 = mesh.F(f, 2);
    const double q[6] = {p[2 * i0], p[2 * i0 + 1], p[2 * i1], p[2 * i1 + 1], p[2 * i2], p[2 * i2 + 1]};
    double r[3];
    if (!evaluate_triangle(charts.frames[f], q, charts.alpha[f], w, r, nullptr))
      return std::numeric_limits<double>::infinity();
    sum += 0.5 * (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  }
  return sum;
}

// The least-squares problem over the parameters (interleaved (u, v) per vertex, one
// 2-vector block per vertex). The cost functions live in a deque (allocated in chunks, not
// one per face: at 1M faces the Problem's construction and destruction took 1.3 s); the
// faces were checked before, so Ceres' per-block checks are skipped.
class RefineProblem {
 public:
  RefineProblem(const mesh::TriMesh& mesh, const Charts& charts, double w, std::vector<double>& params,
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

// Levenberg-Marquardt with sparse normal Cholesky in the given vertex order.
ceres::Solver::Options solver_options(const RefineOptions& options, ceres::Problem& problem,
                                      const std::vector<int>& rank, std::vector<double>& params,
                                      std::vector<std::string>& warnings) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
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
                std::vector<std::string>& warnings) {
  ceres::Solver::Options so = solver_options(options, problem, rank, params, warnings);
  so.max_solver_time_in_seconds = seconds_left;
  bool cancelled = false;
  ExtrapolatedConvergence convergence(options.relative_tolerance);
  so.callbacks.push_back(&convergence);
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

// A chart with at least this share of the faces is solved on its own; the smaller ones are
// solved together, as one problem (one Ceres set-up for many small charts).
constexpr double kAlonePartShare = 0.1;

// The faces of each part: the charts of at least kAlonePartShare of the faces (charts joined
// through shared vertices, so that no two parts share a parameter), largest first (ties:
// lower first face), then the rest as one part.
std::vector<std::vector<int>> solve_parts(const mesh::TriMesh& mesh) {
  mesh::DisjointSets sets(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 1; k < 3; ++k) sets.unite(mesh.F(f, 0), mesh.F(f, k));
  std::vector<int> part_of_root(mesh.num_vertices(), -1);
  std::vector<std::vector<int>> parts;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    int& id = part_of_root[sets.find(mesh.F(f, 0))];
    if (id < 0) {
      id = static_cast<int>(parts.size());
      parts.emplace_back();
    }
    parts[id].push_back(f);
  }
  std::stable_sort(parts.begin(), parts.end(),
                   [](const std::vector<int>& a, const std::vector<int>& b) { return a.size() > b.size(); });
  const size_t alone = static_cast<size_t>(std::ceil(kAlonePartShare * mesh.num_faces()));
  auto small = std::find_if(parts.begin(), parts.end(), [&](const std::vector<int>& p) { return p.size() < alone; });
  if (parts.end() - small > 1) {
    std::vector<int> rest;
    for (auto it = small; it != parts.end(); ++it) rest.insert(rest.end(), it->begin(), it->end());
    std::sort(rest.begin(), rest.end());
    parts.erase(small, parts.end());
    parts.push_back(std::move(rest));
  }
  return parts;
}

// One part: its problem (faces without a residual counted in unguarded) solved within the
// call's time limit.
PartSolve solve_part(const mesh::TriMesh& mesh, const Charts& charts, const RefineOptions& options,
                     const std::vector<int>& rank, Clock::time_point start, const std::vector<int>& faces,
                     std::function<bool(double)> report, std::vector<double>& params, int& unguarded,
                     std::vector<std::string>& warnings) {
  RefineProblem problem(mesh, charts, options.length_weight, params, faces);
  unguarded = problem.unguarded();
  if (options.max_iterations == 0 || problem.problem().NumResidualBlocks() == 0) return {};
  const double seconds_left = options.max_seconds - mesh::seconds_since(start);
  if (seconds_left <= 0.0) return {true, 0, RefineTermination::max_seconds, {}};
  return solve(options, problem.problem(), rank, params, seconds_left, std::move(report), warnings);
}

// Each part solved on its own, side by side (TBB; the parts share no parameter), largest
// first: a part converges by its own measure, so easy charts stop after a few steps instead
// of taking as many as the hardest chart needs, and each step factorizes one part's system,
// not the whole model's.
void refine_parts(const mesh::TriMesh& mesh, const Charts& charts, const RefineOptions& options,
                  const std::vector<int>& vertex_rank, Clock::time_point start, std::vector<double>& params,
                  RefineResult& result) {
  const std::vector<std::vector<int>> parts = solve_parts(mesh);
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

// Final check: flip-free and not worse, else the normalized start.
void keep_if_better(const mesh::TriMesh& mesh, const Charts& charts, double w, const std::vector<double>& params,
                    RefineResult& result) {
  result.energy_after = energy_of(mesh, charts, w, params);
  Eigen::MatrixXd Y = charts.X;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (charts.of_vertex[v] < 0) continue;
    Y(v, 0) = params[2 * v];
    Y(v, 1) = params[2 * v + 1];
  }
  result.flipped_after = count_flips(mesh, charts, Y);
  if (result.flipped_after > 0 || !(result.energy_after <= result.energy_before)) {
    result.warnings.push_back("refine_lengths: refined layout had " + std::to_string(result.flipped_after) +
                              " flips and energy " + std::to_string(result.energy_after) + " (start " +
                              std::to_string(result.energy_before) + "); returned the area-normalized input");
    result.termination = RefineTermination::failed;
    Y = charts.X;
    result.energy_after = result.energy_before;
    result.flipped_after = 0;
  }
  result.UV = Y;
}

// The charts whose boundary crosses itself in result.UV.
void check_boundaries(const Charts& charts, RefineResult& result) {
  const mesh::EdgeTopology& topo = charts.topo;
  std::vector<std::vector<std::pair<int, int>>> chart_segments(charts.count);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.is_boundary_edge(e))
      chart_segments[charts.of_face(topo.EF(e, 0))].emplace_back(topo.EV(e, 0), topo.EV(e, 1));
  for (int c = 0; c < charts.count; ++c)
    if (boundary_overlaps(chart_segments[c], result.UV)) result.overlapping_charts.push_back(c);
  result.boundary_self_overlap = !result.overlapping_charts.empty();
  if (result.boundary_self_overlap)
    result.warnings.push_back("refine_lengths: " + std::to_string(result.overlapping_charts.size()) +
                              " charts have a self-overlapping boundary (first: chart " +
                              std::to_string(result.overlapping_charts.front()) + ")");
}

// Refuses a layout that already has flipped triangles: the UV is returned unchanged.
void refuse_flipped(int flipped, RefineResult& result) {
  result.flipped_before = result.flipped_after = flipped;
  result.energy_before = result.energy_after = std::numeric_limits<double>::quiet_NaN();
  result.termination = RefineTermination::refused_flipped_input;
  result.warnings.push_back("refine_lengths: input has " + std::to_string(flipped) +
                            " flipped or collapsed UV triangles; refinement skipped, UV unchanged");
}

RefineResult refine_in_unit_size(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                                 const RefineOptions& options, const std::vector<int>& vertex_rank) {
  const auto start = Clock::now();
  check_input(mesh, UV, options);
  check_vertex_rank(mesh, vertex_rank);
  const int nv = mesh.num_vertices();
  const double w = options.length_weight;
  RefineResult result;
  result.UV = UV;
  if (mesh.num_faces() == 0) {
    result.termination = RefineTermination::converged;
    result.seconds = mesh::seconds_since(start);
    return result;
  }

  Charts charts = face_frames(mesh);
  result.charts = charts.count;
  normalize_areas(mesh, UV, charts);
  const int flipped = count_flips(mesh, charts, charts.X);
  if (flipped > 0) {
    refuse_flipped(flipped, result);
    result.seconds = mesh::seconds_since(start);
    return result;
  }
  if (charts.unscaled_charts > 0)
    result.warnings.push_back("refine_lengths: " + std::to_string(charts.unscaled_charts) +
                              " charts with zero 3D or UV area were not rescaled");

  std::vector<double> params(2 * static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    params[2 * v] = charts.X(v, 0);
    params[2 * v + 1] = charts.X(v, 1);
  }
  result.energy_before = energy_of(mesh, charts, w, params);
  refine_parts(mesh, charts, options, vertex_rank, start, params, result);
  keep_if_better(mesh, charts, w, params, result);
  if (options.check_boundary_overlap) check_boundaries(charts, result);
  result.seconds = mesh::seconds_since(start);
  return result;
}

}  // namespace

// Ceres' trust-region radius and parameter tolerance are absolute, so the solve runs in
// units where the total 3D area is 1 and the UVs are centred: the result is then the same,
// up to that similarity, at any scale and position (issue 8).
RefineResult refine_lengths(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const RefineOptions& options,
                            const std::vector<int>& vertex_rank) {
  const bool indices_valid = cut_mesh.F.size() == 0 || (cut_mesh.F.minCoeff() >= 0 && cut_mesh.F.maxCoeff() < cut_mesh.num_vertices());
  if (cut_mesh.num_faces() == 0 || UV.rows() != cut_mesh.num_vertices() || UV.cols() != 2 || !indices_valid ||
      !cut_mesh.V.allFinite())
    return refine_in_unit_size(cut_mesh, UV, options, vertex_rank);  // its checks name the problem
  const double area = mesh::face_areas(cut_mesh).sum();
  const double unit = area > 0 && std::isfinite(area) ? std::sqrt(area) : 1.0;
  mesh::TriMesh scaled;
  const Eigen::RowVector3d centre = cut_mesh.V.colwise().mean();
  scaled.V = (cut_mesh.V.rowwise() - centre) / unit;
  scaled.F = cut_mesh.F;
  const Eigen::RowVector2d uv_centre = UV.allFinite() ? Eigen::RowVector2d(UV.colwise().mean()) : Eigen::RowVector2d::Zero();
  RefineResult result = refine_in_unit_size(scaled, (UV.rowwise() - uv_centre) / unit, options, vertex_rank);
  if (std::isnan(result.energy_before)) result.UV = UV;  // refused: the input exactly as given
  else result.UV = (result.UV * unit).rowwise() + uv_centre;
  return result;
}

}  // namespace abf
