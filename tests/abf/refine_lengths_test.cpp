#include "abf/refine_lengths.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "abf/flatten.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"

namespace {

using mesh::kPi;

// Distortion metrics as uveval defines them (tools/uveval/README.md, "Per-triangle
// Jacobian" and "Metrics"): per mesh normalization k = sqrt(sum A3 / sum |A_uv|), 3D
// degenerate faces excluded, means weighted by 3D area (angle error: unweighted over
// corners, degrees).
struct Metrics {
  double stretch_l2 = 0;        // Sander L2 of the texture -> surface map
  double area_distortion = 0;   // mean max(s1 s2, 1/(s1 s2))
  double angle_error = 0;       // mean |angle_uv - angle_3d|, degrees
  double symmetric_dirichlet = 0;  // mean (s1^2 + s1^-2 + s2^2 + s2^-2) / 4
  int flips = 0;                // det J <= 0
};

struct Sv {
  double s1 = 0, s2 = 0, det = 0;
};
// uveval's per-triangle Jacobian J = k [q1-q0 | q2-q0] inverse([l b; 0 c]) and its
// closed-form singular values.
Sv singular_values(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                   const Eigen::Vector2d& q0, const Eigen::Vector2d& q1, const Eigen::Vector2d& q2,
                   double k) {
  const double l = (p1 - p0).norm();
  const Eigen::Vector3d x = (p1 - p0) / l;
  const double b = (p2 - p0).dot(x);
  const double c = 2 * mesh::triangle_area(p0, p1, p2) / l;
  Eigen::Matrix2d M, Dq;
  M << l, b, 0, c;
  Dq.col(0) = q1 - q0;
  Dq.col(1) = q2 - q0;
  const Eigen::Matrix2d J = k * Dq * M.inverse();
  const double E = (J(0, 0) + J(1, 1)) / 2, F = (J(0, 0) - J(1, 1)) / 2;
  const double G = (J(1, 0) + J(0, 1)) / 2, H = (J(1, 0) - J(0, 1)) / 2;
  Sv sv;
  sv.s1 = std::hypot(E, H) + std::hypot(F, G);
  sv.det = J.determinant();
  sv.s2 = std::abs(sv.det) / sv.s1;
  return sv;
}

Metrics metrics(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV) {
  double a3 = 0, auv = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)),
                          p2 = mesh.V.row(mesh.F(f, 2));
    if (mesh::is_degenerate_triangle(p0, p1, p2)) continue;
    a3 += mesh::triangle_area(p0, p1, p2);
    auv += std::abs(mesh::signed_area_2d(UV.row(mesh.F(f, 0)).transpose(),
                                          UV.row(mesh.F(f, 1)).transpose(),
                                          UV.row(mesh.F(f, 2)).transpose()));
  }
  const double k = std::sqrt(a3 / auv);
  Metrics m;
  double wsum = 0, stretch = 0, area = 0, sd = 0, angle = 0;
  int corners = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)),
                          p2 = mesh.V.row(mesh.F(f, 2));
    if (mesh::is_degenerate_triangle(p0, p1, p2)) continue;
    const Eigen::Vector2d q0 = UV.row(mesh.F(f, 0)), q1 = UV.row(mesh.F(f, 1)),
                          q2 = UV.row(mesh.F(f, 2));
    const Sv sv = singular_values(p0, p1, p2, q0, q1, q2, k);
    const double s1 = sv.s1, s2 = sv.s2, det = sv.det;
    if (det <= 0) ++m.flips;
    const double A = mesh::triangle_area(p0, p1, p2);
    wsum += A;
    stretch += A * (1 / (s2 * s2) + 1 / (s1 * s1)) / 2;
    area += A * std::max(s1 * s2, 1 / (s1 * s2));
    sd += A * (s1 * s1 + 1 / (s1 * s1) + s2 * s2 + 1 / (s2 * s2)) / 4;
    const Eigen::Vector3d P[3] = {p0, p1, p2};
    const Eigen::Vector2d Q[3] = {q0, q1, q2};
    for (int i = 0; i < 3; ++i) {
      const double a3d = mesh::angle_at(P[i], P[(i + 1) % 3], P[(i + 2) % 3]);
      const double a2d = mesh::angle_at_2d(Q[i], Q[(i + 1) % 3], Q[(i + 2) % 3]);
      angle += std::abs(a2d - a3d) * 180 / kPi;
      ++corners;
    }
  }
  m.stretch_l2 = std::sqrt(stretch / wsum);
  m.area_distortion = area / wsum;
  m.symmetric_dirichlet = sd / wsum;
  m.angle_error = angle / corners;
  return m;
}

