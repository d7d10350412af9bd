#pragma once
// Mip levels of an image, as a viewer's sampler builds them, and trilinear lookups in them:
// the footprint filter of texture transfer, and tests that look at an atlas from far away.
#include <Eigen/Core>
#include <vector>

#include "texture/bake/bake.h"

namespace bake {

using io::Image;

// levels[0] = image, each next level half the size (rounded up) down to 1 x 1: texel (x, y)
// is the mean of texels 2x..2x+1 x 2y..2y+1 of the level above, looked up through the wrap
// modes (an odd size repeats, clamps or mirrors its last column or row).
std::vector<Image> mip_pyramid(const Image& image, WrapMode wrap_u, WrapMode wrap_v);
// The same in place: levels holds the image (and maybe finer levels); the coarser ones are appended.
void add_mip_levels(std::vector<Image>& levels, WrapMode wrap_u, WrapMode wrap_v);

// Trilinear lookup: sample_bilinear in levels floor(lod) and floor(lod) + 1, blended by the
// fraction; lod is clamped to [0, levels.size() - 1]. levels must not be empty.
Eigen::VectorXf sample_trilinear(const std::vector<Image>& levels, const Eigen::Vector2d& uv, double lod,
                                 WrapMode wrap_u, WrapMode wrap_v);
// The same into out[0 .. levels[0].channels): no allocation, for lookups per texel.
void sample_trilinear_into(const std::vector<Image>& levels, const Eigen::Vector2d& uv, double lod, WrapMode wrap_u,
                           WrapMode wrap_v, float* out);

}  // namespace bake
