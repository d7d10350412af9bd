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

namespace atlas {

NeckSplitResult split_at_neck(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                              const std::vector<int>& faces, const NeckSplitOptions& options) {
  if (!(options.min_piece_area > 0.0 && options.min_piece_area <= 0.5)) {
    throw mesh::InvalidInput("split_at_neck: min_piece_area = " + std::to_string(options.min_piece_area) +
                              ", expected in (0, 0.5]");
  }
  if (options.directions < 1) {
    throw mesh::InvalidInput("split_at_neck: directions = " + std::to_string(options.directions) +
                              ", expected >= 1");
  }
  if (!(options.cut_weight >= 0.0)) {
    throw mesh::InvalidInput("split_at_neck: cut_weight = " + std::to_string(options.cut_weight) + ", expected >= 0");
  }
  NeckSplitResult result;
  const int n = static_cast<int>(faces.size());
  std::vector<Eigen::Vector2d> centroid(n);
  std::vector<std::array<Eigen::Vector2d, 3>> corner(n);
  std::vector<double> area(n);
  std::vector<std::tuple<int, int, int>> edges;  // (lower vertex, upper vertex, local face)
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    const int f = faces[i];
    if (f < 0 || f >= mesh.num_faces()) {
      throw mesh::InvalidInput("split_at_neck: face " + std::to_string(f) + " out of range");
    }
    std::array<Eigen::Vector2d, 3> p;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k), w = mesh.F(f, (k + 1) % 3);
      if (v < 0 || v >= UV.rows() || v >= mesh.num_vertices()) {
        throw mesh::InvalidInput("split_at_neck: face " + std::to_string(f) + " has vertex " +
                                  std::to_string(v) + " out of range");
      }
      p[k] = UV.row(v).transpose();
      edges.emplace_back(std::min(v, w), std::max(v, w), i);
    }
    centroid[i] = (p[0] + p[1] + p[2]) / 3.0;
    corner[i] = p;
    area[i] = std::abs(mesh::signed_area_2d(p[0], p[1], p[2]));
    total += area[i];
  }
  if (n < 2 || !(total > 0.0)) return result;
  std::sort(edges.begin(), edges.end());
  struct Interior {
    int a, b;
    double length;
  };
  std::vector<Interior> interior;
  for (size_t e = 0; e + 1 < edges.size(); ++e) {
    const auto& [u, v, i] = edges[e];
    const auto& [u2, v2, j] = edges[e + 1];
    if (u != u2 || v != v2) continue;
    interior.push_back({i, j, (mesh.V.row(u) - mesh.V.row(v)).norm()});
    ++e;
  }

  // Principal axis of the area-weighted centroids.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) mean += area[i] * centroid[i];
  mean /= total;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d d = centroid[i] - mean;
    sxx += area[i] * d.x() * d.x(), syy += area[i] * d.y() * d.y(), sxy += area[i] * d.x() * d.y();
  }
  const double axis = 0.5 * std::atan2(2.0 * sxy, sxx - syy);

  const double unit = std::sqrt(total);
  double best_score = std::numeric_limits<double>::infinity(), best_cut = 0.0;
  std::vector<int> best_rank;
  int best_p = -1;
  std::vector<int> order(n), rank(n);
  std::vector<double> t(n), diff(n);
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
      t[i] = centroid[i].dot(d);
      const double inf = std::numeric_limits<double>::infinity();
      extent[i] = Eigen::Vector4d(inf, -inf, inf, -inf);
      for (const Eigen::Vector2d& q : corner[i]) {
        const double a = q.dot(d), b = q.dot(e);
        extent[i] = join(extent[i], Eigen::Vector4d(a, a, b, b));
      }
    }
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return t[a] < t[b]; });
    for (int r = 0; r < n; ++r) rank[order[r]] = r;
    prefix[0] = extent[order[0]];
    for (int r = 1; r < n; ++r) prefix[r] = join(prefix[r - 1], extent[order[r]]);
    suffix[n - 1] = extent[order[n - 1]];
    for (int r = n - 2; r >= 0; --r) suffix[r] = join(suffix[r + 1], extent[order[r]]);
    // The edge between ranks r1 < r2 is cut by every position p in [r1, r2).
    std::fill(diff.begin(), diff.end(), 0.0);
    for (const Interior& edge : interior) {
      const int r1 = std::min(rank[edge.a], rank[edge.b]), r2 = std::max(rank[edge.a], rank[edge.b]);
      diff[r1] += edge.length;
      diff[r2] -= edge.length;
    }
    double cut = 0.0, left = 0.0;
    for (int p = 0; p + 1 < n; ++p) {
      cut += diff[p];
      left += area[order[p]];
      if (left < options.min_piece_area * total || total - left < options.min_piece_area * total) continue;
      const double score = (square(prefix[p]) + square(suffix[p + 1])) / total + options.cut_weight * cut / unit;
      if (score < best_score * (1.0 - 1e-12)) {
        best_score = score;
        best_cut = cut;
        best_p = p;
        best_rank = rank;
      }
    }
  }
  if (best_p < 0) return result;
  result.cut_length = best_cut;

  // Components of each side, faces joined through shared edges (a piece never hangs on a
  // single vertex).
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto side = [&](int i) { return best_rank[i] <= best_p ? 0 : 1; };
  for (const Interior& edge : interior) {
    if (side(edge.a) != side(edge.b)) continue;
    const int x = find(edge.a), y = find(edge.b);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  std::vector<int> piece_of_root(n, -1);
  std::vector<std::pair<int, int>> by_face(n);  // (face id, local) to emit pieces in face order
  for (int i = 0; i < n; ++i) by_face[i] = {faces[i], i};
  std::sort(by_face.begin(), by_face.end());
  for (const auto& [f, i] : by_face) {
    const int root = find(i);
    if (piece_of_root[root] < 0) {
      piece_of_root[root] = static_cast<int>(result.pieces.size());
      result.pieces.emplace_back();
    }
    result.pieces[piece_of_root[root]].push_back(f);
  }
  return result;
}

}  // namespace atlas
