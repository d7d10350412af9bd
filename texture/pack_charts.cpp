#include "texture/pack_charts.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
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

// Conservative coverage: a cell counts as touched when the triangle comes within this many
// texels of it, so floating-point rounding never drops a texel whose centre the final UVs
// cover.
constexpr double kCoverEps = 1e-6;

struct Span {
  int a, b;  // inclusive column range
};
using Rows = std::vector<std::vector<Span>>;  // spans per bitmap row

struct Chart {
  std::vector<int> faces;
  std::vector<int> vertices;     // chart vertices (global ids)
  std::vector<Eigen::Vector2d> q; // per chart vertex: normalized, box-aligned UV (math convention)
  Eigen::MatrixXi local_F;       // faces in local vertex ids
  double area3d = 0.0;
};

// A chart at one scale and one of the four 90-degree orientations.
struct Footprint {
  int w = 0, h = 0;         // raw footprint size (cells)
  Rows raw;                 // h rows
  Rows dilated;             // h + 2p rows, columns shifted by p
  std::vector<int> widest;  // per dilated row: its widest span
  Eigen::Vector2d min_corner{0.0, 0.0};  // subtracted from s * M_r q
};

// Rotation by r * 90 degrees in math convention, then v -> -v (image rows point down).
// The flip is the math -> glTF convention change itself (v_gltf = 1 - v_math up to a
// translation): it is where an unmirrored chart acquires its negative raw signed area.
Eigen::Vector2d to_image(const Eigen::Vector2d& q, int r) {
  Eigen::Vector2d p = q;
  for (int i = 0; i < r; ++i) p = Eigen::Vector2d(-p.y(), p.x());
  return Eigen::Vector2d(p.x(), -p.y());
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; returns the hull counter-clockwise without repeated points.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Angle whose rotation by -angle puts the hull's minimum-area bounding box axis-aligned
// (the minimum-area box has a side on a hull edge, Freeman & Shapira 1975).
double min_area_box_angle(const std::vector<Eigen::Vector2d>& pts) {
  const std::vector<Eigen::Vector2d> hull = convex_hull(pts);
  if (hull.size() < 3) return 0.0;
  double best_area = std::numeric_limits<double>::infinity(), best_angle = 0.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    const double len = e.norm();
    if (len == 0.0) continue;
    const Eigen::Vector2d d = e / len, n(-d.y(), d.x());
    double lo_d = std::numeric_limits<double>::infinity(), hi_d = -lo_d, lo_n = lo_d, hi_n = -lo_d;
    for (const Eigen::Vector2d& p : hull) {
      const double a = p.dot(d), b = p.dot(n);
      lo_d = std::min(lo_d, a), hi_d = std::max(hi_d, a);
      lo_n = std::min(lo_n, b), hi_n = std::max(hi_n, b);
    }
    const double area = (hi_d - lo_d) * (hi_n - lo_n);
    if (area < best_area * (1.0 - 1e-12)) {
      best_area = area;
      best_angle = std::atan2(d.y(), d.x());
    }
  }
  return best_angle;
}

// Marks the cells of [0,w) x [0,h) that triangle abc touches (row slabs clipped exactly,
// widened by kCoverEps).
void cover_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    int w, int h, std::vector<uint8_t>& cells) {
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
    for (int i = i0; i <= i1; ++i) cells[static_cast<size_t>(j) * w + i] = 1;
  }
}

Rows spans_of(const std::vector<uint8_t>& cells, int w, int h) {
  Rows rows(h);
  for (int j = 0; j < h; ++j) {
    const uint8_t* row = cells.data() + static_cast<size_t>(j) * w;
    for (int i = 0; i < w;) {
      if (!row[i]) { ++i; continue; }
      int k = i;
      while (k + 1 < w && row[k + 1]) ++k;
      rows[j].push_back({i, k});
      i = k + 1;
    }
  }
  return rows;
}

