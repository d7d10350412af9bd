// Repairs of glTF input that texflat's output would otherwise copy into a file the
// glTF-Validator refuses; each is reported as a warning naming the JSON path.
#include <cmath>
#include <cstring>
#include <string>

#include "texture/io/readers.h"

namespace io::detail {
namespace {

using nlohmann::json;

// Core glTF 2.0 (3.7.2.1): FLOAT for these; KHR_mesh_quantization allows integer types.
bool float_only(const std::string& semantic) {
  return semantic == "POSITION" || semantic == "NORMAL" || semantic == "TANGENT";
}

// TEXCOORD_n, COLOR_n, WEIGHTS_n: FLOAT or normalized UNSIGNED_BYTE / UNSIGNED_SHORT.
bool float_or_unsigned_normalized(const std::string& semantic) {
  return semantic.rfind("TEXCOORD_", 0) == 0 || semantic.rfind("COLOR_", 0) == 0 || semantic.rfind("WEIGHTS_", 0) == 0;
}

bool allowed_in_core(const std::string& semantic, const AttributeData& a) {
  if (a.component_type == kFloat) return true;
  if (float_only(semantic)) return false;
  if (float_or_unsigned_normalized(semantic))
    return a.normalized && (a.component_type == kUnsignedByte || a.component_type == kUnsignedShort);
  return true;  // JOINTS_n and application-specific attributes: any type
}

void repair_rotation(json& node, const std::string& path, std::vector<std::string>& warnings) {
  json& r = node["rotation"];
  double q[4], norm2 = 0;
  for (int k = 0; k < 4; ++k) q[k] = r[k].get<double>(), norm2 += q[k] * q[k];
  const double norm = std::sqrt(norm2);
  if (std::abs(norm - 1.0) <= 1e-6) return;  // within the validator's tolerance
  if (!(norm > 1e-12) || !std::isfinite(norm)) {
    warnings.push_back(path + ".rotation " + r.dump() + " is no rotation: replaced by the identity [0,0,0,1]");
    r = json::array({0.0, 0.0, 0.0, 1.0});
    return;
  }
  warnings.push_back(path + ".rotation " + r.dump() + " is not a unit quaternion: normalized");
  for (int k = 0; k < 4; ++k) r[k] = q[k] / norm;
}

}  // namespace

bool repair_gltf_json(json& doc, std::vector<std::string>& warnings) {
  const size_t before = warnings.size();
  if (doc.contains("accessors"))
    for (size_t i = 0; i < doc["accessors"].size(); ++i) {
      json& a = doc["accessors"][i];
      if (!a.value("normalized", false)) continue;
      const int type = a.value("componentType", 0);
      if (type != kFloat && type != kUnsignedInt) continue;
      warnings.push_back("accessors[" + std::to_string(i) + "]: normalized is not allowed for " +
                         (type == kFloat ? std::string("FLOAT") : std::string("UNSIGNED_INT")) + " components: ignored");
      a.erase("normalized");
    }
  if (doc.contains("nodes"))
    for (size_t i = 0; i < doc["nodes"].size(); ++i)
      if (doc["nodes"][i].contains("rotation")) repair_rotation(doc["nodes"][i], "nodes[" + std::to_string(i) + "]", warnings);
  return warnings.size() != before;
}

void repair_attribute_type(const std::string& semantic, bool quantization, const std::string& where,
                           AttributeData& a, std::vector<std::string>& warnings) {
  if (quantization || allowed_in_core(semantic, a)) return;
  AttributeData f;
  f.component_type = kFloat;
  f.num_components = a.num_components;
  const int n = a.count();
  f.bytes.resize(static_cast<size_t>(n) * f.element_size());
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < a.num_components; ++c) {
      const float v = static_cast<float>(a.value(i, c));
      std::memcpy(f.bytes.data() + (static_cast<size_t>(i) * a.num_components + c) * 4, &v, 4);
    }
  warnings.push_back(where + ": componentType " + std::to_string(a.component_type) + (a.normalized ? " normalized" : "") +
                     " needs KHR_mesh_quantization, which the file does not declare: converted to FLOAT");
  a = std::move(f);
}

}  // namespace io::detail
