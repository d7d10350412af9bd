#include "texture/place_charts.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "seams/errors.h"
#include "seams/geometry.h"

namespace texture {
namespace {

// Orientation o of n: a rotation by (o mod n/4) * 90/(n/4) degrees, then by floor(o / (n/4))
// exact quarter turns (math convention), then v -> -v (image rows point down). The flip is the
// math -> glTF convention change itself (v_gltf = 1 - v_math up to a translation): it is where
// an unmirrored chart acquires its negative raw signed area.
Eigen::Vector2d to_image(const Eigen::Vector2d& q, int o, int n) {
  Eigen::Vector2d p = q;
  if (n >= 4) {
    const int steps = n / 4, sub = o % steps;
    if (sub != 0) p = Eigen::Rotation2Dd(sub * (seams::kPi / 2) / steps) * p;
    for (int i = 0; i < o / steps; ++i) p = Eigen::Vector2d(-p.y(), p.x());
  }
  return Eigen::Vector2d(p.x(), -p.y());
}

// Conservative coverage: a cell counts as touched when the triangle comes within this many
// texels of it, so floating-point rounding never drops a texel whose centre the final UVs
// cover.
constexpr double kCoverEps = 1e-6;

struct Span {
  int a, b;  // inclusive column range
};
using Rows = std::vector<std::vector<Span>>;  // spans per bitmap row

// A chart at one scale and one orientation.
struct Footprint {
  int w = 0, h = 0;         // raw footprint size (cells)
  Rows raw;                 // h rows
  Rows dilated;             // h + 2p rows, columns shifted by p
  std::vector<int> widest;  // per dilated row: its widest span
  Eigen::Vector2d min_corner{0.0, 0.0};  // subtracted from s * M_r q
};

// Adds to rows the cells of [0,w) x [0,h) that triangle abc touches, one span per row (row
// slabs clipped exactly, widened by kCoverEps).
void cover_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    int w, int h, Rows& rows) {
  const Eigen::Vector2d p[3] = {a, b, c};
  const double ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
  const int j0 = std::max(0, static_cast<int>(std::floor(ymin - kCoverEps)));
  const int j1 = std::min(h - 1, static_cast<int>(std::floor(ymax + kCoverEps)));
  for (int j = j0; j <= j1; ++j) {
    const double lo = std::max(ymin, j - kCoverEps), hi = std::min(ymax, j + 1 + kCoverEps);
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector2d& s = p[e];
      const Eigen::Vector2d& t = p[(e + 1) % 3];
      // Part of segment s-t inside the slab lo <= y <= hi.
      double t0 = 0.0, t1 = 1.0;
      const double dy = t.y() - s.y();
      if (dy == 0.0) {
        if (s.y() < lo || s.y() > hi) continue;
      } else {
        double ta = (lo - s.y()) / dy, tb = (hi - s.y()) / dy;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
        if (t0 > t1) continue;
      }
      const double xa = s.x() + t0 * (t.x() - s.x()), xb = s.x() + t1 * (t.x() - s.x());
      xmin = std::min({xmin, xa, xb});
      xmax = std::max({xmax, xa, xb});
    }
    if (xmin > xmax) continue;
    const int i0 = std::max(0, static_cast<int>(std::floor(xmin - kCoverEps)));
    const int i1 = std::min(w - 1, static_cast<int>(std::floor(xmax + kCoverEps)));
    rows[j].push_back({i0, i1});
  }
}

// Sorts a row's spans and merges those that overlap or touch.
void merge_spans(std::vector<Span>& row) {
  std::sort(row.begin(), row.end(), [](const Span& x, const Span& y) { return x.a < y.a || (x.a == y.a && x.b < y.b); });
  size_t k = 0;
  for (size_t i = 0; i < row.size(); ++i) {
    if (k > 0 && row[i].a <= row[k - 1].b + 1) {
      row[k - 1].b = std::max(row[k - 1].b, row[i].b);
    } else {
      row[k++] = row[i];
    }
  }
  row.resize(k);
}

// Footprints are kept as spans, never as dense cell arrays: a large chart at a large scale
// costs its triangle-row crossings, not its box area.
Footprint make_footprint(const PlaceChart& chart, double scale, int o, int orientations, int pad) {
  Footprint fp;
  std::vector<Eigen::Vector2d> pts(chart.q.size());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i] = scale * to_image(chart.q[i], o, orientations);
    lo = lo.cwiseMin(pts[i]);
    hi = hi.cwiseMax(pts[i]);
  }
  fp.min_corner = lo;
  for (Eigen::Vector2d& p : pts) p -= lo;
  const Eigen::Vector2d ext = hi - lo;
  fp.w = static_cast<int>(std::floor(ext.x() + kCoverEps)) + 1;
  fp.h = static_cast<int>(std::floor(ext.y() + kCoverEps)) + 1;
  fp.raw.assign(fp.h, {});
  for (int f = 0; f < chart.F.rows(); ++f) {
    cover_triangle(pts[chart.F(f, 0)], pts[chart.F(f, 1)], pts[chart.F(f, 2)], fp.w, fp.h, fp.raw);
  }
  for (std::vector<Span>& row : fp.raw) merge_spans(row);
  // Chebyshev dilation by pad: dilated cell (i, j) covers raw cells i-2p..i, j-2p..j.
  const int hd = fp.h + 2 * pad;
  fp.dilated.assign(hd, {});
  for (int j = 0; j < hd; ++j) {
    std::vector<Span>& row = fp.dilated[j];
    for (int src = std::max(0, j - 2 * pad); src <= std::min(fp.h - 1, j); ++src) {
      for (const Span& sp : fp.raw[src]) row.push_back({sp.a, sp.b + 2 * pad});
    }
    merge_spans(row);
  }
  fp.widest.assign(hd, 0);
  for (int j = 0; j < hd; ++j) {
    for (const Span& sp : fp.dilated[j]) fp.widest[j] = std::max(fp.widest[j], sp.b - sp.a + 1);
  }
  return fp;
}

