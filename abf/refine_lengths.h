#pragma once
// Length refinement after ABF (issue 5): moves the UVs of a flip-free chart layout to
// lower length and area distortion against the isometric target, never flipping a
// triangle. This is the post-step of Sheffer 2002 (its reference [16], Sheffer & de
// Sturler 2002), solved with Ceres Solver (Levenberg-Marquardt, sparse normal Cholesky
// through SuiteSparse, analytic derivatives, multithreaded).
//
// Energy (per 3D triangle t with area A_t, singular values s1 >= s2 > 0 of the Jacobian
// J of the affine map 3D triangle -> UV triangle, uveval's "Per-triangle Jacobian"):
//
//   E = sum_t A_t e_t / sum_t A_t,
//   e_t = w * (s1^2 + s1^-2 + s2^2 + s2^-2 - 4) / 4        (symmetric Dirichlet, length)
//       + (1 - w) * (s1/s2 + s2/s1 - 2) / 2                (MIPS, conformal)
//
// with w = RefineOptions::length_weight. Both terms are 0 exactly for an isometry
// (w = 1) or a similarity (the MIPS term), and both grow without bound as a UV triangle
// collapses (det J -> 0), so the minimizer is repelled from flips on top of the hard
// guard below. Why this energy: the symmetric Dirichlet term penalizes compression
// (s2 -> 0, i.e. Sander's L2/Linf stretch of the texture) as strongly as expansion, so
// minimizing it lowers exactly the stretch and area distortion ABF lets drift; the
// MIPS term is scale-free and only sees shape, so lowering w keeps the layout closer
// to ABF's angles. The normalization (/4, /2) makes both terms agree to second order
// for a pure shear (2 eps^2 for s1,2 = 1 +- eps): w trades length against angle without changing the scale of
// E. At w = 1, E = uveval's symmetricDirichletMean - 1 (area-weighted).
// Each term is written as 3 smooth least-squares residuals per triangle (similarity /
// anti-similarity split of J: s = |similar part|, t = |anti-similar part|, s1 = s + t,
// s2 = s - t), smooth for det J > 0 and 0 at an isometry, so Ceres' Gauss-Newton
// model is exact where the isometric target is reachable (developable charts).
//
// Flip guard: a triangle's residual evaluation fails when its normalized det J (the UV
// to 3D area ratio) is <= kMinAreaRatio or not finite, which makes Ceres' trust region
// reject that step and shrink; so every accepted iterate, and the output, is flip-free.
// The result is checked again at the end; if a flip or a higher energy were found the
// (normalized) input is returned with a warning.
//
// Scale: the target is isometric at the global scale (UV area = 3D area, so all charts
// have one texel density, 1 UV unit per 3D unit). Each chart (connected component of
// faces) is first scaled uniformly about its centroid so its UV area equals its 3D area
// (angle-preserving, a good uniform start for an ABF layout); energy_before is measured
// on that scaled input, and the output UV is in 3D units. The output is not rescaled
// again: the energy's own optimal scale puts a curved chart's UV area within a few %
// of its 3D area (tests: <= 5%; a rescale would raise E).
// Rigid motion: the energy is invariant to per-chart rotation and translation; one
// vertex per chart is held fixed (removes translation) and the remaining 1-D rotation
// gauge is handled by Levenberg-Marquardt's damping (it changes no energy). Boundary
// vertices are otherwise free.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"

