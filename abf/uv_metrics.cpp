#include "abf/uv_metrics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "seams/mesh/geometry.h"
#include "seams/mesh/topology.h"

namespace abf {
namespace {

constexpr double kZeroAreaRatio = 1e-10;  // uveval: normalized s1*s2 at most this is zero-area

Eigen::Vector3d row3(const mesh::TriMesh& m, int v) { return m.V.row(v).transpose(); }

}  // namespace

TriangleDistortion triangle_distortion(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                       const Eigen::Vector2d& q0, const Eigen::Vector2d& q1, const Eigen::Vector2d& q2,
                                       double uv_scale) {
  // Local frame of the 3D triangle: x along p1 - p0, y in its plane.
  const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0;
  const double l = e1.norm();
  const Eigen::Vector3d x = e1 / l;
  const double b = e2.dot(x);
  const double c = e1.cross(e2).norm() / l;
  Eigen::Matrix2d Q;
  Q.col(0) = uv_scale * (q1 - q0);
  Q.col(1) = uv_scale * (q2 - q0);
  Eigen::Matrix2d P;
  P << l, b, 0, c;
  const Eigen::Matrix2d J = Q * P.inverse();
  const double E = (J(0, 0) + J(1, 1)) / 2, F = (J(0, 0) - J(1, 1)) / 2;
  const double G = (J(1, 0) + J(0, 1)) / 2, H = (J(1, 0) - J(0, 1)) / 2;
  TriangleDistortion d;
  d.s1 = std::hypot(E, H) + std::hypot(F, G);
  const double det = J.determinant();
  d.s2 = d.s1 > 0 ? std::abs(det) / d.s1 : 0.0;
  d.det_sign = det > 0 ? 1 : (det < 0 ? -1 : 0);
  return d;
}

namespace {

// uveval's scale k = sqrt(sum A3 / sum |A_uv|) over faces not degenerate in 3D.
double uv_scale_of(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, std::vector<bool>& degenerate) {
  const int nf = mesh.num_faces();
  degenerate.assign(nf, false);
  double area3 = 0, area_uv = 0;
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = row3(mesh, mesh.F(f, 0)), p1 = row3(mesh, mesh.F(f, 1)), p2 = row3(mesh, mesh.F(f, 2));
    degenerate[f] = mesh::is_degenerate_triangle(p0, p1, p2);
    if (degenerate[f]) continue;
    area3 += mesh::triangle_area(p0, p1, p2);
    area_uv += std::abs(mesh::signed_area_2d(UV.row(mesh.F(f, 0)), UV.row(mesh.F(f, 1)), UV.row(mesh.F(f, 2))));
  }
  return area_uv > 0 ? std::sqrt(area3 / area_uv) : 1.0;
}

// The corner angle errors of an evaluated face, degrees.
void angle_errors(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, int f, double* errors) {
  for (int k = 0; k < 3; ++k) {
    const double angle3 = mesh::angle_at(row3(mesh, mesh.F(f, k)), row3(mesh, mesh.F(f, (k + 1) % 3)),
                                          row3(mesh, mesh.F(f, (k + 2) % 3)));
    const double angle_uv = mesh::angle_at_2d(UV.row(mesh.F(f, k)), UV.row(mesh.F(f, (k + 1) % 3)),
                                               UV.row(mesh.F(f, (k + 2) % 3)));
    errors[k] = std::abs(angle_uv - angle3) * 180.0 / mesh::kPi;
  }
}

}  // namespace

