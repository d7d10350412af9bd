#include "abf/refine_energy.h"

#include <cmath>

#include "abf/refine_lengths.h"
#include "seams/mesh/geometry.h"

namespace abf {

bool triangle_frame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                    const Eigen::Vector3d& p2, TriangleFrame* frame) {
  if (mesh::is_degenerate_triangle(p0, p1, p2)) return false;
  const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0;
  const double l = e1.norm();
  const Eigen::Vector3d x = e1 / l;
  const double bx = e2.dot(x);
  const double c = (e2 - bx * x).norm();
  if (!(l > 0.0) || !(c > 0.0)) return false;
  frame->a[0] = -1.0 / l;
  frame->a[1] = 1.0 / l;
  frame->a[2] = 0.0;
  frame->b[0] = bx / (l * c) - 1.0 / c;
  frame->b[1] = -bx / (l * c);
  frame->b[2] = 1.0 / c;
  return true;
}

bool evaluate_triangle(const TriangleFrame& fr, const double q[6], double alpha, double w,
                       double* r, double* jacobian) {
  const double u0 = q[0], v0 = q[1], u1 = q[2], v1 = q[3], u2 = q[4], v2 = q[5];
  const double J00 = fr.a[0] * u0 + fr.a[1] * u1 + fr.a[2] * u2;
  const double J01 = fr.b[0] * u0 + fr.b[1] * u1 + fr.b[2] * u2;
  const double J10 = fr.a[0] * v0 + fr.a[1] * v1 + fr.a[2] * v2;
  const double J11 = fr.b[0] * v0 + fr.b[1] * v1 + fr.b[2] * v2;
  const double E = 0.5 * (J00 + J11), F = 0.5 * (J00 - J11);
  const double G = 0.5 * (J10 + J01), H = 0.5 * (J10 - J01);
  const double S2 = E * E + H * H, T = F * F + G * G;
  const double D = S2 - T;
  // The flip guard: rejecting the evaluation makes Ceres reject the step.
  if (!(D > kMinAreaRatio) || !std::isfinite(D) || !std::isfinite(S2)) return false;
  const double s = std::sqrt(S2);
  const double sw = std::sqrt(w);
  const double K = 3.0 * S2 - T;  // > 0 since S2 > T
  const double A = K / (S2 * D * D);
  const double Phi = w * (1.0 + A) + 4.0 * (1.0 - w) / D;
  const double phi = std::sqrt(Phi);
  r[0] = alpha * sw * (s - 1.0 / s);
  r[1] = alpha * phi * F;
  r[2] = alpha * phi * G;
  if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || !std::isfinite(r[2])) return false;
  if (jacobian == nullptr) return true;

  // d r / d (E, F, G, H).
  const double dr0_ds = alpha * sw * (1.0 + 1.0 / S2);
  const double dA_dS2 = A * (3.0 / K - 1.0 / S2 - 2.0 / D);
  const double dA_dT = A * (-1.0 / K + 2.0 / D);
  const double dPhi_dS2 = w * dA_dS2 - 4.0 * (1.0 - w) / (D * D);
  const double dPhi_dT = w * dA_dT + 4.0 * (1.0 - w) / (D * D);
  const double dphi_dS2 = dPhi_dS2 / (2.0 * phi), dphi_dT = dPhi_dT / (2.0 * phi);
  const double dphi[4] = {2.0 * E * dphi_dS2, 2.0 * F * dphi_dT, 2.0 * G * dphi_dT,
                          2.0 * H * dphi_dS2};
  double dr[3][4];
  dr[0][0] = dr0_ds * E / s;
  dr[0][1] = 0.0;
  dr[0][2] = 0.0;
  dr[0][3] = dr0_ds * H / s;
  for (int k = 0; k < 4; ++k) {
    dr[1][k] = alpha * F * dphi[k];
    dr[2][k] = alpha * G * dphi[k];
  }
  dr[1][1] += alpha * phi;
  dr[2][2] += alpha * phi;

  // Chain rule through E = (J00+J11)/2, F = (J00-J11)/2, G = (J10+J01)/2, H = (J10-J01)/2.
  for (int i = 0; i < 3; ++i) {
    const double dE = dr[i][0], dF = dr[i][1], dG = dr[i][2], dH = dr[i][3];
    for (int k = 0; k < 3; ++k) {
      jacobian[6 * i + 2 * k] = 0.5 * (fr.a[k] * (dE + dF) + fr.b[k] * (dG - dH));
      jacobian[6 * i + 2 * k + 1] = 0.5 * (fr.b[k] * (dE - dF) + fr.a[k] * (dG + dH));
    }
  }
  return true;
}

}  // namespace abf
