#pragma once
// Bake option (b) of the pipeline: every texture the input's materials use (the core slots and
// those of extensions such as KHR_materials_sheen or clearcoat) transferred from the old UVs
// to the atlas.
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"
#include "texture/bake/bake.h"
#include "texture/bake/rasterize.h"
#include "texture/io/image_io.h"
#include "texture/io/load_model.h"
#include "texture/io/material_textures.h"
#include "texture/io/write_gltf.h"

namespace pipeline {

struct TransferredTexture {
  std::string slot = io::kBaseColorSlot;  // texture/io/material_textures.h
  io::TextureKind kind = io::TextureKind::kColor;
  io::Image image;        // the atlas image: values as the old images store them (sRGB colour
                               // for colour slots, linear data otherwise), every texel filled
  std::vector<int> materials;  // materials (Model::materials) whose slot now points at it
  int mag_filter = -1;         // the first material's sampler filters (glTF enums; -1: unset)
  int min_filter = -1;
  bool from_jpeg = false;      // every old image it was baked from was a JPEG
  // Every old image it was baked from was a palette PNG, and its values are resampled as
  // stored (not normals or directions): their colours, at most 256 (else empty).
  std::vector<io::Rgba8> palette;
  // With a palette: the texels the bake wrote (1), the rest being the fill around the charts;
  // the palette's error is judged on them (io::WriteImageOptions::palette_texels).
  std::vector<uint8_t> chart_texels;
  int page = 0;  // the atlas page (RunResult::pages) it is the image of
};

// A texture info left as it was: it reads the input's UVs, which the output keeps as an extra
// TEXCOORD set (write_result shifts its texCoord to that set).
struct KeptTexture {
  int material = -1;
  std::string slot;
};

struct TransferTexturesOptions {
  int dilate_rings = 8;  // texels of gutter grown around the charts (bake::dilate); the rest
                         // of the atlas is filled by push-pull
  int max_samples = bake::TransferOptions{}.max_samples;  // the footprint filter (texture/bake/bake.h)
  // Warn when the atlas keeps less than 1 / this of a slot's old texel density (linear).
  double density_warning_ratio = 1.25;
};

struct TransferTexturesResult {
  std::vector<TransferredTexture> textures;  // one per slot some face's material uses: core slots in
                                             // TextureSlot order, then the others by slot
  std::vector<KeptTexture> kept;             // texture infos that could not be moved
  std::vector<std::string> warnings;         // kept or skipped slots, texel density lost
};

// One atlas image per slot, shared by all materials that use the slot: the charts of different
// materials never overlap in the one atlas, so each texel is baked from the old texture of
// its own face's material (bake::bake_transfer with that texture info's TEXCOORD set, wrap
// modes, KHR_texture_transform and the footprint filter; normal maps and anisotropy directions
// re-expressed in the new tangent frames). Images of one slot with different channel counts
// are widened to the largest (grey -> RGB, alpha 1). A texture whose image cannot be decoded
// (no PNG/JPEG source, e.g. WebP only) is kept (KeptTexture) with a warning. layout /
// layout_mesh / raster: the pipeline's (raster of layout.F, layout.uv); old UVs per corner
// come from model.mesh.UV through layout.source_vertex, and the frame normals from
// model.mesh.N. A model without material textures gives an empty result.
TransferTexturesResult transferred_textures(const io::Model& model, const io::UvLayout& layout,
                                            const mesh::TriMesh& layout_mesh, const bake::RasterResult& raster,
                                            const TransferTexturesOptions& options = {});

}  // namespace pipeline
