#include "texture/atlas/place_charts.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "texture/atlas/footprint.h"

namespace atlas {
namespace {

// The bits of word wi that lie in columns [lo, hi].
uint64_t word_mask(int wi, int lo, int hi) {
  uint64_t mask = ~uint64_t{0};
  if (wi == (lo >> 6)) mask &= ~uint64_t{0} << (lo & 63);
  if (wi == (hi >> 6) && (hi & 63) != 63) mask &= (uint64_t{1} << ((hi & 63) + 1)) - 1;
  return mask;
}

// First set bit in [lo, hi] of a row of words, or -1.
int find_set_in(const uint64_t* row, int lo, int hi) {
  for (int wi = lo >> 6; wi <= (hi >> 6); ++wi) {
    const uint64_t word = row[wi] & word_mask(wi, lo, hi);
    if (word) return wi * 64 + std::countr_zero(word);
  }
  return -1;
}

// First clear bit at or after x in a row of `words` words, or size.
int find_clear_in(const uint64_t* row, int words, int size, int x) {
  for (int wi = x >> 6; wi < words; ++wi) {
    uint64_t word = ~row[wi];
    if (wi == (x >> 6)) word &= ~uint64_t{0} << (x & 63);
    if (word) return std::min(size, wi * 64 + std::countr_zero(word));
  }
  return size;
}

// Occupancy of the atlas, one bit per texel, rows of 64-bit words; and per band of kBand
// rows, the union of its rows (a column clear there is clear in all of them).
class Bitmap {
 public:
  explicit Bitmap(int size)
      : size_(size),
        words_((size + 63) / 64),
        bits_(static_cast<size_t>(words_) * size, 0),
        band_bits_(static_cast<size_t>(words_) * std::max(0, size - kBand + 1), 0) {}
  int size() const { return size_; }

  // First set bit in [lo, hi] of row y, or -1.
  int find_set(int y, int lo, int hi) const { return find_set_in(row(y), lo, hi); }
  // First clear bit at or after x in row y, or size().
  int find_clear(int y, int x) const { return find_clear_in(row(y), words_, size_, x); }
  // The same in the union of rows y .. y + kBand - 1 (y <= size - kBand).
  int find_set_in_band(int y, int lo, int hi) const { return find_set_in(band_row(y), lo, hi); }
  int find_clear_in_band(int y, int x) const { return find_clear_in(band_row(y), words_, size_, x); }
  void set(int y, int lo, int hi) {
    uint64_t* row = bits_.data() + static_cast<size_t>(y) * words_;
    for (int wi = lo >> 6; wi <= (hi >> 6); ++wi) {
      row[wi] |= word_mask(wi, lo, hi);
    }
  }
  // Longest run of clear bits in row y (kept up to date by update_longest_run).
  int longest_run(int y) const { return longest_[y]; }
  void update_longest_run(int y) { longest_[y] = longest_clear_run(bits_.data() + static_cast<size_t>(y) * words_); }
  // Longest run of columns clear in all of rows y .. y + kBand - 1 (y <= size - kBand; kept
  // up to date by update_bands for the bands that meet rows lo..hi).
  int band_longest_run(int y) const { return band_longest_[y]; }
  void update_bands(int lo, int hi) {
    for (int y = std::max(0, lo - kBand + 1); y <= std::min(hi, size_ - kBand); ++y) {
      uint64_t* any = band_bits_.data() + static_cast<size_t>(y) * words_;
      std::fill(any, any + words_, 0);
      for (int r = y; r < y + kBand; ++r) {
        const uint64_t* bits = row(r);
        for (int wi = 0; wi < words_; ++wi) any[wi] |= bits[wi];
      }
      band_longest_[y] = longest_clear_run(any);
    }
  }

 private:
  const uint64_t* row(int y) const { return bits_.data() + static_cast<size_t>(y) * words_; }
  const uint64_t* band_row(int y) const { return band_bits_.data() + static_cast<size_t>(y) * words_; }

  int size_, words_;
  std::vector<uint64_t> bits_, band_bits_;
  std::vector<int> longest_ = std::vector<int>(size_, size_);
  std::vector<int> band_longest_ = std::vector<int>(size_, size_);

