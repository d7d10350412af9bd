#include "texture/io/gltf_texture_refs.h"

#include <string>
#include <vector>

namespace io::detail {
namespace {

using nlohmann::json;

// Visits the image references of a texture: "source" and extensions' "source".
template <class Fn>
void for_each_image_ref(json& texture, Fn fn) {
  if (texture.contains("source")) fn(texture["source"]);
  if (texture.contains("extensions"))
    for (auto it = texture["extensions"].begin(); it != texture["extensions"].end(); ++it)
      if (it->is_object() && it->contains("source")) fn((*it)["source"]);
}

// Keeps the elements of doc[list] whose flag is set and returns old -> new indices (-1: dropped).
std::vector<int> keep(json& doc, const char* list, const std::vector<bool>& used) {
  std::vector<int> remap(used.size(), -1);
  json kept = json::array();
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i]) remap[i] = static_cast<int>(kept.size()), kept.push_back(doc[list][i]);
  if (kept.empty()) doc.erase(list);
  else doc[list] = kept;
  return remap;
}

}  // namespace

std::string escape_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

void set_material_texture(json& doc, int material, const std::string& slot, int texture) {
  json& info = doc["materials"][material][json::json_pointer(slot)];
  if (!info.is_object()) info = json::object();
  info["index"] = texture;
  info.erase("texCoord");
  if (info.contains("extensions")) {
    info["extensions"].erase("KHR_texture_transform");
    if (info["extensions"].empty()) info.erase("extensions");
  }
}

void shift_texcoord(json& doc, int material, const std::string& slot, int by) {
  const json::json_pointer pointer(slot);
  json& m = doc["materials"][material];
  if (!m.contains(pointer)) return;
  json& info = m[pointer];
  info["texCoord"] = info.value("texCoord", 0) + by;
  if (info.contains("extensions") && info["extensions"].contains("KHR_texture_transform")) {
    json& t = info["extensions"]["KHR_texture_transform"];
    if (t.contains("texCoord")) t["texCoord"] = t["texCoord"].get<int>() + by;
  }
}

void drop_unused_textures(json& doc) {
  if (doc.contains("textures")) {
    std::vector<bool> used(doc["textures"].size(), false);
    auto mark = [&](const std::string&, json& info) {
      const int t = info["index"].get<int>();
      if (t >= 0 && t < static_cast<int>(used.size())) used[t] = true;
    };
    if (doc.contains("materials"))
      for (json& m : doc["materials"]) for_each_texture_info(m, mark);
    const std::vector<int> remap = keep(doc, "textures", used);
    auto renumber = [&](const std::string&, json& info) {
      const int t = info["index"].get<int>();
      if (t >= 0 && t < static_cast<int>(remap.size())) info["index"] = remap[t];
    };
    if (doc.contains("materials"))
      for (json& m : doc["materials"]) for_each_texture_info(m, renumber);
  }
  for (const char* list : {"images", "samplers"}) {
    if (!doc.contains(list)) continue;
    const bool images = std::string(list) == "images";
    std::vector<bool> used(doc[list].size(), false);
    if (doc.contains("textures"))
      for (json& t : doc["textures"]) {
        if (images) for_each_image_ref(t, [&](json& r) { used[r.get<size_t>()] = true; });
        else if (t.contains("sampler")) used[t["sampler"].get<size_t>()] = true;
      }
    const std::vector<int> remap = keep(doc, list, used);
    if (doc.contains("textures"))
      for (json& t : doc["textures"]) {
        if (images) for_each_image_ref(t, [&](json& r) { r = remap[r.get<size_t>()]; });
        else if (t.contains("sampler")) t["sampler"] = remap[t["sampler"].get<size_t>()];
      }
  }
  bool transform_used = false;
  auto find_transform = [&](const std::string&, json& info) {
    transform_used |= info.contains("extensions") && info["extensions"].contains("KHR_texture_transform");
  };
  if (doc.contains("materials"))
    for (json& m : doc["materials"]) for_each_texture_info(m, find_transform);
  if (!transform_used) undeclare_extension(doc, "KHR_texture_transform");
}

void undeclare_extension(json& doc, const std::string& name) {
  for (const char* list : {"extensionsUsed", "extensionsRequired"}) {
    if (!doc.contains(list)) continue;
    json kept = json::array();
    for (const json& e : doc[list])
      if (e != name) kept.push_back(e);
    if (kept.empty()) doc.erase(list);
    else doc[list] = kept;
  }
}

}  // namespace io::detail
