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

}  // namespace

AnglesResult flatten_angles(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                            const AbfOptions& options, const std::vector<int>& vertex_rank) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXi& F = chart.F;
  const int nf = chart.num_faces(), nv = chart.num_vertices();
  if (nf == 0) throw mesh::InvalidInput("abf::flatten_angles: chart has no faces");
  const double lo = options.min_angle, hi = kPi - options.min_angle;

  // Interior vertices (those with a closed fan) carry the planarity and wheel constraints.
  std::vector<int> id(nv, -1);
  int interior = 0;
  for (int v = 0; v < nv; ++v)
    if (topo.vertex_corner(v) >= 0 && !topo.boundary_vertex[v]) id[v] = interior++;

  // Targets: 3D angles, scaled to 2 pi around interior vertices, clamped.
  Eigen::VectorXd beta = mesh::corner_angles(chart);
  {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(interior);
    for (int c = 0; c < 3 * nf; ++c)
      if (id[F(c / 3, c % 3)] >= 0) sum(id[F(c / 3, c % 3)]) += beta(c);
    for (int c = 0; c < 3 * nf; ++c) {
      const int i = id[F(c / 3, c % 3)];
      if (i >= 0 && sum(i) > 0.0) beta(c) *= 2.0 * kPi / sum(i);
      if (!std::isfinite(beta(c))) beta(c) = kPi / 3.0;
      beta(c) = std::clamp(beta(c), lo, hi);
    }
  }

  // Multiplier system pattern: 2x2 blocks on interior-vertex adjacency.
  const Eigen::MatrixXi edge_nodes = unknown_edges(topo.EV, id);
  BlockPattern pattern = block_pattern(interior, edge_nodes);
  SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix, unknown_rank(vertex_rank, id, interior));

  // What a factorization is worth in CG iterations: its flops over one iteration's (a solve
  // with the factor, 4 per factor nonzero, and a product with the matrix, 4 per stored entry),
  // over the factorization's higher flop rate (dense kernels on supernodes): measured 2.5x the
  // CG's on ogre's 52K-face chart, 1-5x on grids of 10K-500K faces.
  constexpr double kFactorizationFlopRate = 2.0;
  const double cg_iterations_per_factorization =
      cholesky.factor_flops() /
      (kFactorizationFlopRate * (4.0 * cholesky.factor_nonzeros() + 4.0 * pattern.matrix.nonzeros()) + 1.0);

  constexpr double kWanderResidual = 1e-2;
  // One Newton solve from alpha = beta; exact_where_convex: see face_terms.
  auto newton = [&](bool exact_where_convex, double progress_share) {
    AnglesResult result;
    Eigen::VectorXd alpha = beta;
    Eigen::VectorXd log_sin(3 * nf), cot(3 * nf);
    Eigen::VectorXd wheel_multiplier = Eigen::VectorXd::Zero(interior);
    auto update_trig = [&] {
      for (int c = 0; c < 3 * nf; ++c) {
        const double s = std::sin(alpha(c));
        log_sin(c) = std::log(s);
        cot(c) = std::cos(alpha(c)) / s;
      }
    };

    // Factorization reuse: CG on the current system preconditioned by the last factorization
    // needs a few cheap solves where a new factorization costs O(n^1.5).
    constexpr double kCgTolerance = 1e-8;  // residual of the multiplier change, relative to the start
    constexpr int kCgMaxIterations = 25;    // beyond this, refactorize
    bool factorized = false;
    // A CG solve that took more iterations than a factorization is worth makes the next step
    // refactorize; the step after that tries CG again. Where the Newton iteration converges
    // only linearly (ogre's 52K-face chart: 6 CG iterations per step after a factorization,
    // rising to the cap of 25, at 7.5 ms each against a 65 ms factorization) CG would
    // otherwise cost the most. Counted, not timed, so that reruns give identical results.
    bool refactorize_next = false;
    Eigen::VectorXd previous_lambda2 = Eigen::VectorXd::Zero(2 * interior);

    // alpha = beta is the unconstrained minimum (E = 0): feasible there means optimal, so
    // the step criterion starts satisfied.
    double last_step = 0.0;
    // Full Newton steps without a merit function: on a hard chart the iterates can drift away
    // from feasibility for a while, so an unconverged solve hands out its most feasible one.
    Eigen::VectorXd best_alpha = alpha;
    double best_residual = std::numeric_limits<double>::infinity();
    int best_iteration = 0;
    for (int iteration = 0;; ++iteration) {
      update_trig();
      const Constraints C = constraints(F, id, interior, alpha, log_sin);
      result.residual_history.push_back(C.residual);
      result.residual = C.residual;
      result.iterations = iteration;
      result.last_step = last_step;
      if (!std::isfinite(C.residual)) {
        result.failure = "non-finite constraint residual";
        break;
      }
      if (C.residual < best_residual) {
        best_residual = C.residual;
        best_alpha = alpha;
        best_iteration = iteration;
      }
      if (C.residual < options.tolerance && last_step < options.step_tolerance) {
        result.converged = true;
        break;
      }
      if (iteration >= options.max_iterations) {
        result.failure = "iteration cap " + std::to_string(options.max_iterations) + " reached, residual " +
                         scientific(C.residual);
        break;
      }
      // Near feasibility a converging Newton iteration does not lose it twice in a row: the
      // mixed Hessian is wandering, and the clamped attempt takes over.
      const size_t n = result.residual_history.size();
      if (exact_where_convex && n >= 3 && result.residual_history[n - 3] < kWanderResidual &&
          result.residual_history[n - 2] > result.residual_history[n - 3] &&
          result.residual_history[n - 1] > result.residual_history[n - 2]) {
        result.failure = "residual rose twice below " + scientific(kWanderResidual);
        break;
      }

      // One face's terms, shared by the assembly and the back substitution. The Lagrangian
      // Hessian is diagonal per corner: h = e + wheel, energy e = 2/beta^2, wheel second
      // derivatives (d^2/dalpha^2 log sin = -1/sin^2; corner c enters the wheel of F(prev c)
      // with + and that of F(next c) with -). Eliminating the triangle constraint needs h
      // positive definite only on the face's plane sum(delta alpha) = 0, not per corner:
      //   P = Z (Z^T H Z)^-1 Z^T = [[h1+h2, -h2, -h1], [-h2, h0+h2, -h0], [-h1, -h0, h0+h1]] / s,
      //   u = H^-1 1 / (1^T H^-1 1) = (h1 h2, h0 h2, h0 h1) / s,   s = h0 h1 + h0 h2 + h1 h2,
      // so the step is delta alpha = P (g - J2^T lambda2) - u * (triangle residual). The exact h
      // is kept on faces whose plane curvature stays above half the energy's (first attempt
      // only, see below); otherwise (needles under large wheel multipliers) each corner's
      // negative wheel term is clamped to -e/2, which keeps every h >= e/2 > 0: an SPD system
      // and a descent step.
      struct FaceTerms {
        double P[3][3], u[3], g[3], tri = 0.0;
        int node[3];
      };
      auto plane_curvature = [](const double h[3]) {  // smallest eigenvalue of Z^T H Z, or <= 0
        const double trace = 2.0 * (h[0] + h[1] + h[2]) / 3.0;
        const double det = (h[0] * h[1] + h[0] * h[2] + h[1] * h[2]) / 3.0;
        if (!(trace > 0.0 && det > 0.0)) return 0.0;
        return det / (0.5 * trace + std::sqrt(std::max(0.0, 0.25 * trace * trace - det)));
      };
      // Energy and wheel parts of one face's diagonal Hessian.
      auto hessian_parts = [&](int f, double e[3], double wheel[3]) {
        for (int k = 0; k < 3; ++k) {
          const int c = 3 * f + k;
          e[k] = 2.0 / (beta(c) * beta(c));
          const int ip = id[F(f, (k + 2) % 3)], in = id[F(f, (k + 1) % 3)];
          const double inv_sin2 = 1.0 + cot(c) * cot(c);
          wheel[k] = 0.0;
          if (ip >= 0) wheel[k] -= wheel_multiplier(ip) * inv_sin2;
          if (in >= 0) wheel[k] += wheel_multiplier(in) * inv_sin2;
        }
      };
      auto face_terms = [&](int f) {
        FaceTerms t;
        t.tri = C.tri(f);
        double e[3], wheel[3], h[3];
        hessian_parts(f, e, wheel);
        for (int k = 0; k < 3; ++k) {
          const int c = 3 * f + k;
          t.g[k] = -e[k] * (alpha(c) - beta(c));
          t.node[k] = id[F(f, k)];
          h[k] = e[k] + wheel[k];
        }
        // h >= e/2 per corner already bounds the plane's curvature by half the energy's.
        const bool per_corner = wheel[0] >= -0.5 * e[0] && wheel[1] >= -0.5 * e[1] && wheel[2] >= -0.5 * e[2];
        if (!exact_where_convex || !(per_corner || plane_curvature(h) >= 0.5 * plane_curvature(e)))
          for (int k = 0; k < 3; ++k) h[k] = e[k] + std::max(wheel[k], -0.5 * e[k]);
        const double s = h[0] * h[1] + h[0] * h[2] + h[1] * h[2];
        for (int k = 0; k < 3; ++k) {
          const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
          t.P[k][k] = (h[k1] + h[k2]) / s;
          t.P[k1][k2] = t.P[k2][k1] = -h[k] / s;
          t.u[k] = h[k1] * h[k2] / s;
        }
        return t;
      };

      std::fill(pattern.matrix.value.begin(), pattern.matrix.value.end(), 0.0);
      Eigen::VectorXd rhs = C.c2;  // J2 (P g - u tri) - b2 with b2 = -C2; the J2 part is added below
      double G[6][3], PG[3][6];
      for (int f = 0; f < nf; ++f) {
        const FaceTerms t = face_terms(f);
        const int* node = t.node;
        for (int k = 0; k < 3; ++k) {
          for (int j = 0; j < 3; ++j) G[2 * k][j] = G[2 * k + 1][j] = 0.0;
          G[2 * k][k] = 1.0;
          G[2 * k + 1][(k + 1) % 3] = cot(3 * f + (k + 1) % 3);
          G[2 * k + 1][(k + 2) % 3] = -cot(3 * f + (k + 2) % 3);
        }
        for (int i = 0; i < 3; ++i)
          for (int r = 0; r < 6; ++r) PG[i][r] = t.P[i][0] * G[r][0] + t.P[i][1] * G[r][1] + t.P[i][2] * G[r][2];
        // Right-hand side: J2 (P g - u tri).
        for (int k = 0; k < 3; ++k) {
          if (node[k] < 0) continue;
          for (int s = 0; s < 2; ++s) {
            const int r = 2 * k + s;
            rhs(2 * node[k] + s) += PG[0][r] * t.g[0] + PG[1][r] * t.g[1] + PG[2][r] * t.g[2] -
                                    (G[r][0] * t.u[0] + G[r][1] * t.u[1] + G[r][2] * t.u[2]) * t.tri;
          }
        }
        // Local Schur complement G P G^T, scattered into 2x2 blocks.
        auto local = [&](int a, int b) {
          Eigen::Matrix2d B;
          for (int s = 0; s < 2; ++s)
            for (int t = 0; t < 2; ++t) {
              const int r = 2 * a + s, u = 2 * b + t;
              B(s, t) = G[r][0] * PG[0][u] + G[r][1] * PG[1][u] + G[r][2] * PG[2][u];
            }
          return B;
        };
        for (int k = 0; k < 3; ++k) {
          if (node[k] < 0) continue;
          add_node_block(pattern, node[k], local(k, k));
          const int k1 = (k + 1) % 3;
          if (node[k1] < 0) continue;
          const int e = topo.FE(f, k);
          if (edge_nodes(e, 0) == node[k])
            add_edge_block(pattern, edge_nodes, e, local(k, k1));
          else
            add_edge_block(pattern, edge_nodes, e, local(k1, k));
        }
      }

      Eigen::VectorXd lambda2;
      try {
        bool solved = false;
        if (options.reuse_factorization && factorized && !refactorize_next) {
          lambda2 = previous_lambda2;
          int cg_iterations = 0;
          solved = preconditioned_cg(pattern.matrix, cholesky, rhs, lambda2, kCgTolerance, kCgMaxIterations,
                                     cg_iterations);
          refactorize_next = cg_iterations > cg_iterations_per_factorization;
          result.cg_iterations += cg_iterations;
        }
        if (!solved) {
          cholesky.factorize(pattern.matrix);
          refactorize_next = false;
          factorized = true;
          ++result.factorizations;
          // The change from the previous multipliers, for the same reason as in the CG.
          lambda2 = previous_lambda2 + cholesky.solve(rhs - multiply(pattern.matrix, previous_lambda2));
        }
        previous_lambda2 = lambda2;
      } catch (const mesh::SolverFailure& e) {
        result.failure = e.what();
        break;
      }

      // Back substitution: delta alpha = P (g - J2^T lambda2) - u tri per face.
      last_step = 0.0;
      bool finite = true;
      for (int f = 0; f < nf; ++f) {
        const FaceTerms t = face_terms(f);
        // g - J2^T lambda2 restricted to this face's corners.
        double r[3] = {t.g[0], t.g[1], t.g[2]};
        for (int k = 0; k < 3; ++k) {
          if (t.node[k] < 0) continue;
          const double plan = lambda2(2 * t.node[k]), wheel = lambda2(2 * t.node[k] + 1);
          r[k] -= plan;
          r[(k + 1) % 3] -= wheel * cot(3 * f + (k + 1) % 3);
          r[(k + 2) % 3] += wheel * cot(3 * f + (k + 2) % 3);
        }
        for (int k = 0; k < 3; ++k) {
          const int c = 3 * f + k;
          const double step = t.P[k][0] * r[0] + t.P[k][1] * r[1] + t.P[k][2] * r[2] - t.u[k] * t.tri;
          if (!std::isfinite(step)) finite = false;
          last_step = std::max(last_step, std::abs(step));
          alpha(c) = std::clamp(alpha(c) + step, lo, hi);
        }
      }
      if (!finite) {
        result.failure = "non-finite Newton step";
        break;
      }
      for (int i = 0; i < interior; ++i) wheel_multiplier(i) = lambda2(2 * i + 1);

      if (options.progress &&
          !options.progress(std::min(1.0, progress_share * (iteration + 1.0) / std::max(1, options.max_iterations) +
                                              (1.0 - progress_share))))
        throw mesh::SolverFailure("abf::flatten_angles: cancelled");
    }

    if (!result.converged && best_residual < result.residual) {
      alpha = best_alpha;
      result.residual = best_residual;
      result.failure += "; kept step " + std::to_string(best_iteration) + ", residual " + scientific(best_residual);
    }
    result.corner_angles = std::move(alpha);
    return result;
  };

  // First with the exact Hessian on convex faces (quadratic convergence on most charts).
  // When that attempt wanders (on charts with many needles, as on ogre, its residual can
  // climb from 1e-5 to 1e-3 over 40 steps) or fails, again with every negative wheel term
  // clamped, keeping the converged or more feasible one. Reaching the cap is not redone:
  // there both attempts converge linearly to about the same residual.
  AnglesResult result = newton(true, 1.0);
  if (!result.converged && result.failure.rfind("iteration cap", 0) != 0) {
    AnglesResult clamped = newton(false, 0.0);
    const int factorizations = result.factorizations + clamped.factorizations;
    const int cg_iterations = result.cg_iterations + clamped.cg_iterations;
    const int steps = result.iterations + clamped.iterations;
    if (clamped.converged || clamped.residual <= result.residual) result = std::move(clamped);
    result.discarded_steps = steps - result.iterations;
    result.factorizations = factorizations;
    result.cg_iterations = cg_iterations;
  }
  result.interior_vertices = interior;
  result.factor_nonzeros = cholesky.factor_nonzeros();
  Eigen::VectorXd alpha = std::move(result.corner_angles);
  if (!alpha.allFinite()) {  // never hand out NaN: fall back to the targets
    alpha = beta;
    result.converged = false;
    if (result.failure.empty()) result.failure = "non-finite angles";
  }
  result.energy = ((alpha - beta).array() / beta.array()).square().sum();
  for (int c = 0; c < 3 * nf; ++c)
    if (alpha(c) <= lo || alpha(c) >= hi) ++result.clamped_angles;
  result.corner_angles = std::move(alpha);
  result.target_angles = std::move(beta);
  result.seconds = mesh::seconds_since(start);
  return result;
}

}  // namespace abf
