#include "abf/boundary_overlap.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace abf {
namespace {

// Do segments p0p1 and q0q1 intersect (touching included)?
int orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  return (d > 0.0) - (d < 0.0);
}
bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}
bool segments_intersect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                        const Eigen::Vector2d& q0, const Eigen::Vector2d& q1) {
  const int o1 = orientation(p0, p1, q0), o2 = orientation(p0, p1, q1);
  const int o3 = orientation(q0, q1, p0), o4 = orientation(q0, q1, p1);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(p0, p1, q0)) return true;
  if (o2 == 0 && on_segment(p0, p1, q1)) return true;
  if (o3 == 0 && on_segment(q0, q1, p0)) return true;
  if (o4 == 0 && on_segment(q0, q1, p1)) return true;
  return false;
}

}  // namespace

// A uniform grid of about #segments cells (cell at least the mean segment length) bins the
// segments by bounding box; only segments in a common cell are tested.
bool boundary_overlaps(const std::vector<std::pair<int, int>>& segments, const Eigen::MatrixXd& UV) {
  const int n = static_cast<int>(segments.size());
  if (n < 3) return false;
  Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  double total_length = 0.0;
  for (const auto& [i, j] : segments) {
    const Eigen::Vector2d a = UV.row(i).transpose(), b = UV.row(j).transpose();
    lo = lo.cwiseMin(a).cwiseMin(b);
    hi = hi.cwiseMax(a).cwiseMax(b);
    total_length += (b - a).norm();
  }
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-300);
  const double cell = std::max(total_length / n, std::sqrt(extent.x() * extent.y() / n));
  const int nx = std::clamp(static_cast<int>(extent.x() / cell) + 1, 1, 4096);
  const int ny = std::clamp(static_cast<int>(extent.y() / cell) + 1, 1, 4096);
  const double cx = extent.x() / nx, cy = extent.y() / ny;
  std::vector<std::vector<int>> grid(static_cast<size_t>(nx) * ny);
  auto cell_of = [&](double x, double lo_x, double size, int count) {
    return std::clamp(static_cast<int>((x - lo_x) / size), 0, count - 1);
  };
  for (int s = 0; s < n; ++s) {
    const Eigen::Vector2d a = UV.row(segments[s].first).transpose();
    const Eigen::Vector2d b = UV.row(segments[s].second).transpose();
    const int x0 = cell_of(std::min(a.x(), b.x()), lo.x(), cx, nx);
    const int x1 = cell_of(std::max(a.x(), b.x()), lo.x(), cx, nx);
    const int y0 = cell_of(std::min(a.y(), b.y()), lo.y(), cy, ny);
    const int y1 = cell_of(std::max(a.y(), b.y()), lo.y(), cy, ny);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) grid[static_cast<size_t>(y) * nx + x].push_back(s);
  }
  for (const auto& bucket : grid) {
    for (size_t i = 0; i < bucket.size(); ++i) {
      const auto [a0, a1] = segments[bucket[i]];
      for (size_t j = i + 1; j < bucket.size(); ++j) {
        const auto [b0, b1] = segments[bucket[j]];
        if (a0 == b0 || a0 == b1 || a1 == b0 || a1 == b1) continue;
        if (segments_intersect(UV.row(a0).transpose(), UV.row(a1).transpose(),
                               UV.row(b0).transpose(), UV.row(b1).transpose()))
          return true;
      }
    }
  }
  return false;
}

}  // namespace abf
