#include "texture/atlas/place_charts.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace atlas {
namespace {

// Orientation o of n: a rotation by (o mod n/4) * 90/(n/4) degrees, then by floor(o / (n/4))
// exact quarter turns (math convention), then v -> -v (image rows point down). The flip is the
// math -> glTF convention change itself (v_gltf = 1 - v_math up to a translation): it is where
// an unmirrored chart acquires its negative raw signed area.
// One orientation's map, its rotation computed once for all the points of a chart.
class ToImage {
 public:
  ToImage(int o, int n) {
    if (n < 4) return;
    const int steps = n / 4, sub = o % steps;
    if (sub != 0) rotation_ = Eigen::Rotation2Dd(sub * (mesh::kPi / 2) / steps).toRotationMatrix();
    rotate_ = sub != 0;
    quarter_turns_ = o / steps;
  }
  Eigen::Vector2d operator()(const Eigen::Vector2d& q) const {
    Eigen::Vector2d p = rotate_ ? Eigen::Vector2d(rotation_ * q) : q;
    for (int i = 0; i < quarter_turns_; ++i) p = Eigen::Vector2d(-p.y(), p.x());
    return Eigen::Vector2d(p.x(), -p.y());
  }

 private:
  Eigen::Matrix2d rotation_ = Eigen::Matrix2d::Identity();
  bool rotate_ = false;
  int quarter_turns_ = 0;
};

// Conservative coverage: a cell counts as touched when the triangle comes within this many
// texels of it, so floating-point rounding never drops a texel whose centre the final UVs
// cover.
constexpr double kCoverEps = 1e-6;

struct Span {
  int a, b;  // inclusive column range
};
struct RowSpan {
  int row, a, b;
};

// Spans per bitmap row, stored flat (a few allocations per footprint, not one per row): row j
// holds spans[start[j] .. start[j + 1]), sorted, disjoint and not touching.
struct Rows {
  std::vector<int> start;
  std::vector<Span> spans;
  struct View {
    const Span *first, *last;
    const Span* begin() const { return first; }
    const Span* end() const { return last; }
  };
  View row(int j) const { return {spans.data() + start[j], spans.data() + start[j + 1]}; }
};

// Rows of h rows from loose spans: bucketed by row (counting sort), each row sorted, and
// merged where they overlap or touch.
// Counting sort of items (each with a .row in [0, h)) by row, stable: returns where each
// row's items start (h + 1 entries) and fills out in row order.
template <typename Item, typename Out, typename Convert>
std::vector<int> bucket_by_row(const std::vector<Item>& items, int h, std::vector<Out>& out, Convert convert) {
  std::vector<int> offset(h + 1, 0);
  for (const Item& it : items) ++offset[it.row + 1];
  for (int j = 0; j < h; ++j) offset[j + 1] += offset[j];
  out.resize(items.size());
  std::vector<int> fill(offset.begin(), offset.end() - 1);
  for (const Item& it : items) out[fill[it.row]++] = convert(it);
  return offset;
}

// Appends s to the row of out that starts at row_start, merged into its last span when they
// overlap or touch (s.a not below that span's start).
void append_merged(std::vector<Span>& out, size_t row_start, Span s) {
  if (out.size() > row_start && s.a <= out.back().b + 1) {
    out.back().b = std::max(out.back().b, s.b);
  } else {
    out.push_back(s);
  }
}

Rows rows_of(const std::vector<RowSpan>& items, int h) {
  std::vector<Span> bucket;
  const std::vector<int> offset = bucket_by_row(items, h, bucket, [](const RowSpan& it) { return Span{it.a, it.b}; });
  Rows rows;
  rows.start.assign(h + 1, 0);
  rows.spans.reserve(items.size());
  for (int j = 0; j < h; ++j) {
    Span* first = bucket.data() + offset[j];
    Span* last = bucket.data() + offset[j + 1];
    std::sort(first, last, [](const Span& x, const Span& y) { return x.a < y.a || (x.a == y.a && x.b < y.b); });
    const size_t row_start = rows.spans.size();
    for (const Span* it = first; it != last; ++it) append_merged(rows.spans, row_start, *it);
    rows.start[j + 1] = static_cast<int>(rows.spans.size());
  }
  return rows;
}

// Appends to out the union of two rows (each sorted, disjoint, not touching), merging
// spans that overlap or touch: one linear pass.
void merge_rows(Rows::View x, Rows::View y, std::vector<Span>& out) {
  const size_t row_start = out.size();
  auto push = [&](Span s) { append_merged(out, row_start, s); };
  const Span *i = x.begin(), *j = y.begin();
  while (i != x.end() || j != y.end()) {
    if (j == y.end() || (i != x.end() && i->a <= j->a)) {
      push(*i++);
    } else {
      push(*j++);
    }
  }
}

// Rows out of rows row(0..h), each built by merge(j, spans).
template <typename Merge>
Rows build_rows(int h, Merge merge) {
  Rows rows;
  rows.start.assign(h + 1, 0);
  for (int j = 0; j < h; ++j) {
    merge(j, rows.spans);
    rows.start[j + 1] = static_cast<int>(rows.spans.size());
  }
  return rows;
}

// Chebyshev dilation by d = 2 pad of raw rows (h rows): dilated cell (i, j) covers raw cells
// i-d..i, j-d..j (h + d rows). Rows widen by d, then unions over windows of d + 1 rows are
// built by doubling (windows of 1, 2, 4, ... rows), so each row costs a few linear merges.
Rows dilate_rows(const Rows& raw, int h, int d) {
  const Rows::View none{nullptr, nullptr};
  const int hd = h + d;
  // Window of 1: raw row j (j < h) widened; empty beyond.
  Rows window = build_rows(hd, [&](int j, std::vector<Span>& out) {
    if (j >= h) return;
    const size_t row_start = out.size();
    for (const Span& sp : raw.row(j)) append_merged(out, row_start, {sp.a, sp.b + d});
  });
  int size = 1;
  auto row_or_none = [&](const Rows& r, int j) { return j >= 0 ? r.row(j) : none; };
  while (2 * size <= d + 1) {
    window = build_rows(hd, [&](int j, std::vector<Span>& out) {
      merge_rows(window.row(j), row_or_none(window, j - size), out);
    });
    size *= 2;
  }
  if (size == d + 1) return window;
  // Two overlapping windows of `size` rows cover the d + 1 rows ending at j.
  return build_rows(hd, [&](int j, std::vector<Span>& out) {
    merge_rows(window.row(j), row_or_none(window, j - (d + 1 - size)), out);
  });
}

// A chart at one scale and one orientation.
struct Footprint {
  int w = 0, h = 0;         // raw footprint size (cells)
  Rows raw;                 // h rows
  Rows dilated;             // h + 2p rows, columns shifted by p
  std::vector<int> widest;  // per dilated row: its widest span
  Eigen::Vector2d min_corner{0.0, 0.0};  // subtracted from scale * rotate(q)
};

// Adds to rows the cells of [0,w) x [0,h) that triangle abc touches, one span per row (row
// slabs clipped exactly, widened by kCoverEps).
void cover_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    int w, int h, std::vector<RowSpan>& rows) {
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
    rows.push_back({j, i0, i1});
  }
}