double total_uv_area(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV) {
  double a = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    a += mesh::signed_area_2d(UV.row(mesh.F(f, 0)).transpose(), UV.row(mesh.F(f, 1)).transpose(),
                               UV.row(mesh.F(f, 2)).transpose());
  return a;
}

// Planar projection onto z = 0, mirrored if needed so that faces are ccw.
Eigen::MatrixXd planar_projection(const mesh::TriMesh& mesh) {
  Eigen::MatrixXd UV = mesh.V.leftCols(2);
  if (total_uv_area(mesh, UV) < 0) UV.col(0) *= -1;
  return UV;
}

int negative_faces(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV) {
  int n = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (mesh::signed_area_2d(UV.row(mesh.F(f, 0)).transpose(), UV.row(mesh.F(f, 1)).transpose(),
                              UV.row(mesh.F(f, 2)).transpose()) <= 0)
      ++n;
  return n;
}

TEST(RefineTriangleResiduals, AnalyticJacobianMatchesCentralDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d P;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) P(i, j) = U(rng);
    // A 2D image of the triangle under a random orientation-preserving linear map.
    const Eigen::Vector3d e1 = P.row(1) - P.row(0), e2 = P.row(2) - P.row(0);
    const Eigen::Vector3d x = e1.normalized(), y = (e2 - e2.dot(x) * x).normalized();
    Eigen::Matrix2d L;
    L << 1 + 0.6 * U(rng), 0.6 * U(rng), 0.6 * U(rng), 1 + 0.6 * U(rng);
    if (L.determinant() < 0.2) continue;
    Eigen::Matrix<double, 3, 2> Q;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = P.row(i) - P.row(0);
      Q.row(i) = (L * Eigen::Vector2d(d.dot(x), d.dot(y))).transpose() +
                 Eigen::RowVector2d(U(rng), U(rng));
    }
    const double w = (trial % 5) / 4.0;  // 0, 0.25, 0.5, 0.75, 1
    const double alpha = 0.5 + std::abs(U(rng));
    const abf::TriangleResiduals r = abf::refine_triangle_residuals(P, Q, alpha, w);
    if (!r.valid) continue;
    Eigen::Matrix<double, 3, 6> numeric;
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix<double, 3, 2> Qp = Q, Qm = Q;
      Qp(j / 2, j % 2) += h;
      Qm(j / 2, j % 2) -= h;
      const auto rp = abf::refine_triangle_residuals(P, Qp, alpha, w);
      const auto rm = abf::refine_triangle_residuals(P, Qm, alpha, w);
      ASSERT_TRUE(rp.valid && rm.valid);
      numeric.col(j) = (rp.residuals - rm.residuals) / (2 * h);
    }
    const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
    EXPECT_LT((r.jacobian - numeric).cwiseAbs().maxCoeff() / scale, 1e-6)
        << "trial " << trial << "\nanalytic\n" << r.jacobian << "\nnumeric\n" << numeric;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(RefineTriangleResiduals, HalfSquaredNormIsTheSingularValueEnergy) {
  // Two routes: the residual form vs e_t from the singular values (uveval's closed form).
  Eigen::Matrix3d P;
  P << 0, 0, 0, 2, 0.3, 0.1, 0.4, 1.5, -0.2;
  Eigen::Matrix<double, 3, 2> Q;
  Q << 0.1, 0.2, 2.5, 0.1, 0.9, 1.1;
  const Sv sv = singular_values(P.row(0), P.row(1), P.row(2), Q.row(0), Q.row(1), Q.row(2), 1.0);
  ASSERT_GT(sv.det, 0);
  const double s1 = sv.s1, s2 = sv.s2;
  EXPECT_GT(s1 / s2, 1.5);  // a clearly non-conformal test case
  for (double w : {0.0, 0.3, 0.7, 1.0}) {
    const double e = w * (s1 * s1 + 1 / (s1 * s1) + s2 * s2 + 1 / (s2 * s2) - 4) / 4 +
                     (1 - w) * (s1 / s2 + s2 / s1 - 2) / 2;
    const auto r = abf::refine_triangle_residuals(P, Q, std::sqrt(0.37), w);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.residuals.squaredNorm() / 2, 0.37 * e, 1e-12 * std::max(1.0, e)) << "w " << w;
  }
}

