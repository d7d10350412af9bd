#include "texture/atlas/split_overlapping.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace atlas {
namespace {

using Tri = std::array<Eigen::Vector2d, 3>;

// Separating-axis test for two triangles in the plane (exact for convex polygons with the
// edge normals as axes): true when on every axis the projections overlap by more than eps.
bool interiors_overlap(const Tri& a, const Tri& b, double eps) {
  for (const Tri* t : {&a, &b}) {
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector2d d = (*t)[(e + 1) % 3] - (*t)[e];
      const double len = d.norm();
      if (len == 0.0) continue;
      const Eigen::Vector2d n(-d.y() / len, d.x() / len);
      double lo_a = std::numeric_limits<double>::infinity(), hi_a = -lo_a, lo_b = lo_a, hi_b = -lo_a;
      for (int k = 0; k < 3; ++k) {
        lo_a = std::min(lo_a, a[k].dot(n)), hi_a = std::max(hi_a, a[k].dot(n));
        lo_b = std::min(lo_b, b[k].dot(n)), hi_b = std::max(hi_b, b[k].dot(n));
      }
      if (std::min(hi_a, hi_b) - std::max(lo_a, lo_b) <= eps) return false;
    }
  }
  return true;
}

}  // namespace

OverlapSplitResult split_overlapping(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                                     const std::vector<int>& faces, const OverlapSplitOptions& options) {
  OverlapSplitResult result;
  const int n = static_cast<int>(faces.size());
  if (n == 0) return result;
  std::vector<Tri> tri(n);
  std::vector<std::tuple<int, int, int>> edge_face;  // (lower vertex, upper vertex, local face)
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int i = 0; i < n; ++i) {
    const int f = faces[i];
    if (f < 0 || f >= F.rows()) {
      throw mesh::InvalidInput("split_overlapping: face " + std::to_string(f) + " out of range 0.." +
                                std::to_string(F.rows() - 1));
    }
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      if (v < 0 || v >= UV.rows()) {
        throw mesh::InvalidInput("split_overlapping: face " + std::to_string(f) + " has vertex " +
                                  std::to_string(v) + " out of range");
      }
      tri[i][k] = UV.row(v).transpose();
      lo = lo.cwiseMin(tri[i][k]);
      hi = hi.cwiseMax(tri[i][k]);
      const int w = F(f, (k + 1) % 3);
      edge_face.emplace_back(std::min(v, w), std::max(v, w), i);
    }
  }
  std::sort(edge_face.begin(), edge_face.end());
  // Faces across each shared edge (CSR): the region grows through edges, so a piece never
  // hangs on a single vertex.
  std::vector<std::pair<int, int>> adjacent;
  for (size_t a = 0; a < edge_face.size();) {
    size_t b = a;
    while (b < edge_face.size() && std::get<0>(edge_face[b]) == std::get<0>(edge_face[a]) &&
           std::get<1>(edge_face[b]) == std::get<1>(edge_face[a]))
      ++b;
    for (size_t x = a; x < b; ++x)
      for (size_t y = a; y < b; ++y)
        if (x != y) adjacent.emplace_back(std::get<2>(edge_face[x]), std::get<2>(edge_face[y]));
    a = b;
  }
  std::sort(adjacent.begin(), adjacent.end());
  const double diag = (hi - lo).norm();
  const double eps = options.tolerance * diag;
  // Uniform grid with about one face per cell.
  const Eigen::Vector2d ext = (hi - lo).cwiseMax(diag * 1e-9 + std::numeric_limits<double>::min());
  const double cell = std::max(std::sqrt(ext.prod() / n), std::max(ext.x(), ext.y()) / 4096.0);
  const int gx = std::max(1, static_cast<int>(std::ceil(ext.x() / cell)));
  const int gy = std::max(1, static_cast<int>(std::ceil(ext.y() / cell)));
  auto cell_range = [&](const Tri& t, int& x0, int& x1, int& y0, int& y1) {
    Eigen::Vector2d a = t[0].cwiseMin(t[1]).cwiseMin(t[2]), b = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
    x0 = std::clamp(static_cast<int>(std::floor((a.x() - lo.x()) / cell)), 0, gx - 1);
    x1 = std::clamp(static_cast<int>(std::floor((b.x() - lo.x()) / cell)), 0, gx - 1);
    y0 = std::clamp(static_cast<int>(std::floor((a.y() - lo.y()) / cell)), 0, gy - 1);
    y1 = std::clamp(static_cast<int>(std::floor((b.y() - lo.y()) / cell)), 0, gy - 1);
  };
  std::vector<std::vector<int>> grid(static_cast<size_t>(gx) * gy);
  std::vector<int> piece_of(n, -1), seen(n, -1), touched;
  int next_seed = 0;
  for (int piece = 0;; ++piece) {
    while (next_seed < n && piece_of[next_seed] >= 0) ++next_seed;
    if (next_seed == n) break;
    for (int c : touched) grid[c].clear();
    touched.clear();
    std::vector<int> members;
    std::deque<int> queue{next_seed};
    seen[next_seed] = piece;
    while (!queue.empty()) {
      const int i = queue.front();
      queue.pop_front();
      int x0, x1, y0, y1;
      cell_range(tri[i], x0, x1, y0, y1);
      const bool flat = std::abs(mesh::signed_area_2d(tri[i][0], tri[i][1], tri[i][2])) <= eps * diag;
      bool overlaps = false;
      for (int y = y0; y <= y1 && !overlaps && !flat; ++y) {
        for (int x = x0; x <= x1 && !overlaps; ++x) {
          for (int j : grid[static_cast<size_t>(y) * gx + x]) {
            if (interiors_overlap(tri[i], tri[j], eps)) {
              overlaps = true;
              break;
            }
          }
        }
      }
      if (overlaps) continue;  // placed faces only grow: it stays out of this piece
      piece_of[i] = piece;
      members.push_back(faces[i]);
      if (!flat) {
        for (int y = y0; y <= y1; ++y) {
          for (int x = x0; x <= x1; ++x) {
            const size_t c = static_cast<size_t>(y) * gx + x;
            if (grid[c].empty()) touched.push_back(static_cast<int>(c));
            grid[c].push_back(i);
          }
        }
      }
      for (auto it = std::lower_bound(adjacent.begin(), adjacent.end(), std::make_pair(i, -1));
           it != adjacent.end() && it->first == i; ++it) {
        const int j = it->second;
        if (piece_of[j] < 0 && seen[j] != piece) {
          seen[j] = piece;
          queue.push_back(j);
        }
      }
    }
    std::sort(members.begin(), members.end());
    result.pieces.push_back(std::move(members));
  }
  return result;
}

}  // namespace atlas
