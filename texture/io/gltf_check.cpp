// Strict type and reference checks of a glTF document's raw JSON, before tinygltf reads it
// (tinygltf 2.7 accepts wrong types silently in several places). Every message names the
// JSON path.
#include <map>
#include <string>

#include "texture/io/readers.h"

namespace io::detail {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string json_type(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "boolean";
  if (v.is_number_integer() || v.is_number_unsigned()) return "integer";
  if (v.is_number()) return "number";
  if (v.is_string()) return "string";
  if (v.is_array()) return "array";
  return "object";
}

// Strict type and reference checks of the raw JSON (tinygltf 2.7 accepts wrong types
// silently in several places). Every message names the JSON path.
class Checker {
 public:
  Checker(const fs::path& file, const json& doc) : file_(file), doc_(doc) {}

  void run() {
    document_and_asset();
    counts();
    index(doc_, "scene", "", "scenes");
    scenes_and_nodes();
    node_graph();
    meshes();
    accessors();
    buffers_and_views();
    materials();
    textures_images_samplers_skins();
  }

 private:
  void document_and_asset() {
    if (!doc_.is_object()) fail("", "the document is a " + json_type(doc_) + ", not an object");
    check_extensions_everywhere(doc_, "");
    const json* asset = member(doc_, "asset", "");
    if (!asset) fail("asset", "missing (required)");
    object(*asset, "asset");
    if (!asset->contains("version")) fail("asset.version", "missing (required)");
    string(asset->at("version"), "asset.version");
    if (asset->at("version").get<std::string>().rfind("2.", 0) != 0)
      fail("asset.version", "'" + asset->at("version").get<std::string>() + "' is not glTF 2.x");
    string_array(doc_, "extensionsUsed", "");
    string_array(doc_, "extensionsRequired", "");

  }

  void scenes_and_nodes() {
    each("scenes", [&](const json& s, const std::string& p) {
      name(s, p);
      index_array(s, "nodes", p, "nodes");
    });
    each("nodes", [&](const json& n, const std::string& p) {
      name(n, p);
      index_array(n, "children", p, "nodes");
      index(n, "mesh", p, "meshes");
      index(n, "camera", p, "cameras");
      index(n, "skin", p, "skins");
      numbers(n, "matrix", p, 16);
      numbers(n, "translation", p, 3);
      numbers(n, "rotation", p, 4);
      numbers(n, "scale", p, 3);
      numbers(n, "weights", p, -1);
    });
  }

  void meshes() {
    each("meshes", [&](const json& m, const std::string& p) {
      name(m, p);
      numbers(m, "weights", p, -1);
      const json* prims = member(m, "primitives", p);
      if (!prims) fail(p + ".primitives", "missing (required)");
      if (!prims->is_array()) fail(p + ".primitives", "is a " + json_type(*prims) + ", not an array");
      for (size_t i = 0; i < prims->size(); ++i) {
        const std::string pp = p + ".primitives[" + std::to_string(i) + "]";
        const json& prim = (*prims)[i];
        object(prim, pp);
        const json* attrs = member(prim, "attributes", pp);
        if (!attrs) fail(pp + ".attributes", "missing (required)");
        object(*attrs, pp + ".attributes");
        for (auto it = attrs->begin(); it != attrs->end(); ++it) reference(*it, pp + ".attributes." + it.key(), "accessors");
        index(prim, "indices", pp, "accessors");
        index(prim, "material", pp, "materials");
        if (const json* mode = member(prim, "mode", pp)) {
          integer(*mode, pp + ".mode");
          if (mode->get<long long>() < 0 || mode->get<long long>() > 6)
            fail(pp + ".mode", std::to_string(mode->get<long long>()) + " is not a primitive mode (0..6)");
        }
        if (const json* targets = member(prim, "targets", pp)) {
          array(*targets, pp + ".targets");
          for (size_t t = 0; t < targets->size(); ++t) {
            const std::string tp = pp + ".targets[" + std::to_string(t) + "]";
            object((*targets)[t], tp);
            for (auto it = (*targets)[t].begin(); it != (*targets)[t].end(); ++it)
              reference(*it, tp + "." + it.key(), "accessors");
          }
        }
      }
    });
  }

