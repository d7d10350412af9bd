#include "texture/atlas/split_overlapping.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>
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


constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;

// An arc of directions around a point: [start, start + length), radians, length <= 2 pi.
struct Arc {
  double start = 0, length = kTwoPi;
};

// The directions from c that triangle t covers: its angle at c when c is one of its corners,
// else the smallest arc holding its corners (all directions when c lies inside it).
Arc arc_from(const Eigen::Vector2d& c, const Tri& t) {
  constexpr double kMargin = 1e-9;  // rounding of atan2 must not drop a true overlap
  std::array<double, 3> angle{};
  int n = 0;
  for (const Eigen::Vector2d& p : t)
    if (p != c) angle[n++] = std::atan2(p.y() - c.y(), p.x() - c.x());
  if (n < 2) return {};
  for (int k = 1; k < n; ++k)  // (std::sort on 2-3 values trips GCC 12's -Warray-bounds)
    for (int j = k; j > 0 && angle[j] < angle[j - 1]; --j) std::swap(angle[j], angle[j - 1]);
  // The largest gap between consecutive directions; the arc is its complement.
  double gap = angle[0] + kTwoPi - angle[n - 1], after = angle[0];
  for (int k = 1; k < n; ++k)
    if (angle[k] - angle[k - 1] > gap) gap = angle[k] - angle[k - 1], after = angle[k];
  if (n == 3 && gap <= kPi + kMargin) return {};  // c inside (or on) the triangle
  return {after - kMargin, kTwoPi - gap + 2 * kMargin};
}

