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

// Rotating calipers (Toussaint 1983): a convex polygon's projections on a direction rise,
// then fall along it, and the point of the largest moves forward as the direction turns with
// the hull's edges, so each pointer passes the hull about once: linear in the hull's size
// instead of quadratic (a fan of 1M faces is a disk of 1M hull points).
class Caliper {
 public:
  explicit Caliper(const std::vector<Eigen::Vector2d>& hull) : hull_(hull) {}

  // The largest projection of the hull's points on dir; successive dirs must turn with the
  // hull's order (forward), as its edges' directions and their normals do.
  double largest(const Eigen::Vector2d& dir) {
    const size_t h = hull_.size();
    if (!started_) {  // the first direction: a full scan
      started_ = true;
      for (size_t j = 1; j < h; ++j)
        if (hull_[j].dot(dir) > hull_[k_].dot(dir)) k_ = j;
    }
    for (size_t steps = 0; steps < h && hull_[(k_ + 1) % h].dot(dir) >= hull_[k_].dot(dir); ++steps) k_ = (k_ + 1) % h;
    return hull_[k_].dot(dir);
  }

 private:
  const std::vector<Eigen::Vector2d>& hull_;
  size_t k_ = 0;
  bool started_ = false;
};

}  // namespace

double min_area_box_angle(const std::vector<Eigen::Vector2d>& pts) {
  const std::vector<Eigen::Vector2d> hull = convex_hull(pts);
  if (hull.size() < 3) return 0.0;
  double best_area = std::numeric_limits<double>::infinity(), best_angle = 0.0;
  Caliper along(hull), against(hull), across(hull), back(hull);  // +d, -d, +n, -n
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    const double len = e.norm();
    if (len == 0.0) continue;
    const Eigen::Vector2d d = e / len, n(-d.y(), d.x());
    const double area = (along.largest(d) + against.largest(-d)) * (across.largest(n) + back.largest(-n));
    if (area < best_area * (1.0 - 1e-12)) {
      best_area = area;
      best_angle = std::atan2(d.y(), d.x());
    }
  }
  return best_angle;
}

}  // namespace atlas