TEST(RefineTriangleResiduals, IsometryHasZeroResidualAndFlipIsInvalid) {
  Eigen::Matrix3d P;
  P << 0, 0, 1, 1, 0, 1, 0, 1, 1;
  Eigen::Matrix<double, 3, 2> Q;
  Q << 5, 5, 5 + std::cos(0.3), 5 + std::sin(0.3), 5 - std::sin(0.3), 5 + std::cos(0.3);
  const auto r = abf::refine_triangle_residuals(P, Q, 1.0, 0.7);
  ASSERT_TRUE(r.valid);
  EXPECT_LT(r.residuals.norm(), 1e-12);
  Eigen::Matrix<double, 3, 2> flipped = Q;
  flipped.col(0) *= -1;
  EXPECT_FALSE(abf::refine_triangle_residuals(P, flipped, 1.0, 0.7).valid);
  Eigen::Matrix<double, 3, 2> collapsed = Q;
  collapsed.row(2) = (Q.row(0) + Q.row(1)) / 2;
  EXPECT_FALSE(abf::refine_triangle_residuals(P, collapsed, 1.0, 0.7).valid);
}

void expect_refinement_helps(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV0,
                             double max_angle_increase_deg) {
  ASSERT_EQ(negative_faces(mesh, UV0), 0);
  const Metrics before = metrics(mesh, UV0);
  const abf::RefineResult r = abf::refine_lengths(mesh, UV0);
  const Metrics after = metrics(mesh, r.UV);
  EXPECT_EQ(r.flipped_before, 0);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(after.flips, 0);
  EXPECT_EQ(negative_faces(mesh, r.UV), 0);
  EXPECT_LT(r.energy_after, r.energy_before);
  EXPECT_NE(r.termination, abf::RefineTermination::failed);
  EXPECT_GT(r.iterations, 0);
  EXPECT_FALSE(r.boundary_self_overlap);
  // Clearly lower stretch and area distortion (excess over 1 at least halved).
  EXPECT_LT(after.stretch_l2 - 1, 0.5 * (before.stretch_l2 - 1))
      << before.stretch_l2 << " -> " << after.stretch_l2;
  EXPECT_LT(after.area_distortion - 1, 0.5 * (before.area_distortion - 1))
      << before.area_distortion << " -> " << after.area_distortion;
  EXPECT_LE(after.angle_error, before.angle_error + max_angle_increase_deg)
      << before.angle_error << " -> " << after.angle_error;
  std::printf("    stretch %.4f -> %.4f, area %.4f -> %.4f, angle %.3f -> %.3f deg, E %.4g -> %.4g, %d it\n",
              before.stretch_l2, after.stretch_l2, before.area_distortion, after.area_distortion,
              before.angle_error, after.angle_error, r.energy_before, r.energy_after, r.iterations);
  // energy at w = 1 matches uveval's symmetric Dirichlet mean - 1: check via a 0-iteration run.
  abf::RefineOptions o;
  o.length_weight = 1.0;
  o.max_iterations = 0;
  const abf::RefineResult e = abf::refine_lengths(mesh, r.UV, o);
  EXPECT_NEAR(e.energy_before, after.symmetric_dirichlet - 1, 1e-9 * after.symmetric_dirichlet);
  // Scale semantics: UV area = 3D area up to the energy's own optimal scale (a few %).
  EXPECT_NEAR(total_uv_area(mesh, r.UV) / mesh::face_areas(mesh).sum(), 1.0, 0.05);
}

// An angle-preserving start with large area drift, like ABF's: the hemisphere's
// stereographic projection from the opposite pole (conformal up to discretization,
// areas shrink by up to 4x towards the equator).
TEST(RefineLengths, HemisphereStereographicConformalStart) {
  const mesh::TriMesh mesh = mesh::make_hemisphere(10, 24);
  Eigen::MatrixXd UV(mesh.num_vertices(), 2);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    UV.row(v) = mesh.V.row(v).head<2>() / (1.0 + std::abs(mesh.V(v, 2)));
  if (total_uv_area(mesh, UV) < 0) UV.col(0) *= -1;
  expect_refinement_helps(mesh, UV, 3.0);
}

TEST(RefineLengths, HemispherePlanarProjection) {
  const mesh::TriMesh mesh = mesh::make_hemisphere(10, 24);
  expect_refinement_helps(mesh, planar_projection(mesh), 0.0);
}

// The planar projection followed by the conformal map z -> exp(0.8 z) of the plane: on a
// bumpy grid, near-conformal where the bumps are mild, area drift up to e^1.6 across.
Eigen::MatrixXd conformal_warp(const mesh::TriMesh& mesh) {
  Eigen::MatrixXd UV = planar_projection(mesh);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double r = std::exp(0.8 * UV(v, 0)), theta = 0.8 * UV(v, 1);
    UV.row(v) = Eigen::RowVector2d(r * std::cos(theta), r * std::sin(theta));
  }
  return UV;
}

TEST(RefineLengths, BumpyGridConformalWarp) {
  const mesh::TriMesh mesh = mesh::make_grid(30, 30, 0.1, 2);
  expect_refinement_helps(mesh, conformal_warp(mesh), 1.0);
}