// The placed faces of one piece, for "does this triangle overlap any of them". Faces go into
// a uniform grid by bounding box, except faces at a hub (a vertex with many faces, as the
// centre of a fan): every face of a hub's fan touches the hub's cell, so a grid would test
// each against all. A hub keeps its faces as arcs of directions sorted by start instead;
// a face is only in the cone of its arc, so only faces whose arcs meet the triangle's arc
// seen from the hub can overlap it.
class PlacedFaces {
 public:
  PlacedFaces(const std::vector<Tri>& tri, const std::vector<int>& hub_of, const std::vector<Eigen::Vector2d>& hub_at,
              const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double eps)
      : tri_(tri), hub_of_(hub_of), hub_at_(hub_at), lo_(lo), eps_(eps), hubs_(hub_at.size()),
        hub_seen_(hub_at.size(), -1) {
    const int n = static_cast<int>(tri.size());
    // About one grid face (or hub) per cell: a fan's faces all live at its hub, so its grid
    // is one cell, not n cells that each of its long faces would cross by the hundred.
    const int in_grid = static_cast<int>(std::count(hub_of.begin(), hub_of.end(), -1) + hub_at.size());
    const Eigen::Vector2d ext = (hi - lo).cwiseMax((hi - lo).norm() * 1e-9 + std::numeric_limits<double>::min());
    cell_ = std::max(std::sqrt(ext.prod() / std::max(1, in_grid)), std::max(ext.x(), ext.y()) / 4096.0);
    gx_ = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_)));
    gy_ = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_)));
    grid_.resize(static_cast<size_t>(gx_) * gy_);
    hub_cells_.resize(grid_.size());
    // Each hub is listed in the cells its faces cover (faces taken hub by hub, so a cell
    // lists a hub once).
    std::vector<int> by_hub;
    for (int i = 0; i < n; ++i)
      if (hub_of[i] >= 0) by_hub.push_back(i);
    std::stable_sort(by_hub.begin(), by_hub.end(), [&](int x, int y) { return hub_of[x] < hub_of[y]; });
    for (int i : by_hub)
      for_cells(tri[i], [&](size_t c) {
        if (hub_cells_[c].empty() || hub_cells_[c].back() != hub_of[i]) hub_cells_[c].push_back(hub_of[i]);
      });
  }

  bool overlaps_any(int i) {
    const Tri& t = tri_[i];
    ++query_;
    bool hit = false;
    for_cells(t, [&](size_t c) {
      for (int j : grid_[c]) hit = hit || interiors_overlap(t, tri_[j], eps_);
      for (int h : hub_cells_[c]) {
        if (hit || hub_seen_[h] == query_ || hubs_[h].empty()) continue;
        hub_seen_[h] = query_;
        hit = hub_overlaps(h, t);
      }
    });
    return hit;
  }

  // Calls visit(j) once for every placed face j != i whose interior overlaps face i's;
  // stops when visit returns false.
  template <class Visit>
  void for_each_overlap(int i, Visit visit) {
    const Tri& t = tri_[i];
    ++query_;
    if (face_seen_.size() != tri_.size()) face_seen_.assign(tri_.size(), -1);
    bool go = true;
    auto offer = [&](int j) {
      if (go && j != i && face_seen_[j] != query_) {
        face_seen_[j] = query_;
        if (interiors_overlap(t, tri_[j], eps_)) go = visit(j);
      }
      return go;
    };
    for_cells(t, [&](size_t c) {
      for (int j : grid_[c]) offer(j);
      for (int h : hub_cells_[c]) {
        if (!go || hub_seen_[h] == query_ || hubs_[h].empty()) continue;
        hub_seen_[h] = query_;
        hub_candidates(h, t, offer);
      }
    });
  }

  void insert(int i) {
    const Tri& t = tri_[i];
    if (const int h = hub_of_[i]; h >= 0) {
      const Arc arc = arc_from(hub_at_[h], t);
      if (hubs_[h].empty()) touched_hubs_.push_back(h);
      hubs_[h].emplace(arc.start, std::make_pair(arc.length, i));
      return;
    }
    for_cells(t, [&](size_t c) {
      if (grid_[c].empty()) touched_cells_.push_back(c);
      grid_[c].push_back(i);
    });
  }

  void clear() {
    for (size_t c : touched_cells_) grid_[c].clear();
    for (int h : touched_hubs_) hubs_[h].clear();
    touched_cells_.clear();
    touched_hubs_.clear();
  }

 private:
  // The cells triangle t covers (not its bounding box: a long thin face, as a fan's, would
  // cost its box's area): per row of cells, the x-range of t within the row's slab.
  template <class Visit>
  void for_cells(const Tri& t, Visit visit) const {
    auto at = [&](double v, double origin, int cells) {
      return std::clamp(static_cast<int>(std::floor((v - origin) / cell_)), 0, cells - 1);
    };
    const double ylo = std::min({t[0].y(), t[1].y(), t[2].y()}), yhi = std::max({t[0].y(), t[1].y(), t[2].y()});
    const double margin = 1e-9 * cell_;
    for (int y = at(ylo, lo_.y(), gy_); y <= at(yhi, lo_.y(), gy_); ++y) {
      const double ya = std::max(ylo, lo_.y() + y * cell_) - margin, yb = std::min(yhi, lo_.y() + (y + 1) * cell_) + margin;
      double xa = std::numeric_limits<double>::infinity(), xb = -xa;
      for (int k = 0; k < 3; ++k) {  // the part of each edge within the slab [ya, yb]
        const Eigen::Vector2d& p = t[k];
        const Eigen::Vector2d& q = t[(k + 1) % 3];
        if (std::max(p.y(), q.y()) < ya || std::min(p.y(), q.y()) > yb) continue;
        for (const double s : {0.0, 1.0}) {
          const double dy = q.y() - p.y();
          const double u = dy == 0 ? s : std::clamp(((s == 0 ? ya : yb) - p.y()) / dy, 0.0, 1.0);
          const double x = p.x() + u * (q.x() - p.x());
          xa = std::min(xa, x), xb = std::max(xb, x);
        }
      }
      if (xa > xb) continue;
      for (int x = at(xa - margin, lo_.x(), gx_); x <= at(xb + margin, lo_.x(), gx_); ++x) visit(static_cast<size_t>(y) * gx_ + x);
    }
  }

  // The hub's faces whose arcs meet t's arc seen from the hub (arcs taken modulo 2 pi). The
  // hub's faces do not overlap and all have a corner at the hub, so their arcs are disjoint
  // (up to eps): sorted by start, only the few before `from` can reach into the query.
  bool hub_overlaps(int h, const Tri& t) const {
    bool hit = false;
    hub_candidates(h, t, [&](int j) { return !(hit = interiors_overlap(t, tri_[j], eps_)); });
    return hit;
  }

  // Offers the hub's faces whose arcs meet t's arc until offer returns false.
  template <class Offer>
  void hub_candidates(int h, const Tri& t, Offer offer) const {
    constexpr int kBefore = 4;
    const Arc q = arc_from(hub_at_[h], t);
    const auto& arcs = hubs_[h];
    for (const double shift : {-kTwoPi, 0.0, kTwoPi}) {
      const double from = q.start + shift, to = from + q.length;
      auto it = arcs.lower_bound(from);
      for (int k = 0; k < kBefore && it != arcs.begin(); ++k) --it;
      for (; it != arcs.end() && it->first < to; ++it)
        if (it->first + it->second.first > from && !offer(it->second.second)) return;
    }
  }

  const std::vector<Tri>& tri_;
  const std::vector<int>& hub_of_;
  const std::vector<Eigen::Vector2d>& hub_at_;
  Eigen::Vector2d lo_;
  double eps_, cell_ = 1;
  int gx_ = 1, gy_ = 1;
  std::vector<std::vector<int>> grid_, hub_cells_;
  std::vector<std::multimap<double, std::pair<double, int>>> hubs_;  // start -> (length, face)
  std::vector<size_t> touched_cells_;
  std::vector<int> touched_hubs_;
  std::vector<long long> hub_seen_, face_seen_;
  long long query_ = 0;
};