// The bits of word wi that lie in columns [lo, hi].
uint64_t word_mask(int wi, int lo, int hi) {
  uint64_t mask = ~uint64_t{0};
  if (wi == (lo >> 6)) mask &= ~uint64_t{0} << (lo & 63);
  if (wi == (hi >> 6) && (hi & 63) != 63) mask &= (uint64_t{1} << ((hi & 63) + 1)) - 1;
  return mask;
}

// Occupancy of the atlas, one bit per texel, rows of 64-bit words.
class Bitmap {
 public:
  explicit Bitmap(int size) : size_(size), words_((size + 63) / 64), bits_(static_cast<size_t>(words_) * size, 0) {}
  int size() const { return size_; }

  // First set bit in [lo, hi] of row y, or -1.
  int find_set(int y, int lo, int hi) const {
    const uint64_t* row = bits_.data() + static_cast<size_t>(y) * words_;
    for (int wi = lo >> 6; wi <= (hi >> 6); ++wi) {
      const uint64_t word = row[wi] & word_mask(wi, lo, hi);
      if (word) return wi * 64 + std::countr_zero(word);
    }
    return -1;
  }
  // First clear bit at or after x in row y, or size().
  int find_clear(int y, int x) const {
    const uint64_t* row = bits_.data() + static_cast<size_t>(y) * words_;
    for (int wi = x >> 6; wi < words_; ++wi) {
      uint64_t word = ~row[wi];
      if (wi == (x >> 6)) word &= ~uint64_t{0} << (x & 63);
      if (word) return std::min(size_, wi * 64 + std::countr_zero(word));
    }
    return size_;
  }
  void set(int y, int lo, int hi) {
    uint64_t* row = bits_.data() + static_cast<size_t>(y) * words_;
    for (int wi = lo >> 6; wi <= (hi >> 6); ++wi) {
      row[wi] |= word_mask(wi, lo, hi);
    }
  }
  // Longest run of clear bits in row y (kept up to date by update_longest_run).
  int longest_run(int y) const { return longest_[y]; }
  void update_longest_run(int y) {
    int best = 0;
    for (int x = find_clear(y, 0); x < size_;) {
      const int end = find_set(y, x, size_ - 1);
      const int stop = end < 0 ? size_ : end;
      best = std::max(best, stop - x);
      if (end < 0) break;
      x = find_clear(y, end);
    }
    longest_[y] = best;
  }

 private:
  int size_, words_;
  std::vector<uint64_t> bits_;
  std::vector<int> longest_ = std::vector<int>(size_, size_);
};

// First fit of the dilated footprint in scanline order (lowest row, then lowest column) with
// the top row at most y_limit. Returns false if there is none.
bool first_fit(const Bitmap& atlas, const Footprint& fp, int pad, int y_limit, int& out_x, int& out_y) {
  const int G = atlas.size();
  const int wd = fp.w + 2 * pad, hd = fp.h + 2 * pad;
  if (wd > G || hd > G) return false;
  y_limit = std::min(y_limit, G - hd);
  int hint = 0;  // the row that failed last is tried first
  for (int y = 0; y <= y_limit; ++y) {
    // Quick reject: some footprint row needs a longer free run than its atlas row has.
    bool possible = true;
    for (int rr = 0; rr < hd && possible; ++rr) {
      const int r = (hint + rr) % hd;
      if (atlas.longest_run(y + r) < fp.widest[r]) {
        possible = false;
        hint = r;
      }
    }
    if (!possible) continue;
    int x = 0;
    while (x <= G - wd) {
      int jump = -1;
      for (int rr = 0; rr < hd && jump < 0; ++rr) {
        const int r = (hint + rr) % hd;
        for (const Span& s : fp.dilated[r]) {
          const int p = atlas.find_set(y + r, x + s.a, x + s.b);
          if (p >= 0) {
            const int q = atlas.find_clear(y + r, p);  // end of the blocking run + 1
            jump = q - s.a;
            hint = r;
            break;
          }
        }
      }
      if (jump < 0) {
        out_x = x;
        out_y = y;
        return true;
      }
      x = jump;
    }
  }
  return false;
}