TEST(RefineLengths, FlatDiskConvergesToIsometry) {
  const mesh::TriMesh mesh = mesh::make_disk(8, 32);
  Eigen::MatrixXd UV(mesh.num_vertices(), 2);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double x = mesh.V(v, 0), y = mesh.V(v, 1);
    UV(v, 0) = 1.3 * x + 0.2 * y * y + 3.0;  // det of the map: 1.3 * 0.7 > 0
    UV(v, 1) = 0.7 * y - 1.0;
  }
  ASSERT_EQ(negative_faces(mesh, UV), 0);
  const Metrics before = metrics(mesh, UV);
  EXPECT_GT(before.stretch_l2, 1.05);
  const abf::RefineResult r = abf::refine_lengths(mesh, UV);
  const Metrics after = metrics(mesh, r.UV);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(r.termination, abf::RefineTermination::converged);
  EXPECT_LT(after.stretch_l2, 1 + 1e-5);
  EXPECT_LT(after.area_distortion, 1 + 1e-5);
  EXPECT_LT(after.angle_error, 1e-2);
  EXPECT_LT(r.energy_after, 1e-8);
  // An isometry keeps every edge length.
  double worst = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      const double l3 = (mesh.V.row(a) - mesh.V.row(b)).norm();
      const double luv = (r.UV.row(a) - r.UV.row(b)).norm();
      worst = std::max(worst, std::abs(luv / l3 - 1));
    }
  EXPECT_LT(worst, 1e-3);
}

TEST(RefineLengths, PureConformalWeightKeepsAnglesOfAConformalStart) {
  // A similarity image of a flat disk is already optimal for w = 0 (MIPS): nothing moves
  // beyond the uniform area normalization.
  const mesh::TriMesh mesh = mesh::make_disk(5, 20);
  Eigen::MatrixXd UV = 0.1 * mesh.V.leftCols(2);
  abf::RefineOptions o;
  o.length_weight = 0.0;
  const abf::RefineResult r = abf::refine_lengths(mesh, UV, o);
  EXPECT_LT(r.energy_before, 1e-20);
  EXPECT_LT(metrics(mesh, r.UV).angle_error, 1e-6);
  EXPECT_NEAR(total_uv_area(mesh, r.UV), mesh::face_areas(mesh).sum(), 1e-9);
}

TEST(RefineLengths, ChartsGetOneTexelDensity) {
  // Two charts given at very different scales both end with UV area = 3D area.
  mesh::TriMesh a = mesh::make_grid(12, 12, 0.1, 2);
  mesh::TriMesh b = mesh::make_hemisphere(6, 16);
  b.V.col(0).array() += 5.0;
  const mesh::TriMesh mesh = mesh::concatenate(a, b);
  Eigen::MatrixXd UV(mesh.num_vertices(), 2);
  UV.topRows(a.num_vertices()) = 10.0 * planar_projection(a);
  UV.bottomRows(b.num_vertices()) = 0.01 * planar_projection(b);
  const abf::RefineResult r = abf::refine_lengths(mesh, UV);
  EXPECT_EQ(r.charts, 2);
  EXPECT_EQ(r.flipped_after, 0);
  const Eigen::MatrixXd UVa = r.UV.topRows(a.num_vertices());
  const Eigen::MatrixXd UVb = r.UV.bottomRows(b.num_vertices());
  EXPECT_NEAR(total_uv_area(a, UVa) / mesh::face_areas(a).sum(), 1.0, 0.02);
  EXPECT_NEAR(total_uv_area(b, UVb) / mesh::face_areas(b).sum(), 1.0, 0.05);
}

// Per-face singular values of UV's map (k = 1: refined UVs are in 3D units).
std::vector<Sv> face_singular_values(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV) {
  std::vector<Sv> out;
  for (int f = 0; f < mesh.num_faces(); ++f)
    out.push_back(singular_values(mesh.V.row(mesh.F(f, 0)).transpose(), mesh.V.row(mesh.F(f, 1)).transpose(),
                                  mesh.V.row(mesh.F(f, 2)).transpose(), UV.row(mesh.F(f, 0)).transpose(),
                                  UV.row(mesh.F(f, 1)).transpose(), UV.row(mesh.F(f, 2)).transpose(), 1.0));
  return out;
}