FaceDistortions face_distortions(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, bool v_up) {
  FaceDistortions out;
  const int nf = mesh.num_faces();
  std::vector<bool> degenerate;
  out.uv_scale = uv_scale_of(mesh, UV, degenerate);
  // Charts: faces joined through shared (cut-mesh) vertices.
  const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
  const Eigen::VectorXi chart = mesh::face_components(topo, &out.charts);
  out.faces.resize(nf);
  std::vector<int> det_sign(nf, 0), positive(out.charts, 0), negative(out.charts, 0);
  for (int f = 0; f < nf; ++f) {
    FaceDistortion& fd = out.faces[f];
    fd.chart = chart(f);
    if (degenerate[f]) continue;
    const Eigen::Vector2d q0 = UV.row(mesh.F(f, 0)), q1 = UV.row(mesh.F(f, 1)), q2 = UV.row(mesh.F(f, 2));
    const TriangleDistortion d = triangle_distortion(row3(mesh, mesh.F(f, 0)), row3(mesh, mesh.F(f, 1)),
                                                     row3(mesh, mesh.F(f, 2)), q0, q1, q2, out.uv_scale);
    fd.s1 = d.s1;
    fd.s2 = d.s2;
    det_sign[f] = v_up ? d.det_sign : -d.det_sign;
    if (!(d.s1 * d.s2 > kZeroAreaRatio) || !q0.allFinite() || !q1.allFinite() || !q2.allFinite()) {
      ++out.zero_area_uv_triangles;
      continue;
    }
    fd.evaluated = true;
    fd.area = mesh::triangle_area(row3(mesh, mesh.F(f, 0)), row3(mesh, mesh.F(f, 1)), row3(mesh, mesh.F(f, 2)));
    angle_errors(mesh, UV, f, fd.angle_error);
    (det_sign[f] > 0 ? positive : negative)[fd.chart]++;
  }
  for (int f = 0; f < nf; ++f) {
    FaceDistortion& fd = out.faces[f];
    const int majority = positive[fd.chart] >= negative[fd.chart] ? 1 : -1;
    fd.flipped = fd.evaluated && det_sign[f] != majority;
  }
  return out;
}

UvMetrics uv_metrics(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, bool v_up) {
  const FaceDistortions faces = face_distortions(mesh, UV, v_up);
  UvMetrics m;
  m.triangles = mesh.num_faces();
  m.uv_scale = faces.uv_scale;
  m.charts = faces.charts;
  m.zero_area_uv_triangles = faces.zero_area_uv_triangles;
  double weight = 0, conformal = 0, area = 0, log_area = 0, stretch2 = 0, dirichlet = 0, angle_sum = 0;
  int corners = 0;
  for (const FaceDistortion& fd : faces.faces) {
    if (!fd.evaluated) continue;
    ++m.evaluated_triangles;
    if (fd.flipped) ++m.flipped_triangles;
    const double a = fd.area, s1 = fd.s1, s2 = fd.s2, j = s1 * s2;
    weight += a;
    conformal += a * s1 / s2;
    m.conformal_max = std::max(m.conformal_max, s1 / s2);
    const double area_ratio = std::max(j, 1 / j);
    area += a * area_ratio;
    m.area_distortion_max = std::max(m.area_distortion_max, area_ratio);
    log_area += a * std::abs(std::log(j));
    stretch2 += a * (1 / (s2 * s2) + 1 / (s1 * s1)) / 2;
    m.stretch_linf = std::max(m.stretch_linf, 1 / s2);
    const double sd = (s1 * s1 + 1 / (s1 * s1) + s2 * s2 + 1 / (s2 * s2)) / 4;
    dirichlet += a * sd;
    m.symmetric_dirichlet_max = std::max(m.symmetric_dirichlet_max, sd);
    for (double error : fd.angle_error) {
      angle_sum += error;
      m.angle_distortion_max = std::max(m.angle_distortion_max, error);
      ++corners;
    }
  }
  if (weight > 0) {
    m.conformal_mean = conformal / weight;
    m.area_distortion_mean = area / weight;
    m.log_area_distortion_mean = log_area / weight;
    m.stretch_l2 = std::sqrt(stretch2 / weight);
    m.symmetric_dirichlet_mean = dirichlet / weight;
  }
  if (corners > 0) m.angle_distortion_mean = angle_sum / corners;
  return m;
}

}  // namespace abf
