#include "texture/bake/rasterize.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/huge_pages.h"

namespace bake {
namespace {

constexpr int kSubpixel = 256;      // fixed point: vertices snap to 1/256 texel
constexpr int kBandRows = 16;       // rows per parallel work item
constexpr double kMaxUv = 64.0;     // |uv| bound keeping the int64 edge functions exact

struct FixedTriangle : RasterTriangle {
  int face = -1;
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;  // candidate texel range (inclusive)
};

// Fixed-point centre of texel index i.
int64_t centre(int i) { return static_cast<int64_t>(i) * kSubpixel + kSubpixel / 2; }

// The edge functions of t at fixed-point point (px, py): E[e] of edge e (vertex e -> e+1) is
// twice the signed area of the edge and the point, the weight of the vertex opposite it.
void edge_functions(const RasterTriangle& t, int64_t px, int64_t py, int64_t E[3]) {
  for (int e = 0; e < 3; ++e) {
    const int n = (e + 1) % 3;
    E[e] = (t.x[n] - t.x[e]) * (py - t.y[e]) - (t.y[n] - t.y[e]) * (px - t.x[e]);
  }
}

// Floor division for a possibly negative numerator (positive divisor).
int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Texel index range whose centres (i*256 + 128) lie in [lo, hi].
void centre_range(int64_t lo, int64_t hi, int limit, int& i0, int& i1) {
  const int64_t a = -floor_div(-(lo - kSubpixel / 2), kSubpixel);  // ceil((lo-128)/256)
  const int64_t b = floor_div(hi - kSubpixel / 2, kSubpixel);
  i0 = static_cast<int>(std::max<int64_t>(a, 0));
  i1 = static_cast<int>(std::min<int64_t>(b, limit - 1));
}

// Top-left rule: an edge owns the centres exactly on it when it runs "up" in these
// coordinates or horizontally to the right. Of an edge's two directions exactly one owns,
// so the two triangles sharing an edge never both (or neither) cover a centre on it.
bool owns_edge(int64_t dx, int64_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

// The texels of row y (centre py) whose centres the triangle covers: [x0, x1] narrowed edge by
// edge, exactly (the edge functions are linear in x). Scanning only this span, not the
// bounding box, keeps long thin triangles (a fan's) from costing their box's area.
void row_span(const FixedTriangle& t, const int64_t bias[3], int64_t py, int& x0, int& x1) {
  for (int e = 0; e < 3 && x0 <= x1; ++e) {
    const int n = (e + 1) % 3;
    const int64_t dx = t.x[n] - t.x[e], dy = t.y[n] - t.y[e];
    const int64_t c = dx * (py - t.y[e]) + dy * t.x[e] - bias[e];  // E - bias = c - dy * px
    if (dy == 0) {
      if (c < 0) x1 = x0 - 1;
    } else if (dy < 0) {  // px >= ceil(c / dy)
      const int64_t px = -floor_div(c, -dy);
      x0 = static_cast<int>(std::max<int64_t>(x0, -floor_div(-(px - kSubpixel / 2), kSubpixel)));
    } else {  // px <= floor(c / dy)
      const int64_t px = floor_div(c, dy);
      x1 = static_cast<int>(std::min<int64_t>(x1, floor_div(px - kSubpixel / 2, kSubpixel)));
    }
  }
}

// The triangles of F snapped to fixed point, positively wound, with their candidate texel
// ranges; zero-area triangles and those outside the image are left out. Throws for bad input.
std::vector<FixedTriangle> fixed_triangles(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, int W, int H) {
  const int nf = static_cast<int>(F.rows());
  std::vector<FixedTriangle> tris;
  tris.reserve(nf);
  for (int f = 0; f < nf; ++f) {
    FixedTriangle t;
    t.face = f;
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      if (v < 0 || v >= UV.rows()) {
        throw mesh::InvalidInput("rasterize: face " + std::to_string(f) + " vertex index " +
                                  std::to_string(v) + " out of range 0.." +
                                  std::to_string(UV.rows() - 1));
      }
      const double u = UV(v, 0), w = UV(v, 1);
      if (!std::isfinite(u) || !std::isfinite(w) || std::abs(u) > kMaxUv || std::abs(w) > kMaxUv) {
        throw mesh::InvalidInput("rasterize: face " + std::to_string(f) + " vertex " +
                                  std::to_string(v) + " has UV (" + std::to_string(u) + ", " +
                                  std::to_string(w) + "), not finite within [-64, 64]");
      }
      t.x[k] = std::llround(u * W * kSubpixel);
      t.y[k] = std::llround(w * H * kSubpixel);
      t.corner[k] = k;
    }
    t.area2 = (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.y[1] - t.y[0]) * (t.x[2] - t.x[0]);
    if (t.area2 == 0) continue;
    if (t.area2 < 0) {
      std::swap(t.x[1], t.x[2]);
      std::swap(t.y[1], t.y[2]);
      std::swap(t.corner[1], t.corner[2]);
      t.area2 = -t.area2;
    }
    centre_range(std::min({t.x[0], t.x[1], t.x[2]}), std::max({t.x[0], t.x[1], t.x[2]}), W, t.x0, t.x1);
    centre_range(std::min({t.y[0], t.y[1], t.y[2]}), std::max({t.y[0], t.y[1], t.y[2]}), H, t.y0, t.y1);
    if (t.x0 > t.x1 || t.y0 > t.y1) continue;
    tris.push_back(t);
  }
  return tris;
}

// What one band of rows draws into: the result's arrays and the band's own overlap flags
// (kBandRows x width, so no atlas-sized buffer is needed for them).
struct Band {
  int row0 = 0, row1 = -1;  // rows, inclusive
  RasterResult& result;
  std::vector<uint8_t> overlapped;
  long long overlaps = 0;
};

// The centres of rows band.row0..row1 that t covers take its face and barycentrics, unless a
// lower face has them already (then the texel counts as overlapping, once).
void draw_triangle(const FixedTriangle& t, Band& band) {
  RasterResult& result = band.result;
  const int W = result.width;
  int64_t bias[3];
  for (int e = 0; e < 3; ++e) {  // edge e runs vertex e -> e+1, opposite vertex e+2
    const int n = (e + 1) % 3;
    bias[e] = owns_edge(t.x[n] - t.x[e], t.y[n] - t.y[e]) ? 0 : 1;
  }
  for (int y = std::max(band.row0, t.y0); y <= std::min(band.row1, t.y1); ++y) {
    const int64_t py = centre(y);
    int x0 = t.x0, x1 = t.x1;
    row_span(t, bias, py, x0, x1);
    for (int x = x0; x <= x1; ++x) {
      int64_t E[3];
      edge_functions(t, centre(x), py, E);
      if (E[0] < bias[0] || E[1] < bias[1] || E[2] < bias[2]) continue;
      const size_t idx = static_cast<size_t>(y) * W + x;
      if (result.face[idx] >= 0) {
        uint8_t& flag = band.overlapped[static_cast<size_t>(y - band.row0) * W + x];
        band.overlaps += !flag;
        flag = 1;
        continue;
      }
      result.face[idx] = t.face;
    }
  }
}

}  // namespace

RasterResult rasterize(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                       const RasterOptions& options) {
  const int W = options.width, H = options.height;
  if (W < 1 || H < 1 || W > 32768 || H > 32768) {
    throw mesh::InvalidInput("rasterize: size " + std::to_string(W) + "x" + std::to_string(H) +
                              " outside 1..32768");
  }
  if (UV.cols() != 2 || (F.rows() > 0 && F.cols() != 3)) {
    throw mesh::InvalidInput("rasterize: UV has " + std::to_string(UV.cols()) +
                              " columns (expected 2), F " + std::to_string(F.cols()) +
                              " (expected 3)");
  }
  const std::vector<FixedTriangle> tris = fixed_triangles(F, UV, W, H);
  const int bands = (H + kBandRows - 1) / kBandRows;
  std::vector<std::vector<int>> band_tris(bands);
  for (int i = 0; i < static_cast<int>(tris.size()); ++i) {
    for (int b = tris[i].y0 / kBandRows; b <= tris[i].y1 / kBandRows; ++b) band_tris[b].push_back(i);
  }

  RasterResult result;
  result.width = W;
  result.height = H;
  const Eigen::Index texels = static_cast<Eigen::Index>(W) * H;
  result.face.resize(texels);  // uninitialized: each band clears its own rows, in parallel
  mesh::advise_huge_pages(result.face.data(), sizeof(int) * texels);
  result.triangles.resize(F.rows());
  for (const FixedTriangle& t : tris) result.triangles[t.face] = t;
  std::vector<long long> band_overlaps(bands, 0), band_covered(bands, 0);
  tbb::parallel_for(0, bands, [&](int b) {
    Band band{b * kBandRows, std::min(H, (b + 1) * kBandRows) - 1, result, {}, 0};
    const Eigen::Index first = static_cast<Eigen::Index>(band.row0) * W;
    const Eigen::Index count = static_cast<Eigen::Index>(band.row1 - band.row0 + 1) * W;
    result.face.segment(first, count).setConstant(-1);
    band.overlapped.assign(count, 0);
    for (int i : band_tris[b]) draw_triangle(tris[i], band);  // increasing face order: the lowest face keeps a texel
    band_overlaps[b] = band.overlaps;
    band_covered[b] = (result.face.segment(first, count).array() >= 0).count();
  });
  for (int b = 0; b < bands; ++b) {
    result.overlapping_texels += band_overlaps[b];
    result.covered_texels += band_covered[b];
  }
  return result;
}

Eigen::Vector3f RasterResult::bary(size_t idx) const {
  const RasterTriangle& t = triangles[face[idx]];
  int64_t E[3];
  edge_functions(t, centre(static_cast<int>(idx % width)), centre(static_cast<int>(idx / width)), E);
  // The weight of vertex j is the edge function of the edge opposite it.
  const double inv_area = 1.0 / static_cast<double>(t.area2);
  Eigen::Vector3f b;
  b[t.corner[0]] = static_cast<float>(E[1] * inv_area);
  b[t.corner[1]] = static_cast<float>(E[2] * inv_area);
  b[t.corner[2]] = static_cast<float>(E[0] * inv_area);
  return b;
}

}  // namespace bake