// A chart of 256 faces or more is solved on its own: it converges by its own measure and
// ends as it does alone (up to a rigid motion), however many steps another chart of the
// model needs.
TEST(RefineLengths, LargeChartsAreRefinedAsIfAlone) {
  const mesh::TriMesh a = mesh::make_disk(8, 32);  // a sheared flat disk: one or two steps
  Eigen::MatrixXd UVa = a.V.leftCols(2);
  UVa.col(0) = 1.3 * UVa.col(0) + 0.4 * UVa.col(1);
  mesh::TriMesh b = mesh::make_hemisphere(10, 24);  // projected hemisphere: many steps
  b.V.col(0).array() += 5.0;
  const Eigen::MatrixXd UVb = planar_projection(b);
  const mesh::TriMesh both = mesh::concatenate(a, b);
  Eigen::MatrixXd UV(both.num_vertices(), 2);
  UV << UVa, UVb;
  const abf::RefineResult ra = abf::refine_lengths(a, UVa), rb = abf::refine_lengths(b, UVb);
  const abf::RefineResult r = abf::refine_lengths(both, UV);
  ASSERT_GT(a.num_faces(), both.num_faces() / 10);
  ASSERT_GT(b.num_faces(), both.num_faces() / 10);
  EXPECT_LT(ra.iterations, rb.iterations);
  EXPECT_EQ(r.iterations, rb.iterations);
  const std::vector<Sv> alone_a = face_singular_values(a, ra.UV), alone_b = face_singular_values(b, rb.UV);
  const std::vector<Sv> together = face_singular_values(both, r.UV);
  double worst = 0;
  for (int f = 0; f < a.num_faces(); ++f)
    worst = std::max({worst, std::abs(together[f].s1 - alone_a[f].s1), std::abs(together[f].s2 - alone_a[f].s2)});
  for (int f = 0; f < b.num_faces(); ++f) {
    const Sv& t = together[a.num_faces() + f];
    worst = std::max({worst, std::abs(t.s1 - alone_b[f].s1), std::abs(t.s2 - alone_b[f].s2)});
  }
  EXPECT_LT(worst, 1e-6);
  std::printf("    alone %d and %d iterations, together %d; largest singular value change %.3g\n", ra.iterations,
              rb.iterations, r.iterations, worst);
}

// The largest change of a face's singular values between two layouts of the same faces, the
// faces of `part` starting at `first` in `whole`.
double singular_value_change(const std::vector<Sv>& whole, int first, const std::vector<Sv>& part) {
  double worst = 0;
  for (size_t f = 0; f < part.size(); ++f)
    worst = std::max({worst, std::abs(whole[first + f].s1 - part[f].s1), std::abs(whole[first + f].s2 - part[f].s2)});
  return worst;
}

// Charts under 256 faces are solved in bundles of charts of similar start distortion: three
// sheared disks fill a bundle before a projected hemisphere (more distorted, more steps)
// starts the next, so the disks end as they do without it, and it as it does alone. Solved
// in one problem with the disks, the cap takes their trust region's steps and ends orders
// of magnitude further from its own result than the bound below. A flat grid laid out as it
// is (isometric already) makes each of them less than a tenth of the model's faces.
TEST(RefineLengths, SmallChartsAreBundledByStartDistortion) {
  mesh::TriMesh disk = mesh::make_disk(4, 16);
  Eigen::MatrixXd UVd = disk.V.leftCols(2);
  UVd.col(0) = 1.3 * UVd.col(0) + 0.4 * UVd.col(1);
  mesh::TriMesh disks = disk;
  Eigen::MatrixXd UVs = UVd;
  for (int k = 1; k < 3; ++k) {
    mesh::TriMesh next = disk;
    next.V.col(0).array() += 3.0 * k;
    disks = mesh::concatenate(disks, next);
    Eigen::MatrixXd both(UVs.rows() + UVd.rows(), 2);
    both << UVs, UVd.rowwise() + Eigen::RowVector2d(3.0 * k, 0.0);
    UVs = both;
  }
  mesh::TriMesh cap = mesh::make_hemisphere(6, 16);
  cap.V.col(1).array() += 5.0;
  const Eigen::MatrixXd UVc = planar_projection(cap);
  ASSERT_LT(disk.num_faces(), 256);
  ASSERT_GE(disks.num_faces(), 256);
  ASSERT_LT(cap.num_faces(), 256);
  mesh::TriMesh grid = mesh::make_grid(30, 30);
  grid.V.col(1).array() -= 5.0;
  const mesh::TriMesh all = mesh::concatenate(mesh::concatenate(disks, cap), grid);
  ASSERT_LT(10 * cap.num_faces(), all.num_faces());
  Eigen::MatrixXd UV(all.num_vertices(), 2);
  UV << UVs, UVc, planar_projection(grid);

  const abf::RefineResult rd = abf::refine_lengths(disks, UVs), rc = abf::refine_lengths(cap, UVc);
  const abf::RefineResult r = abf::refine_lengths(all, UV);
  EXPECT_LT(rd.iterations, rc.iterations);
  EXPECT_EQ(r.iterations, rc.iterations);
  const std::vector<Sv> together = face_singular_values(all, r.UV);
  const double disks_change = singular_value_change(together, 0, face_singular_values(disks, rd.UV));
  const double cap_change = singular_value_change(together, disks.num_faces(), face_singular_values(cap, rc.UV));
  EXPECT_LT(disks_change, 1e-9);
  EXPECT_LT(cap_change, 1e-9);
  std::printf("    disks %d iterations, cap %d, together %d; largest singular value change %.3g and %.3g\n",
              rd.iterations, rc.iterations, r.iterations, disks_change, cap_change);
}

