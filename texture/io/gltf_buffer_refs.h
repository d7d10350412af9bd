#pragma once
// Internal to texture/io (write_gltf): the references a glTF JSON document makes to its
// accessors and bufferViews, visited to drop the unused ones and renumber the rest.
#include <nlohmann/json.hpp>

namespace io::detail {

// Extensions whose references to accessors and bufferViews this writer knows (or that make
// none), so unreferenced accessors and bufferViews can be dropped and the rest renumbered.
bool compaction_safe(const nlohmann::json& doc);

// Visits every accessor reference the writer knows (mutable, to renumber).
template <class Fn>
void for_each_accessor_ref(nlohmann::json& doc, Fn fn) {
  if (doc.contains("meshes"))
    for (nlohmann::json& m : doc["meshes"])
      if (m.contains("primitives"))
        for (nlohmann::json& p : m["primitives"]) {
          if (p.contains("attributes"))
            for (auto it = p["attributes"].begin(); it != p["attributes"].end(); ++it) fn(*it);
          if (p.contains("indices")) fn(p["indices"]);
          if (p.contains("targets"))
            for (nlohmann::json& t : p["targets"])
              for (auto it = t.begin(); it != t.end(); ++it) fn(*it);
        }
  if (doc.contains("skins"))
    for (nlohmann::json& s : doc["skins"])
      if (s.contains("inverseBindMatrices")) fn(s["inverseBindMatrices"]);
  if (doc.contains("animations"))
    for (nlohmann::json& a : doc["animations"])
      if (a.contains("samplers"))
        for (nlohmann::json& s : a["samplers"]) {
          if (s.contains("input")) fn(s["input"]);
          if (s.contains("output")) fn(s["output"]);
        }
  if (doc.contains("nodes"))
    for (nlohmann::json& n : doc["nodes"])
      if (n.contains("extensions") && n["extensions"].contains("EXT_mesh_gpu_instancing") &&
          n["extensions"]["EXT_mesh_gpu_instancing"].contains("attributes"))
        for (auto it = n["extensions"]["EXT_mesh_gpu_instancing"]["attributes"].begin();
             it != n["extensions"]["EXT_mesh_gpu_instancing"]["attributes"].end(); ++it)
          fn(*it);
}

// Visits every bufferView reference the writer knows (mutable, to renumber).
template <class Fn>
void for_each_view_ref(nlohmann::json& doc, Fn fn) {
  if (doc.contains("accessors"))
    for (nlohmann::json& a : doc["accessors"]) {
      if (a.contains("bufferView")) fn(a["bufferView"]);
      if (a.contains("sparse")) {
        fn(a["sparse"]["indices"]["bufferView"]);
        fn(a["sparse"]["values"]["bufferView"]);
      }
    }
  if (doc.contains("images"))
    for (nlohmann::json& im : doc["images"])
      if (im.contains("bufferView")) fn(im["bufferView"]);
  if (doc.contains("meshes"))
    for (nlohmann::json& m : doc["meshes"])
      for (nlohmann::json& p : m["primitives"])
        if (p.contains("extensions") && p["extensions"].contains("KHR_draco_mesh_compression"))
          fn(p["extensions"]["KHR_draco_mesh_compression"]["bufferView"]);
}

}  // namespace io::detail