Footprint make_footprint(const Chart& chart, double scale, int r, int pad) {
  Footprint fp;
  std::vector<Eigen::Vector2d> pts(chart.q.size());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i] = scale * to_image(chart.q[i], r);
    lo = lo.cwiseMin(pts[i]);
    hi = hi.cwiseMax(pts[i]);
  }
  fp.min_corner = lo;
  for (Eigen::Vector2d& p : pts) p -= lo;
  const Eigen::Vector2d ext = hi - lo;
  fp.w = static_cast<int>(std::floor(ext.x() + kCoverEps)) + 1;
  fp.h = static_cast<int>(std::floor(ext.y() + kCoverEps)) + 1;
  std::vector<uint8_t> cells(static_cast<size_t>(fp.w) * fp.h, 0);
  for (int f = 0; f < chart.local_F.rows(); ++f) {
    cover_triangle(pts[chart.local_F(f, 0)], pts[chart.local_F(f, 1)], pts[chart.local_F(f, 2)],
                   fp.w, fp.h, cells);
  }
  fp.raw = spans_of(cells, fp.w, fp.h);
  // Chebyshev dilation by pad: separable max filters (a row pass, then a column pass).
  const int wd = fp.w + 2 * pad, hd = fp.h + 2 * pad;
  std::vector<uint8_t> horiz(static_cast<size_t>(wd) * fp.h, 0);
  for (int j = 0; j < fp.h; ++j) {
    for (const Span& s : fp.raw[j]) {
      std::fill(horiz.begin() + static_cast<size_t>(j) * wd + s.a,
                horiz.begin() + static_cast<size_t>(j) * wd + s.b + 2 * pad + 1, 1);
    }
  }
  std::vector<uint8_t> dil(static_cast<size_t>(wd) * hd, 0);
  for (int i = 0; i < wd; ++i) {
    int last = -1;  // most recent source row with the cell set
    for (int j = 0; j < hd; ++j) {
      // dilated row j covers source rows j-2p .. j
      if (j < fp.h && horiz[static_cast<size_t>(j) * wd + i]) last = j;
      if (last >= 0 && last >= j - 2 * pad) dil[static_cast<size_t>(j) * wd + i] = 1;
    }
  }
  fp.dilated = spans_of(dil, wd, hd);
  fp.widest.assign(hd, 0);
  for (int j = 0; j < hd; ++j) {
    for (const Span& sp : fp.dilated[j]) fp.widest[j] = std::max(fp.widest[j], sp.b - sp.a + 1);
  }
  return fp;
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
      uint64_t word = row[wi];
      if (wi == (lo >> 6)) word &= ~uint64_t{0} << (lo & 63);
      if (wi == (hi >> 6) && (hi & 63) != 63) word &= (uint64_t{1} << ((hi & 63) + 1)) - 1;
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
    for (int x = lo; x <= hi; ++x) row[x >> 6] |= uint64_t{1} << (x & 63);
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

struct Placement {
  int r = 0;          // orientation
  Eigen::Vector2d offset{0.0, 0.0};  // atlas texel coordinates = s * M_r q - min_corner + offset
  Eigen::Vector2d min_corner{0.0, 0.0};
};

// Packs all charts at one scale; false when one does not fit.
bool pack_at_scale(const std::vector<Chart>& charts, const std::vector<int>& order, double scale,
                   int resolution, int pad, bool rotate, std::vector<Placement>& placements) {
  const int margin = (pad + 1) / 2;   // to the atlas border
  const int e = pad - margin;         // dilated footprints may reach this far outside
  Bitmap atlas(resolution + 2 * e);
  placements.assign(charts.size(), Placement{});
  const int orientations = rotate ? 4 : 1;
  for (int c : order) {
    int best_r = -1, best_x = 0, best_y = 0;
    long long best_score = std::numeric_limits<long long>::max();
    Footprint best_fp;
    for (int r = 0; r < orientations; ++r) {
      Footprint fp = make_footprint(charts[c], scale, r, pad);
      int x, y;
      // Only a placement earlier in scanline order than the best so far can win.
      const int limit = best_r < 0 ? atlas.size() : best_y;
      if (limit < 0 || !first_fit(atlas, fp, pad, limit, x, y)) continue;
      const long long score = static_cast<long long>(y) * atlas.size() + x;
      if (score < best_score) {
        best_score = score;
        best_r = r, best_x = x, best_y = y;
        best_fp = std::move(fp);
      }
    }
    if (best_r < 0) return false;
    for (int j = 0; j < best_fp.h; ++j) {
      for (const Span& s : best_fp.raw[j]) {
        atlas.set(best_y + pad + j, best_x + pad + s.a, best_x + pad + s.b);
      }
      atlas.update_longest_run(best_y + pad + j);
    }
    Placement& pl = placements[c];
    pl.r = best_r;
    pl.min_corner = best_fp.min_corner;
    pl.offset = Eigen::Vector2d(best_x + pad - e, best_y + pad - e);
  }
  return true;
}

}  // namespace