// The flattening's vertex order (two charts, one after the other) is a permutation and
// gives Ceres the same problem: the same refined layout as Ceres' own ordering.
TEST(RefineLengths, FlatteningVertexRankGivesTheSameResult) {
  mesh::TriMesh a = mesh::make_grid(14, 14, 0.1, 2);
  mesh::TriMesh b = mesh::make_hemisphere(6, 16);
  b.V.col(0).array() += 5.0;
  const mesh::TriMesh mesh = mesh::concatenate(a, b);
  const abf::Flattening flat = abf::flatten(mesh);
  ASSERT_EQ(static_cast<int>(flat.vertex_rank.size()), mesh.num_vertices());
  std::vector<int> sorted = flat.vertex_rank;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < mesh.num_vertices(); ++k) ASSERT_EQ(sorted[k], k);
  // Chart a's vertices come first.
  for (int v = 0; v < a.num_vertices(); ++v) EXPECT_LT(flat.vertex_rank[v], a.num_vertices());

  const abf::RefineResult own = abf::refine_lengths(mesh, flat.UV);
  const abf::RefineResult shared = abf::refine_lengths(mesh, flat.UV, {}, flat.vertex_rank);
  EXPECT_EQ(shared.flipped_after, 0);
  EXPECT_NEAR(shared.energy_after, own.energy_after, 1e-9);
  EXPECT_LT((shared.UV - own.UV).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_THROW(abf::refine_lengths(mesh, flat.UV, {}, std::vector<int>(3, 0)), mesh::InvalidInput);
}

// The run stops once the decrease still expected is below relative_tolerance * E, so its
// energy is within about that fraction of a run converged much further (an extrapolation
// from the first steps: 1.1e-3 here at 1e-3), in fewer iterations.
// A bumpy grid of 12K vertices after ABF (above 1e4 vertices the trust region starts at
// the vertex count).
TEST(RefineLengths, StopsWithinItsToleranceOfTheConvergedEnergy) {
  const mesh::TriMesh mesh = mesh::make_grid(109, 109, 0.1, 3);
  ASSERT_GT(mesh.num_vertices(), 10000);
  const abf::Flattening flat = abf::flatten(mesh);
  abf::RefineOptions tight;
  tight.relative_tolerance = 1e-7;
  const abf::RefineResult converged = abf::refine_lengths(mesh, flat.UV, tight, flat.vertex_rank);
  const abf::RefineResult r = abf::refine_lengths(mesh, flat.UV, {}, flat.vertex_rank);
  EXPECT_EQ(r.termination, abf::RefineTermination::converged);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_LT(r.energy_after, 0.5 * r.energy_before);
  EXPECT_LE(r.energy_after, converged.energy_after * (1 + 2 * abf::RefineOptions{}.relative_tolerance));
  EXPECT_GE(r.energy_after, converged.energy_after * (1 - 1e-9));
  EXPECT_LE(r.iterations, 3);
  EXPECT_LT(r.iterations, converged.iterations);
  std::printf("    E %.6g -> %.6g in %d it (tolerance 1e-7: %.6g in %d it)\n", r.energy_before,
              r.energy_after, r.iterations, converged.energy_after, converged.iterations);
}

