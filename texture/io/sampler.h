#pragma once
// How a glTF texture reference maps UVs to its image: the sampler's wrap modes and
// KHR_texture_transform (read by material_textures, applied by texture/bake/bake.h).
#include <Eigen/Core>

namespace io {

enum class WrapMode { kRepeat, kClampToEdge, kMirroredRepeat };  // glTF sampler wrapS/wrapT

// KHR_texture_transform: uv' = translation * rotation * scale * uv, rotation matrix
// [cos r, sin r; -sin r, cos r] (radians, as the extension specifies).
struct TextureTransform {
  Eigen::Vector2d offset{0.0, 0.0};
  double rotation = 0.0;
  Eigen::Vector2d scale{1.0, 1.0};
};

}  // namespace io
