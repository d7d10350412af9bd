#pragma once
// The core of pipeline/report/render.cpp's CPU rasterizer (internal: not part of the library API):
// a deterministic parallel loop, sRGB conversions, polygon clipping, fixed-point triangle
// setup with the top-left fill rule, and row-band binning.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "texture/io/image_io.h"

namespace report::detail {

constexpr int kMaxSamples = 32768; // image side in samples (size * supersample): keeps the
                                   // int64 edge functions exact with the guard band below
constexpr double kGuard = 1.0;     // guard band: geometry is clipped to the image grown by this
                                   // many image sides on each side (outside it nothing shows)

constexpr int kSubpixel = 256;  // fixed point: screen vertices snap to 1/256 sample
constexpr int kBandRows = 16;   // sample rows per parallel work item

// ---- parallel loop over work items (row bands), deterministic: items are independent ----
int thread_count(int requested);  // requested > 0, else the hardware's (at most 16)
void parallel_items(int items, int threads, const std::function<void(int)>& fn);

// floor(v) clamped to [lo, hi], safe for any double (no out-of-range int conversion).
int floor_clamped(double v, int lo, int hi);

// ---- colour -------------------------------------------------------------------------------
float srgb_encode(float c);
float srgb_decode(float c);
// Linear RGB samples (W*ss x H*ss) -> sRGB-encoded W x H image by a box filter.
io::Image downsample(const std::vector<Eigen::Vector3f>& samples, int width, int height,
                          int ss, int threads);

// ---- triangle setup: clipping, snapping, the top-left rule --------------------------------

// A vertex during clipping: position in the clipping space (camera space for the model,
// (x, y, 1) sample coordinates for the UV layout) and barycentrics in the original triangle.
struct ClipVertex {
  Eigen::Vector3d p;
  Eigen::Vector3d bary;
};

// Keeps the part of polygon where plane . (p, 1) >= 0 (Sutherland-Hodgman).
void clip_polygon(std::vector<ClipVertex>& poly, const Eigen::Vector4d& plane,
                  std::vector<ClipVertex>& scratch);

// A triangle ready to rasterize: snapped vertices with positive doubled area, the
// perspective weights (1/depth) and original barycentrics of each vertex.
struct ScreenTriangle {
  int face = -1;
  int64_t x[3], y[3];
  int64_t area2 = 0;
  int64_t bias[3];         // 1 when edge e (vertex e -> e+1) does not own centres on it
  float inv_depth[3];      // 1 / camera depth (1 for the 2D layout)
  Eigen::Matrix3f bary;    // column i: original barycentrics of vertex i
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;  // sample range of candidate centres (inclusive)
};

// Builds the screen triangle from sample-space positions; false when it covers nothing.
bool make_screen_triangle(int face, const std::array<Eigen::Vector2d, 3>& s,
                          const std::array<float, 3>& inv_depth,
                          const std::array<Eigen::Vector3d, 3>& bary, int W, int H,
                          ScreenTriangle& t);

// Calls fn(x, y, l) for every sample centre of rows [row0, row1] the triangle covers, with l
// the screen-space barycentric weights of its three vertices.
template <class Fn>
void raster_rows(const ScreenTriangle& t, int row0, int row1, Fn&& fn) {
  const int ya = std::max(row0, t.y0), yb = std::min(row1, t.y1);
  const double inv_area = 1.0 / static_cast<double>(t.area2);
  int64_t dx[3], dy[3];
  for (int e = 0; e < 3; ++e) {
    const int n = (e + 1) % 3;
    dx[e] = t.x[n] - t.x[e];
    dy[e] = t.y[n] - t.y[e];
  }
  for (int y = ya; y <= yb; ++y) {
    const int64_t py = static_cast<int64_t>(y) * kSubpixel + kSubpixel / 2;
    const int64_t px0 = static_cast<int64_t>(t.x0) * kSubpixel + kSubpixel / 2;
    int64_t E[3];
    for (int e = 0; e < 3; ++e) E[e] = dx[e] * (py - t.y[e]) - dy[e] * (px0 - t.x[e]);
    for (int x = t.x0; x <= t.x1; ++x) {
      if (E[0] - t.bias[0] >= 0 && E[1] - t.bias[1] >= 0 && E[2] - t.bias[2] >= 0) {
        // Edge e is opposite vertex e + 2.
        const Eigen::Vector3d l(E[1] * inv_area, E[2] * inv_area, E[0] * inv_area);
        fn(x, y, l);
      }
      for (int e = 0; e < 3; ++e) E[e] -= dy[e] * kSubpixel;
    }
  }
}

// Triangles of each band of kBandRows sample rows, in increasing triangle order.
std::vector<std::vector<int>> bin_rows(const std::vector<ScreenTriangle>& tris, int H);

}  // namespace report::detail
