#include "texture/bake/mip_pyramid.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace bake {

std::vector<Image> mip_pyramid(const Image& image, WrapMode wrap_u, WrapMode wrap_v) {
  std::vector<Image> levels{image};
  while (levels.back().width > 1 || levels.back().height > 1) {
    const Image& up = levels.back();
    Image down((up.width + 1) / 2, (up.height + 1) / 2, up.channels);
    for (int y = 0; y < down.height; ++y) {
      const int ys[2] = {wrap_index(2 * y, up.height, wrap_v), wrap_index(2 * y + 1, up.height, wrap_v)};
      for (int x = 0; x < down.width; ++x) {
        const int xs[2] = {wrap_index(2 * x, up.width, wrap_u), wrap_index(2 * x + 1, up.width, wrap_u)};
        for (int c = 0; c < up.channels; ++c)
          down.at(x, y, c) = 0.25f * (up.at(xs[0], ys[0], c) + up.at(xs[1], ys[0], c) + up.at(xs[0], ys[1], c) +
                                      up.at(xs[1], ys[1], c));
      }
    }
    levels.push_back(std::move(down));
  }
  return levels;
}

Eigen::VectorXf sample_trilinear(const std::vector<Image>& levels, const Eigen::Vector2d& uv, double lod,
                                 WrapMode wrap_u, WrapMode wrap_v) {
  assert(!levels.empty() && "sample_trilinear: no levels");
  const int last = static_cast<int>(levels.size()) - 1;
  lod = std::isfinite(lod) ? std::clamp(lod, 0.0, static_cast<double>(last)) : 0.0;
  const int l0 = std::min(static_cast<int>(std::floor(lod)), last);
  const double a = lod - l0;
  Eigen::VectorXf v = sample_bilinear(levels[l0], uv, wrap_u, wrap_v);
  if (a > 0.0 && l0 < last)
    v = static_cast<float>(1.0 - a) * v + static_cast<float>(a) * sample_bilinear(levels[l0 + 1], uv, wrap_u, wrap_v);
  return v;
}

}  // namespace bake
