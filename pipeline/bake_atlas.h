#pragma once
// The bake stage of pipeline::run: which bake BakeMode::automatic stands for, and the atlas
// images.
#include "pipeline/run.h"

namespace pipeline {

// What BakeMode::automatic stands for on this model: transfer when a material of a primitive
// with faces has a texture, else vertex colours when the model has them, else the checker;
// none in lightmap mode (uv_set > 0).
BakeMode automatic_bake(const io::Model& model, int uv_set);

// Lightmap mode (options.uv_set > 0) bakes nothing and needs TEXCOORD_0 .. uv_set - 1 in the
// model. Throws mesh::InvalidInput, naming the problem, before any work is done.
void check_uv_set(const io::Model& model, const RunOptions& options);

// Bakes r.layout as options.bake asks (resolved), filling r.bake, r.dilate_rings, r.checker,
// r.base_color, r.transferred, r.kept_textures and r.warnings (fallbacks): one image per slot
// of the first page (of r.pages, layout.face_page), from that page's faces only. Every atlas
// image has its gutter dilated and the rest filled by push-pull (texture/bake/dilate.h).
void bake_atlas(const io::Model& model, const RunOptions& options, RunResult& r);

// One page's images, as bake_atlas made the first page's: write_result bakes the others one
// at a time, so that memory holds one page's images, not all of them.
struct PageImages {
  std::vector<TransferredTexture> transferred;  // BakeMode::transfer: every slot, page set
  std::vector<KeptTexture> kept;                // texture infos left reading the old UVs
  io::Image base_color;                         // the checker or vertex colours (else empty)
  std::vector<std::string> warnings;
};

// The images of page `page` of r (after bake_atlas: r.bake resolved); nothing for
// BakeMode::none. Throws mesh::InvalidInput for a page outside 0 .. r.pages - 1.
PageImages bake_page(const io::Model& model, const RunResult& r, int page);

// The baseColor atlas of a bake (of the first page): the transferred baseColor slot, else the
// checker or vertex colours baked; null when nothing of it was baked.
const io::Image* baked_base_color(const RunResult& r);

}  // namespace pipeline