  void accessors() {
    each("accessors", [&](const json& a, const std::string& p) {
      name(a, p);
      index(a, "bufferView", p, "bufferViews");
      non_negative(a, "byteOffset", p);
      const json* ct = member(a, "componentType", p);
      if (!ct) fail(p + ".componentType", "missing (required)");
      integer(*ct, p + ".componentType");
      if (component_size(ct->get<int>()) == 0)
        fail(p + ".componentType", std::to_string(ct->get<long long>()) + " is not a glTF component type");
      const json* count = member(a, "count", p);
      if (!count) fail(p + ".count", "missing (required)");
      integer(*count, p + ".count");
      if (count->get<long long>() < 0) fail(p + ".count", "is negative");
      const json* type = member(a, "type", p);
      if (!type) fail(p + ".type", "missing (required)");
      string(*type, p + ".type");
      if (type_components(type->get<std::string>()) == 0) fail(p + ".type", "'" + type->get<std::string>() + "' is not an accessor type");
      if (const json* nz = member(a, "normalized", p); nz && !nz->is_boolean()) fail(p + ".normalized", "is a " + json_type(*nz) + ", not a boolean");
      numbers(a, "min", p, -1);
      numbers(a, "max", p, -1);
      if (const json* sp = member(a, "sparse", p)) {
        const std::string sp_path = p + ".sparse";
        object(*sp, sp_path);
        required_non_negative(*sp, "count", sp_path);
        const json* ind = member(*sp, "indices", sp_path);
        const json* val = member(*sp, "values", sp_path);
        if (!ind) fail(sp_path + ".indices", "missing (required)");
        if (!val) fail(sp_path + ".values", "missing (required)");
        object(*ind, sp_path + ".indices");
        object(*val, sp_path + ".values");
        if (!ind->contains("bufferView")) fail(sp_path + ".indices.bufferView", "missing (required)");
        if (!val->contains("bufferView")) fail(sp_path + ".values.bufferView", "missing (required)");
        index(*ind, "bufferView", sp_path + ".indices", "bufferViews");
        index(*val, "bufferView", sp_path + ".values", "bufferViews");
        non_negative(*ind, "byteOffset", sp_path + ".indices");
        non_negative(*val, "byteOffset", sp_path + ".values");
        const json* ict = member(*ind, "componentType", sp_path + ".indices");
        if (!ict) fail(sp_path + ".indices.componentType", "missing (required)");
        integer(*ict, sp_path + ".indices.componentType");
      }
    });
  }

  void buffers_and_views() {
    std::vector<long long> buffer_length;
    each("buffers", [&](const json& b, const std::string& p) {
      name(b, p);
      buffer_length.push_back(required_non_negative(b, "byteLength", p));
      if (const json* uri = member(b, "uri", p)) string(*uri, p + ".uri");
    });
    each("bufferViews", [&](const json& v, const std::string& p) {
      name(v, p);
      if (!v.contains("buffer")) fail(p + ".buffer", "missing (required)");
      index(v, "buffer", p, "buffers");
      const long long offset = non_negative(v, "byteOffset", p);
      const long long length = required_non_negative(v, "byteLength", p);
      if (length < 1) fail(p + ".byteLength", "must be at least 1");
      if (const json* stride = member(v, "byteStride", p)) {
        integer(*stride, p + ".byteStride");
        if (stride->get<long long>() < 4 || stride->get<long long>() > 252)
          fail(p + ".byteStride", std::to_string(stride->get<long long>()) + " is outside 4..252");
      }
      if (const json* target = member(v, "target", p)) integer(*target, p + ".target");
      const long long buffer = v.at("buffer").get<long long>();
      if (offset + length > buffer_length[buffer])
        fail(p, "byteOffset + byteLength = " + std::to_string(offset + length) + " exceeds buffers[" +
                    std::to_string(buffer) + "].byteLength = " + std::to_string(buffer_length[buffer]));
    });
  }

  void materials() {
    each("materials", [&](const json& m, const std::string& p) {
      name(m, p);
      if (const json* pbr = member(m, "pbrMetallicRoughness", p)) {
        const std::string pp = p + ".pbrMetallicRoughness";
        object(*pbr, pp);
        numbers(*pbr, "baseColorFactor", pp, 4);
        number(*pbr, "metallicFactor", pp);
        number(*pbr, "roughnessFactor", pp);
        texture_info(*pbr, "baseColorTexture", pp);
        texture_info(*pbr, "metallicRoughnessTexture", pp);
      }
      texture_info(m, "normalTexture", p);
      texture_info(m, "occlusionTexture", p);
      texture_info(m, "emissiveTexture", p);
      if (const json* nt = member(m, "normalTexture", p)) number(*nt, "scale", p + ".normalTexture");
      if (const json* ot = member(m, "occlusionTexture", p)) number(*ot, "strength", p + ".occlusionTexture");
      numbers(m, "emissiveFactor", p, 3);
      if (const json* am = member(m, "alphaMode", p)) string(*am, p + ".alphaMode");
      number(m, "alphaCutoff", p);
      if (const json* ds = member(m, "doubleSided", p); ds && !ds->is_boolean()) fail(p + ".doubleSided", "is a " + json_type(*ds) + ", not a boolean");
      // Texture references inside material extensions (KHR_materials_*): any "...Texture" object.
      if (const json* ext = member(m, "extensions", p))
        for (auto it = ext->begin(); it != ext->end(); ++it)
          for (auto jt = it->begin(); jt != it->end(); ++jt)
            if (jt.key().size() > 7 && jt.key().compare(jt.key().size() - 7, 7, "Texture") == 0)
              texture_info(*it, jt.key(), p + ".extensions." + it.key());
    });
  }

