#pragma once
// Texel-centre rasterization of UV triangles into an atlas: which face covers each texel
// and where (barycentrics), the texel -> surface map every bake uses.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace bake {

struct RasterOptions {
  int width = 2048;   // texels
  int height = 2048;  // texels
};

// A face as the rasterizer covers it: vertices in fixed point (1/256 texel), reordered so
// that twice the signed area, area2, is positive (0: the face covers nothing).
struct RasterTriangle {
  int64_t x[3] = {0, 0, 0}, y[3] = {0, 0, 0};
  int corner[3] = {0, 1, 2};  // the face's corner k of each reordered vertex
  int64_t area2 = 0;
};

struct RasterResult {
  int width = 0;
  int height = 0;
  Eigen::VectorXi face;  // width*height, texel (x, y) at y*width + x: covering face, -1 if none
  // Per face of F. The barycentrics are computed from them when a bake asks, not stored per
  // texel: three floats a texel would triple the raster's memory (192 MB at 4096^2).
  std::vector<RasterTriangle> triangles;
  long long covered_texels = 0;      // texels with face >= 0
  long long overlapping_texels = 0;  // texels whose centre two or more triangles cover (overlap
                                     // in UV); the lowest face id is stored there

  // Barycentric weights of corners F(face,0..2) at the centre of texel idx (its face must be
  // >= 0), from the same exact edge functions that decided its coverage.
  Eigen::Vector3f bary(size_t idx) const;
};

// Rasterizes every triangle of F with UV (#V x 2, glTF convention: u right, v down, texel
// (x, y) spans [x/W, (x+1)/W] x [y/H, (y+1)/H], its centre at ((x+0.5)/W, (y+0.5)/H)).
// A texel belongs to a triangle when its centre is inside; centres exactly on an edge or
// vertex follow the top-left fill rule, evaluated exactly on vertices snapped to 1/256 texel,
// so triangles sharing an edge cover each centre along it exactly once, with no gaps.
// Either winding is accepted; zero-area triangles cover nothing. Triangles outside the
// image are clipped. Multithreaded over row bands (TBB); the result does not depend on the
// thread count.
// Throws mesh::InvalidInput for width/height outside 1..32768, UV with != 2 columns, F
// indices out of range or non-finite UVs of a face.
RasterResult rasterize(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                       const RasterOptions& options = {});

}  // namespace bake
