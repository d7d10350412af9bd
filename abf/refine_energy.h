#pragma once
// The per-triangle energy of refine_lengths (abf/refine_lengths.h): a triangle's frame and
// its three least-squares residuals with their Jacobian.
#include <Eigen/Core>

namespace abf {

// The affine map of a 3D triangle to its UV triangle has Jacobian J with rows
// J(0,:) = (a . u, b . u), J(1,:) = (a . v, b . v), where u, v are the three UV
// coordinates and a, b the gradients of the hat functions in the triangle's local
// frame (p0 at the origin, x along p1 - p0): frame coordinates (0,0), (l,0), (bx,c).
struct TriangleFrame {
  double a[3];
  double b[3];
};

// False for a degenerate 3D triangle (no frame exists).
bool triangle_frame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                    const Eigen::Vector3d& p2, TriangleFrame* frame);

// Residuals of e_t (see abf/refine_lengths.h) for UV coordinates q = (u0, v0, u1, v1, u2, v2).
// With J split into a similarity part (E, H) and an anti-similarity part (F, G),
// s = |(E,H)|, T = F^2 + G^2, det J = D = s^2 - T and s1 = s + t, s2 = s - t:
//   (SD - 4) / 4 = (s - 1/s)^2 / 2 + T h / 2,   h = 1 + (3 s^2 - T) / (s^2 D^2)
//   (MIPS - 2) / 2 = 2 T / D
// so with alpha = sqrt_weight the residuals
//   r0 = alpha sqrt(w) (s - 1/s),  (r1, r2) = alpha phi (F, G),
//   phi^2 = w h + 4 (1 - w) / D
// satisfy |r|^2 / 2 = weight * e_t, are smooth for D > 0 and vanish at an isometry.
// jacobian: 3 x 6 row-major, or nullptr.
bool evaluate_triangle(const TriangleFrame& fr, const double q[6], double alpha, double w,
                       double* r, double* jacobian);

}  // namespace abf
