// The report's UV layout picture: the charts' triangles filled, their edges drawn, supersampled.
#include "pipeline/report/render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "pipeline/report/screen_raster.h"

namespace report {
namespace {

using namespace detail;  // the rasterizer core (pipeline/report/screen_raster.h)

// ---- the UV layout ------------------------------------------------------------------------

void check_uv_options(const UvLayoutOptions& o) {
  if (o.size < 1 || o.size > 16384 || o.supersample < 1 || o.supersample > 8 ||
      static_cast<long long>(o.size) * o.supersample > kMaxSamples) {
    throw mesh::InvalidInput("render_uv_layout: size " + std::to_string(o.size) + " (1..16384) or supersample " +
                              std::to_string(o.supersample) + " (1..8, size * supersample <= " +
                              std::to_string(kMaxSamples) + ") out of range");
  }
  if (o.checker_cells < 1) throw mesh::InvalidInput("render_uv_layout: checker_cells < 1");
  if (!(o.edge_width_px >= 0.0f) || !(o.boundary_width_px >= 0.0f) || !(o.edge_opacity >= 0.0f) ||
      !(o.edge_opacity <= 1.0f)) {
    throw mesh::InvalidInput("render_uv_layout: edge widths must be >= 0 and edge_opacity in [0,1]");
  }
}

// Marks samples within half_width of the 2D segment a-b (sample coordinates) with mark.
void mark_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double half_width, int S,
                  uint8_t mark, std::vector<uint8_t>& mask) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  if (std::max(a.x(), b.x()) + half_width < 0 || std::max(a.y(), b.y()) + half_width < 0 ||
      std::min(a.x(), b.x()) - half_width > S || std::min(a.y(), b.y()) - half_width > S) {
    return;
  }
  const int x0 = floor_clamped(std::min(a.x(), b.x()) - half_width, 0, S - 1);
  const int x1 = floor_clamped(std::max(a.x(), b.x()) + half_width, 0, S - 1);
  const int y0 = floor_clamped(std::min(a.y(), b.y()) - half_width, 0, S - 1);
  const int y1 = floor_clamped(std::max(a.y(), b.y()) + half_width, 0, S - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d p(x + 0.5, y + 0.5);
      const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
      if ((p - a - t * d).squaredNorm() <= half_width * half_width) {
        uint8_t& m = mask[static_cast<size_t>(y) * S + x];
        m = std::max(m, mark);
      }
    }
}


// Throws mesh::InvalidInput for UV not #V x 2, F not #F x 3, ids out of range, non-finite UVs.
void check_uv_layout(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV) {
  if (UV.cols() != 2 || (F.rows() > 0 && F.cols() != 3)) {
    throw mesh::InvalidInput("render_uv_layout: UV has " + std::to_string(UV.cols()) +
                              " columns (expected 2), F " + std::to_string(F.cols()) + " (expected 3)");
  }
  const int nf = static_cast<int>(F.rows());
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      if (v < 0 || v >= UV.rows()) {
        throw mesh::InvalidInput("render_uv_layout: face " + std::to_string(f) + " vertex index " +
                                  std::to_string(v) + " out of range 0.." + std::to_string(UV.rows() - 1));
      }
      if (!UV.row(v).allFinite()) {
        throw mesh::InvalidInput("render_uv_layout: UV of vertex " + std::to_string(v) + " (face " +
                                  std::to_string(f) + ") is not finite");
      }
    }
}

// The faces in sample coordinates (S a side), clipped to the guard band like the 3D path.
std::vector<ScreenTriangle> uv_triangles(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, int S) {
  const int nf = static_cast<int>(F.rows());
  const std::array<Eigen::Vector4d, 4> planes = {
      Eigen::Vector4d(1, 0, kGuard * S, 0), Eigen::Vector4d(-1, 0, (1 + kGuard) * S, 0),
      Eigen::Vector4d(0, 1, kGuard * S, 0), Eigen::Vector4d(0, -1, (1 + kGuard) * S, 0)};
  auto sample_point = [&](int v) { return Eigen::Vector3d(UV(v, 0) * S, UV(v, 1) * S, 1.0); };
  std::vector<ScreenTriangle> tris;
  tris.reserve(nf);
  std::vector<ClipVertex> poly, scratch;
  const std::array<float, 3> flat = {1.0f, 1.0f, 1.0f};
  const std::array<Eigen::Vector3d, 3> unit = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                               Eigen::Vector3d(0, 0, 1)};
  for (int f = 0; f < nf; ++f) {
    poly = {{sample_point(F(f, 0)), unit[0]}, {sample_point(F(f, 1)), unit[1]},
            {sample_point(F(f, 2)), unit[2]}};
    bool inside = true;
    for (const ClipVertex& cv : poly)
      for (const Eigen::Vector4d& pl : planes) inside = inside && pl.head<3>().dot(cv.p) + pl[3] >= 0;
    if (!inside)
      for (const Eigen::Vector4d& pl : planes)
        if (poly.size() >= 3) clip_polygon(poly, pl, scratch);
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
      ScreenTriangle t;
      const std::array<Eigen::Vector2d, 3> s = {poly[0].p.head<2>(), poly[k].p.head<2>(),
                                                poly[k + 1].p.head<2>()};
      if (make_screen_triangle(f, s, flat, unit, S, S, t)) tris.push_back(t);
    }
  }
  return tris;
}

