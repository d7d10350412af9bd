// Polygon triangulation for the OBJ, PLY and OFF readers: ear clipping on a linked ring, with
// the ear test looking only at the corners that can block an ear (those not strictly convex
// at the start; a strictly convex corner of a simple polygon stays convex and never lies in
// an ear) through a k-d tree, so a convex polygon takes linear time and a concave one
// about n log n for ordinary outlines. Self-intersecting outlines have no ears; after a work
// budget the clipping stops looking for ears, so no input takes quadratic time.
#include <algorithm>
#include <cmath>

#include "texture/io/readers.h"

namespace io::detail {
namespace {

// The corners projected onto the polygon's best-fit plane (Newell normal), winding kept.
std::vector<Eigen::Vector2d> project_to_plane(const Eigen::MatrixXd& V, const std::vector<int>& corners) {
  const int n = static_cast<int>(corners.size());
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d a = V.row(corners[i]).transpose();
    const Eigen::Vector3d b = V.row(corners[(i + 1) % n]).transpose();
    normal += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                              (a.x() - b.x()) * (a.y() + b.y()));
  }
  int drop = 2;
  normal.cwiseAbs().maxCoeff(&drop);
  const int ax = (drop + 1) % 3, ay = (drop + 2) % 3;
  // Projection keeps the winding when the dropped axis component of the normal is positive.
  const double sign = normal[drop] >= 0 ? 1.0 : -1.0;
  std::vector<Eigen::Vector2d> P(n);
  for (int i = 0; i < n; ++i) P[i] = Eigen::Vector2d(V(corners[i], ax), V(corners[i], ay) * sign);
  return P;
}

// The corners that may block an ear, in a k-d tree (median splits, leaves of a few corners)
// that forgets corners once they cannot block any more: a subtree without live corners is
// skipped, so queries stay cheap while the outline shrinks. (A uniform grid is not: a fine
// outline puts hundreds of corners in each cell it crosses.)
class BlockerTree {
 public:
  BlockerTree(const std::vector<Eigen::Vector2d>& P, std::vector<int> blockers)
      : P_(P), order_(std::move(blockers)), leaf_of_(P.size(), -1), dead_(P.size(), 0) {
    if (!order_.empty()) build(0, static_cast<int>(order_.size()), -1);
  }

  // Calls visit(q) for the live blockers q in the box [a, b] until it returns true; blockers
  // for which dead(q) holds are forgotten on the way.
  template <class Dead, class Visit>
  bool any_in_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Dead dead, Visit visit) {
    if (nodes_.empty()) return false;
    stack_.assign(1, 0);
    while (!stack_.empty()) {
      const Node& node = nodes_[stack_.back()];
      stack_.pop_back();
      if (node.alive == 0 || (node.hi.array() < a.array()).any() || (node.lo.array() > b.array()).any()) continue;
      if (node.left >= 0) {
        stack_.push_back(node.left);
        stack_.push_back(node.right);
        continue;
      }
      for (int i = node.begin; i < node.end; ++i) {
        const int q = order_[i];
        if (dead_[q]) continue;
        if (dead(q)) {
          forget(q);
          continue;
        }
        if ((P_[q].array() >= a.array()).all() && (P_[q].array() <= b.array()).all() && visit(q)) return true;
      }
    }
    return false;
  }

 private:
  struct Node {
    Eigen::Vector2d lo, hi;  // bounding box of the node's corners
    int begin = 0, end = 0;  // order_[begin, end)
    int left = -1, right = -1, parent = -1;
    int alive = 0;           // live corners below
  };

  int build(int begin, int end, int parent) {
    constexpr int kLeaf = 8;
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    Node node;
    node.begin = begin, node.end = end, node.parent = parent, node.alive = end - begin;
    node.lo = node.hi = P_[order_[begin]];
    for (int i = begin; i < end; ++i) node.lo = node.lo.cwiseMin(P_[order_[i]]), node.hi = node.hi.cwiseMax(P_[order_[i]]);
    if (end - begin <= kLeaf) {
      for (int i = begin; i < end; ++i) leaf_of_[order_[i]] = id;
    } else {
      const int axis = (node.hi - node.lo).x() >= (node.hi - node.lo).y() ? 0 : 1, mid = (begin + end) / 2;
      std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                       [&](int x, int y) { return P_[x][axis] < P_[y][axis]; });
      node.left = build(begin, mid, id);
      node.right = build(mid, end, id);
    }
    nodes_[id] = node;
    return id;
  }

  void forget(int q) {
    dead_[q] = 1;
    for (int node = leaf_of_[q]; node >= 0; node = nodes_[node].parent) --nodes_[node].alive;
  }

  const std::vector<Eigen::Vector2d>& P_;
  std::vector<int> order_, leaf_of_, stack_;
  std::vector<char> dead_;
  std::vector<Node> nodes_;
};

// Tolerances relative to the corner's own edges (a sine of 1e-12), not to the polygon's
// size: the corners of a fine outline of 10^5 points are far flatter than the polygon is wide.
constexpr double kSine = 1e-12;

// Ear clipping on the linked ring of the projected corners P (at least 4), appending the
// triangles to `tris`.
class EarClipper {
 public:
  EarClipper(const std::vector<int>& corners, std::vector<Eigen::Vector2d> P, std::vector<std::array<int, 3>>& tris)
      : corners_(corners), P_(std::move(P)), n_(static_cast<int>(corners.size())), prev_(n_), next_(ring(n_, prev_)),
        tree_(P_, blockers()), clipped_(n_, 0), budget_(32LL * n_ + 4096), remaining_(n_), tris_(tris) {}

