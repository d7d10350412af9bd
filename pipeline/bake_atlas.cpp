#include "pipeline/bake_atlas.h"

#include <algorithm>

#include "pipeline/uv_layout.h"
#include "seams/mesh/errors.h"
#include "texture/bake/bake.h"
#include "texture/bake/dilate.h"
#include "texture/io/material_textures.h"
#include "texture/bake/rasterize.h"

namespace pipeline {

BakeMode automatic_bake(const io::Model& model, int uv_set) {
  if (uv_set > 0) return BakeMode::none;
  const std::vector<io::MaterialTextures> textures = io::material_textures(model);
  for (const io::PrimitiveInfo& p : model.primitives)
    if (p.num_faces > 0 && p.material >= 0 && p.material < static_cast<int>(textures.size()) &&
        !textures[p.material].slots.empty())
      return BakeMode::transfer;
  return model.mesh.C.rows() > 0 ? BakeMode::vertex_colors : BakeMode::checker;
}

void check_uv_set(const io::Model& model, const RunOptions& options) {
  const int n = options.uv_set;
  const std::string what = model.source.filename().string() + ": uv_set " + std::to_string(n);
  if (n < 0) throw mesh::InvalidInput(what + " is negative");
  if (n == 0) return;
  if (options.bake != BakeMode::automatic && options.bake != BakeMode::none)
    throw mesh::InvalidInput(what + ": the lightmap mode keeps every material and texture, so it bakes nothing (bake " +
                              to_string(options.bake) + " asked)");
  if (static_cast<int>(model.mesh.UV.size()) < n)
    throw mesh::InvalidInput(what + ": the model has " + std::to_string(model.mesh.UV.size()) +
                              " TEXCOORD sets; the new one must follow them (at most TEXCOORD_" +
                              std::to_string(model.mesh.UV.size()) + ")");
  for (const io::PrimitiveInfo& p : model.primitives)
    if (!p.has_texcoord0)
      throw mesh::InvalidInput(what + ": mesh " + std::to_string(p.mesh) + " primitive " + std::to_string(p.primitive) +
                                " has no TEXCOORD_0; the new set must follow the existing ones");
}

namespace {

// The faces of one page (RunResult::pages): the layout and its mesh with only those faces,
// every vertex kept (the bakes index vertices, not faces, of the whole layout).
struct PageLayout {
  io::UvLayout layout;
  mesh::TriMesh mesh;
};

PageLayout page_layout(const RunResult& r, int page) {
  const std::vector<int> faces = page_faces(r.layout, page);
  const auto n = static_cast<Eigen::Index>(faces.size());
  PageLayout out;
  out.layout.source_vertex = r.layout.source_vertex;
  out.layout.uv = r.layout.uv;
  out.layout.F.resize(n, 3);
  out.layout.face_primitive.resize(n);
  if (r.layout.source_face.size()) out.layout.source_face.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out.layout.F.row(i) = r.layout.F.row(faces[i]);
    out.layout.face_primitive(i) = r.layout.face_primitive(faces[i]);
    if (r.layout.source_face.size()) out.layout.source_face(i) = r.layout.source_face(faces[i]);
  }
  out.mesh.V = r.layout_mesh.V;
  out.mesh.C = r.layout_mesh.C;
  out.mesh.F = out.layout.F;
  out.mesh.face_primitive = out.layout.face_primitive;
  return out;
}

// One page's images (its texels: the page's faces only) as r.bake says.
PageImages bake_layout(const io::Model& model, const RunResult& r, const io::UvLayout& layout,
                       const mesh::TriMesh& layout_mesh, int page) {
  PageImages out;
  bake::RasterOptions raster_options;
  raster_options.width = raster_options.height = r.atlas_resolution;
  bake::RasterResult raster = bake::rasterize(layout.F, layout.uv, raster_options);
  if (r.bake == BakeMode::transfer) {
    TransferTexturesOptions transfer_options;
    transfer_options.dilate_rings = r.dilate_rings;
    TransferTexturesResult transfer = transferred_textures(model, layout, layout_mesh, raster, transfer_options);
    for (const auto& w : transfer.warnings) out.warnings.push_back("bake: " + w);
    for (TransferredTexture& t : transfer.textures) t.page = page;
    out.transferred = std::move(transfer.textures);
    out.kept = std::move(transfer.kept);
    return out;
  }
  io::Image image = r.bake == BakeMode::checker ? bake::bake_checker(layout_mesh, raster, r.checker)
                                                : bake::bake_vertex_colors(layout_mesh, raster);
  bake::DilateOptions dilate_options;
  dilate_options.rings = r.dilate_rings;
  dilate_options.push_pull = true;
  std::vector<uint8_t> chart_texels = bake::chart_texels(raster.face);
  raster = {};  // the fill needs the chart flags only
  out.base_color = bake::dilate(std::move(image), std::move(chart_texels), dilate_options).image;
  return out;
}

}  // namespace

PageImages bake_page(const io::Model& model, const RunResult& r, int page) {
  if (page < 0 || page >= r.pages)
    throw mesh::InvalidInput("bake_page: page " + std::to_string(page) + " of " + std::to_string(r.pages));
  if (r.bake == BakeMode::none) return {};
  if (r.pages == 1) return bake_layout(model, r, r.layout, r.layout_mesh, 0);
  const PageLayout part = page_layout(r, page);
  return bake_layout(model, r, part.layout, part.mesh, page);
}

void bake_atlas(const io::Model& model, const RunOptions& options, RunResult& r) {
  BakeMode bake = options.bake == BakeMode::automatic ? automatic_bake(model, options.uv_set) : options.bake;
  if (bake == BakeMode::vertex_colors && r.layout_mesh.C.rows() == 0) {
    r.warnings.push_back("bake: the model has no vertex colors; baked the checker instead");
    bake = BakeMode::checker;
  }
  r.bake = bake;
  r.uv_set = options.uv_set;
  r.dilate_rings = std::max(2 * options.pack.padding, 4);
  r.checker = options.checker;
  r.checker.texel_density = r.packing.texel_density;
  if (bake == BakeMode::none) return;
  PageImages first = bake_page(model, r, 0);
  if (bake == BakeMode::transfer && first.transferred.empty() && first.kept.empty()) {
    r.bake = r.layout_mesh.C.rows() > 0 ? BakeMode::vertex_colors : BakeMode::checker;
    r.warnings.push_back("bake: no material of the model has a texture to transfer; baked the " +
                         std::string(r.bake == BakeMode::checker ? "checker" : "vertex colors") + " instead");
    first = bake_page(model, r, 0);
  }
  r.warnings.insert(r.warnings.end(), first.warnings.begin(), first.warnings.end());
  r.transferred = std::move(first.transferred);
  r.kept_textures = std::move(first.kept);
  r.base_color = std::move(first.base_color);
}

const io::Image* baked_base_color(const RunResult& r) {
  for (const TransferredTexture& t : r.transferred)
    if (t.slot == io::kBaseColorSlot && !t.image.empty()) return &t.image;
  return r.base_color.empty() ? nullptr : &r.base_color;
}

}  // namespace pipeline