struct RowCrossing {
  int row;
  double x;
};

// Sorts by (row, x): a counting sort over the h rows, then each row's few crossings.
void sort_by_row(std::vector<RowCrossing>& crossings, int h) {
  std::vector<RowCrossing> sorted;
  const std::vector<int> start = bucket_by_row(crossings, h, sorted, [](const RowCrossing& c) { return c; });
  for (int j = 0; j < h; ++j)
    std::sort(sorted.begin() + start[j], sorted.begin() + start[j + 1],
              [](const RowCrossing& p, const RowCrossing& q) { return p.x < q.x; });
  crossings = std::move(sorted);
}

// Footprints are kept as spans, never as dense cell arrays: a large chart at a large scale
// costs its triangle-row crossings, not its box area.
Footprint make_footprint(const PlaceChart& chart, double scale, int o, int orientations, int pad) {
  Footprint fp;
  std::vector<Eigen::Vector2d> pts(chart.q.size());
  const ToImage to_image(o, orientations);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i] = scale * to_image(chart.q[i]);
    lo = lo.cwiseMin(pts[i]);
    hi = hi.cwiseMax(pts[i]);
  }
  fp.min_corner = lo;
  for (Eigen::Vector2d& p : pts) p -= lo;
  const Eigen::Vector2d ext = hi - lo;
  fp.w = static_cast<int>(std::floor(ext.x() + kCoverEps)) + 1;
  fp.h = static_cast<int>(std::floor(ext.y() + kCoverEps)) + 1;
  std::vector<RowSpan> items;
  if (chart.boundary.rows() == 0) {
    for (int f = 0; f < chart.F.rows(); ++f) {
      cover_triangle(pts[chart.F(f, 0)], pts[chart.F(f, 1)], pts[chart.F(f, 2)], fp.w, fp.h, items);
    }
  } else {
    // A region without overlaps covers the cells its boundary touches and the cells whose
    // centre is inside: a cell it meets without touching the boundary lies wholly inside.
    // Inside is decided on each row's centre line by the even-odd rule.
    std::vector<RowCrossing> crossings;
    for (int e = 0; e < chart.boundary.rows(); ++e) {
      const Eigen::Vector2d& a = pts[chart.boundary(e, 0)];
      const Eigen::Vector2d& b = pts[chart.boundary(e, 1)];
      cover_triangle(a, b, b, fp.w, fp.h, items);
      if (a.y() == b.y()) continue;
      const double y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
      // Rows whose centre j + 1/2 lies in [y0, y1).
      const int j0 = std::max(0, static_cast<int>(std::ceil(y0 - 0.5)));
      const int j1 = std::min(fp.h - 1, static_cast<int>(std::ceil(y1 - 0.5)) - 1);
      for (int j = j0; j <= j1; ++j) {
        const double yc = j + 0.5;
        crossings.push_back({j, a.x() + (yc - a.y()) * (b.x() - a.x()) / (b.y() - a.y())});
      }
    }
    sort_by_row(crossings, fp.h);
    for (size_t i = 0; i + 1 < crossings.size(); i += 2) {
      assert(crossings[i].row == crossings[i + 1].row && "a closed boundary crosses each row evenly");
      const int i0 = std::clamp(static_cast<int>(std::floor(crossings[i].x)), 0, fp.w - 1);
      const int i1 = std::clamp(static_cast<int>(std::floor(crossings[i + 1].x)), 0, fp.w - 1);
      items.push_back({crossings[i].row, i0, i1});
    }
  }
  fp.raw = rows_of(items, fp.h);
  fp.dilated = dilate_rows(fp.raw, fp.h, 2 * pad);
  const int hd = fp.h + 2 * pad;
  fp.widest.assign(hd, 0);
  for (int j = 0; j < hd; ++j) {
    for (const Span& sp : fp.dilated.row(j)) fp.widest[j] = std::max(fp.widest[j], sp.b - sp.a + 1);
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
      const int r = hint + rr < hd ? hint + rr : hint + rr - hd;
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
        const int r = hint + rr < hd ? hint + rr : hint + rr - hd;
        for (const Span& s : fp.dilated.row(r)) {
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
    // The footprints do not depend on the atlas: traced in parallel, tried in order.
    std::vector<Footprint> footprints((n + step - 1) / step);
    tbb::parallel_for(0, static_cast<int>(footprints.size()),
                      [&](int i) { footprints[i] = make_footprint(charts[c], scale, i * step, n, pad); });
    for (int o = 0; o < n; o += step) {
      Footprint& fp = footprints[o / step];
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
      for (const Span& s : best_fp.raw.row(j)) atlas.set(best_y + pad + j, best_x + pad + s.a, best_x + pad + s.b);
      atlas.update_longest_run(best_y + pad + j);
    }
    Placement& pl = placements[c];
    pl.orientation = best_o;
    pl.min_corner = best_fp.min_corner;
    pl.offset = Eigen::Vector2d(best_x + pad - e, best_y + pad - e);
  }
  return true;
}

