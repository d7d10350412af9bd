#pragma once
// Texture baking into a packed atlas: every texel that RasterResult assigns to a face gets
// a value computed at its surface point; other texels stay 0 (fill them with dilate.h).
// All bakes take the cut mesh whose faces the raster's face ids index. Multithreaded over
// rows (TBB), deterministic.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "seams/mesh/mesh.h"
#include "texture/bake/rasterize.h"
#include "texture/io/image_io.h"
#include "texture/io/sampler.h"

namespace bake {

using io::Image;
using io::TextureTransform;
using io::WrapMode;

// ---- (a) the demonstration texture: a checker that shows distortion at a glance ----------

enum class CheckerSpace {
  kSurface,  // 3D checker of cubes (origin: bounding-box minimum), baked through the surface
             // point: the atlas image shows the flattening's distortion, the model looks right
  kTexture,  // square checker in texture space: on the model distortion shows as non-square
             // cells (undistorted charts give cell_size squares in 3D)
};

struct CheckerOptions {
  CheckerSpace space = CheckerSpace::kSurface;
  double cell_size = 0.05;     // relative to bounding_box_diagonal(mesh): cube edge (kSurface)
                               // or square edge in 3D units at texel_density (kTexture)
  double texel_density = 0.0;  // texels per 3D unit (PackResult::texel_density); kTexture only
  Eigen::Vector3f color_even{0.92f, 0.92f, 0.92f};  // sRGB-encoded RGB, cells of even parity
  Eigen::Vector3f color_odd{0.15f, 0.25f, 0.55f};   // and of odd parity
};

// RGB image (3 channels) of raster's size. Cell parity (kSurface) is
// (floor(dx/c) + floor(dy/c) + floor(dz/c)) mod 2 with d = p - bbox_min, c = cell_size * diag.
// Throws mesh::InvalidInput for cell_size <= 0, a zero-size mesh, or kTexture with
// texel_density <= 0.
io::Image bake_checker(const mesh::TriMesh& mesh, const RasterResult& raster,
                   const CheckerOptions& options = {});

// ---- (c) vertex colours -----------------------------------------------------------------

struct VertexColorOptions {
  bool srgb = true;  // encode RGB to sRGB (baseColor textures are sRGB); alpha stays linear
};

// RGBA image (4 channels): mesh.C (#V x 4 linear RGBA) interpolated at each texel.
// Throws mesh::InvalidInput when mesh.C is not #V x 4 (#V x 3 is taken with alpha 1).
io::Image bake_vertex_colors(const mesh::TriMesh& mesh, const RasterResult& raster,
                         const VertexColorOptions& options = {});

// ---- (d) distortion heat map -----------------------------------------------------------

struct HeatmapOptions {
  double max_stretch = 2.0;  // stretch shown in full red; 1 (isometric) is blue, log scale between
};

struct HeatmapResult {
  io::Image image;                 // RGB, sRGB-encoded
  Eigen::VectorXd face_stretch;  // #F: Sander L2 stretch of the texture->surface map of each face
                                 // after global area normalization (uveval's stretchL2 per face;
                                 // 1 = isometric; +inf for zero-area UV faces)
};

// UV: #V x 2, the atlas UVs the raster was made from.
// Throws mesh::InvalidInput for UV not #V x 2 or max_stretch <= 1.
HeatmapResult bake_stretch_heatmap(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                                   const RasterResult& raster, const HeatmapOptions& options = {});

// ---- (b) transfer of existing textures --------------------------------------------------

// Texel index i (any int) of a row or column of n > 0 texels under `mode`, in [0, n).
int wrap_index(int i, int n, io::WrapMode mode);

Eigen::Vector2d apply_texture_transform(const io::TextureTransform& transform, const Eigen::Vector2d& uv);

// Bilinear sample of image at uv (glTF convention; texel centres at (x+0.5)/W) with the
// wrap modes applied to the texel lookups. Returns image.channels values.
Eigen::VectorXf sample_bilinear(const io::Image& image, const Eigen::Vector2d& uv, io::WrapMode wrap_u,
                                io::WrapMode wrap_v);
// The same into out[0 .. image.channels): no allocation, for lookups per texel.
void sample_bilinear_into(const io::Image& image, const Eigen::Vector2d& uv, io::WrapMode wrap_u, io::WrapMode wrap_v,
                          float* out);
// One lookup's values, `channels` floats: on the stack up to 4 (every decoded image has at
// most 4), on the heap beyond.
class ChannelValues {
 public:
  explicit ChannelValues(int channels) : many_(channels > 4 ? channels : 0) {}
  float* data() { return many_.empty() ? few_.data() : many_.data(); }

