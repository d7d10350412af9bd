// The minimum-area box's angle by rotating calipers, against the box measured at each hull
// edge's angle directly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "texture/atlas/min_area_box.h"

namespace {

// The area of the points' bounding box once rotated by -angle.
double box_area(const std::vector<Eigen::Vector2d>& pts, double angle) {
  const Eigen::Vector2d d(std::cos(angle), std::sin(angle)), n(-d.y(), d.x());
  double lo_d = INFINITY, hi_d = -INFINITY, lo_n = INFINITY, hi_n = -INFINITY;
  for (const Eigen::Vector2d& p : pts) {
    lo_d = std::min(lo_d, p.dot(d)), hi_d = std::max(hi_d, p.dot(d));
    lo_n = std::min(lo_n, p.dot(n)), hi_n = std::max(hi_n, p.dot(n));
  }
  return (hi_d - lo_d) * (hi_n - lo_n);
}

}  // namespace

TEST(MinAreaBox, RotatedRectangleIsFoundExactly) {
  // A 4 x 1 rectangle turned by 0.3 rad, with points inside.
  const double a = 0.3;
  const Eigen::Vector2d d(std::cos(a), std::sin(a)), n(-d.y(), d.x());
  const std::vector<Eigen::Vector2d> pts = {0 * d, 4 * d, 4 * d + n, n, 2 * d + 0.5 * n, d + 0.2 * n};
  EXPECT_NEAR(box_area(pts, atlas::min_area_box_angle(pts)), 4.0, 1e-12);
}

TEST(MinAreaBox, RandomPointsGiveTheSmallestBoxOfAllEdgeAngles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> pts(60);
    for (Eigen::Vector2d& p : pts) p = Eigen::Vector2d(3 * u(rng), u(rng));
    // The smallest box has a side on a hull edge, so it is among those of every pair's angle.
    double brute = INFINITY;
    for (const Eigen::Vector2d& p : pts)
      for (const Eigen::Vector2d& q : pts)
        if (p != q) brute = std::min(brute, box_area(pts, std::atan2(q.y() - p.y(), q.x() - p.x())));
    EXPECT_NEAR(box_area(pts, atlas::min_area_box_angle(pts)), brute, 1e-12 * brute) << trial;
  }
}

TEST(MinAreaBox, HullOfATwoHundredThousandPointEllipse) {
  // Every point on the hull (a fan of 200,000 faces flattens to such a disk): the former
  // search, quadratic in the hull, took minutes here. The ellipse's smallest box is its
  // axes' one, 2a x 2b.
  const int n = 200000;
  const double a = 3.0, b = 1.0, turn = 0.2;
  std::vector<Eigen::Vector2d> pts(n);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    const Eigen::Vector2d e(a * std::cos(t), b * std::sin(t));
    pts[i] = Eigen::Vector2d(std::cos(turn) * e.x() - std::sin(turn) * e.y(), std::sin(turn) * e.x() + std::cos(turn) * e.y());
  }
  const double angle = atlas::min_area_box_angle(pts);
  EXPECT_NEAR(box_area(pts, angle), 4 * a * b, 1e-6);
  EXPECT_NEAR(std::remainder(angle - turn, M_PI / 2), 0.0, 1e-3);
}