// A caller that needs the layout within a distortion bound, and no lower: the refinement
// stops at the first step that reaches it, short of convergence, and not before; with
// Levenberg-Marquardt and with dogleg (the strategy the pipeline gives such a caller).
TEST(RefineLengths, StopsOnceWithinTheDistortionAsked) {
  const mesh::TriMesh mesh = mesh::make_grid(30, 30, 0.1, 2);
  const Eigen::MatrixXd UV = conformal_warp(mesh);
  auto e_d = [&](const Eigen::MatrixXd& uv) { return 4 * metrics(mesh, uv).symmetric_dirichlet; };
  const abf::RefineResult full = abf::refine_lengths(mesh, UV);
  const double start = e_d(UV), converged = e_d(full.UV);
  ASSERT_GT(full.iterations, 2);
  for (const abf::RefineStrategy strategy : {abf::RefineStrategy::levenberg_marquardt, abf::RefineStrategy::dogleg}) {
    SCOPED_TRACE(strategy == abf::RefineStrategy::dogleg ? "dogleg" : "levenberg_marquardt");
    abf::RefineOptions o;
    o.strategy = strategy;
    o.stop_distortion = converged + 0.2 * (start - converged);
    const abf::RefineResult r = abf::refine_lengths(mesh, UV, o);
    EXPECT_EQ(r.termination, abf::RefineTermination::converged);
    EXPECT_EQ(r.flipped_after, 0);
    EXPECT_LE(e_d(r.UV), o.stop_distortion);
    EXPECT_GT(e_d(r.UV), converged + 1e-6);
    EXPECT_GT(r.iterations, 0);
    EXPECT_LT(r.iterations, full.iterations);
    std::printf("    E_d %.4f -> %.4f in %d it (stop at %.4f; converged %.4f in %d it)\n", start, e_d(r.UV),
                r.iterations, o.stop_distortion, converged, full.iterations);
    // Already within it: no step.
    o.stop_distortion = start + 1.0;
    EXPECT_EQ(abf::refine_lengths(mesh, UV, o).iterations, 0);
  }
}

TEST(RefineLengths, RefusesFlippedInputAndReturnsItUnchanged) {
  const mesh::TriMesh mesh = mesh::make_grid(6, 6);
  Eigen::MatrixXd UV = planar_projection(mesh);
  // Push an interior vertex across its neighbours: some of its faces flip.
  const int v = 3 * 7 + 3;  // grid vertex (3, 3) of a 7 x 7 vertex grid
  UV(v, 0) += 0.4;
  ASSERT_GT(negative_faces(mesh, UV), 0);
  const abf::RefineResult r = abf::refine_lengths(mesh, UV);
  EXPECT_EQ(r.flipped_before, negative_faces(mesh, UV));
  EXPECT_EQ(r.termination, abf::RefineTermination::refused_flipped_input);
  EXPECT_FALSE(r.warnings.empty());
  EXPECT_EQ((r.UV - UV).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.iterations, 0);
}

TEST(RefineLengths, FaceDegenerateIn3DKeepsItsUVOrientation) {
  // Lift a grid vertex in 3D onto the line through two others of one of its faces: that
  // face has no 3D area (no energy), its UV triangle must still stay ccw.
  mesh::TriMesh mesh = mesh::make_grid(6, 6);
  const Eigen::MatrixXd UV = planar_projection(mesh);
  int face = -1;
  for (int f = 0; f < mesh.num_faces() && face < 0; ++f)
    if (mesh.F(f, 0) == 8) face = f;  // interior vertex (1, 1) of the 7 x 7 vertex grid
  ASSERT_GE(face, 0);
  const int a = mesh.F(face, 0), b = mesh.F(face, 1), c = mesh.F(face, 2);
  mesh.V.row(a) = 2 * mesh.V.row(b) - mesh.V.row(c);  // a, b, c collinear in 3D
  ASSERT_TRUE(mesh::is_degenerate_triangle(mesh.V.row(a), mesh.V.row(b), mesh.V.row(c)));
  const abf::RefineResult r = abf::refine_lengths(mesh, UV);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(negative_faces(mesh, r.UV), 0);
  EXPECT_LT(r.energy_after, r.energy_before);
  for (const auto& w : r.warnings) EXPECT_EQ(w.find("not orientation-guarded"), std::string::npos) << w;
}

TEST(RefineLengths, ThrowsOnBadInput) {
  const mesh::TriMesh mesh = mesh::make_grid(3, 3);
  const Eigen::MatrixXd UV = planar_projection(mesh);
  EXPECT_THROW(abf::refine_lengths(mesh, UV.topRows(3)), mesh::InvalidInput);
  Eigen::MatrixXd bad = UV;
  bad(2, 1) = std::nan("");
  EXPECT_THROW(abf::refine_lengths(mesh, bad), mesh::InvalidInput);
  abf::RefineOptions o;
  o.length_weight = 1.5;
  EXPECT_THROW(abf::refine_lengths(mesh, UV, o), mesh::InvalidInput);
  o = {};
  o.max_seconds = 0;
  EXPECT_THROW(abf::refine_lengths(mesh, UV, o), mesh::InvalidInput);
  o = {};
  o.relative_tolerance = -1;
  EXPECT_THROW(abf::refine_lengths(mesh, UV, o), mesh::InvalidInput);
  o = {};
  o.max_iterations = -1;
  EXPECT_THROW(abf::refine_lengths(mesh, UV, o), mesh::InvalidInput);
  for (double stop : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o = {};
    o.stop_distortion = stop;
    EXPECT_THROW(abf::refine_lengths(mesh, UV, o), mesh::InvalidInput) << stop;
  }
  mesh::TriMesh broken = mesh;
  broken.F(0, 1) = mesh.num_vertices();
  EXPECT_THROW(abf::refine_lengths(broken, UV), mesh::InvalidInput);
}

