#include "texture/io/gltf_buffer_refs.h"

#include <set>
#include <string>

namespace io::detail {

bool compaction_safe(const nlohmann::json& doc) {
  static const std::set<std::string> known = {
      "KHR_mesh_quantization", "KHR_draco_mesh_compression", "KHR_texture_transform", "KHR_texture_basisu",
      "EXT_texture_webp", "KHR_lights_punctual", "KHR_materials_variants", "KHR_xmp_json_ld",
      "KHR_materials_pbrSpecularGlossiness", "KHR_materials_unlit", "KHR_materials_clearcoat",
      "KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_ior", "KHR_materials_specular",
      "KHR_materials_sheen", "KHR_materials_iridescence", "KHR_materials_anisotropy",
      "KHR_materials_emissive_strength", "EXT_mesh_gpu_instancing"};
  if (doc.contains("extensionsUsed"))
    for (const nlohmann::json& e : doc["extensionsUsed"])
      if (!e.is_string() || !known.count(e.get<std::string>())) return false;
  return true;
}

}  // namespace io::detail