 private:
  std::array<float, 4> few_{};
  std::vector<float> many_;
};

// Tangent frame of a triangle for glTF-convention UVs: columns T, B, N with N = normal
// (normalized), T = dP/du made orthogonal to N and normalized, B = w * (N x T), w = +1 when
// the UV triangle is unmirrored (B then points to decreasing v, "up" in the image, as glTF's
// +Y of normal maps), -1 when mirrored. Falls back to any frame around N for a zero-area UV.
Eigen::Matrix3d uv_tangent_frame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                 const Eigen::Vector3d& p2, const Eigen::Vector2d& uv0,
                                 const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2,
                                 const Eigen::Vector3d& normal);

// What uv_tangent_frame takes from the triangle alone, so that a bake computes it once per
// face and only the normal's part per texel: tangent_frame(triangle_tangents(p, uv), n) is
// uv_tangent_frame(p, uv, n), bit for bit.
struct TriangleTangents {
  Eigen::Vector3d e1, e2;  // p1 - p0, p2 - p0
  Eigen::Vector3d T, B;    // dP/du, dP/dv (zero for a zero-area UV triangle)
};
TriangleTangents triangle_tangents(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                   const Eigen::Vector3d& p2, const Eigen::Vector2d& uv0,
                                   const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2);
Eigen::Matrix3d tangent_frame(const TriangleTangents& t, const Eigen::Vector3d& normal);

// Re-expresses tangent-space normal n_old (frame_old columns T, B, N) in frame_new:
// normalize(frame_new^-1 * frame_old * n_old), the inverse of what a shader does with the new
// frame, so the object-space normal is unchanged. The frames are orthonormal, as
// uv_tangent_frame makes them (T and N unit and orthogonal, B = +-N x T), so frame_new^-1 is
// its transpose.
Eigen::Vector3d retarget_tangent_normal(const Eigen::Vector3d& n_old,
                                        const Eigen::Matrix3d& frame_old,
                                        const Eigen::Matrix3d& frame_new);

// Per-corner values (3F x k, row 3f+k) from per-vertex values (#V x k).
Eigen::MatrixXd corner_values(const Eigen::MatrixXi& F, const Eigen::MatrixXd& per_vertex);

// What the old texture's values are, for carrying them to the new UVs.
enum class TransferValues {
  kPlain,             // values as stored, resampled
  kTangentNormal,     // RGB = (n + 1) / 2, a tangent-space normal: re-expressed per texel from the
                      // old UVs' tangent frame (raw old UVs, as a viewer's tangents) to the new one
  kTangentDirection,  // RG = (d + 1) / 2, a direction in the tangent plane (KHR_materials_anisotropy):
                      // rotated from the old frame to the new one, its length kept; the other
                      // channels as stored
};

struct TransferOptions {
  WrapMode wrap_u = WrapMode::kRepeat;
  WrapMode wrap_v = WrapMode::kRepeat;
  TextureTransform transform;          // of the old texture reference, applied to old UVs
  TransferValues values = TransferValues::kPlain;
  // Footprint filter: where an atlas texel covers s > 1 old texels (s: the larger singular
  // value of the face's Jacobian d(old texel) / d(atlas texel), transform included), the texel
  // averages n x n lookups spread over its square, n = min(ceil(s), max_samples), each
  // trilinear at mip level log2(s / n) of the old image (texture/bake/mip_pyramid.h). So tiled or
  // squeezed detail is prefiltered instead of aliased. 0: one bilinear lookup per texel.
  int max_samples = 6;
  // Faces to bake (#F flags, empty: every face): the texels of the others stay 0, so the charts
  // of several materials are baked from their own textures without a masked copy of the raster.
  std::vector<uint8_t> faces;
};

// For each texel: the old UVs of its surface point (barycentric blend of old_UV rows 3f+k,
// glTF convention) sample old_image (bilinearly, or through the footprint filter where it is
// minified). new_UV (#V x 2) are the raster's UVs (the Jacobians and the new tangent frames);
// mesh.N (#V x 3) is interpolated for the frame normal when present, else the face normal is
// used. Output has old_image's channel count.
// Throws mesh::InvalidInput for old_UV not 3F x 2, new_UV not #V x 2, an empty old_image,
// max_samples < 0, faces neither empty nor #F flags, or tangent values with fewer than 3
// channels (normals) or 2 (directions).
Image bake_transfer(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV,
                    const Eigen::MatrixXd& old_UV, const Image& old_image,
                    const RasterResult& raster, const TransferOptions& options = {});

// What bake_transfer reads of an old image: the image and its mip levels (levels[0] is the
// image; the others only when options.max_samples > 0, with options' wrap modes), built once
// for all the bakes that read the image with those options. Throws mesh::InvalidInput for an
// empty or inconsistent image.
struct TransferSource {
  std::vector<Image> levels;
};
TransferSource transfer_source(Image old_image, const TransferOptions& options = {});

// bake_transfer into out (raster-sized, with the source's channels): only the texels of
// options.faces are written, so the bakes of several materials share one image. Throws as
// bake_transfer does, and for out of another size.
void bake_transfer_into(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV, const Eigen::MatrixXd& old_UV,
                        const TransferSource& source, const RasterResult& raster, const TransferOptions& options,
                        Image& out);

}  // namespace bake
