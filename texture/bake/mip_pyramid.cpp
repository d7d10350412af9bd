#include "texture/bake/mip_pyramid.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace bake {

namespace {

// The two texels of level `up` (n wide) behind texel i of the next level, through the wrap mode.
std::vector<std::array<int, 2>> parent_pairs(int down, int n, WrapMode wrap) {
  std::vector<std::array<int, 2>> pairs(down);
  for (int i = 0; i < down; ++i) pairs[i] = {wrap_index(2 * i, n, wrap), wrap_index(2 * i + 1, n, wrap)};
  return pairs;
}

}  // namespace

void add_mip_levels(std::vector<Image>& levels, WrapMode wrap_u, WrapMode wrap_v) {
  while (levels.back().width > 1 || levels.back().height > 1) {
    const Image& up = levels.back();
    Image down((up.width + 1) / 2, (up.height + 1) / 2, up.channels);
    const std::vector<std::array<int, 2>> xs = parent_pairs(down.width, up.width, wrap_u);
    const std::vector<std::array<int, 2>> ys = parent_pairs(down.height, up.height, wrap_v);
    tbb::parallel_for(0, down.height, [&](int y) {
      for (int x = 0; x < down.width; ++x)
        for (int c = 0; c < up.channels; ++c)
          down.at(x, y, c) = 0.25f * (up.at(xs[x][0], ys[y][0], c) + up.at(xs[x][1], ys[y][0], c) +
                                      up.at(xs[x][0], ys[y][1], c) + up.at(xs[x][1], ys[y][1], c));
    });
    levels.push_back(std::move(down));
  }
}

std::vector<Image> mip_pyramid(const Image& image, WrapMode wrap_u, WrapMode wrap_v) {
  std::vector<Image> levels{image};
  add_mip_levels(levels, wrap_u, wrap_v);
  return levels;
}

void sample_trilinear_into(const std::vector<Image>& levels, const Eigen::Vector2d& uv, double lod, WrapMode wrap_u,
                           WrapMode wrap_v, float* out) {
  assert(!levels.empty() && "sample_trilinear: no levels");
  const int last = static_cast<int>(levels.size()) - 1;
  lod = std::isfinite(lod) ? std::clamp(lod, 0.0, static_cast<double>(last)) : 0.0;
  const int l0 = std::min(static_cast<int>(std::floor(lod)), last);
  const double a = lod - l0;
  sample_bilinear_into(levels[l0], uv, wrap_u, wrap_v, out);
  if (!(a > 0.0 && l0 < last)) return;
  const int C = levels[0].channels;
  ChannelValues finer_values(C);
  float* finer = finer_values.data();
  sample_bilinear_into(levels[l0 + 1], uv, wrap_u, wrap_v, finer);
  const float keep = static_cast<float>(1.0 - a), take = static_cast<float>(a);
  for (int c = 0; c < C; ++c) out[c] = keep * out[c] + take * finer[c];
}

Eigen::VectorXf sample_trilinear(const std::vector<Image>& levels, const Eigen::Vector2d& uv, double lod,
                                 WrapMode wrap_u, WrapMode wrap_v) {
  assert(!levels.empty() && "sample_trilinear: no levels");
  Eigen::VectorXf v(levels[0].channels);
  sample_trilinear_into(levels, uv, lod, wrap_u, wrap_v, v.data());
  return v;
}

}  // namespace bake
