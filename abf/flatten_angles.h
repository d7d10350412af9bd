#pragma once
// Angle Based Flattening (Sheffer & de Sturler 2001) solved the ABF++ way (Sheffer, Lévy,
// Mogilnitsky, Bogomyakov 2005): planar corner angles closest to the 3D angles that are
// the angles of a flat triangulation.
//
// Unknowns: one angle alpha per corner (3F, corner convention of seams/mesh/mesh.h).
// Targets beta: the 3D angles, scaled at every interior vertex so they sum to 2 pi, then
// clamped to [min_angle, pi - min_angle]. Energy E = sum (alpha - beta)^2 / beta^2 subject to
//   triangle:  alpha_0 + alpha_1 + alpha_2 = pi                         (every face)
//   planarity: sum of alpha around v = 2 pi                           (interior v)
//   wheel:     sum over faces around v of log sin(alpha_next) - log sin(alpha_prev) = 0
//              (the sine law: the edge lengths around v close up; interior v)
// Positivity (alpha > 0) is kept by clamping: beta and, after every Newton step, alpha
// are clamped to [min_angle, pi - min_angle]; a clamp only bites on degenerate corners.
//
// Newton on the Lagrangian, ABF++ elimination (paper section 4): the Hessian block is
// diagonal (energy 2/beta^2 plus the wheel constraints' second derivatives), the triangle
// block is eliminated in closed form per face, which only needs the face's Hessian to be
// positive definite on its plane sum(delta alpha) = 0 (exact Hessian kept while that plane's
// curvature stays above half the energy's; otherwise its negative wheel terms are clamped
// to half the energy term per corner), leaving one sparse symmetric positive
// definite system over the vertex and wheel multipliers (2 unknowns per interior vertex,
// 2x2 blocks on the vertex adjacency), factorized by CHOLMOD (abf/sparse_cholesky.h:
// pattern and symbolic analysis once, numeric factorization per step, or reused as a
// CG preconditioner, see AbfOptions::reuse_factorization). Assembly is linear time with
// the precomputed pattern.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace abf {

// convex: the flip-free last resort of abf::flatten (abf/convex_embedding.h), never a choice.
enum class Method { abf, lscm, convex };
// "abf" / "lscm" / "convex".
std::string to_string(Method method);

struct AbfOptions {
  Method method = Method::abf;  // flatten(): ABF++ (LSCM fallback per component) or LSCM only
  int max_iterations = 50;      // Newton steps per component
  double tolerance = 1e-10;     // relative constraint residual (see AnglesResult::residual)
  double step_tolerance = 1e-8; // radians; converged also needs the last step's largest
                                // angle change below this (optimality, not only feasibility)
  double min_angle = 1e-4;      // radians; beta and alpha are clamped to [min_angle, pi - min_angle]
  // Newton steps after the first solve their multiplier system by conjugate gradients
  // preconditioned with the last Cholesky factorization (from the previous multipliers, to
  // 1e-8 of the starting residual: an inexact Newton step whose error shrinks with the
  // step), refactorizing when that needs more than 25 iterations, and at the step after a CG
  // solve that took more iterations than a factorization's flops are worth (see
  // flatten_angles.cpp). Off: one numeric factorization per step, as in the paper. Same step
  // counts on the tested meshes.
  bool reuse_factorization = true;
  // Called after every Newton step with the fraction of the work done, in [0, 1]; return
  // false to cancel (the call then throws mesh::SolverFailure "cancelled").
  std::function<bool(double fraction)> progress;
};

// How a flatten_angles solve ended. to_string gives each a message; AnglesResult::failure
// adds the numbers.
enum class AnglesStatus {
  converged,            // residual < tolerance and last_step < step_tolerance
  iteration_cap,        // max_iterations Newton steps taken
  wandered,             // the exact-Hessian attempt lost feasibility twice in a row near it
  solver_failure,       // the multiplier system could not be factorized (not SPD, CHOLMOD error)
  non_finite_residual,  // the constraint residual became NaN or infinite
  non_finite_step,      // a Newton step was not finite
  non_finite_angles,    // the angles were not finite at the end (the targets are returned)
};
// "converged", "iteration cap", "residual rose twice", "solver failure",
// "non-finite constraint residual", "non-finite Newton step", "non-finite angles".
std::string to_string(AnglesStatus status);

struct AnglesResult {
  Eigen::VectorXd corner_angles;      // 3F alpha, radians
  Eigen::VectorXd target_angles;      // 3F beta, radians (rescaled, clamped)
  int iterations = 0;                 // Newton steps taken
  // Relative constraint residual before the first step and after each step:
  // max of |triangle sum - pi| / pi, |vertex sum - 2 pi| / (2 pi), |wheel| (dimensionless).
  std::vector<double> residual_history;
  double residual = 0.0;              // of the returned angles: the last entry of residual_history,
                                      // or, when an unconverged solve returns its most feasible
                                      // iterate instead of the last, that one's
  double last_step = 0.0;             // radians, largest |delta alpha| of the last step
  double energy = 0.0;                // sum (alpha - beta)^2 / beta^2
  bool converged = false;             // residual < tolerance and last_step < step_tolerance
  AnglesStatus status = AnglesStatus::converged;  // of the returned solve; converged iff converged
  std::string failure;                // why not converged, with the numbers (empty when converged)
  int interior_vertices = 0;
  int clamped_angles = 0;             // corners whose alpha sits on a clamp bound at the end
  double factor_nonzeros = 0.0;       // nonzeros of the Cholesky factor (memory)
  // Newton steps of the solve that was not kept: a first attempt with the exact Hessian on
  // convex faces that wanders (residual rising twice in a row below 1e-2) or fails is
  // followed by one with all negative wheel terms clamped, and the converged (or more
  // feasible) of the two is returned.
  int discarded_steps = 0;
  int factorizations = 0;             // numeric Cholesky factorizations (both attempts)
  int cg_iterations = 0;              // preconditioned CG iterations (reuse_factorization; both)
  double seconds = 0.0;               // wall time of the solve
};

// chart: V #V x 3, F #F x 3 ccw, manifold, with boundary (a disk for flatten()).
// topo: build_edge_topology(chart.F, chart.num_vertices()).
// Throws mesh::InvalidInput for a mesh without faces, mesh::SolverFailure on cancel.
// A Newton failure (non-SPD system, NaN, iteration cap) is reported in the result.
// vertex_rank: optional fill-reducing order of the chart's vertices (abf::fill_reducing_rank
// on topo.EV), shared with the chart's other solves; empty: computed here.
AnglesResult flatten_angles(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                            const AbfOptions& options = {}, const std::vector<int>& vertex_rank = {});

}  // namespace abf
