#pragma once
// The only home of angle, area and length helpers (see STYLE.md).
#include <Eigen/Core>

#include "seams/mesh/mesh.h"

namespace mesh {

// Interior angle at a between b and c, radians in [0, pi]; atan2 form, exact near 0 and pi.
double angle_at(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);
double angle_at_2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

// 3F corner angles in radians (corner convention of mesh.h).
Eigen::VectorXd corner_angles(const TriMesh& mesh);

// #V: 2 pi minus the sum of the corner angles at each vertex (the angle defect, the discrete
// Gaussian curvature of interior vertices; 2 pi at unused vertices).
Eigen::VectorXd angle_defects(const TriMesh& mesh);

// #F face areas.
Eigen::VectorXd face_areas(const TriMesh& mesh);
double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Signed area of a 2D triangle: positive when a, b, c are counter-clockwise.
double signed_area_2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

// Diagonal of the axis-aligned bounding box of the vertices used by faces (0 for none).
// Every size-relative tolerance of texflat is scaled by this or by mean_edge_length.
double bounding_box_diagonal(const TriMesh& mesh);

// Axis-aligned box of the vertices used by faces; lo = +inf, hi = -inf for no faces.
void bounding_box(const TriMesh& mesh, Eigen::Vector3d& lo, Eigen::Vector3d& hi);

// Mean length of the face edges (each face's three edges counted once per face).
double mean_edge_length(const TriMesh& mesh);

// A face is degenerate when twice its area is at most kDegenerateRatio * (longest edge)^2:
// a shape test, independent of scale. 1e-10 matches uveval's definition.
constexpr double kDegenerateRatio = 1e-10;
bool is_degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

constexpr double kPi = 3.14159265358979323846;

}  // namespace mesh
