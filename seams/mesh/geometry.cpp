#include "seams/mesh/geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mesh {

double angle_at(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d u = b - a, v = c - a;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

double angle_at_2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  return std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v));
}

Eigen::VectorXd angle_defects(const TriMesh& mesh) {
  const Eigen::VectorXd angles = corner_angles(mesh);
  Eigen::VectorXd defect = Eigen::VectorXd::Constant(mesh.num_vertices(), 2 * 3.14159265358979323846);
  for (int c = 0; c < angles.size(); ++c) defect(mesh.F(c / 3, c % 3)) -= angles(c);
  return defect;
}

Eigen::VectorXd corner_angles(const TriMesh& mesh) {
  Eigen::VectorXd angles(3 * mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      angles(3 * f + k) = angle_at(mesh.V.row(mesh.F(f, k)).transpose(),
                                   mesh.V.row(mesh.F(f, (k + 1) % 3)).transpose(),
                                   mesh.V.row(mesh.F(f, (k + 2) % 3)).transpose());
  return angles;
}

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

Eigen::VectorXd face_areas(const TriMesh& mesh) {
  Eigen::VectorXd areas(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f)
    areas(f) = triangle_area(mesh.V.row(mesh.F(f, 0)).transpose(), mesh.V.row(mesh.F(f, 1)).transpose(),
                             mesh.V.row(mesh.F(f, 2)).transpose());
  return areas;
}

double signed_area_2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
}

void bounding_box(const TriMesh& mesh, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = mesh.V.row(mesh.F(f, k)).transpose();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
}

double bounding_box_diagonal(const TriMesh& mesh) {
  if (mesh.num_faces() == 0) return 0.0;
  Eigen::Vector3d lo, hi;
  bounding_box(mesh, lo, hi);
  return (hi - lo).norm();
}

double mean_edge_length(const TriMesh& mesh) {
  if (mesh.num_faces() == 0) return 0.0;
  double sum = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) sum += (mesh.V.row(mesh.F(f, k)) - mesh.V.row(mesh.F(f, (k + 1) % 3))).norm();
  return sum / (3.0 * mesh.num_faces());
}

bool is_degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  const double twice_area = (b - a).cross(c - a).norm();
  return !(twice_area > kDegenerateRatio * longest);  // also true for NaN and for a point
}

}  // namespace mesh