// The order charts are placed in, largest box first (ties by chart id), which of them try
// every orientation, and their total area (the scale search's bound).
struct PackingOrder {
  std::vector<int> order;
  std::vector<bool> fine;
  double total_area = 0.0;
};

PackingOrder packing_order(const std::vector<PlaceChart>& charts, const PlaceOptions& options) {
  PackingOrder out;
  out.order.resize(charts.size());
  std::iota(out.order.begin(), out.order.end(), 0);
  std::vector<double> key(charts.size()), area(charts.size(), 0.0);
  for (size_t c = 0; c < charts.size(); ++c) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const Eigen::Vector2d& p : charts[c].q) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    key[c] = (hi - lo).prod();
    for (int f = 0; f < charts[c].F.rows(); ++f)
      area[c] += std::abs(mesh::signed_area_2d(charts[c].q[charts[c].F(f, 0)], charts[c].q[charts[c].F(f, 1)],
                                                charts[c].q[charts[c].F(f, 2)]));
    out.total_area += area[c];
  }
  out.fine.resize(charts.size());
  for (size_t c = 0; c < charts.size(); ++c) out.fine[c] = area[c] >= options.fine_rotation_area * out.total_area;
  std::stable_sort(out.order.begin(), out.order.end(), [&](int a, int b) { return key[a] > key[b]; });
  return out;
}