TEST(RefineLengths, ReportsSelfOverlappingBoundary) {
  // A straight strip (3D) laid out as 1.5 turns of an annulus: flip-free, but its
  // boundary crosses itself, and bending a thin strip costs so little energy that the
  // refinement does not unwind it within a few iterations.
  mesh::TriMesh strip = mesh::make_grid(150, 2);
  const double turns = 1.5, r0 = 1.0, width = 0.1;
  const double length = 2 * kPi * turns * (r0 + width / 2);
  Eigen::MatrixXd UV(strip.num_vertices(), 2);
  for (int v = 0; v < strip.num_vertices(); ++v) {
    const double x = strip.V(v, 0), y = strip.V(v, 1);
    strip.V(v, 0) = x * length;
    strip.V(v, 1) = y * width;
    const double theta = 2 * kPi * turns * x, r = r0 + width * (1 - y);
    UV(v, 0) = r * std::cos(theta);
    UV(v, 1) = r * std::sin(theta);
  }
  ASSERT_EQ(negative_faces(strip, UV), 0);
  abf::RefineOptions o;
  o.max_iterations = 3;
  const abf::RefineResult r = abf::refine_lengths(strip, UV, o);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_TRUE(r.boundary_self_overlap);
  ASSERT_EQ(r.overlapping_charts.size(), 1u);
  EXPECT_EQ(r.overlapping_charts[0], 0);
  // Only 1.0 turn (minus a gap) does not overlap.
  Eigen::MatrixXd UV1 = UV;
  for (int v = 0; v < strip.num_vertices(); ++v) {
    const double x = strip.V(v, 0) / length, y = strip.V(v, 1) / width;
    const double theta = 2 * kPi * 0.9 * x, r = r0 + width * (1 - y);
    UV1(v, 0) = r * std::cos(theta);
    UV1(v, 1) = r * std::sin(theta);
  }
  o.max_iterations = 0;
  EXPECT_FALSE(abf::refine_lengths(strip, UV1, o).boundary_self_overlap);
}

TEST(RefineLengths, ProgressCallbackCanCancel) {
  const mesh::TriMesh mesh = mesh::make_grid(20, 20, 0.2, 3);
  const Eigen::MatrixXd UV = planar_projection(mesh);
  abf::RefineOptions o;
  int calls = 0;
  double last = -1;
  bool monotone = true;
  o.progress = [&](double fraction) {
    monotone = monotone && fraction >= last && fraction <= 1.0;
    last = fraction;
    return ++calls < 3;
  };
  const abf::RefineResult r = abf::refine_lengths(mesh, UV, o);
  EXPECT_EQ(r.termination, abf::RefineTermination::cancelled);
  EXPECT_EQ(calls, 3);
  EXPECT_TRUE(monotone);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_LE(r.energy_after, r.energy_before);
  EXPECT_LE(r.iterations, 3);
}

TEST(RefineLengths, IterationLimitIsReportedWithAWarning) {
  const mesh::TriMesh mesh = mesh::make_hemisphere(10, 24);
  abf::RefineOptions o;
  o.max_iterations = 1;
  const abf::RefineResult r = abf::refine_lengths(mesh, planar_projection(mesh), o);
  EXPECT_EQ(r.termination, abf::RefineTermination::max_iterations);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LT(r.energy_after, r.energy_before);
  const std::string expected = "refine_lengths: stopped at max_iterations after 1 iterations, not converged";
  EXPECT_NE(std::find(r.warnings.begin(), r.warnings.end(), expected), r.warnings.end());
}

TEST(RefineLengths, TerminationNames) {
  // The texts the CLI's JSON and the warnings carry.
  EXPECT_EQ(abf::to_string(abf::RefineTermination::converged), "converged");
  EXPECT_EQ(abf::to_string(abf::RefineTermination::max_iterations), "max_iterations");
  EXPECT_EQ(abf::to_string(abf::RefineTermination::max_seconds), "max_seconds");
  EXPECT_EQ(abf::to_string(abf::RefineTermination::cancelled), "cancelled");
  EXPECT_EQ(abf::to_string(abf::RefineTermination::refused_flipped_input), "refused_flipped_input");
  EXPECT_EQ(abf::to_string(abf::RefineTermination::failed), "failed");
}

}  // namespace
