#include "abf/flatten_angles.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "abf/sparse_cholesky.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/stopwatch.h"

namespace abf {

std::string to_string(Method method) {
  switch (method) {
    case Method::abf: return "abf";
    case Method::lscm: return "lscm";
    case Method::convex: return "convex";
  }
  return "unknown";
}

std::string to_string(AnglesStatus status) {
  switch (status) {
    case AnglesStatus::converged: return "converged";
    case AnglesStatus::iteration_cap: return "iteration cap";
    case AnglesStatus::wandered: return "residual rose twice";
    case AnglesStatus::solver_failure: return "solver failure";
    case AnglesStatus::non_finite_residual: return "non-finite constraint residual";
    case AnglesStatus::non_finite_step: return "non-finite Newton step";
    case AnglesStatus::non_finite_angles: return "non-finite angles";
  }
  return "unknown";
}

namespace {

using mesh::kPi;

std::string scientific(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1e", x);
  return text;
}

struct Constraints {
  double residual = 0.0;
  Eigen::VectorXd tri;    // #F, alpha sums - pi
  Eigen::VectorXd c2;     // 2 per interior vertex: [planarity, wheel]
};

// Constraint values at alpha (log sines in log_sin, 3F).
Constraints constraints(const Eigen::MatrixXi& F, const std::vector<int>& id, int interior,
                        const Eigen::VectorXd& alpha, const Eigen::VectorXd& log_sin) {
  Constraints c;
  const int nf = static_cast<int>(F.rows());
  c.tri.resize(nf);
  c.c2 = Eigen::VectorXd::Zero(2 * interior);
  double worst = 0.0;
  for (int f = 0; f < nf; ++f) {
    c.tri(f) = alpha(3 * f) + alpha(3 * f + 1) + alpha(3 * f + 2) - kPi;
    worst = std::max(worst, std::abs(c.tri(f)) / kPi);
    for (int k = 0; k < 3; ++k) {
      const int i = id[F(f, k)];
      if (i < 0) continue;
      c.c2(2 * i) += alpha(3 * f + k);
      c.c2(2 * i + 1) += log_sin(3 * f + (k + 1) % 3) - log_sin(3 * f + (k + 2) % 3);
    }
  }
  for (int i = 0; i < interior; ++i) {
    c.c2(2 * i) -= 2.0 * kPi;
    worst = std::max(worst, std::abs(c.c2(2 * i)) / (2.0 * kPi));
    worst = std::max(worst, std::abs(c.c2(2 * i + 1)));
  }
  c.residual = worst;
  return c;
}

// Conjugate gradients on A x = b preconditioned by a factorization of a nearby matrix
// (the previous Newton step's), from x. The tolerance is relative to the residual at the
// start, b - A x: x holds the previous multipliers, so what is solved is their change and
// its accuracy follows the Newton step, not the size of the multipliers. Returns false when
// that is not reached within `max_iterations`.
bool preconditioned_cg(const SymmetricSparse& A, const SparseCholesky& preconditioner, const Eigen::VectorXd& b,
                       Eigen::VectorXd& x, double tolerance, int max_iterations, int& iterations) {
  iterations = 0;
  Eigen::VectorXd r = b - multiply(A, x);
  const double target = tolerance * r.norm();
  if (r.norm() == 0.0) return true;
  Eigen::VectorXd z = preconditioner.solve(r);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (iterations = 1; iterations <= max_iterations; ++iterations) {
    const Eigen::VectorXd Ap = multiply(A, p);
    const double pAp = p.dot(Ap);
    if (!(pAp > 0.0)) return false;
    const double step = rz / pAp;
    x += step * p;
    r -= step * Ap;
    if (!x.allFinite()) return false;
    if (r.norm() <= target) return true;
    z = preconditioner.solve(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return false;
}

// What both Newton attempts share: the interior vertices and the target angles.
struct AngleProblem {
  const Eigen::MatrixXi& F;
  int nf = 0;
  double lo = 0.0, hi = 0.0;  // the clamp bounds of beta and alpha
  std::vector<int> id;        // #V: interior vertex number, -1 elsewhere
  int interior = 0;
  Eigen::VectorXd beta;       // 3F targets
};

// Interior vertices (those with a closed fan) carry the planarity and wheel constraints.
// Targets: 3D angles, scaled to 2 pi around interior vertices, clamped.
AngleProblem angle_problem(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, const AbfOptions& options) {
  AngleProblem p{chart.F, chart.num_faces(), options.min_angle, kPi - options.min_angle, {}, 0, {}};
  const Eigen::MatrixXi& F = chart.F;
  p.id.assign(chart.num_vertices(), -1);
  for (int v = 0; v < chart.num_vertices(); ++v)
    if (topo.vertex_corner(v) >= 0 && !topo.boundary_vertex[v]) p.id[v] = p.interior++;
  p.beta = mesh::corner_angles(chart);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(p.interior);
  for (int c = 0; c < 3 * p.nf; ++c)
    if (p.id[F(c / 3, c % 3)] >= 0) sum(p.id[F(c / 3, c % 3)]) += p.beta(c);
  for (int c = 0; c < 3 * p.nf; ++c) {
    const int i = p.id[F(c / 3, c % 3)];
    if (i >= 0 && sum(i) > 0.0) p.beta(c) *= 2.0 * kPi / sum(i);
    if (!std::isfinite(p.beta(c))) p.beta(c) = kPi / 3.0;
    p.beta(c) = std::clamp(p.beta(c), p.lo, p.hi);
  }
  return p;
}

// The multiplier system: 2x2 blocks on the interior-vertex adjacency, its pattern analyzed
// once for both attempts.
struct MultiplierSystem {
  Eigen::MatrixXi edge_nodes;
  BlockPattern pattern;
  SparseCholesky cholesky;
  double cg_iterations_per_factorization = 0.0;

  MultiplierSystem(const mesh::EdgeTopology& topo, const AngleProblem& p, const std::vector<int>& vertex_rank)
      : edge_nodes(unknown_edges(topo.EV, p.id)), pattern(block_pattern(p.interior, edge_nodes)) {
    cholesky.analyze(pattern.matrix, unknown_rank(vertex_rank, p.id, p.interior));
    // What a factorization is worth in CG iterations: its flops over one iteration's (a
    // solve with the factor, 4 per factor nonzero, and a product with the matrix, 4 per
    // stored entry), over the factorization's higher flop rate (dense kernels on
    // supernodes): measured 2.5x the CG's on ogre's 52K-face chart, 1-5x on grids of
    // 10K-500K faces.
    constexpr double kFactorizationFlopRate = 2.0;
    cg_iterations_per_factorization =
        cholesky.factor_flops() /
        (kFactorizationFlopRate * (4.0 * cholesky.factor_nonzeros() + 4.0 * pattern.matrix.nonzeros()) + 1.0);
  }
};

// One face's terms, shared by the assembly and the back substitution. The Lagrangian
// Hessian is diagonal per corner: h = e + wheel, energy e = 2/beta^2, wheel second
// derivatives (d^2/dalpha^2 log sin = -1/sin^2; corner c enters the wheel of F(prev c)
// with + and that of F(next c) with -). Eliminating the triangle constraint needs h
// positive definite only on the face's plane sum(delta alpha) = 0, not per corner:
//   P = Z (Z^T H Z)^-1 Z^T = [[h1+h2, -h2, -h1], [-h2, h0+h2, -h0], [-h1, -h0, h0+h1]] / s,
//   u = H^-1 1 / (1^T H^-1 1) = (h1 h2, h0 h2, h0 h1) / s,   s = h0 h1 + h0 h2 + h1 h2,
// so the step is delta alpha = P (g - J2^T lambda2) - u * (triangle residual). The exact h
// is kept on faces whose plane curvature stays above half the energy's (first attempt
// only, see flatten_angles); otherwise (needles under large wheel multipliers) each
// corner's negative wheel term is clamped to -e/2, which keeps every h >= e/2 > 0: an SPD
// system and a descent step.
struct FaceTerms {
  double P[3][3], u[3], g[3], tri = 0.0;
  int node[3];
};

// Smallest eigenvalue of Z^T H Z for the diagonal H = diag(h), or <= 0.
double plane_curvature(const double h[3]) {
  const double trace = 2.0 * (h[0] + h[1] + h[2]) / 3.0;
  const double det = (h[0] * h[1] + h[0] * h[2] + h[1] * h[2]) / 3.0;
  if (!(trace > 0.0 && det > 0.0)) return 0.0;
  return det / (0.5 * trace + std::sqrt(std::max(0.0, 0.25 * trace * trace - det)));
}

// The face's rows of the constraint Jacobian J2: G[2k] (planarity) and G[2k+1] (wheel) of
// the face's corner k's vertex, over the face's three angles.
using FaceJacobian = double[6][3];
void face_jacobian(const Eigen::VectorXd& cot, int f, FaceJacobian G) {
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) G[2 * k][j] = G[2 * k + 1][j] = 0.0;
    G[2 * k][k] = 1.0;
    G[2 * k + 1][(k + 1) % 3] = cot(3 * f + (k + 1) % 3);
    G[2 * k + 1][(k + 2) % 3] = -cot(3 * f + (k + 2) % 3);
  }
}

// Whether, and why, the Newton iteration stops before the next step.
struct Stop {
  bool stop = false;
  AnglesStatus status = AnglesStatus::converged;
  std::string message;
};

// One Newton solve from alpha = beta; exact_where_convex: see FaceTerms.
class NewtonSolve {
 public:
  NewtonSolve(const AngleProblem& problem, const mesh::EdgeTopology& topo, const AbfOptions& options,
              MultiplierSystem& system, bool exact_where_convex)
      : p_(problem), topo_(topo), options_(options), system_(system), exact_where_convex_(exact_where_convex),
        alpha_(problem.beta), log_sin_(3 * problem.nf), cot_(3 * problem.nf),
        wheel_multiplier_(Eigen::VectorXd::Zero(problem.interior)),
        previous_lambda2_(Eigen::VectorXd::Zero(2 * problem.interior)), best_alpha_(alpha_) {}

