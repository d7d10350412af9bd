#include "pipeline/report/screen_raster.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <utility>

namespace report::detail {

namespace {

int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Sample indices whose centres (i*256 + 128) lie in [lo, hi], clamped to [0, limit).
void centre_range(int64_t lo, int64_t hi, int limit, int& i0, int& i1) {
  const int64_t a = -floor_div(-(lo - kSubpixel / 2), kSubpixel);
  const int64_t b = floor_div(hi - kSubpixel / 2, kSubpixel);
  i0 = static_cast<int>(std::max<int64_t>(a, 0));
  i1 = static_cast<int>(std::min<int64_t>(b, limit - 1));
}

// The tie rule for centres exactly on an edge: of an edge's two directions exactly one owns
// them, so two triangles sharing an edge cover each centre on it once (no cracks, no double
// blending). The same rule as bake::rasterize.
bool owns_edge(int64_t dx, int64_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

}  // namespace

int thread_count(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(hw, 1u, 16u));
}

void parallel_items(int items, int threads, const std::function<void(int)>& fn) {
  threads = std::min(threads, items);
  if (threads <= 1) {
    for (int i = 0; i < items; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  auto worker = [&]() {
    for (int i = next.fetch_add(1); i < items; i = next.fetch_add(1)) fn(i);
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

int floor_clamped(double v, int lo, int hi) {
  if (!(v >= lo)) return lo;  // also NaN
  if (v >= hi) return hi;
  return static_cast<int>(std::floor(v));
}

float srgb_encode(float c) {
  if (!(c < 1.0f)) return 1.0f;  // exact white (the formula gives 1 - 6e-8 in float)
  c = std::max(c, 0.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float srgb_decode(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

io::Image downsample(const std::vector<Eigen::Vector3f>& samples, int width, int height,
                          int ss, int threads) {
  io::Image image(width, height, 3);
  const int sw = width * ss;
  const float inv = 1.0f / static_cast<float>(ss * ss);
  parallel_items(height, threads, [&](int y) {
    for (int x = 0; x < width; ++x) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i)
          sum += samples[static_cast<size_t>(y * ss + j) * sw + (x * ss + i)];
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = srgb_encode(sum[c] * inv);
    }
  });
  return image;
}

void clip_polygon(std::vector<ClipVertex>& poly, const Eigen::Vector4d& plane,
                  std::vector<ClipVertex>& scratch) {
  scratch.clear();
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const ClipVertex& a = poly[i];
    const ClipVertex& b = poly[(i + 1) % n];
    const double da = plane.head<3>().dot(a.p) + plane[3];
    const double db = plane.head<3>().dot(b.p) + plane[3];
    if (da >= 0) scratch.push_back(a);
    if ((da >= 0) != (db >= 0)) {
      const double t = da / (da - db);
      scratch.push_back({a.p + t * (b.p - a.p), a.bary + t * (b.bary - a.bary)});
    }
  }
  poly.swap(scratch);
}

bool make_screen_triangle(int face, const std::array<Eigen::Vector2d, 3>& s,
                          const std::array<float, 3>& inv_depth,
                          const std::array<Eigen::Vector3d, 3>& bary, int W, int H,
                          ScreenTriangle& t) {
  t.face = face;
  int order[3] = {0, 1, 2};
  for (int k = 0; k < 3; ++k) {
    t.x[k] = std::llround(s[k].x() * kSubpixel);
    t.y[k] = std::llround(s[k].y() * kSubpixel);
  }
  t.area2 = (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.y[1] - t.y[0]) * (t.x[2] - t.x[0]);
  if (t.area2 == 0) return false;
  if (t.area2 < 0) {
    std::swap(t.x[1], t.x[2]);
    std::swap(t.y[1], t.y[2]);
    std::swap(order[1], order[2]);
    t.area2 = -t.area2;
  }
  for (int k = 0; k < 3; ++k) {
    t.inv_depth[k] = inv_depth[order[k]];
    t.bary.col(k) = bary[order[k]].cast<float>();
  }
  for (int e = 0; e < 3; ++e) {
    const int n = (e + 1) % 3;
    t.bias[e] = owns_edge(t.x[n] - t.x[e], t.y[n] - t.y[e]) ? 0 : 1;
  }
  centre_range(std::min({t.x[0], t.x[1], t.x[2]}), std::max({t.x[0], t.x[1], t.x[2]}), W, t.x0, t.x1);
  centre_range(std::min({t.y[0], t.y[1], t.y[2]}), std::max({t.y[0], t.y[1], t.y[2]}), H, t.y0, t.y1);
  return t.x0 <= t.x1 && t.y0 <= t.y1;
}

std::vector<std::vector<int>> bin_rows(const std::vector<ScreenTriangle>& tris, int H) {
  const int bands = (H + kBandRows - 1) / kBandRows;
  std::vector<std::vector<int>> bins(bands);
  for (int i = 0; i < static_cast<int>(tris.size()); ++i)
    for (int b = tris[i].y0 / kBandRows; b <= tris[i].y1 / kBandRows; ++b) bins[b].push_back(i);
  return bins;
}

}  // namespace report::detail