// Coverage count per sample, saturating at 2 (overlap).
std::vector<uint8_t> coverage(const std::vector<ScreenTriangle>& tris, int S, int threads) {
  std::vector<uint8_t> cover(static_cast<size_t>(S) * S, 0);
  const std::vector<std::vector<int>> bins = bin_rows(tris, S);
  parallel_items(static_cast<int>(bins.size()), threads, [&](int band) {
    const int row0 = band * kBandRows, row1 = std::min(S, row0 + kBandRows) - 1;
    for (int i : bins[band]) {
      raster_rows(tris[i], row0, row1, [&](int x, int y, const Eigen::Vector3d&) {
        uint8_t& c = cover[static_cast<size_t>(y) * S + x];
        c = static_cast<uint8_t>(std::min(2, c + 1));
      });
    }
  });
  return cover;
}

// Per sample: 1 on an interior edge (two or more faces), 2 on a chart boundary edge.
std::vector<uint8_t> edge_mask_of(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, const UvLayoutOptions& options, int S) {
  const int nf = static_cast<int>(F.rows()), ss = options.supersample;
  std::vector<uint8_t> edge_mask(static_cast<size_t>(S) * S, 0);
  if (options.edge_width_px > 0.0f || options.boundary_width_px > 0.0f) {
    std::vector<std::pair<int, int>> edges;
    edges.reserve(3 * static_cast<size_t>(nf));
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    std::sort(edges.begin(), edges.end());
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && edges[j] == edges[i]) ++j;
      const bool boundary = j - i == 1;
      const double width = boundary ? options.boundary_width_px : options.edge_width_px;
      if (width > 0.0 && edges[i].first != edges[i].second) {
        const Eigen::Vector2d a = UV.row(edges[i].first).transpose() * S;
        const Eigen::Vector2d b = UV.row(edges[i].second).transpose() * S;
        mark_segment(a, b, 0.5 * width * ss, S, boundary ? 2 : 1, edge_mask);
      }
      i = j;
    }
  }
  return edge_mask;
}

}  // namespace

io::Image render_uv_layout(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                                const UvLayoutOptions& options) {
  check_uv_options(options);
  check_uv_layout(F, UV);
  const int ss = options.supersample, S = options.size * ss;
  const int threads = thread_count(0);
  const std::vector<ScreenTriangle> tris = uv_triangles(F, UV, S);
  const std::vector<uint8_t> cover = coverage(tris, S, threads);
  const std::vector<uint8_t> edge_mask = edge_mask_of(F, UV, options, S);
  std::vector<Eigen::Vector3f> samples(static_cast<size_t>(S) * S, options.background);
  parallel_items(S, threads, [&](int y) {
    for (int x = 0; x < S; ++x) {
      const size_t idx = static_cast<size_t>(y) * S + x;
      Eigen::Vector3f c = options.background;
      if (cover[idx] == 1) {
        const int cu = static_cast<int>(std::floor((x + 0.5) / S * options.checker_cells));
        const int cv = static_cast<int>(std::floor((y + 0.5) / S * options.checker_cells));
        c = (cu + cv) % 2 == 0 ? options.checker_even : options.checker_odd;
      } else if (cover[idx] >= 2) {
        c = options.overlap_tint;
      }
      if (edge_mask[idx] == 1) c = (1.0f - options.edge_opacity) * c + options.edge_opacity * options.edge_color;
      if (edge_mask[idx] == 2) c = options.edge_color;
      samples[idx] = c;
    }
  });
  return downsample(samples, options.size, options.size, ss, threads);
}

io::Image render_uv_layout(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, int size) {
  UvLayoutOptions options;
  options.size = size;
  return render_uv_layout(F, UV, options);
}

}  // namespace report