namespace abf {

// A UV triangle with normalized det J (UV area / 3D area, after the per-chart area
// normalization) at or below this counts as flipped / collapsed; it matches uveval's
// zero-area test s1*s2 <= 1e-10.
constexpr double kMinAreaRatio = 1e-10;

// Ceres' trust-region strategy of the refinement.
enum class RefineStrategy { levenberg_marquardt, dogleg };

struct RefineOptions {
  double length_weight = 0.7;   // in [0, 1]: 1 = pure symmetric Dirichlet (isometric),
                                // 0 = pure MIPS (conformal) term
  int max_iterations = 50;      // Levenberg-Marquardt iterations (>= 0)
  double max_seconds = 60;      // wall-clock limit of the Ceres solve (> 0)
  // Each solved part (a chart of 256 faces or more, or a bundle of smaller charts of similar
  // start distortion) is converged when the decrease still to come, extrapolated
  // geometrically from its last two steps' decreases, or else the decrease of the step just
  // taken (when smaller than the step's before), is below this fraction of its E
  // (scale-free). Each iteration costs a sparse factorization of the part. The extrapolation
  // is an estimate: on a 12K-vertex bumpy grid after ABF, E 0.10844 -> 0.048453 in 2
  // iterations at 1e-3, 1.1e-3 above the 0.048400 of a 1e-7 run (7 iterations). Powell's
  // dogleg ended higher on hard charts (ogre: E_d 5.14 against 4.32).
  double relative_tolerance = 1e-3;
  // > 0: each solved part also stops as soon as its E_d (the area-weighted mean over its faces
  // of s1^2 + s1^-2 + s2^2 + s2^-2, 4 = isometric) is at or below this: a caller that needs
  // the layout within a distortion bound, and no lower, spares the steps after it (each a
  // sparse factorization of the part). 0: to convergence.
  double stop_distortion = 0.0;
  // Levenberg-Marquardt reaches lower energies on hard charts (above); Powell's dogleg keeps
  // its factorization when a step is refused (one that would flip a triangle), where
  // Levenberg-Marquardt factorizes again. For a caller with a stop_distortion that a part
  // reaches, dogleg gets there with fewer factorizations, which on large parts cost seconds
  // each.
  RefineStrategy strategy = RefineStrategy::levenberg_marquardt;
  int threads = 0;              // 0 = std::thread::hardware_concurrency()
  bool check_boundary_overlap = true;  // segment-intersection test of each chart's boundary
  // Called after each iteration with progress in [0, 1] (the larger of iterations and
  // time used, as fractions of the limits); return false to stop early (termination
  // cancelled, the last accepted, flip-free iterate is returned). May be empty.
  std::function<bool(double fraction)> progress;
};

// How refine_lengths ended.
enum class RefineTermination {
  converged,
  max_iterations,         // RefineOptions::max_iterations reached
  max_seconds,            // RefineOptions::max_seconds reached
  cancelled,              // RefineOptions::progress returned false
  refused_flipped_input,  // the input UV had flipped triangles; returned unchanged
  failed,                 // Ceres failed, or its result failed the final check and the
                          // area-normalized input is returned (see warnings)
};
// "converged", "max_iterations", "max_seconds", "cancelled", "refused_flipped_input", "failed".
std::string to_string(RefineTermination termination);

struct RefineResult {
  Eigen::MatrixXd UV;           // #V x 2 refined UVs, 3D units (isometric scale)
  double energy_before = 0.0;   // E (above) of the area-normalized input (NaN if refused)
  double energy_after = 0.0;    // E of UV; <= energy_before (NaN if refused)
  int iterations = 0;           // Ceres iterations run (of the part that ran the most)
  double seconds = 0.0;         // wall time of the whole call
  int flipped_before = 0;       // non-degenerate 3D faces with det J <= kMinAreaRatio
  int flipped_after = 0;        // the same on UV (0 unless the input was refused)
  bool boundary_self_overlap = false;  // some chart's boundary crosses itself (if checked)
  std::vector<int> overlapping_charts; // those charts, ids in mesh::face_components order
  int charts = 0;               // connected components of faces
  RefineTermination termination = RefineTermination::converged;
  std::vector<std::string> warnings;  // weaker results, one line each
};

// cut_mesh: the cut (seamed) mesh, V #V x 3, F #F x 3 ccw; each connected component of
// faces is a chart (a disk for ABF output; other topologies work but are not expected).
// UV: #V x 2, math convention (ccw faces have positive signed UV area), flip-free.
// If UV has flipped or collapsed triangles (flipped_before > 0) nothing is solved: the
// input UV is returned unchanged with termination refused_flipped_input and a
// warning. Vertices no face uses keep their UV. Faces degenerate in 3D
// (mesh::is_degenerate_triangle) carry no energy but still must keep their UV
// orientation.
// vertex_rank: optional fill-reducing order of cut_mesh's vertices for Ceres' sparse
// Cholesky (Flattening::vertex_rank); empty: computed here (abf::fill_reducing_rank).
// Throws mesh::InvalidInput for UV not #V x 2, non-finite UV or positions, face
// indices out of range, options out of range, or vertex_rank not empty and not #V long.
RefineResult refine_lengths(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV,
                            const RefineOptions& options = {}, const std::vector<int>& vertex_rank = {});

// The per-triangle residuals behind E, exposed so tests can check the hand-written
// Jacobian against numeric derivatives. P: the 3D triangle (rows p0, p1, p2), Q: its UV
// triangle (rows q0, q1, q2), sqrt_weight: sqrt of the triangle's weight (A_t / sum A in
// refine_lengths), w: length_weight. residuals (3) satisfy
// residuals.squaredNorm() / 2 = weight * e_t; jacobian is d residuals / d (u0, v0, u1,
// v1, u2, v2). valid is false (residuals undefined) when det J <= kMinAreaRatio or P is
// degenerate.
struct TriangleResiduals {
  Eigen::Vector3d residuals = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 6> jacobian = Eigen::Matrix<double, 3, 6>::Zero();
  bool valid = false;
};
TriangleResiduals refine_triangle_residuals(const Eigen::Matrix3d& P,
                                            const Eigen::Matrix<double, 3, 2>& Q,
                                            double sqrt_weight, double w);

}  // namespace abf