PackResult pack_charts(const seams::TriMesh& cut_mesh, const Eigen::MatrixXd& UV,
                       const PackOptions& options) {
  const int nv = cut_mesh.num_vertices(), nf = cut_mesh.num_faces();
  if (options.resolution < 8) {
    throw seams::InvalidInput("pack_charts: resolution = " + std::to_string(options.resolution) +
                              ", expected >= 8");
  }
  if (options.padding < 0 || options.padding > options.resolution / 4) {
    throw seams::InvalidInput("pack_charts: padding = " + std::to_string(options.padding) +
                              ", expected 0.." + std::to_string(options.resolution / 4));
  }
  if (!(options.scale_tolerance > 0.0 && options.scale_tolerance < 0.5)) {
    throw seams::InvalidInput("pack_charts: scale_tolerance = " +
                              std::to_string(options.scale_tolerance) + ", expected in (0, 0.5)");
  }
  if (UV.rows() != nv || UV.cols() != 2) {
    throw seams::InvalidInput("pack_charts: UV is " + std::to_string(UV.rows()) + "x" +
                              std::to_string(UV.cols()) + ", expected " + std::to_string(nv) +
                              "x2");
  }
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = cut_mesh.F(f, k);
      if (v < 0 || v >= nv) {
        throw seams::InvalidInput("pack_charts: face " + std::to_string(f) + " has vertex " +
                                  std::to_string(v) + " out of range");
      }
      if (!UV.row(v).allFinite()) {
        throw seams::InvalidInput("pack_charts: vertex " + std::to_string(v) + " of face " +
                                  std::to_string(f) + " has a non-finite UV");
      }
    }
  }

  PackResult result;
  result.UV = Eigen::MatrixXd::Zero(nv, 2);
  result.face_chart = Eigen::VectorXi::Constant(nf, -1);
  if (nf == 0) return result;

  // Charts: faces joined through shared vertices (union-find on vertices).
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (int f = 0; f < nf; ++f) {
    for (int k = 1; k < 3; ++k) {
      const int a = find(cut_mesh.F(f, 0)), b = find(cut_mesh.F(f, k));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> root_chart(nv, -1);
  std::vector<Chart> charts;
  for (int f = 0; f < nf; ++f) {
    const int root = find(cut_mesh.F(f, 0));
    if (root_chart[root] < 0) {
      root_chart[root] = static_cast<int>(charts.size());
      charts.emplace_back();
    }
    result.face_chart[f] = root_chart[root];
    charts[root_chart[root]].faces.push_back(f);
  }
  result.charts = static_cast<int>(charts.size());

  // Per chart: local vertices, area normalization, minimum-area box rotation.
  std::vector<int> local(nv, -1);
  double total_area = 0.0;
  for (Chart& ch : charts) {
    ch.local_F.resize(static_cast<Eigen::Index>(ch.faces.size()), 3);
    double area_uv = 0.0;
    for (size_t i = 0; i < ch.faces.size(); ++i) {
      const int f = ch.faces[i];
      for (int k = 0; k < 3; ++k) {
        const int v = cut_mesh.F(f, k);
        if (local[v] < 0) {
          local[v] = static_cast<int>(ch.vertices.size());
          ch.vertices.push_back(v);
        }
        ch.local_F(static_cast<Eigen::Index>(i), k) = local[v];
      }
      const Eigen::Vector3d p0 = cut_mesh.V.row(cut_mesh.F(f, 0)).transpose();
      const Eigen::Vector3d p1 = cut_mesh.V.row(cut_mesh.F(f, 1)).transpose();
      const Eigen::Vector3d p2 = cut_mesh.V.row(cut_mesh.F(f, 2)).transpose();
      ch.area3d += seams::triangle_area(p0, p1, p2);
      area_uv += std::abs(seams::signed_area_2d(UV.row(cut_mesh.F(f, 0)).transpose(),
                                                UV.row(cut_mesh.F(f, 1)).transpose(),
                                                UV.row(cut_mesh.F(f, 2)).transpose()));
    }
    // One texel density for all charts: each chart's UV area becomes its 3D area. A chart
    // without UV or 3D area keeps its UV scale.
    const double k = (area_uv > 0.0 && ch.area3d > 0.0) ? std::sqrt(ch.area3d / area_uv) : 1.0;
    total_area += ch.area3d > 0.0 ? ch.area3d : area_uv;
    ch.q.resize(ch.vertices.size());
    for (size_t i = 0; i < ch.vertices.size(); ++i) ch.q[i] = k * UV.row(ch.vertices[i]).transpose();
    if (options.allow_rotation) {
      const double angle = min_area_box_angle(ch.q);
      const Eigen::Rotation2Dd rot(-angle);
      for (Eigen::Vector2d& p : ch.q) p = rot * p;
    }
    for (int v : ch.vertices) local[v] = -1;
  }

  std::vector<int> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  // Largest minimum-area box first (ties by chart id).
  std::vector<double> key(charts.size());
  for (size_t c = 0; c < charts.size(); ++c) {
    Eigen::Vector2d lo2 = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi2 = -lo2;
    for (const Eigen::Vector2d& p : charts[c].q) {
      lo2 = lo2.cwiseMin(p);
      hi2 = hi2.cwiseMax(p);
    }
    key[c] = (hi2 - lo2).prod();
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return key[a] > key[b]; });

  const int R = options.resolution, pad = options.padding;
  // Area bound: at s_max the charts alone would fill the atlas.
  const double s_max = total_area > 0.0 ? R / std::sqrt(total_area) : 1.0;
  std::vector<Placement> placements, best_placements;
  double lo = 0.0, hi = s_max, s = 0.8 * s_max;
  int iterations = 0;
  auto report = [&](double fraction) {
    if (options.progress && !options.progress(std::min(1.0, fraction))) {
      result.cancelled = true;
      result.UV.resize(0, 2);
    }
    return !result.cancelled;
  };
  // Bracket the largest feasible scale, then bisect geometrically.
  while (true) {
    if (!report(iterations / 12.0)) return result;
    ++iterations;
    const bool fits = pack_at_scale(charts, order, s, R, pad, options.allow_rotation, placements);
    if (fits) {
      lo = s;
      best_placements = placements;
    } else {
      hi = s;
    }
    if (lo > 0.0 && hi / lo <= 1.0 + options.scale_tolerance) break;
    if (lo == 0.0) {
      s *= 0.7;
      if (s < s_max * 1e-6) {
        throw seams::InvalidInput("pack_charts: " + std::to_string(charts.size()) +
                                  " charts do not fit into " + std::to_string(R) + "^2 texels " +
                                  "with padding " + std::to_string(pad) + " at any scale");
      }
    } else {
      s = std::sqrt(lo * hi);
    }
  }
  result.scale_iterations = iterations;
  result.texel_density = lo;

  for (size_t c = 0; c < charts.size(); ++c) {
    const Placement& pl = best_placements[c];
    for (size_t i = 0; i < charts[c].vertices.size(); ++i) {
      const Eigen::Vector2d t = lo * to_image(charts[c].q[i], pl.r) - pl.min_corner + pl.offset;
      result.UV.row(charts[c].vertices[i]) = t.transpose() / static_cast<double>(R);
    }
  }
  double uv_area = 0.0;
  for (int f = 0; f < nf; ++f) {
    uv_area += std::abs(seams::signed_area_2d(result.UV.row(cut_mesh.F(f, 0)).transpose(),
                                              result.UV.row(cut_mesh.F(f, 1)).transpose(),
                                              result.UV.row(cut_mesh.F(f, 2)).transpose()));
  }
  result.utilization = uv_area;
  report(1.0);
  return result;
}

}  // namespace texture
