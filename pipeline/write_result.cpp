// pipeline::write_result (declared in pipeline/run.h).
#include "pipeline/bake_atlas.h"
#include "pipeline/run.h"

namespace pipeline {
namespace {

// No alpha channel, or alpha 1 wherever 8 bits can tell.
bool opaque(const io::Image& image) {
  if (image.channels != 2 && image.channels != 4) return true;
  for (size_t i = image.channels - 1; i < image.pixels.size(); i += image.channels)
    if (image.pixels[i] < 1.0f - 0.5f / 255.0f) return false;
  return true;
}

}  // namespace

void write_result(const io::Model& model, const RunResult& result, const std::filesystem::path& out,
                  const WriteResultOptions& options) {
  io::WriteOptions write_options;
  write_options.uv_set = result.uv_set;
  write_options.replace = options.replace;
  // Textures that stay read the input's UVs: keep them.
  write_options.keep_old_uv_as_texcoord1 = options.keep_old_uvs || !result.kept_textures.empty();
  for (const KeptTexture& k : result.kept_textures) write_options.old_uv_textures.push_back({k.material, k.slot});
  auto bake = [&](const io::Image& image, const TransferredTexture& like, const std::vector<int>& materials,
                  std::string name) {
    if (like.page > 0) name += "_page" + std::to_string(like.page);
    const bool jpeg = options.image_format == io::ImageFormat::kJpeg ||
                      (options.jpeg_like_input && like.from_jpeg && like.kind == io::TextureKind::kColor && opaque(image));
    io::WriteImageOptions image_options;
    image_options.format = jpeg ? io::ImageFormat::kJpeg : io::ImageFormat::kPng;
    image_options.bits = jpeg ? 8 : options.image_bits;
    image_options.srgb = like.kind == io::TextureKind::kColor;
    // Baked from palette PNGs only: a palette PNG of their colours, the input's own choice.
    if (!jpeg && options.jpeg_like_input && options.image_bits == 8) {
      image_options.palette = like.palette;
      image_options.palette_texels = like.chart_texels;
    }
    const auto bytes = io::encode_image(image, image_options);
    for (int material : materials)
      write_options.baked.push_back({material, jpeg ? "image/jpeg" : "image/png", {bytes.begin(), bytes.end()}, name,
                                     like.slot, like.kind, like.mag_filter, like.min_filter, like.page});
  };
  std::vector<int> every_material;  // -1: primitives without a material
  for (int material = -1; material < static_cast<int>(model.materials.size()); ++material)
    every_material.push_back(material);
  auto encode_page = [&](const std::vector<TransferredTexture>& transferred, const io::Image& base_color, int page) {
    for (const TransferredTexture& t : transferred) bake(t.image, t, t.materials, "texflat_" + io::slot_name(t.slot));
    if (base_color.empty()) return;
    TransferredTexture like;
    like.page = page;
    bake(base_color, like, every_material, "texflat_base_color");
  };
  encode_page(result.transferred, result.base_color, 0);
  // The other pages one at a time: only their encoded images stay.
  for (int page = 1; page < result.pages && result.bake != BakeMode::none; ++page) {
    const PageImages images = bake_page(model, result, page);
    encode_page(images.transferred, images.base_color, page);
  }
  io::write_gltf(model, &result.layout, out, write_options);
}

}  // namespace pipeline
