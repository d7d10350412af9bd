// Material texture references from the raw glTF JSON the loader keeps (so that extension
// fields such as KHR_texture_transform are read as the file states them).
#include "texture/io/material_textures.h"

#include <tiny_gltf.h>

#include <algorithm>

#include "seams/mesh/errors.h"
#include "texture/io/gltf_texture_refs.h"
#include "texture/io/readers.h"

namespace io {
namespace {

using nlohmann::json;

WrapMode wrap_mode(const json& sampler, const char* key) {
  switch (sampler.value(key, 10497)) {
    case 33071: return WrapMode::kClampToEdge;
    case 33648: return WrapMode::kMirroredRepeat;
    default: return WrapMode::kRepeat;
  }
}

// Core slots first, in the order the header lists them; then the others by pointer.
int slot_rank(const std::string& slot) {
  const std::string core[] = {kBaseColorSlot, kMetallicRoughnessSlot, kNormalSlot, kOcclusionSlot, kEmissiveSlot};
  for (int i = 0; i < 5; ++i)
    if (slot == core[i]) return i;
  return 5;
}

// The texCoord of a texture info (the loader type-checks only the core slots').
int texcoord_of(const json& info, int fallback, const std::string& where) {
  if (!info.contains("texCoord")) return fallback;
  const json& t = info["texCoord"];
  if (!t.is_number_unsigned() || t.get<long long>() > 255)
    throw mesh::InvalidInput(where + ".texCoord is " + t.dump() + ", not a TEXCOORD set");
  return t.get<int>();
}

TextureReference reference(const json& doc, const json& info, const std::string& slot, const std::string& where) {
  TextureReference r;
  r.slot = slot;
  r.kind = texture_kind(slot);
  r.texture = info["index"].get<int>();
  r.texcoord = texcoord_of(info, 0, where + slot);
  const json& tex = doc["textures"][r.texture];
  r.image = tex.value("source", -1);
  if (tex.contains("sampler")) {
    const json& sampler = doc["samplers"][tex["sampler"].get<int>()];
    r.wrap_u = wrap_mode(sampler, "wrapS");
    r.wrap_v = wrap_mode(sampler, "wrapT");
    r.mag_filter = sampler.value("magFilter", -1);
    r.min_filter = sampler.value("minFilter", -1);
  }
  if (info.contains("extensions") && info["extensions"].contains("KHR_texture_transform")) {
    const json& t = info["extensions"]["KHR_texture_transform"];
    r.has_transform = true;
    if (t.contains("offset")) r.transform.offset = {t["offset"][0].get<double>(), t["offset"][1].get<double>()};
    if (t.contains("scale")) r.transform.scale = {t["scale"][0].get<double>(), t["scale"][1].get<double>()};
    r.transform.rotation = t.value("rotation", 0.0);
    r.texcoord = texcoord_of(t, r.texcoord, where + slot + "/extensions/KHR_texture_transform");
  }
  return r;
}

std::shared_ptr<const detail::SourceData> gltf_source(const Model& model, const char* function) {
  auto src = std::static_pointer_cast<const detail::SourceData>(model.writer_data);
  if (!src || !src->is_gltf || !src->gltf)
    throw mesh::InvalidInput(std::string(function) + ": " + model.source.string() + " is not a loaded glTF");
  return src;
}

}  // namespace

bool slot_less(const std::string& a, const std::string& b) {
  return std::make_pair(slot_rank(a), a) < std::make_pair(slot_rank(b), b);
}

std::string slot_name(const std::string& slot) { return slot.substr(slot.rfind('/') + 1); }

std::string to_string(TextureKind kind) {
  switch (kind) {
    case TextureKind::kColor: return "colour";
    case TextureKind::kData: return "data";
    case TextureKind::kNormal: return "normal map";
    case TextureKind::kDirection: return "direction map";
  }
  return "unknown";
}

TextureKind texture_kind(const std::string& slot) {
  const std::string name = slot_name(slot);
  for (const char* color : {"baseColorTexture", "emissiveTexture", "sheenColorTexture", "specularColorTexture",
                            "diffuseTexture", "specularGlossinessTexture"})
    if (name == color) return TextureKind::kColor;
  if (name == "normalTexture" || name == "clearcoatNormalTexture") return TextureKind::kNormal;
  if (name == "anisotropyTexture") return TextureKind::kDirection;
  return TextureKind::kData;
}

std::vector<MaterialTextures> material_textures(const Model& model) {
  std::vector<MaterialTextures> out(model.materials.size());
  auto src = std::static_pointer_cast<const detail::SourceData>(model.writer_data);
  if (!src || !src->is_gltf || !src->json.contains("materials")) return out;
  const json& doc = src->json;
  const json& materials = doc["materials"];
  const size_t textures = doc.contains("textures") ? doc["textures"].size() : 0;
  for (size_t m = 0; m < out.size() && m < materials.size(); ++m) {
    std::vector<TextureReference>& slots = out[m].slots;
    detail::for_each_texture_info(materials[m], [&](const std::string& slot, const json& info) {
      const long long t = info["index"].get<long long>();
      const std::string where = model.source.filename().string() + ": materials[" + std::to_string(m) + "]";
      if (t >= 0 && static_cast<size_t>(t) < textures) slots.push_back(reference(doc, info, slot, where));
    });
    std::stable_sort(slots.begin(), slots.end(),
                     [](const TextureReference& a, const TextureReference& b) { return slot_less(a.slot, b.slot); });
  }
  return out;
}

namespace {

// The stored bytes of images[image] (empty when it has none) and a name for messages.
std::pair<std::vector<std::uint8_t>, std::string> image_bytes(const Model& model, int image, const char* function) {
  const auto src = gltf_source(model, function);
  const tinygltf::Model& g = *src->gltf;
  if (image < 0 || image >= static_cast<int>(g.images.size()))
    throw mesh::InvalidInput(std::string(function) + ": " + model.source.filename().string() + ": image " +
                              std::to_string(image) + " is out of range (" + std::to_string(g.images.size()) + " images)");
  const tinygltf::Image& im = g.images[image];
  std::vector<std::uint8_t> bytes = im.image;
  if (bytes.empty() && im.bufferView >= 0) {
    const tinygltf::BufferView& view = g.bufferViews.at(im.bufferView);
    const std::vector<unsigned char>& data = g.buffers.at(view.buffer).data;
    if (view.byteOffset + view.byteLength <= data.size())
      bytes.assign(data.begin() + view.byteOffset, data.begin() + view.byteOffset + view.byteLength);
  }
  const std::string what = model.source.filename().string() + ": images[" + std::to_string(image) + "]" +
                           (im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? "" : " (" + im.uri + ")");
  return {std::move(bytes), what};
}

}  // namespace

Image material_image(const Model& model, int image, const DecodeOptions& options) {
  const auto [bytes, what] = image_bytes(model, image, "material_image");
  if (bytes.empty()) throw mesh::IoError("material_image: " + what + " has no data");
  try {
    return decode_image(bytes, options);
  } catch (const mesh::IoError& e) {
    throw mesh::IoError("material_image: " + what + ": " + e.what());
  }
}

bool is_jpeg_image(const Model& model, int image) {
  const std::vector<std::uint8_t> bytes = image_bytes(model, image, "is_jpeg_image").first;
  return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

std::vector<Rgba8> image_palette(const Model& model, int image) {
  return png_palette(image_bytes(model, image, "image_palette").first);
}

}  // namespace texture
