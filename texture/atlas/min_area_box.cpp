#include "texture/atlas/min_area_box.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace atlas {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; returns the hull counter-clockwise without repeated points.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace

double min_area_box_angle(const std::vector<Eigen::Vector2d>& pts) {
  const std::vector<Eigen::Vector2d> hull = convex_hull(pts);
  if (hull.size() < 3) return 0.0;
  double best_area = std::numeric_limits<double>::infinity(), best_angle = 0.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    const double len = e.norm();
    if (len == 0.0) continue;
    const Eigen::Vector2d d = e / len, n(-d.y(), d.x());
    double lo_d = std::numeric_limits<double>::infinity(), hi_d = -lo_d, lo_n = lo_d, hi_n = -lo_d;
    for (const Eigen::Vector2d& p : hull) {
      const double a = p.dot(d), b = p.dot(n);
      lo_d = std::min(lo_d, a), hi_d = std::max(hi_d, a);
      lo_n = std::min(lo_n, b), hi_n = std::max(hi_n, b);
    }
    const double area = (hi_d - lo_d) * (hi_n - lo_n);
    if (area < best_area * (1.0 - 1e-12)) {
      best_area = area;
      best_angle = std::atan2(d.y(), d.x());
    }
  }
  return best_angle;
}

}  // namespace atlas