  // Longest run of clear bits in one row's words.
  int longest_clear_run(const uint64_t* words) const {
    int best = 0, run = 0;
    for (int wi = 0; wi < words_; ++wi) {
      const uint64_t word = words[wi];  // bits past size_ are never set
      const int bits = std::min(64, size_ - wi * 64);
      int pos = 0;
      while (pos < bits) {
        const uint64_t rest = word >> pos;
        if (rest == 0) {
          run += bits - pos;
          break;
        }
        const int clear = std::countr_zero(rest);
        best = std::max(best, run + clear);
        run = 0;
        pos += clear;
        pos += std::countr_one(word >> pos);
      }
    }
    return std::max(best, run);
  }
};

// Columns the footprint's bands (every kBand-th, and the last) cover in all their rows must
// be clear in the atlas's band unions under them: where one is not, the first column x may
// take past that blocked run (every x before it covers a blocked column), else -1. It
// replaces kBand row tests with one where the atlas is crowded.
int band_jump(const Bitmap& atlas, const Footprint& fp, int x, int y) {
  auto blocked = [&](int k) {
    const Span& c = fp.band_common[k];
    if (span_width(c) == 0) return -1;
    const int p = atlas.find_set_in_band(y + k, x + c.a, x + c.b);
    return p < 0 ? -1 : atlas.find_clear_in_band(y + k, p) - c.a;
  };
  const int bands = static_cast<int>(fp.band_common.size());
  for (int k = 0; k < bands; k += kBand)
    if (const int jump = blocked(k); jump >= 0) return jump;
  return bands > 0 && (bands - 1) % kBand != 0 ? blocked(bands - 1) : -1;
}

// First fit of the dilated footprint in scanline order (lowest row, then lowest column) with
// the top row at most y_limit. Returns false if there is none.
bool first_fit(const Bitmap& atlas, const Footprint& fp, int pad, int y_limit, int& out_x, int& out_y) {
  const int G = atlas.size();
  const int wd = fp.w + 2 * pad, hd = fp.h + 2 * pad;
  if (wd > G || hd > G) return false;
  y_limit = std::min(y_limit, G - hd);
  int hint = 0, band_hint = 0;  // the row and band that failed last are tried first
  const int bands = static_cast<int>(fp.band_common.size());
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
    // Then bands of rows: the footprint's rows r .. r + kBand - 1 share a span that must fit
    // in the columns clear in all their atlas rows.
    for (int kk = 0; kk < bands && possible; ++kk) {
      const int k = band_hint + kk < bands ? band_hint + kk : band_hint + kk - bands;
      if (atlas.band_longest_run(y + k) < span_width(fp.band_common[k])) {
        possible = false;
        band_hint = k;
      }
    }
    if (!possible) continue;
    int x = 0;
    while (x <= G - wd) {
      int jump = band_jump(atlas, fp, x, y);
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

// A chart's first fit in one orientation.
struct Fit {
  bool found = false;
  int x = 0, y = 0;
  long long score = 0;  // (bottom row + 1) * G + x: lower is better
};

// Places one chart by first fit on `atlas` (every orientation side by side, see
// place_charts) and marks its footprint; false when it does not fit.
bool place_chart(const PlaceChart& chart, bool fine, double scale, const PlaceOptions& options, Bitmap& atlas,
                 Placement& pl) {
  const int pad = options.padding, n = options.orientations;
  const int e = pad - (pad + 1) / 2;  // dilated footprints may reach this far outside
  const int G = atlas.size();
  const int step = fine ? 1 : std::max(1, n / 4);
  // Each orientation's footprint and first fit are found side by side. An orientation
  // whose footprint would end lower than the best one found so far cannot win, so its
  // search stops there; the winner is the lowest score, then the lowest orientation, as
  // trying them in order would find.
  const int count = (n + step - 1) / step;
  std::vector<Footprint> footprints(count);
  std::vector<Fit> fits(count);
  // The frames give each orientation's height before its cells are traced: lowest first,
  // so that the first fits found spare the taller orientations their tracing.
  std::vector<FootprintFrame> frames(count);
  tbb::parallel_for(0, count, [&](int i) { frames[i] = footprint_frame(chart, scale, i * step, n); });
  std::vector<int> by_height(count);
  std::iota(by_height.begin(), by_height.end(), 0);
  std::stable_sort(by_height.begin(), by_height.end(), [&](int a, int b) { return frames[a].h < frames[b].h; });
  std::atomic<int> best_end{G};  // lowest bottom row + 1 of a fit so far
  tbb::parallel_for(0, count, [&](int k) {
    const int i = by_height[k];
    const int hd = frames[i].h + 2 * pad;
    if (best_end.load() - hd < 0) return;
    footprints[i] = make_footprint(chart, frames[i], pad);
    const int limit = best_end.load() - hd;
    Fit& fit = fits[i];
    if (limit < 0 || !first_fit(atlas, footprints[i], pad, limit, fit.x, fit.y)) return;
    fit.found = true;
    fit.score = static_cast<long long>(fit.y + hd) * G + fit.x;
    int end = best_end.load();
    while (fit.y + hd < end && !best_end.compare_exchange_weak(end, fit.y + hd)) {
    }
  });
  int best = -1;
  for (int i = 0; i < count; ++i)
    if (fits[i].found && (best < 0 || fits[i].score < fits[best].score)) best = i;
  if (best < 0) return false;
  const Footprint& fp = footprints[best];
  const int best_x = fits[best].x, best_y = fits[best].y;
  for (int j = 0; j < fp.h; ++j) {
    for (const Span& s : fp.raw.row(j)) atlas.set(best_y + pad + j, best_x + pad + s.a, best_x + pad + s.b);
    atlas.update_longest_run(best_y + pad + j);
  }
  atlas.update_bands(best_y + pad, best_y + pad + fp.h - 1);
  pl.orientation = best * step;
  pl.min_corner = fp.min_corner;
  pl.offset = Eigen::Vector2d(best_x + pad - e, best_y + pad - e);
  return true;
}

// One page's bitmap (the atlas grown by the reach of dilated footprints past its border) and
// an upper bound of its free texels.
struct Page {
  Bitmap bitmap;
  double free = 0.0;
};

Page empty_page(const PlaceOptions& options) {
  const int e = options.padding - (options.padding + 1) / 2;
  Page page{Bitmap(options.resolution + 2 * e), 0.0};
  page.free = static_cast<double>(options.resolution) * options.resolution;
  return page;
}

// Packs all charts at one scale; false when one does not fit. With options.pages, a chart
// that fits on no page so far starts a new one (first fit over the pages in order); false
// only when it does not fit an empty page.
bool pack_at_scale(const std::vector<PlaceChart>& charts, const std::vector<int>& order,
                   const std::vector<bool>& fine, const std::vector<double>& area, double scale,
                   const PlaceOptions& options, std::vector<Placement>& placements, int& pages_used) {
  std::vector<Page> pages;
  pages.push_back(empty_page(options));
  placements.assign(charts.size(), Placement{});
  for (int c : order) {
    // A chart covers at least its area in texels: pages with less free room are skipped.
    const double texels = area[c] * scale * scale;
    bool placed = false;
    for (size_t p = 0; p < pages.size() && !placed; ++p) {
      if (pages[p].free < texels) continue;
      placed = place_chart(charts[c], fine[c], scale, options, pages[p].bitmap, placements[c]);
      if (placed) placements[c].page = static_cast<int>(p), pages[p].free -= texels;
    }
    if (placed) continue;
    if (!options.pages) return false;
    pages.push_back(empty_page(options));
    if (!place_chart(charts[c], fine[c], scale, options, pages.back().bitmap, placements[c])) return false;
    placements[c].page = static_cast<int>(pages.size()) - 1;
    pages.back().free -= texels;
  }
  pages_used = static_cast<int>(pages.size());
  return true;
}

// The order charts are placed in, largest box first (ties by chart id), which of them try
// every orientation, and their total area (the scale search's bound).
struct PackingOrder {
  std::vector<int> order;
  std::vector<bool> fine;
  std::vector<double> area;  // per chart, in units of q
  double total_area = 0.0;
};

PackingOrder packing_order(const std::vector<PlaceChart>& charts, const PlaceOptions& options) {
  PackingOrder out;
  out.order.resize(charts.size());
  std::iota(out.order.begin(), out.order.end(), 0);
  std::vector<double> key(charts.size());
  std::vector<double>& area = out.area;
  area.assign(charts.size(), 0.0);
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
      int pages = 1;
      if (pack_at_scale(charts_, order_.order, order_.fine, order_.area, s, at, placements, pages)) {
        lo = s;
        best = placements;
        best_pages = pages;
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
  int best_pages = 1;  // pages of the last packing that fitted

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

// PlaceOptions::pages: the charts at initial_scale on as many pages as they need, or at the
// largest scale below it at which each fits an empty page.
PlaceResult place_on_pages(ScaleSearch& search, const PlaceOptions& options) {
  PlaceResult result;
  if (!(options.initial_scale > 0.0) || !std::isfinite(options.initial_scale))
    throw mesh::InvalidInput("place_charts: pages need a positive initial_scale (the texel density), not " +
                             std::to_string(options.initial_scale));
  const double scale = search.run(options, options.initial_scale, options.initial_scale, 1.25,
                                  options.scale_tolerance, 0.0, result.placements);
  result.iterations = search.iterations;
  if (scale == 0.0) {
    result.cancelled = true;
    result.placements.clear();
    return result;
  }
  result.scale = scale;
  result.pages = search.best_pages;
  return result;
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
  if (options.pages) return place_on_pages(search, options);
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
    // The coarse cells cover each chart more loosely than the full ones, so the full packing
    // mostly fits one step above the coarse scale: starting there spares a full packing that
    // fits, and brackets the same steps (a first step that fails goes back to the coarse scale),
    // so the search ends where it would from the coarse scale. Not with a floor, which the
    // first packing must meet.
    if (!(options.min_scale > 0.0) && start * step < s_max) start *= step;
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