  void textures_images_samplers_skins() {
    each("textures", [&](const json& t, const std::string& p) {
      name(t, p);
      index(t, "sampler", p, "samplers");
      index(t, "source", p, "images");
    });
    each("images", [&](const json& im, const std::string& p) {
      name(im, p);
      if (const json* uri = member(im, "uri", p)) string(*uri, p + ".uri");
      if (const json* mt = member(im, "mimeType", p)) string(*mt, p + ".mimeType");
      index(im, "bufferView", p, "bufferViews");
      if (!im.contains("uri") && !im.contains("bufferView")) fail(p, "has neither uri nor bufferView");
    });
    each("samplers", [&](const json& s, const std::string& p) {
      name(s, p);
      for (const char* k : {"magFilter", "minFilter", "wrapS", "wrapT"})
        if (const json* v = member(s, k, p)) integer(*v, p + "." + k);
    });
    each("skins", [&](const json& s, const std::string& p) {
      index(s, "inverseBindMatrices", p, "accessors");
      index(s, "skeleton", p, "nodes");
      index_array(s, "joints", p, "nodes");
    });
  }

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    invalid(file_, (path.empty() ? std::string() : path + ": ") + what);
  }
  const json* member(const json& obj, const char* key, const std::string& path) const {
    if (!obj.is_object()) fail(path, "is a " + json_type(obj) + ", not an object");
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  void object(const json& v, const std::string& p) const {
    if (!v.is_object()) fail(p, "is a " + json_type(v) + ", not an object");
  }
  void array(const json& v, const std::string& p) const {
    if (!v.is_array()) fail(p, "is a " + json_type(v) + ", not an array");
  }
  void string(const json& v, const std::string& p) const {
    if (!v.is_string()) fail(p, "is a " + json_type(v) + ", not a string");
  }
  void integer(const json& v, const std::string& p) const {
    if (!(v.is_number_integer() || v.is_number_unsigned())) fail(p, "is a " + json_type(v) + ", not an integer");
  }
  void name(const json& obj, const std::string& p) const {
    object(obj, p);
    if (const json* n = member(obj, "name", p)) string(*n, p + ".name");
  }
  void number(const json& obj, const char* key, const std::string& p) const {
    if (const json* v = member(obj, key, p); v && !v->is_number())
      fail(p + "." + key, "is a " + json_type(*v) + ", not a number");
  }
  void numbers(const json& obj, const char* key, const std::string& p, int size) const {
    const json* v = member(obj, key, p);
    if (!v) return;
    array(*v, p + "." + key);
    if (size >= 0 && static_cast<int>(v->size()) != size)
      fail(p + "." + key, "has " + std::to_string(v->size()) + " elements, expected " + std::to_string(size));
    for (size_t i = 0; i < v->size(); ++i)
      if (!(*v)[i].is_number()) fail(p + "." + key + "[" + std::to_string(i) + "]", "is a " + json_type((*v)[i]) + ", not a number");
  }
  void string_array(const json& obj, const char* key, const std::string& p) const {
    const json* v = member(obj, key, p);
    if (!v) return;
    const std::string kp = p.empty() ? key : p + "." + key;
    array(*v, kp);
    for (size_t i = 0; i < v->size(); ++i) string((*v)[i], kp + "[" + std::to_string(i) + "]");
  }
  long long non_negative(const json& obj, const char* key, const std::string& p) const {
    const json* v = member(obj, key, p);
    if (!v) return 0;
    integer(*v, p + "." + key);
    if (v->get<long long>() < 0) fail(p + "." + key, std::to_string(v->get<long long>()) + " is negative");
    return v->get<long long>();
  }
  long long required_non_negative(const json& obj, const char* key, const std::string& p) const {
    if (!obj.contains(key)) fail(p + "." + key, "missing (required)");
    return non_negative(obj, key, p);
  }
  size_t count_of(const char* top) const { return count_.count(top) ? count_.at(top) : 0; }
  void reference(const json& v, const std::string& p, const char* top) const {
    integer(v, p);
    const long long i = v.get<long long>();
    if (i < 0 || i >= static_cast<long long>(count_of(top)))
      fail(p, std::to_string(i) + " is not a valid index into " + top + " (" + std::to_string(count_of(top)) + " entries)");
  }
  void index(const json& obj, const char* key, const std::string& p, const char* top) const {
    if (const json* v = member(obj, key, p)) reference(*v, p.empty() ? key : p + "." + key, top);
  }
  void index_array(const json& obj, const char* key, const std::string& p, const char* top) const {
    const json* v = member(obj, key, p);
    if (!v) return;
    array(*v, p + "." + key);
    for (size_t i = 0; i < v->size(); ++i) reference((*v)[i], p + "." + key + "[" + std::to_string(i) + "]", top);
  }
  void texture_info(const json& obj, const std::string& key, const std::string& p) const {
    const json* t = member(obj, key.c_str(), p);
    if (!t) return;
    const std::string tp = p + "." + key;
    object(*t, tp);
    if (!t->contains("index")) fail(tp + ".index", "missing (required texture reference)");
    reference(t->at("index"), tp + ".index", "textures");
    non_negative(*t, "texCoord", tp);
    if (const json* ext = member(*t, "extensions", tp))
      if (const json* tt = member(*ext, "KHR_texture_transform", tp + ".extensions")) {
        const std::string xp = tp + ".extensions.KHR_texture_transform";
        object(*tt, xp);
        numbers(*tt, "offset", xp, 2);
        numbers(*tt, "scale", xp, 2);
        number(*tt, "rotation", xp);
        non_negative(*tt, "texCoord", xp);
      }
  }
  void counts() {
    for (const char* top : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
                            "meshes", "nodes", "samplers", "scenes", "skins", "textures"}) {
      const json* v = member(doc_, top, "");
      if (!v) continue;
      array(*v, top);
      for (size_t i = 0; i < v->size(); ++i) object((*v)[i], std::string(top) + "[" + std::to_string(i) + "]");
      count_[top] = v->size();
    }
  }
  template <class Fn>
  void each(const char* top, Fn fn) const {
    const json* v = member(doc_, top, "");
    if (!v) return;
    for (size_t i = 0; i < v->size(); ++i) fn((*v)[i], std::string(top) + "[" + std::to_string(i) + "]");
  }
  // "extensions" must be an object of objects wherever it appears (extras are free-form).
  void check_extensions_everywhere(const json& v, const std::string& p) const {
    if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it) {
        const std::string kp = p.empty() ? it.key() : p + "." + it.key();
        if (it.key() == "extras") continue;
        if (it.key() == "extensions") {
          object(*it, kp);
          for (auto jt = it->begin(); jt != it->end(); ++jt) object(*jt, kp + "." + jt.key());
        }
        check_extensions_everywhere(*it, kp);
      }
    } else if (v.is_array()) {
      for (size_t i = 0; i < v.size(); ++i) check_extensions_everywhere(v[i], p + "[" + std::to_string(i) + "]");
    }
  }
  // Each node has at most one parent, and following parents never loops (glTF: the node
  // hierarchy is a set of disjoint trees). Iterative, so a deep chain cannot overflow the stack.
  void node_graph() const {
    const size_t n = count_of("nodes");
    std::vector<long long> parent(n, -1);
    each("nodes", [&](const json& node, const std::string& p) {
      const long long self = std::stoll(p.substr(6, p.size() - 7));
      if (const json* ch = member(node, "children", p))
        for (const json& c : *ch) {
          const long long k = c.get<long long>();
          if (k == self) fail(p + ".children", "node " + std::to_string(k) + " is its own child (node hierarchy has a cycle)");
          if (parent[k] >= 0)
            fail("nodes[" + std::to_string(k) + "]", "is a child of both nodes[" + std::to_string(parent[k]) + "] and nodes[" +
                                                         std::to_string(self) + "]");
          parent[k] = self;
        }
    });
    for (size_t start = 0; start < n; ++start) {
      size_t steps = 0;
      for (long long v = parent[start]; v >= 0; v = parent[v])
        if (++steps > n || v == static_cast<long long>(start))
          fail("nodes[" + std::to_string(start) + "]", "node hierarchy has a cycle (nodes[" + std::to_string(start) +
                                                          "] is its own ancestor)");
    }
    each("scenes", [&](const json& s, const std::string& p) {
      if (const json* roots = member(s, "nodes", p))
        for (const json& r : *roots)
          if (parent[r.get<long long>()] >= 0)
            fail(p + ".nodes", "nodes[" + std::to_string(r.get<long long>()) + "] is not a root node (child of nodes[" +
                                   std::to_string(parent[r.get<long long>()]) + "])");
    });
  }

  const fs::path& file_;
  const json& doc_;
  std::map<std::string, size_t> count_;
};

}  // namespace

void check_gltf_json(const fs::path& file, const json& doc) { Checker(file, doc).run(); }

}  // namespace io::detail
