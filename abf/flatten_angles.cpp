#include "abf/flatten_angles.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "abf/sparse_cholesky.h"
#include "seams/errors.h"
#include "seams/geometry.h"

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

using seams::kPi;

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
// (the previous Newton step's), from x. Returns false when the relative residual does
// not reach `tolerance` within `max_iterations`.
bool preconditioned_cg(const SymmetricSparse& A, const SparseCholesky& preconditioner, const Eigen::VectorXd& b,
                       Eigen::VectorXd& x, double tolerance, int max_iterations, int& iterations) {
  const double b_norm = b.norm();
  iterations = 0;
  if (b_norm == 0.0) {
    x.setZero();
    return true;
  }
  Eigen::VectorXd r = b - multiply(A, x);
  if (r.norm() <= tolerance * b_norm) return true;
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
    if (r.norm() <= tolerance * b_norm) return true;
    z = preconditioner.solve(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return false;
}

}  // namespace

AnglesResult flatten_angles(const seams::TriMesh& chart, const seams::EdgeTopology& topo,
                            const AbfOptions& options, const std::vector<int>& vertex_rank) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXi& F = chart.F;
  const int nf = chart.num_faces(), nv = chart.num_vertices();
  if (nf == 0) throw seams::InvalidInput("abf::flatten_angles: chart has no faces");
  const double lo = options.min_angle, hi = kPi - options.min_angle;

  // Interior vertices (those with a closed fan) carry the planarity and wheel constraints.
  std::vector<int> id(nv, -1);
  int interior = 0;
  for (int v = 0; v < nv; ++v)
    if (topo.vertex_corner(v) >= 0 && !topo.boundary_vertex[v]) id[v] = interior++;

  AnglesResult result;
  result.interior_vertices = interior;

  // Targets: 3D angles, scaled to 2 pi around interior vertices, clamped.
  Eigen::VectorXd beta = seams::corner_angles(chart);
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
  Eigen::VectorXd alpha = beta;

  // Multiplier system pattern: 2x2 blocks on interior-vertex adjacency.
  const Eigen::MatrixXi edge_nodes = unknown_edges(topo.EV, id);
  BlockPattern pattern = block_pattern(interior, edge_nodes);
  SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix, unknown_rank(vertex_rank, id, interior));
  result.factor_nonzeros = cholesky.factor_nonzeros();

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
  constexpr double kCgTolerance = 1e-12;  // relative residual of the multiplier system
  constexpr int kCgMaxIterations = 25;    // beyond this, refactorize
  bool factorized = false;
  Eigen::VectorXd previous_lambda2 = Eigen::VectorXd::Zero(2 * interior);

  // alpha = beta is the unconstrained minimum (E = 0): feasible there means optimal, so
  // the step criterion starts satisfied.
  double last_step = 0.0;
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
    if (C.residual < options.tolerance && last_step < options.step_tolerance) {
      result.converged = true;
      break;
    }
    if (iteration >= options.max_iterations) {
      result.failure = "iteration cap " + std::to_string(options.max_iterations) +
                       " reached, residual " + std::to_string(C.residual);
      break;
    }

    // Per-corner diagonal Hessian h, its inverse d and the energy gradient g.
    // Wheel second derivatives: d^2/dalpha^2 log sin = -1/sin^2; corner c enters the
    // wheel of F(prev c) with + and that of F(next c) with -.
    auto hessian = [&](int f, int k) {
      const int c = 3 * f + k;
      const double w = 1.0 / (beta(c) * beta(c));
      double h = 2.0 * w;
      const int ip = id[F(f, (k + 2) % 3)], in = id[F(f, (k + 1) % 3)];
      const double inv_sin2 = 1.0 + cot(c) * cot(c);
      double wheel = 0.0;
      if (ip >= 0) wheel -= wheel_multiplier(ip) * inv_sin2;
      if (in >= 0) wheel += wheel_multiplier(in) * inv_sin2;
      h += std::max(wheel, -w);  // keep h >= w > 0: SPD system, a descent step
      return h;
    };

    // One face's terms, shared by the assembly and the back substitution: inverse Hessian
    // d, energy gradient g, q = sum d, r1 = triangle residual + d . g, interior node ids.
    struct FaceTerms {
      double d[3], g[3], q = 0.0, r1 = 0.0;
      int node[3];
    };
    auto face_terms = [&](int f) {
      FaceTerms t;
      t.r1 = C.tri(f);
      for (int k = 0; k < 3; ++k) {
        const int c = 3 * f + k;
        t.d[k] = 1.0 / hessian(f, k);
        t.g[k] = -2.0 * (alpha(c) - beta(c)) / (beta(c) * beta(c));
        t.q += t.d[k];
        t.r1 += t.d[k] * t.g[k];
        t.node[k] = id[F(f, k)];
      }
      return t;
    };

    std::fill(pattern.matrix.value.begin(), pattern.matrix.value.end(), 0.0);
    Eigen::VectorXd rhs = C.c2;  // J2 D g - b2 with b2 = -C2; the J2 D g part is added below
    double G[6][3];
    double m[6];
    for (int f = 0; f < nf; ++f) {
      const FaceTerms t = face_terms(f);
      const double *d = t.d, *g = t.g, q = t.q, r1 = t.r1;
      const int* node = t.node;
      for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j) G[2 * k][j] = G[2 * k + 1][j] = 0.0;
        G[2 * k][k] = 1.0;
        G[2 * k + 1][(k + 1) % 3] = cot(3 * f + (k + 1) % 3);
        G[2 * k + 1][(k + 2) % 3] = -cot(3 * f + (k + 2) % 3);
      }
      for (int r = 0; r < 6; ++r) m[r] = G[r][0] * d[0] + G[r][1] * d[1] + G[r][2] * d[2];
      // Right-hand side: J2 D g - M q^-1 r1.
      for (int k = 0; k < 3; ++k) {
        if (node[k] < 0) continue;
        for (int s = 0; s < 2; ++s) {
          const int r = 2 * k + s;
          rhs(2 * node[k] + s) += G[r][0] * d[0] * g[0] + G[r][1] * d[1] * g[1] +
                                  G[r][2] * d[2] * g[2] - m[r] * r1 / q;
        }
      }
      // Local Schur complement G D G^T - m m^T / q, scattered into 2x2 blocks.
      auto local = [&](int a, int b) {
        Eigen::Matrix2d B;
        for (int s = 0; s < 2; ++s)
          for (int t = 0; t < 2; ++t) {
            const int r = 2 * a + s, u = 2 * b + t;
            B(s, t) = G[r][0] * d[0] * G[u][0] + G[r][1] * d[1] * G[u][1] +
                      G[r][2] * d[2] * G[u][2] - m[r] * m[u] / q;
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
      if (options.reuse_factorization && factorized) {
        lambda2 = previous_lambda2;
        int cg_iterations = 0;
        solved = preconditioned_cg(pattern.matrix, cholesky, rhs, lambda2, kCgTolerance, kCgMaxIterations,
                                   cg_iterations);
        result.cg_iterations += cg_iterations;
      }
      if (!solved) {
        cholesky.factorize(pattern.matrix);
        factorized = true;
        ++result.factorizations;
        lambda2 = cholesky.solve(rhs);
      }
      previous_lambda2 = lambda2;
    } catch (const seams::SolverFailure& e) {
      result.failure = e.what();
      break;
    }

    // Back substitution: lambda1 per face, then delta alpha = D (g - J^T lambda).
    last_step = 0.0;
    bool finite = true;
    for (int f = 0; f < nf; ++f) {
      const FaceTerms t = face_terms(f);
      const double *d = t.d, *g = t.g, q = t.q, r1 = t.r1;
      const int* node = t.node;
      // J2^T lambda2 restricted to this face's corners, and m . lambda2.
      double jt[3] = {0.0, 0.0, 0.0};
      for (int k = 0; k < 3; ++k) {
        if (node[k] < 0) continue;
        const double plan = lambda2(2 * node[k]), wheel = lambda2(2 * node[k] + 1);
        jt[k] += plan;
        jt[(k + 1) % 3] += wheel * cot(3 * f + (k + 1) % 3);
        jt[(k + 2) % 3] -= wheel * cot(3 * f + (k + 2) % 3);
      }
      const double m_lambda = d[0] * jt[0] + d[1] * jt[1] + d[2] * jt[2];
      const double lambda1 = (r1 - m_lambda) / q;
      for (int k = 0; k < 3; ++k) {
        const int c = 3 * f + k;
        const double step = d[k] * (g[k] - lambda1 - jt[k]);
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
        !options.progress(std::min(1.0, (iteration + 1.0) / std::max(1, options.max_iterations))))
      throw seams::SolverFailure("abf::flatten_angles: cancelled");
  }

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
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace abf
