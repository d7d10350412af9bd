#pragma once
// UV distortion metrics, defined exactly as ../shared/tools/uveval defines them (its
// README, "Per-triangle Jacobian" and "Metrics"), so texflat's reports agree with it.
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"

namespace abf {

// Singular values s1 >= s2 >= 0 of the Jacobian of the affine map from 3D triangle
// (p0,p1,p2) to UV triangle (q0,q1,q2), UVs multiplied by `uv_scale`; det_sign is the sign
// of det J (+1 keeps the winding of a math-convention layout, v up).
struct TriangleDistortion {
  double s1 = 0, s2 = 0;
  int det_sign = 0;
};
TriangleDistortion triangle_distortion(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                       const Eigen::Vector2d& q0, const Eigen::Vector2d& q1, const Eigen::Vector2d& q2,
                                       double uv_scale = 1.0);

struct UvMetrics {
  int triangles = 0;
  int evaluated_triangles = 0;        // not degenerate in 3D nor zero-area in UV
  int flipped_triangles = 0;          // sign(det J) differs from the majority of the chart
  int zero_area_uv_triangles = 0;
  int charts = 0;                     // connected through shared UV vertices
  double uv_scale = 1.0;              // k = sqrt(sum A3 / sum |A_uv|)
  double angle_distortion_mean = 0;   // degrees, over corners, unweighted
  double angle_distortion_max = 0;
  double conformal_mean = 1, conformal_max = 1;          // s1/s2, area-weighted mean
  double area_distortion_mean = 1, area_distortion_max = 1;  // max(s1 s2, 1/(s1 s2))
  double log_area_distortion_mean = 0;                   // |log(s1 s2)|
  double stretch_l2 = 1, stretch_linf = 1;               // Sander et al. 2001, texture -> surface
  double symmetric_dirichlet_mean = 1, symmetric_dirichlet_max = 1;  // (s1^2+s1^-2+s2^2+s2^-2)/4
};

// One triangle's part in uv_metrics, for per-face and per-chart views of the same numbers.
struct FaceDistortion {
  bool evaluated = false;             // neither degenerate in 3D nor zero-area in UV
  bool flipped = false;               // evaluated, and sign(det J) differs from its chart's majority
  int chart = 0;                      // connected through shared UV vertices
  double area = 0;                    // 3D area (0 when degenerate)
  double s1 = 0, s2 = 0;              // singular values, UVs times uv_scale
  double angle_error[3] = {0, 0, 0};  // degrees, per corner (evaluated faces only)
};

struct FaceDistortions {
  double uv_scale = 1.0;              // as UvMetrics::uv_scale
  int charts = 0;
  int zero_area_uv_triangles = 0;
  std::vector<FaceDistortion> faces;  // per face of the mesh
};

// The per-face values uv_metrics aggregates (same arguments, same definitions).
FaceDistortions face_distortions(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, bool v_up = true);

// UV: #V x 2 per mesh vertex (a cut mesh: seams are split vertices). Sign convention:
// v_up = true for math-convention layouts (abf), false for glTF-convention UVs (v down),
// where an unmirrored chart has negative raw signed area.
UvMetrics uv_metrics(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, bool v_up = true);

}  // namespace abf