// The scale searches of one place_charts call, counting the packings they try.
class ScaleSearch {
 public:
  ScaleSearch(const std::vector<PlaceChart>& charts, const PackingOrder& order, const PlaceOptions& options)
      : charts_(charts), order_(order), options_(options) {}

  // Brackets the largest feasible scale from `start` in steps of `step`, then bisects
  // geometrically until the bracket is `tolerance` wide. Returns 0 when cancelled, -1 when
  // start does not fit and `floor` (> 0) is set.
  double run(const PlaceOptions& at, double start, double upper, double step, double tolerance, double floor,
             std::vector<Placement>& best) {
    std::vector<Placement> placements;
    double lo = 0.0, hi = upper, s = std::min(std::max(start, floor), upper);
    while (true) {
      if (options_.progress && !options_.progress(std::min(1.0, iterations / 12.0))) return 0.0;
      ++iterations;
      if (pack_at_scale(charts_, order_.order, order_.fine, s, at, placements)) {
        lo = s;
        best = placements;
      } else {
        hi = s;
      }
      if (lo > 0.0 && hi / lo <= 1.0 + tolerance) return lo;
      if (lo == 0.0 && floor > 0.0) return -1.0;
      if (lo == 0.0) {
        s /= step;
        if (s < upper * 1e-6) throw no_fit();
      } else if (hi == upper && lo * step < upper) {
        s = lo * step;
      } else {
        s = std::sqrt(lo * hi);
      }
    }
  }

  int iterations = 0;

 private:
  mesh::InvalidInput no_fit() const {
    return mesh::InvalidInput("pack_charts: " + std::to_string(charts_.size()) + " charts do not fit into " +
                               std::to_string(options_.resolution) + "^2 texels with padding " +
                               std::to_string(options_.padding) + " at any scale");
  }

  const std::vector<PlaceChart>& charts_;
  const PackingOrder& order_;
  const PlaceOptions& options_;
};

PlaceResult below_min_scale(int tried) {
  PlaceResult below;
  below.iterations = tried;
  below.below_min_scale = true;
  return below;
}

}  // namespace

Eigen::Vector2d placed_point(const Eigen::Vector2d& q, const Placement& placement, double scale,
                             int orientations) {
  return scale * ToImage(placement.orientation, orientations)(q) - placement.min_corner + placement.offset;
}

PlaceResult place_charts(const std::vector<PlaceChart>& charts, const PlaceOptions& options) {
  PlaceResult result;
  if (charts.empty()) return result;
  const int R = options.resolution, pad = options.padding;
  const PackingOrder order = packing_order(charts, options);
  ScaleSearch search(charts, order, options);
  // Area bound: at s_max the charts alone would fill the atlas.
  const double s_max = order.total_area > 0.0 ? R / std::sqrt(order.total_area) : 1.0;
  double start = options.initial_scale > 0.0 ? std::min(options.initial_scale, s_max) : 0.8 * s_max;
  double step = 1.25;
  // A coarse bitmap (at most 512 texels a side) finds the scale roughly and cheaply; the full
  // resolution then only refines it.
  const int k = R / 512;
  if (k >= 2) {
    PlaceOptions coarse = options;
    coarse.resolution = R / k;
    coarse.padding = (pad + k - 1) / k;
    std::vector<Placement> unused;
    const double sc = search.run(coarse, start / k, s_max / k, step, 0.02, options.min_scale / k, unused);
    if (sc == 0.0) {
      result.cancelled = true;
      return result;
    }
    if (sc < 0.0) return below_min_scale(search.iterations);
    start = sc * k;
    step = 1.03;
    if (options.estimate_only) {
      result.iterations = search.iterations;
      result.scale = start;
      return result;
    }
  }
  const double lo = search.run(options, start, s_max, step, options.scale_tolerance, options.min_scale, result.placements);
  if (lo == 0.0) {
    result.cancelled = true;
    result.placements.clear();
    return result;
  }
  if (lo < 0.0) return below_min_scale(search.iterations);
  result.iterations = search.iterations;
  result.scale = lo;
  return result;
}

}  // namespace atlas
