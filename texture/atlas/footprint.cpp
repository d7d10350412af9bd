#include "texture/atlas/footprint.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace atlas {
namespace {

// Conservative coverage: a cell counts as touched when the triangle comes within this many
// texels of it, so floating-point rounding never drops a texel whose centre the final UVs
// cover.
constexpr double kCoverEps = 1e-6;

struct RowSpan {
  int row, a, b;
};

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

// Rows of h rows from loose spans: bucketed by row (counting sort), each row sorted, and
// merged where they overlap or touch.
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


// Calls f(j, lo, hi) for each row j of [0, h) that the y range [ymin, ymax] touches, with
// the row's slab clipped to the range (widened by kCoverEps).
template <typename F>
void for_each_slab(double ymin, double ymax, int h, F f) {
  const int j0 = std::max(0, static_cast<int>(std::floor(ymin - kCoverEps)));
  const int j1 = std::min(h - 1, static_cast<int>(std::floor(ymax + kCoverEps)));
  for (int j = j0; j <= j1; ++j) f(j, std::max(ymin, j - kCoverEps), std::min(ymax, j + 1 + kCoverEps));
}

// Widens [xmin, xmax] by the part of segment s-t inside the slab lo <= y <= hi, if any.
void add_slab_extent(const Eigen::Vector2d& s, const Eigen::Vector2d& t, double lo, double hi, double& xmin,
                     double& xmax) {
  double t0 = 0.0, t1 = 1.0;
  const double dy = t.y() - s.y();
  if (dy == 0.0) {
    if (s.y() < lo || s.y() > hi) return;
  } else {
    double ta = (lo - s.y()) / dy, tb = (hi - s.y()) / dy;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return;
  }
  const double xa = s.x() + t0 * (t.x() - s.x()), xb = s.x() + t1 * (t.x() - s.x());
  xmin = std::min({xmin, xa, xb});
  xmax = std::max({xmax, xa, xb});
}

// Appends row j's cells from xmin to xmax (widened by kCoverEps, clipped to [0, w)), if any.
void add_cells(int j, double xmin, double xmax, int w, std::vector<RowSpan>& rows) {
  if (xmin > xmax) return;
  const int i0 = std::max(0, static_cast<int>(std::floor(xmin - kCoverEps)));
  const int i1 = std::min(w - 1, static_cast<int>(std::floor(xmax + kCoverEps)));
  rows.push_back({j, i0, i1});
}

// Adds to rows the cells of [0,w) x [0,h) that triangle abc touches, one span per row (row
// slabs clipped exactly, widened by kCoverEps).
void cover_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    int w, int h, std::vector<RowSpan>& rows) {
  const Eigen::Vector2d p[3] = {a, b, c};
  for_each_slab(std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()}), h, [&](int j, double lo, double hi) {
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
    for (int e = 0; e < 3; ++e) add_slab_extent(p[e], p[(e + 1) % 3], lo, hi, xmin, xmax);
    add_cells(j, xmin, xmax, w, rows);
  });
}

// The cells segment ab touches, as cover_triangle(a, b, b) covers them with one clip a row
// instead of three.
void cover_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int w, int h, std::vector<RowSpan>& rows) {
  for_each_slab(std::min(a.y(), b.y()), std::max(a.y(), b.y()), h, [&](int j, double lo, double hi) {
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
    add_slab_extent(a, b, lo, hi, xmin, xmax);
    add_cells(j, xmin, xmax, w, rows);
  });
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

}  // namespace

// Footprints are kept as spans, never as dense cell arrays: a large chart at a large scale
// costs its triangle-row crossings, not its box area.
FootprintFrame footprint_frame(const PlaceChart& chart, double scale, int o, int orientations) {
  FootprintFrame frame;
  std::vector<Eigen::Vector2d>& pts = frame.pts;
  pts.assign(chart.q.size(), Eigen::Vector2d::Zero());
  const ToImage to_image(o, orientations);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  auto place = [&](int i) {
    pts[i] = scale * to_image(chart.q[i]);
    lo = lo.cwiseMin(pts[i]);
    hi = hi.cwiseMax(pts[i]);
  };
  // A chart traced from its boundary needs its boundary points only; they also bound it.
  if (chart.boundary.rows() == 0) {
    for (size_t i = 0; i < pts.size(); ++i) place(static_cast<int>(i));
  } else {
    for (int e = 0; e < chart.boundary.rows(); ++e) place(chart.boundary(e, 0)), place(chart.boundary(e, 1));
  }
  frame.min_corner = lo;
  for (Eigen::Vector2d& p : pts) p -= lo;
  const Eigen::Vector2d ext = hi - lo;
  frame.w = static_cast<int>(std::floor(ext.x() + kCoverEps)) + 1;
  frame.h = static_cast<int>(std::floor(ext.y() + kCoverEps)) + 1;
  return frame;
}

Footprint make_footprint(const PlaceChart& chart, double scale, int o, int orientations, int pad) {
  return make_footprint(chart, footprint_frame(chart, scale, o, orientations), pad);
}

Footprint make_footprint(const PlaceChart& chart, const FootprintFrame& frame, int pad) {
  Footprint fp;
  const std::vector<Eigen::Vector2d>& pts = frame.pts;
  fp.min_corner = frame.min_corner;
  fp.w = frame.w;
  fp.h = frame.h;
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
      cover_segment(a, b, fp.w, fp.h, items);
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
  // Each row's widest span, and the columns the widest spans of kBand rows in a row share: a
  // span common to those rows is at least that wide.
  fp.widest.assign(hd, 0);
  std::vector<Span> widest_span(hd, Span{0, -1});
  for (int j = 0; j < hd; ++j) {
    for (const Span& sp : fp.dilated.row(j)) {
      if (span_width(sp) > fp.widest[j]) {
        fp.widest[j] = span_width(sp);
        widest_span[j] = sp;
      }
    }
  }
  fp.band_common.assign(std::max(0, hd - kBand + 1), Span{0, -1});
  for (int r = 0; r + kBand <= hd; ++r) {
    Span common = widest_span[r];
    for (int i = 1; i < kBand; ++i) {
      common.a = std::max(common.a, widest_span[r + i].a);
      common.b = std::min(common.b, widest_span[r + i].b);
    }
    fp.band_common[r] = common;
  }
  return fp;
}

}  // namespace atlas