  void run() {
    while (remaining_ > 3) {
      ++work_;
      if (is_ear(cur_)) {
        clip(cur_);
        continue;
      }
      cur_ = next_[cur_];
      const bool over_budget = mode_ == Mode::kEars && work_ >= budget_;
      if (++stall_ < remaining_ && !over_budget) continue;
      // A whole turn without an ear, or the budget spent.
      stall_ = 0;
      if (mode_ == Mode::kEars && !over_budget) clip_most_convex();
      else mode_ = mode_ == Mode::kEars ? Mode::kRelaxed : Mode::kForced;
    }
    tris_.push_back({corners_[prev_[cur_]], corners_[cur_], corners_[next_[cur_]]});
  }

 private:
  // Work budget: past it, corners are clipped when convex (relaxed) and then in ring order
  // (forced), which only self-intersecting outlines ever reach.
  enum class Mode { kEars, kRelaxed, kForced };

  // The ring's links: prev into `prev`, next returned.
  static std::vector<int> ring(int n, std::vector<int>& prev) {
    std::vector<int> next(n);
    for (int i = 0; i < n; ++i) prev[i] = (i + n - 1) % n, next[i] = (i + 1) % n;
    return next;
  }
  // The corners not strictly convex at the start.
  std::vector<int> blockers() const {
    std::vector<int> b;
    for (int i = 0; i < n_; ++i)
      if (!convex(prev_[i], i, next_[i])) b.push_back(i);
    return b;
  }

  double cross(int a, int b, int c) const {
    return (P_[b] - P_[a]).x() * (P_[c] - P_[a]).y() - (P_[b] - P_[a]).y() * (P_[c] - P_[a]).x();
  }
  bool convex(int a, int b, int c) const {
    return cross(a, b, c) > kSine * (P_[b] - P_[a]).norm() * (P_[c] - P_[b]).norm();
  }
  bool same_point(int a, int b) const { return corners_[a] == corners_[b] || P_[a] == P_[b]; }
  // A clipped corner, or one that has become strictly convex (clipping only shrinks the
  // angles of a simple polygon, so it stays convex), never blocks again.
  bool dead(int q) const { return clipped_[q] || convex(prev_[q], q, next_[q]); }
  bool blocks(int a, int b, int c, int q, double tol) const {  // q in the closed triangle abc
    if (q == a || q == b || q == c) return false;
    if (same_point(q, a) || same_point(q, b) || same_point(q, c)) return false;
    return cross(a, b, q) >= -tol && cross(b, c, q) >= -tol && cross(c, a, q) >= -tol;
  }

  bool is_ear(int b) {
    const int a = prev_[b], c = next_[b];
    if (mode_ == Mode::kForced) return true;
    if (!convex(a, b, c)) return false;
    if (mode_ == Mode::kRelaxed) return true;
    const Eigen::Vector2d lo = P_[a].cwiseMin(P_[b]).cwiseMin(P_[c]), hi = P_[a].cwiseMax(P_[b]).cwiseMax(P_[c]);
    const double tol = kSine * (hi - lo).squaredNorm();
    return !tree_.any_in_box(lo, hi, [this](int q) { return dead(q); },
                             [&](int q) { return ++work_, blocks(a, b, c, q, tol); });
  }

  void clip(int b) {
    tris_.push_back({corners_[prev_[b]], corners_[b], corners_[next_[b]]});
    clipped_[b] = 1;
    next_[prev_[b]] = next_[b];
    prev_[next_[b]] = prev_[b];
    // Step past the next corner (as mapbox's earcut does): a convex polygon is then clipped
    // every other corner per turn, which keeps triangles fat and vertex degrees about
    // 2 log n, where clipping at one place would make a fan around one corner.
    cur_ = next_[next_[b]];
    --remaining_;
    stall_ = 0;
  }

  // The most convex corner: the outline is self-intersecting.
  void clip_most_convex() {
    int best = cur_;
    for (int k = next_[cur_]; k != cur_; k = next_[k])
      if (cross(prev_[k], k, next_[k]) > cross(prev_[best], best, next_[best])) best = k;
    work_ += remaining_;
    clip(best);
  }

  const std::vector<int>& corners_;
  const std::vector<Eigen::Vector2d> P_;
  const int n_;
  std::vector<int> prev_, next_;
  BlockerTree tree_;
  std::vector<char> clipped_;
  long long work_ = 0;
  const long long budget_;
  Mode mode_ = Mode::kEars;
  int cur_ = 0, remaining_, stall_ = 0;
  std::vector<std::array<int, 3>>& tris_;
};

}  // namespace

std::vector<std::array<int, 3>> triangulate_polygon(const Eigen::MatrixXd& V, const std::vector<int>& corners) {
  std::vector<std::array<int, 3>> tris;
  const int n = static_cast<int>(corners.size());
  if (n < 3) return tris;
  tris.reserve(n - 2);
  if (n == 3) {
    tris.push_back({corners[0], corners[1], corners[2]});
    return tris;
  }
  EarClipper(corners, project_to_plane(V, corners), tris).run();
  return tris;
}

}  // namespace io::detail