// Hubs: vertices of at least kHubDegree faces; hub_of[i] is the first hub corner of face i.
constexpr int kHubDegree = 32;
void find_hubs(const Eigen::MatrixXi& F, const std::vector<int>& faces, const Eigen::MatrixXd& UV,
               std::vector<int>& hub_of, std::vector<Eigen::Vector2d>& hub_at) {
  std::unordered_map<int, int> degree, hub_id;
  for (int f : faces)
    for (int k = 0; k < 3; ++k) ++degree[F(f, k)];
  hub_of.assign(faces.size(), -1);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3 && hub_of[i] < 0; ++k) {
      const int v = F(faces[i], k);
      if (degree[v] < kHubDegree) continue;
      auto [it, inserted] = hub_id.emplace(v, static_cast<int>(hub_at.size()));
      if (inserted) hub_at.push_back(UV.row(v).transpose());
      hub_of[i] = it->second;
    }
}

// The UV triangles of `faces`, in their order; throws naming the first id out of range.
std::vector<Tri> chart_triangles(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, const std::vector<int>& faces) {
  std::vector<Tri> tri(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) {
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
    }
  }
  return tri;
}

void bounds(const std::vector<Tri>& tri, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Tri& t : tri)
    for (const Eigen::Vector2d& p : t) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
}

// One chart's UV triangles with what the overlap test needs around them.
struct ChartTriangles {
  std::vector<Tri> tri;
  Eigen::Vector2d lo, hi;
  double diag = 0, eps = 0;
  std::vector<int> hub_of;
  std::vector<Eigen::Vector2d> hub_at;
  bool is_flat(int i) const {
    return std::abs(mesh::signed_area_2d(tri[i][0], tri[i][1], tri[i][2])) <= eps * diag;
  }
};

ChartTriangles index_chart(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, const std::vector<int>& faces,
                           double tolerance) {
  ChartTriangles c;
  c.tri = chart_triangles(F, UV, faces);
  bounds(c.tri, c.lo, c.hi);
  c.diag = (c.hi - c.lo).norm();
  c.eps = tolerance * c.diag;
  find_hubs(F, faces, UV, c.hub_of, c.hub_at);
  return c;
}
}  // namespace

OverlapPairs overlapping_pairs(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, const std::vector<int>& faces,
                               size_t max_pairs, const OverlapSplitOptions& options) {
  OverlapPairs result;
  const int n = static_cast<int>(faces.size());
  if (n == 0) return result;
  const ChartTriangles c = index_chart(F, UV, faces, options.tolerance);
  PlacedFaces placed(c.tri, c.hub_of, c.hub_at, c.lo, c.hi, c.eps);
  for (int i = 0; i < n && result.complete; ++i) {
    if (c.is_flat(i)) continue;
    placed.for_each_overlap(i, [&](int j) {  // the faces placed before i
      if (result.pairs.size() >= max_pairs) return result.complete = false;
      result.pairs.emplace_back(j, i);
      return true;
    });
    placed.insert(i);
  }
  return result;
}

OverlapSplitResult split_overlapping(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                                     const std::vector<int>& faces, const OverlapSplitOptions& options) {
  OverlapSplitResult result;
  const int n = static_cast<int>(faces.size());
  if (n == 0) return result;
  const ChartTriangles c = index_chart(F, UV, faces, options.tolerance);
  std::vector<std::tuple<int, int, int>> edge_face;  // (lower vertex, upper vertex, local face)
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const int v = F(faces[i], k), w = F(faces[i], (k + 1) % 3);
      edge_face.emplace_back(std::min(v, w), std::max(v, w), i);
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
  PlacedFaces placed(c.tri, c.hub_of, c.hub_at, c.lo, c.hi, c.eps);
  std::vector<int> piece_of(n, -1), seen(n, -1);
  int next_seed = 0;
  for (int piece = 0;; ++piece) {
    while (next_seed < n && piece_of[next_seed] >= 0) ++next_seed;
    if (next_seed == n) break;
    placed.clear();
    std::vector<int> members;
    std::deque<int> queue{next_seed};
    seen[next_seed] = piece;
    while (!queue.empty()) {
      const int i = queue.front();
      queue.pop_front();
      const bool flat = c.is_flat(i);
      if (!flat && placed.overlaps_any(i)) continue;  // placed faces only grow: it stays out of this piece
      piece_of[i] = piece;
      members.push_back(faces[i]);
      if (!flat) placed.insert(i);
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