  AnglesResult run(double progress_share);

 private:
  Stop check(const Constraints& C, int iteration, AnglesResult& result);
  void hessian_parts(int f, double e[3], double wheel[3]) const;
  FaceTerms face_terms(int f, const Constraints& C) const;
  Eigen::VectorXd assemble(const Constraints& C);
  void scatter_face(int f, const FaceTerms& t, Eigen::VectorXd& rhs);
  Eigen::VectorXd solve_multipliers(const Eigen::VectorXd& rhs, AnglesResult& result);
  bool step(const Constraints& C, const Eigen::VectorXd& lambda2);
  void report_progress(double progress_share, int iteration) const;
  void update_trig();

  const AngleProblem& p_;
  const mesh::EdgeTopology& topo_;
  const AbfOptions& options_;
  MultiplierSystem& system_;
  const bool exact_where_convex_;

  Eigen::VectorXd alpha_, log_sin_, cot_;
  Eigen::VectorXd wheel_multiplier_;
  // Factorization reuse: CG on the current system preconditioned by the last factorization
  // needs a few cheap solves where a new factorization costs O(n^1.5).
  bool factorized_ = false;
  // A CG solve that took more iterations than a factorization is worth makes the next step
  // refactorize; the step after that tries CG again. Where the Newton iteration converges
  // only linearly (ogre's 52K-face chart: 6 CG iterations per step after a factorization,
  // rising to the cap of 25, at 7.5 ms each against a 65 ms factorization) CG would
  // otherwise cost the most. Counted, not timed, so that reruns give identical results.
  bool refactorize_next_ = false;
  Eigen::VectorXd previous_lambda2_;
  // alpha = beta is the unconstrained minimum (E = 0): feasible there means optimal, so
  // the step criterion starts satisfied.
  double last_step_ = 0.0;
  // Full Newton steps without a merit function: on a hard chart the iterates can drift away
  // from feasibility for a while, so an unconverged solve hands out its most feasible one.
  Eigen::VectorXd best_alpha_;
  double best_residual_ = std::numeric_limits<double>::infinity();
  int best_iteration_ = 0;
};

constexpr double kWanderResidual = 1e-2;

AnglesResult NewtonSolve::run(double progress_share) {
  AnglesResult result;
  for (int iteration = 0;; ++iteration) {
    update_trig();
    const Constraints C = constraints(p_.F, p_.id, p_.interior, alpha_, log_sin_);
    const Stop stop = check(C, iteration, result);
    if (stop.stop) {
      result.status = stop.status;
      result.converged = stop.status == AnglesStatus::converged;
      result.failure = stop.message;
      break;
    }
    const Eigen::VectorXd rhs = assemble(C);
    Eigen::VectorXd lambda2;
    try {
      lambda2 = solve_multipliers(rhs, result);
    } catch (const mesh::SolverFailure& e) {
      result.status = AnglesStatus::solver_failure;
      result.failure = e.what();
      break;
    }
    if (!step(C, lambda2)) {
      result.status = AnglesStatus::non_finite_step;
      result.failure = to_string(result.status);
      break;
    }
    for (int i = 0; i < p_.interior; ++i) wheel_multiplier_(i) = lambda2(2 * i + 1);
    report_progress(progress_share, iteration);
  }
  if (!result.converged && best_residual_ < result.residual) {
    alpha_ = best_alpha_;
    result.residual = best_residual_;
    result.failure += "; kept step " + std::to_string(best_iteration_) + ", residual " + scientific(best_residual_);
  }
  result.corner_angles = std::move(alpha_);
  return result;
}

void NewtonSolve::update_trig() {
  for (int c = 0; c < 3 * p_.nf; ++c) {
    const double s = std::sin(alpha_(c));
    log_sin_(c) = std::log(s);
    cot_(c) = std::cos(alpha_(c)) / s;
  }
}

// Records the residual at this iterate and decides whether to stop before stepping.
Stop NewtonSolve::check(const Constraints& C, int iteration, AnglesResult& result) {
  result.residual_history.push_back(C.residual);
  result.residual = C.residual;
  result.iterations = iteration;
  result.last_step = last_step_;
  if (!std::isfinite(C.residual))
    return {true, AnglesStatus::non_finite_residual, to_string(AnglesStatus::non_finite_residual)};
  if (C.residual < best_residual_) {
    best_residual_ = C.residual;
    best_alpha_ = alpha_;
    best_iteration_ = iteration;
  }
  if (C.residual < options_.tolerance && last_step_ < options_.step_tolerance) return {true, AnglesStatus::converged, ""};
  if (iteration >= options_.max_iterations)
    return {true, AnglesStatus::iteration_cap,
            to_string(AnglesStatus::iteration_cap) + " " + std::to_string(options_.max_iterations) +
                " reached, residual " + scientific(C.residual)};
  // Near feasibility a converging Newton iteration does not lose it twice in a row: the
  // mixed Hessian is wandering, and the clamped attempt takes over.
  const std::vector<double>& history = result.residual_history;
  const size_t n = history.size();
  if (exact_where_convex_ && n >= 3 && history[n - 3] < kWanderResidual && history[n - 2] > history[n - 3] &&
      history[n - 1] > history[n - 2])
    return {true, AnglesStatus::wandered, to_string(AnglesStatus::wandered) + " below " + scientific(kWanderResidual)};
  return {};
}

// Energy and wheel parts of one face's diagonal Hessian.
void NewtonSolve::hessian_parts(int f, double e[3], double wheel[3]) const {
  for (int k = 0; k < 3; ++k) {
    const int c = 3 * f + k;
    e[k] = 2.0 / (p_.beta(c) * p_.beta(c));
    const int ip = p_.id[p_.F(f, (k + 2) % 3)], in = p_.id[p_.F(f, (k + 1) % 3)];
    const double inv_sin2 = 1.0 + cot_(c) * cot_(c);
    wheel[k] = 0.0;
    if (ip >= 0) wheel[k] -= wheel_multiplier_(ip) * inv_sin2;
    if (in >= 0) wheel[k] += wheel_multiplier_(in) * inv_sin2;
  }
}

FaceTerms NewtonSolve::face_terms(int f, const Constraints& C) const {
  FaceTerms t;
  t.tri = C.tri(f);
  double e[3], wheel[3], h[3];
  hessian_parts(f, e, wheel);
  for (int k = 0; k < 3; ++k) {
    const int c = 3 * f + k;
    t.g[k] = -e[k] * (alpha_(c) - p_.beta(c));
    t.node[k] = p_.id[p_.F(f, k)];
    h[k] = e[k] + wheel[k];
  }
  // h >= e/2 per corner already bounds the plane's curvature by half the energy's.
  const bool per_corner = wheel[0] >= -0.5 * e[0] && wheel[1] >= -0.5 * e[1] && wheel[2] >= -0.5 * e[2];
  if (!exact_where_convex_ || !(per_corner || plane_curvature(h) >= 0.5 * plane_curvature(e)))
    for (int k = 0; k < 3; ++k) h[k] = e[k] + std::max(wheel[k], -0.5 * e[k]);
  const double s = h[0] * h[1] + h[0] * h[2] + h[1] * h[2];
  for (int k = 0; k < 3; ++k) {
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    t.P[k][k] = (h[k1] + h[k2]) / s;
    t.P[k1][k2] = t.P[k2][k1] = -h[k] / s;
    t.u[k] = h[k1] * h[k2] / s;
  }
  return t;
}

// The multiplier system J2 P J2^T lambda2 = rhs, into system_.pattern; returns rhs.
Eigen::VectorXd NewtonSolve::assemble(const Constraints& C) {
  std::fill(system_.pattern.matrix.value.begin(), system_.pattern.matrix.value.end(), 0.0);
  Eigen::VectorXd rhs = C.c2;  // J2 (P g - u tri) - b2 with b2 = -C2; the J2 part is added below
  for (int f = 0; f < p_.nf; ++f) scatter_face(f, face_terms(f, C), rhs);
  return rhs;
}

// One face's share of the right-hand side, J2 (P g - u tri), and of the local Schur
// complement G P G^T, scattered into 2x2 blocks.
void NewtonSolve::scatter_face(int f, const FaceTerms& t, Eigen::VectorXd& rhs) {
  double G[6][3], PG[3][6];
  face_jacobian(cot_, f, G);
  const int* node = t.node;
  for (int i = 0; i < 3; ++i)
    for (int r = 0; r < 6; ++r) PG[i][r] = t.P[i][0] * G[r][0] + t.P[i][1] * G[r][1] + t.P[i][2] * G[r][2];
  for (int k = 0; k < 3; ++k) {
    if (node[k] < 0) continue;
    for (int s = 0; s < 2; ++s) {
      const int r = 2 * k + s;
      rhs(2 * node[k] + s) += PG[0][r] * t.g[0] + PG[1][r] * t.g[1] + PG[2][r] * t.g[2] -
                              (G[r][0] * t.u[0] + G[r][1] * t.u[1] + G[r][2] * t.u[2]) * t.tri;
    }
  }
  auto local = [&](int a, int b) {
    Eigen::Matrix2d B;
    for (int s = 0; s < 2; ++s)
      for (int t = 0; t < 2; ++t) {
        const int r = 2 * a + s, u = 2 * b + t;
        B(s, t) = G[r][0] * PG[0][u] + G[r][1] * PG[1][u] + G[r][2] * PG[2][u];
      }
    return B;
  };
  BlockPattern& pattern = system_.pattern;
  for (int k = 0; k < 3; ++k) {
    if (node[k] < 0) continue;
    add_node_block(pattern, node[k], local(k, k));
    const int k1 = (k + 1) % 3;
    if (node[k1] < 0) continue;
    const int e = topo_.FE(f, k);
    if (system_.edge_nodes(e, 0) == node[k])
      add_edge_block(pattern, system_.edge_nodes, e, local(k, k1));
    else
      add_edge_block(pattern, system_.edge_nodes, e, local(k1, k));
  }
}

// lambda2 by CG preconditioned with the last factorization, or by a new factorization.
// Throws mesh::SolverFailure when the system cannot be factorized.
Eigen::VectorXd NewtonSolve::solve_multipliers(const Eigen::VectorXd& rhs, AnglesResult& result) {
  constexpr double kCgTolerance = 1e-8;  // residual of the multiplier change, relative to the start
  constexpr int kCgMaxIterations = 25;    // beyond this, refactorize
  const SymmetricSparse& A = system_.pattern.matrix;
  Eigen::VectorXd lambda2;
  bool solved = false;
  if (options_.reuse_factorization && factorized_ && !refactorize_next_) {
    lambda2 = previous_lambda2_;
    int cg_iterations = 0;
    solved = preconditioned_cg(A, system_.cholesky, rhs, lambda2, kCgTolerance, kCgMaxIterations, cg_iterations);
    refactorize_next_ = cg_iterations > system_.cg_iterations_per_factorization;
    result.cg_iterations += cg_iterations;
  }
  if (!solved) {
    system_.cholesky.factorize(A);
    refactorize_next_ = false;
    factorized_ = true;
    ++result.factorizations;
    // The change from the previous multipliers, for the same reason as in the CG.
    lambda2 = previous_lambda2_ + system_.cholesky.solve(rhs - multiply(A, previous_lambda2_));
  }
  previous_lambda2_ = lambda2;
  return lambda2;
}

// Back substitution: delta alpha = P (g - J2^T lambda2) - u tri per face, then the clamp.
// False when a step is not finite.
bool NewtonSolve::step(const Constraints& C, const Eigen::VectorXd& lambda2) {
  last_step_ = 0.0;
  bool finite = true;
  for (int f = 0; f < p_.nf; ++f) {
    const FaceTerms t = face_terms(f, C);
    // g - J2^T lambda2 restricted to this face's corners.
    double r[3] = {t.g[0], t.g[1], t.g[2]};
    for (int k = 0; k < 3; ++k) {
      if (t.node[k] < 0) continue;
      const double plan = lambda2(2 * t.node[k]), wheel = lambda2(2 * t.node[k] + 1);
      r[k] -= plan;
      r[(k + 1) % 3] -= wheel * cot_(3 * f + (k + 1) % 3);
      r[(k + 2) % 3] += wheel * cot_(3 * f + (k + 2) % 3);
    }
    for (int k = 0; k < 3; ++k) {
      const int c = 3 * f + k;
      const double step = t.P[k][0] * r[0] + t.P[k][1] * r[1] + t.P[k][2] * r[2] - t.u[k] * t.tri;
      if (!std::isfinite(step)) finite = false;
      last_step_ = std::max(last_step_, std::abs(step));
      alpha_(c) = std::clamp(alpha_(c) + step, p_.lo, p_.hi);
    }
  }
  return finite;
}

void NewtonSolve::report_progress(double progress_share, int iteration) const {
  if (options_.progress &&
      !options_.progress(std::min(1.0, progress_share * (iteration + 1.0) / std::max(1, options_.max_iterations) +
                                           (1.0 - progress_share))))
    throw mesh::SolverFailure("abf::flatten_angles: cancelled");
}

// First with the exact Hessian on convex faces (quadratic convergence on most charts).
// When that attempt wanders (on charts with many needles, as on ogre, its residual can
// climb from 1e-5 to 1e-3 over 40 steps) or fails, again with every negative wheel term
// clamped, keeping the converged or more feasible one. Reaching the cap is not redone:
// there both attempts converge linearly to about the same residual.
AnglesResult solve_with_fallback(const AngleProblem& problem, const mesh::EdgeTopology& topo,
                                 const AbfOptions& options, MultiplierSystem& system) {
  AnglesResult result = NewtonSolve(problem, topo, options, system, true).run(1.0);
  if (result.converged || result.status == AnglesStatus::iteration_cap) return result;
  AnglesResult clamped = NewtonSolve(problem, topo, options, system, false).run(0.0);
  const int factorizations = result.factorizations + clamped.factorizations;
  const int cg_iterations = result.cg_iterations + clamped.cg_iterations;
  const int steps = result.iterations + clamped.iterations;
  if (clamped.converged || clamped.residual <= result.residual) result = std::move(clamped);
  result.discarded_steps = steps - result.iterations;
  result.factorizations = factorizations;
  result.cg_iterations = cg_iterations;
  return result;
}

// The returned angles (never NaN: the targets instead), their energy and clamp count.
void finish(const AngleProblem& problem, AnglesResult& result) {
  Eigen::VectorXd alpha = std::move(result.corner_angles);
  if (!alpha.allFinite()) {
    alpha = problem.beta;
    result.converged = false;
    if (result.failure.empty()) {
      result.status = AnglesStatus::non_finite_angles;
      result.failure = to_string(result.status);
    }
  }
  result.energy = ((alpha - problem.beta).array() / problem.beta.array()).square().sum();
  for (int c = 0; c < 3 * problem.nf; ++c)
    if (alpha(c) <= problem.lo || alpha(c) >= problem.hi) ++result.clamped_angles;
  result.corner_angles = std::move(alpha);
  result.target_angles = problem.beta;
}

}  // namespace

AnglesResult flatten_angles(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                            const AbfOptions& options, const std::vector<int>& vertex_rank) {
  const auto start = std::chrono::steady_clock::now();
  if (chart.num_faces() == 0) throw mesh::InvalidInput("abf::flatten_angles: chart has no faces");
  const AngleProblem problem = angle_problem(chart, topo, options);
  MultiplierSystem system(topo, problem, vertex_rank);
  AnglesResult result = solve_with_fallback(problem, topo, options, system);
  result.interior_vertices = problem.interior;
  result.factor_nonzeros = system.cholesky.factor_nonzeros();
  finish(problem, result);
  result.seconds = mesh::seconds_since(start);
  return result;
}

}  // namespace abf
