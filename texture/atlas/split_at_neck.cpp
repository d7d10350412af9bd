#include "texture/atlas/split_at_neck.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "texture/atlas/chart_sweep.h"

namespace atlas {
namespace {

// The sides of a line cut along d, with the faces within `band` (of the chart's extent
// along d) of the line between them re-sided by a minimum cut.
std::vector<int> straightened(const SweepChart& chart, const std::vector<int>& side, const Eigen::Vector2d& d,
                              double band) {
  const int n = static_cast<int>(chart.faces.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, last0 = -lo, first1 = lo;
  for (int i = 0; i < n; ++i) {
    const double t = chart.centroid[i].dot(d);
    lo = std::min(lo, t), hi = std::max(hi, t);
    if (side[i] == 0) last0 = std::max(last0, t);
    if (side[i] == 1) first1 = std::min(first1, t);
  }
  const double line = (last0 + first1) / 2, width = band * (hi - lo);
  std::vector<int> layer(n, -1);
  for (int i = 0; i < n; ++i) {
    const double t = chart.centroid[i].dot(d);
    if (t < line - width) layer[i] = 0;
    if (t > line + width) layer[i] = 1;
  }
  return minimum_cut(chart, layer);
}

}  // namespace

std::vector<NeckSplitResult> split_at_neck(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                                           const std::vector<int>& faces, const NeckSplitOptions& options,
                                           const std::vector<double>& min_piece_areas) {
  for (double f : min_piece_areas)
    if (!(f > 0.0 && f <= 0.5))
      throw mesh::InvalidInput("split_at_neck: min_piece_area = " + std::to_string(f) + ", expected in (0, 0.5]");
  if (options.directions < 1) {
    throw mesh::InvalidInput("split_at_neck: directions = " + std::to_string(options.directions) +
                              ", expected >= 1");
  }
  if (!(options.cut_weight >= 0.0)) {
    throw mesh::InvalidInput("split_at_neck: cut_weight = " + std::to_string(options.cut_weight) + ", expected >= 0");
  }
  if (!(options.band >= 0.0 && options.band <= 0.5)) {
    throw mesh::InvalidInput("split_at_neck: band = " + std::to_string(options.band) + ", expected in [0, 0.5]");
  }
  const int m = static_cast<int>(min_piece_areas.size());
  std::vector<NeckSplitResult> results(m);
  const SweepChart chart = sweep_chart(mesh, UV, faces, "split_at_neck", options.edge_weight);
  const int n = static_cast<int>(faces.size());
  const double total = chart.total_area;
  if (n < 2 || !(total > 0.0)) return results;
  const double axis = principal_axis(chart);

  const double unit = std::sqrt(total);
  // The best position so far of each fraction: the sweeps are shared, only the positions
  // each fraction admits differ.
  struct Best {
    double score = std::numeric_limits<double>::infinity(), cut = 0.0, theta = 0.0;
    int direction = -1, p = -1;
  };
  std::vector<Best> best(m);
  // The face ranks of the directions some fraction's best position is in (others are dropped):
  // a new best position records its direction, not a copy of the ranks.
  std::vector<std::vector<int>> rank(options.directions);
  // Extents of the faces before (prefix) and after (suffix) each position, along d and e.
  std::vector<Eigen::Vector4d> prefix(n), suffix(n);  // (min t, max t, min s, max s)
  std::vector<Eigen::Vector4d> extent(n);
  auto join = [](const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
    return Eigen::Vector4d(std::min(a[0], b[0]), std::max(a[1], b[1]), std::min(a[2], b[2]), std::max(a[3], b[3]));
  };
  auto square = [](const Eigen::Vector4d& x) {
    const double side = std::max(x[1] - x[0], x[3] - x[2]);
    return side * side;
  };
  for (int k = 0; k < options.directions; ++k) {
    const double theta = axis + k * mesh::kPi / options.directions;
    const Eigen::Vector2d d(std::cos(theta), std::sin(theta)), e(-d.y(), d.x());
    for (int i = 0; i < n; ++i) {
      const double inf = std::numeric_limits<double>::infinity();
      extent[i] = Eigen::Vector4d(inf, -inf, inf, -inf);
      for (const Eigen::Vector2d& q : chart.corner[i]) {
        const double a = q.dot(d), b = q.dot(e);
        extent[i] = join(extent[i], Eigen::Vector4d(a, a, b, b));
      }
    }
    Sweep sweep = sweep_along(chart, d);
    prefix[0] = extent[sweep.order[0]];
    for (int r = 1; r < n; ++r) prefix[r] = join(prefix[r - 1], extent[sweep.order[r]]);
    suffix[n - 1] = extent[sweep.order[n - 1]];
    for (int r = n - 2; r >= 0; --r) suffix[r] = join(suffix[r + 1], extent[sweep.order[r]]);
    double left = 0.0;
    for (int p = 0; p + 1 < n; ++p) {
      left += chart.area[sweep.order[p]];
      const double score = (square(prefix[p]) + square(suffix[p + 1])) / total + options.cut_weight * sweep.cut[p] / unit;
      for (int j = 0; j < m; ++j) {
        if (left < min_piece_areas[j] * total || total - left < min_piece_areas[j] * total) continue;
        if (score < best[j].score * (1.0 - 1e-12)) best[j] = {score, sweep.cut[p], theta, k, p};
      }
    }
    rank[k] = std::move(sweep.rank);
    for (int kk = 0; kk <= k; ++kk)
      if (std::none_of(best.begin(), best.end(), [&](const Best& b) { return b.direction == kk; })) rank[kk] = {};
  }
  for (int j = 0; j < m; ++j) {
    if (best[j].p < 0) continue;
    std::vector<int> side(n);
    const std::vector<int>& r = rank[best[j].direction];
    for (int i = 0; i < n; ++i) side[i] = r[i] <= best[j].p ? 0 : 1;
    if (options.band > 0.0)
      side = straightened(chart, side, Eigen::Vector2d(std::cos(best[j].theta), std::sin(best[j].theta)), options.band);
    results[j].cut_length = options.band > 0.0 || options.edge_weight ? cut_length(chart, side) : best[j].cut;
    results[j].pieces = side_pieces(chart, side);
  }
  return results;
}

NeckSplitResult split_at_neck(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                              const std::vector<int>& faces, const NeckSplitOptions& options) {
  return split_at_neck(mesh, UV, faces, options, {options.min_piece_area}).front();
}

}  // namespace atlas
