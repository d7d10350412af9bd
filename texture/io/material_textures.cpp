// Material texture references from the raw glTF JSON the loader keeps (so that extension
// fields such as KHR_texture_transform are read as the file states them).
#include "texture/io/material_textures.h"

#include <tiny_gltf.h>

#include "seams/mesh/errors.h"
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

// The texture info object of `slot` in material m, or nullptr.
const json* slot_info(const json& m, TextureSlot slot) {
  const bool pbr = slot == TextureSlot::kBaseColor || slot == TextureSlot::kMetallicRoughness;
  const json* owner = &m;
  if (pbr) {
    if (!m.contains("pbrMetallicRoughness")) return nullptr;
    owner = &m["pbrMetallicRoughness"];
  }
  const std::string key = to_string(slot);
  return owner->contains(key) ? &(*owner)[key] : nullptr;
}

TextureReference reference(const json& doc, const json& info, TextureSlot slot) {
  TextureReference r;
  r.slot = slot;
  r.texture = info["index"].get<int>();
  r.texcoord = info.value("texCoord", 0);
  const json& tex = doc["textures"][r.texture];
  r.image = tex.value("source", -1);
  if (tex.contains("sampler")) {
    const json& sampler = doc["samplers"][tex["sampler"].get<int>()];
    r.wrap_u = wrap_mode(sampler, "wrapS");
    r.wrap_v = wrap_mode(sampler, "wrapT");
  }
  if (info.contains("extensions") && info["extensions"].contains("KHR_texture_transform")) {
    const json& t = info["extensions"]["KHR_texture_transform"];
    r.has_transform = true;
    if (t.contains("offset")) r.transform.offset = {t["offset"][0].get<double>(), t["offset"][1].get<double>()};
    if (t.contains("scale")) r.transform.scale = {t["scale"][0].get<double>(), t["scale"][1].get<double>()};
    r.transform.rotation = t.value("rotation", 0.0);
    r.texcoord = t.value("texCoord", r.texcoord);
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

std::string to_string(TextureSlot slot) {
  switch (slot) {
    case TextureSlot::kBaseColor: return "baseColorTexture";
    case TextureSlot::kMetallicRoughness: return "metallicRoughnessTexture";
    case TextureSlot::kNormal: return "normalTexture";
    case TextureSlot::kOcclusion: return "occlusionTexture";
    case TextureSlot::kEmissive: return "emissiveTexture";
  }
  return "unknown";
}

bool is_color_slot(TextureSlot slot) { return slot == TextureSlot::kBaseColor || slot == TextureSlot::kEmissive; }

std::vector<MaterialTextures> material_textures(const Model& model) {
  std::vector<MaterialTextures> out(model.materials.size());
  auto src = std::static_pointer_cast<const detail::SourceData>(model.writer_data);
  if (!src || !src->is_gltf || !src->json.contains("materials")) return out;
  const json& doc = src->json;
  const json& materials = doc["materials"];
  for (size_t m = 0; m < out.size() && m < materials.size(); ++m) {
    for (TextureSlot slot : kTextureSlots)
      if (const json* info = slot_info(materials[m], slot)) out[m].slots.push_back(reference(doc, *info, slot));
    if (!materials[m].contains("extensions")) continue;
    const json& ext = materials[m]["extensions"];
    for (auto it = ext.begin(); it != ext.end(); ++it)
      if (it->is_object())
        for (auto jt = it->begin(); jt != it->end(); ++jt)
          if (jt->is_object() && jt->contains("index"))
            out[m].others.push_back("extensions." + it.key() + "." + jt.key());
  }
  return out;
}

Image material_image(const Model& model, int image) {
  const auto src = gltf_source(model, "material_image");
  const tinygltf::Model& g = *src->gltf;
  if (image < 0 || image >= static_cast<int>(g.images.size()))
    throw mesh::InvalidInput("material_image: " + model.source.filename().string() + ": image " +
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
  if (bytes.empty()) throw mesh::IoError("material_image: " + what + " has no data");
  try {
    return decode_image(bytes);
  } catch (const mesh::IoError& e) {
    throw mesh::IoError("material_image: " + what + ": " + e.what());
  }
}

}  // namespace io
