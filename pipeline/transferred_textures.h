#pragma once
// Bake option (b) of the pipeline: every texture the input's materials use (baseColor,
// metallicRoughness, normal, occlusion, emissive) transferred from the old UVs to the atlas.
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"
#include "texture/bake/rasterize.h"
#include "texture/io/image_io.h"
#include "texture/io/load_model.h"
#include "texture/io/material_textures.h"
#include "texture/io/write_gltf.h"

namespace pipeline {

struct TransferredTexture {
  io::TextureSlot slot = io::TextureSlot::kBaseColor;
  io::Image image;        // the atlas image: values as the old images store them (sRGB colour
                               // for baseColor/emissive, linear data otherwise), gutter dilated
  std::vector<int> materials;  // materials (Model::materials) whose slot now points at it
};

struct TransferTexturesOptions {
  int dilate_rings = 8;  // texels of gutter grown around the charts (bake::dilate)
};

struct TransferTexturesResult {
  std::vector<TransferredTexture> textures;  // one per slot some face's material uses, TextureSlot order
  std::vector<std::string> warnings;         // slots not transferred (undecodable image, missing UV set)
};

// One atlas image per slot, shared by all materials that use the slot: the charts of different
// materials never overlap in the one atlas, so each texel is baked from the old texture of
// its own face's material (bake::bake_transfer with that texture info's TEXCOORD set, wrap
// modes and KHR_texture_transform; normal maps re-expressed in the new tangent frames).
// Images of one slot with different channel counts are widened to the largest (grey -> RGB,
// alpha 1). layout / layout_mesh / raster: the pipeline's (raster of layout.F, layout.uv);
// old UVs per corner come from model.mesh.UV through layout.source_vertex, and the frame
// normals from model.mesh.N. A model without material textures gives an empty result.
TransferTexturesResult transferred_textures(const io::Model& model, const io::UvLayout& layout,
                                            const mesh::TriMesh& layout_mesh, const bake::RasterResult& raster,
                                            const TransferTexturesOptions& options = {});

}  // namespace pipeline
