// write_gltf's edits of images, textures, samplers and materials: input images embedded,
// baked atlases added and pointed at by the materials' texture infos.
#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <map>
#include <tuple>

#include "seams/mesh/errors.h"
#include "texture/io/gltf_texture_refs.h"

namespace io::detail {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

[[noreturn]] void bad_texture(const std::string& what) { throw mesh::InvalidInput("write_gltf: " + what); }

std::string detect_mime(const std::vector<unsigned char>& b, const std::string& uri) {
  if (b.size() >= 8 && std::memcmp(b.data(), "\x89PNG", 4) == 0) return "image/png";
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8) return "image/jpeg";
  if (b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 && std::memcmp(b.data() + 8, "WEBP", 4) == 0)
    return "image/webp";
  if (b.size() >= 12 && std::memcmp(b.data(), "\xABKTX 20", 7) == 0) return "image/ktx2";
  std::string ext = fs::path(uri).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".webp") return "image/webp";
  if (ext == ".ktx2") return "image/ktx2";
  return "image/png";
}

json& list(json& doc, const char* name) {
  if (!doc.contains(name)) doc[name] = json::array();
  return doc[name];
}

// A sampler with the baked texture's filters and CLAMP_TO_EDGE, shared by equal ones.
int atlas_sampler(json& doc, const BakedTexture& b) {
  json sampler = {{"wrapS", 33071}, {"wrapT", 33071}};
  if (b.mag_filter >= 0) sampler["magFilter"] = b.mag_filter;
  if (b.min_filter >= 0) sampler["minFilter"] = b.min_filter;
  json& samplers = list(doc, "samplers");
  for (size_t i = 0; i < samplers.size(); ++i)
    if (samplers[i] == sampler) return static_cast<int>(i);
  samplers.push_back(sampler);
  return static_cast<int>(samplers.size()) - 1;
}

// A new image, its sampler and its texture; returns the texture's index.
int add_texture(json& doc, const BakedTexture& b, const AddView& add_view) {
  json image = {{"bufferView", add_view(b.bytes)}, {"mimeType", b.mime_type}};
  if (!b.name.empty()) image["name"] = b.name;
  list(doc, "images").push_back(image);
  const int sampler = atlas_sampler(doc, b);
  list(doc, "textures").push_back({{"source", doc["images"].size() - 1}, {"sampler", sampler}});
  return static_cast<int>(doc["textures"].size()) - 1;
}

// The material "texflat_baked", given to the rewritten primitives that have none.
int add_default_material(json& doc, const std::set<std::pair<int, int>>& rewritten) {
  list(doc, "materials").push_back(baked_material());
  const int material = static_cast<int>(doc["materials"].size()) - 1;
  for (const auto& [m, p] : rewritten) {
    json& prim = doc["meshes"][m]["primitives"][p];
    if (!prim.contains("material")) prim["material"] = material;
  }
  return material;
}

}  // namespace

json baked_material() { return {{"name", "texflat_baked"}, {"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}}; }

void embed_images(json& doc, const tinygltf::Model& gltf, const AddView& add_view) {
  if (!doc.contains("images")) return;
  for (size_t i = 0; i < doc["images"].size(); ++i) {
    json& im = doc["images"][i];
    if (!im.contains("uri")) continue;
    const std::vector<unsigned char>& bytes = gltf.images.at(i).image;
    const std::string uri = im["uri"].get<std::string>();
    const std::string mime = im.contains("mimeType") ? im["mimeType"].get<std::string>() : detect_mime(bytes, uri);
    if (!im.contains("name") && uri.rfind("data:", 0) != 0) im["name"] = fs::path(uri).stem().string();
    im.erase("uri");
    im["bufferView"] = add_view(bytes);
    im["mimeType"] = mime;
  }
}

void add_baked_textures(json& doc, const WriteOptions& options, const std::set<std::pair<int, int>>& rewritten,
                        const PageMaterials& page_materials, const AddView& add_view) {
  // Equal images with equal filters are embedded once.
  std::map<std::tuple<std::string, std::vector<unsigned char>, int, int>, int> texture_of;
  int default_material = -1;
  for (const BakedTexture& b : options.baked) {
    if (b.bytes.empty()) bad_texture("baked texture for material " + std::to_string(b.material) + " has no bytes");
    const auto page_material = page_materials.find({b.material, b.page});
    if (b.page > 0 && page_material == page_materials.end()) continue;
    auto [it, inserted] = texture_of.try_emplace({b.mime_type, b.bytes, b.mag_filter, b.min_filter}, 0);
    if (inserted) it->second = add_texture(doc, b, add_view);
    if (b.page == 0 && b.material < 0 && default_material < 0) default_material = add_default_material(doc, rewritten);
    const int material = b.page > 0 ? page_material->second : b.material < 0 ? default_material : b.material;
    if (material >= static_cast<int>(list(doc, "materials").size()))
      bad_texture("baked texture names material " + std::to_string(material) + ", but there are only " +
                  std::to_string(doc["materials"].size()));
    set_material_texture(doc, material, b.slot, it->second);
  }
  for (const OldUvTexture& t : options.old_uv_textures) {
    if (t.material < 0 || !doc.contains("materials") || t.material >= static_cast<int>(doc["materials"].size()))
      bad_texture("old_uv_textures names material " + std::to_string(t.material) + ", which does not exist");
    shift_texcoord(doc, t.material, t.slot, 1);
    for (const auto& [of, material] : page_materials)
      if (of.first == t.material && of.second > 0) shift_texcoord(doc, material, t.slot, 1);
  }
}

}  // namespace io::detail