// Packs all charts at one scale; false when one does not fit.
bool pack_at_scale(const std::vector<PlaceChart>& charts, const std::vector<int>& order,
                   const std::vector<bool>& fine, double scale, const PlaceOptions& options,
                   std::vector<Placement>& placements) {
  const int pad = options.padding, n = options.orientations;
  const int margin = (pad + 1) / 2;  // to the atlas border
  const int e = pad - margin;        // dilated footprints may reach this far outside
  Bitmap atlas(options.resolution + 2 * e);
  const int G = atlas.size();
  placements.assign(charts.size(), Placement{});
  for (int c : order) {
    int best_o = -1, best_x = 0, best_y = 0;
    long long best_score = std::numeric_limits<long long>::max();
    Footprint best_fp;
    const int step = fine[c] ? 1 : std::max(1, n / 4);
    for (int o = 0; o < n; o += step) {
      Footprint fp = make_footprint(charts[c], scale, o, n, pad);
      const int hd = fp.h + 2 * pad;
      // Only a footprint whose top ends lower than the best so far can win.
      const int limit = best_o < 0 ? G : static_cast<int>(best_score / G) - hd;
      int x, y;
      if (limit < 0 || !first_fit(atlas, fp, pad, limit, x, y)) continue;
      const long long score = static_cast<long long>(y + hd) * G + x;
      if (score < best_score) {
        best_score = score;
        best_o = o, best_x = x, best_y = y;
        best_fp = std::move(fp);
      }
    }
    if (best_o < 0) return false;
    for (int j = 0; j < best_fp.h; ++j) {
      for (const Span& s : best_fp.raw[j]) atlas.set(best_y + pad + j, best_x + pad + s.a, best_x + pad + s.b);
      atlas.update_longest_run(best_y + pad + j);
    }
    Placement& pl = placements[c];
    pl.orientation = best_o;
    pl.min_corner = best_fp.min_corner;
    pl.offset = Eigen::Vector2d(best_x + pad - e, best_y + pad - e);
  }
  return true;
}

}  // namespace

Eigen::Vector2d placed_point(const Eigen::Vector2d& q, const Placement& placement, double scale,
                             int orientations) {
  return scale * to_image(q, placement.orientation, orientations) - placement.min_corner + placement.offset;
}

PlaceResult place_charts(const std::vector<PlaceChart>& charts, const PlaceOptions& options) {
  PlaceResult result;
  if (charts.empty()) return result;
  const int R = options.resolution, pad = options.padding;
  std::vector<int> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  // Largest box first (ties by chart id); the area bound of the scale search.
  std::vector<double> key(charts.size()), area(charts.size(), 0.0);
  double total_area = 0.0;
  for (size_t c = 0; c < charts.size(); ++c) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const Eigen::Vector2d& p : charts[c].q) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    key[c] = (hi - lo).prod();
    for (int f = 0; f < charts[c].F.rows(); ++f)
      area[c] += std::abs(seams::signed_area_2d(charts[c].q[charts[c].F(f, 0)], charts[c].q[charts[c].F(f, 1)],
                                                charts[c].q[charts[c].F(f, 2)]));
    total_area += area[c];
  }
  std::vector<bool> fine(charts.size());
  for (size_t c = 0; c < charts.size(); ++c) fine[c] = area[c] >= options.fine_rotation_area * total_area;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] > key[b]; });

  // Area bound: at s_max the charts alone would fill the atlas.
  const double s_max = total_area > 0.0 ? R / std::sqrt(total_area) : 1.0;
  std::vector<Placement> placements;
  double lo = 0.0, hi = s_max;
  double s = options.initial_scale > 0.0 ? std::min(options.initial_scale, s_max) : 0.8 * s_max;
  int iterations = 0;
  // Bracket the largest feasible scale, then bisect geometrically.
  while (true) {
    if (options.progress && !options.progress(std::min(1.0, iterations / 12.0))) {
      result.cancelled = true;
      return result;
    }
    ++iterations;
    if (pack_at_scale(charts, order, fine, s, options, placements)) {
      lo = s;
      result.placements = placements;
    } else {
      hi = s;
    }
    if (lo > 0.0 && hi / lo <= 1.0 + options.scale_tolerance) break;
    if (lo == 0.0) {
      s *= 0.7;
      if (s < s_max * 1e-6) {
        throw seams::InvalidInput("pack_charts: " + std::to_string(charts.size()) + " charts do not fit into " +
                                  std::to_string(R) + "^2 texels with padding " + std::to_string(pad) +
                                  " at any scale");
      }
    } else if (hi == s_max && lo == s) {
      // Feasible so far: grow towards the area bound instead of bisecting a wide bracket.
      s = std::min(std::sqrt(lo * hi), lo * 1.1);
    } else {
      s = std::sqrt(lo * hi);
    }
  }
  result.iterations = iterations;
  result.scale = lo;
  return result;
}

}  // namespace texture
