// glTF 2.0 reader: strict JSON checks (nlohmann), loading via tinygltf with a file-system
// sandbox, our own accessor decoding (strides, normalization, sparse) and Draco decoding.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

#include "texture/io/gltf_primitives.h"
#include "texture/io/read_regular_file.h"
#include "texture/io/readers.h"

namespace io::detail {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// ---- URIs -----------------------------------------------------------------------------

std::string percent_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// The folder-relative path of a URI, or an InvalidInput when it could leave the folder.
fs::path safe_relative_path(const fs::path& file, const std::string& uri, const std::string& where) {
  const std::string decoded = percent_decode(uri);
  const size_t colon = decoded.find(':');
  const size_t slash = decoded.find_first_of("/\\");
  if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
    invalid(file, where + ": URI '" + uri + "' has a scheme or drive; only relative paths inside the asset folder are allowed");
  if (decoded.empty()) invalid(file, where + ": empty URI");
  if (decoded[0] == '/' || decoded[0] == '\\')
    invalid(file, where + ": URI '" + uri + "' is an absolute path; only relative paths inside the asset folder are allowed");
  if (decoded.find('\0') != std::string::npos) invalid(file, where + ": URI contains a NUL character");
  std::string component;
  for (size_t i = 0; i <= decoded.size(); ++i) {
    if (i == decoded.size() || decoded[i] == '/' || decoded[i] == '\\') {
      if (component == "..")
        invalid(file, where + ": URI '" + uri + "' contains '..'; it may not leave the asset folder");
      component.clear();
    } else {
      component += decoded[i];
    }
  }
  return fs::path(decoded);
}

struct Sandbox {
  fs::path folder;  // canonical asset folder
  std::string base;  // the base_dir string given to tinygltf
};

// Maps a path tinygltf asks for to a file inside the folder, or empty when it lies outside.
fs::path sandboxed(const std::string& requested, const Sandbox& box) {
  if (box.base.empty() || requested.compare(0, box.base.size(), box.base) != 0) return {};
  std::string rest = requested.substr(box.base.size());
  while (!rest.empty() && (rest[0] == '/' || rest[0] == '\\')) rest.erase(0, 1);
  fs::path target = box.folder / fs::path(percent_decode(rest));
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(target, ec);
  if (ec) return {};
  const auto [end, unused] = std::mismatch(box.folder.begin(), box.folder.end(), canonical.begin(), canonical.end());
  (void)unused;
  if (end != box.folder.end()) return {};  // resolves (e.g. through a symlink) outside the folder
  return canonical;
}

bool fs_exists(const std::string& path, void* user) {
  const fs::path p = sandboxed(path, *static_cast<Sandbox*>(user));
  std::error_code ec;
  return !p.empty() && fs::is_regular_file(p, ec);
}
std::string fs_expand(const std::string& path, void*) { return path; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  const fs::path p = sandboxed(path, *static_cast<Sandbox*>(user));
  if (p.empty()) {
    if (err) *err += "refusing to read outside the asset folder: " + path + "\n";
    return false;
  }
  ReadFileResult r = read_regular_file(p);
  if (r.status != ReadFileStatus::kOk) {
    if (err) *err += "cannot read " + p.string() + ": " + r.message + "\n";
    return false;
  }
  *out = std::move(r.bytes);
  return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not allowed while loading\n";
  return false;
}

// Keeps images encoded (no decoding at load): the writer embeds the bytes as they are.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

const std::set<std::string>& supported_required_extensions() {
  static const std::set<std::string> s = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_materials_unlit",
                                          "KHR_materials_pbrSpecularGlossiness", "KHR_texture_basisu",
                                          "EXT_texture_webp", "KHR_lights_punctual", "KHR_materials_emissive_strength",
                                          "KHR_materials_clearcoat", "KHR_materials_transmission",
                                          "KHR_materials_volume", "KHR_materials_ior", "KHR_materials_specular",
                                          "KHR_materials_sheen", "KHR_materials_iridescence",
                                          "KHR_materials_anisotropy", "KHR_materials_variants"};
  return s;
}

// The JSON text of a .gltf or .glb file, and for a GLB the size its BIN chunk declares.
struct GltfText {
  bool binary = false;
  std::string text;
  size_t bin_chunk = 0;
};
GltfText gltf_text(const fs::path& file, const std::vector<unsigned char>& bytes) {
  GltfText out;
  out.binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  std::string& text = out.text;
  size_t& bin_chunk = out.bin_chunk;
  if (out.binary) {
    auto u32 = [&](size_t at) {
      uint32_t v;
      std::memcpy(&v, bytes.data() + at, 4);
      return v;
    };
    if (bytes.size() < 20) invalid(file, "GLB header truncated (" + std::to_string(bytes.size()) + " bytes)");
    if (u32(4) != 2) invalid(file, "GLB version " + std::to_string(u32(4)) + ", expected 2");
    if (u32(8) > bytes.size())
      invalid(file, "GLB header length " + std::to_string(u32(8)) + " exceeds the file size " + std::to_string(bytes.size()));
    const uint32_t json_len = u32(12);
    if (u32(16) != 0x4E4F534Au) invalid(file, "GLB first chunk is not JSON");
    if (20ull + json_len > bytes.size()) invalid(file, "GLB JSON chunk length " + std::to_string(json_len) + " exceeds the file");
    text.assign(bytes.begin() + 20, bytes.begin() + 20 + json_len);
    const size_t next = 20ull + ((json_len + 3u) & ~3u);
    if (next + 8 <= bytes.size()) bin_chunk = u32(next);
  } else {
    text = decode_text(bytes);
  }
  return out;
}

// The document, its depth checked before any parser recurses, then its types and references.
json parse_document(const fs::path& file, const std::string& text, const LoadOptions& options) {
  check_json_depth(file, text, options.max_json_depth);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    invalid(file, std::string("JSON syntax error: ") + e.what());
  } catch (const json::out_of_range& e) {  // a number beyond double's range
    invalid(file, std::string("JSON number out of range: ") + e.what());
  }
  check_gltf_json(file, doc);
  return doc;
}

// The required extensions, each one supported (Draco only when decoding is on); true in
// quantization when KHR_mesh_quantization is declared (integer positions are then valid).
std::set<std::string> required_extensions(const fs::path& file, const json& doc, const LoadOptions& options,
                                          bool& quantization) {
  std::set<std::string> required;
  if (doc.contains("extensionsRequired"))
    for (const json& e : doc["extensionsRequired"]) required.insert(e.get<std::string>());
  for (const std::string& e : required) {
    if (e == "KHR_draco_mesh_compression") {
      if (!options.draco) invalid(file, "required extension KHR_draco_mesh_compression not supported (Draco decoding is off)");
      continue;
    }
    if (!supported_required_extensions().count(e)) invalid(file, "required extension " + e + " not supported");
  }
  quantization = false;
  if (doc.contains("extensionsUsed"))
    for (const json& e : doc["extensionsUsed"]) {
      if (e == "EXT_meshopt_compression") invalid(file, "extension EXT_meshopt_compression not supported");
      quantization |= e == "KHR_mesh_quantization";
    }
  return required;
}

// URIs: checked and resolved before tinygltf opens anything, so missing files are named and
// nothing outside the folder is read. Returns the model's folder.
fs::path resolve_uris(const fs::path& file, const json& doc, const GltfText& in, const LoadOptions& options,
                      ReadResult& read) {
  const bool binary = in.binary;
  const size_t bin_chunk = in.bin_chunk;
  const fs::path folder = fs::weakly_canonical(fs::absolute(file).parent_path());
  for (const char* top : {"buffers", "images"}) {
    if (!doc.contains(top)) continue;
    for (size_t i = 0; i < doc[top].size(); ++i) {
      const json& item = doc[top][i];
      const std::string where = std::string(top) + "[" + std::to_string(i) + "].uri";
      if (!item.contains("uri")) {
        if (std::string(top) == "buffers" && (i != 0 || !binary))
          invalid(file, std::string(top) + "[" + std::to_string(i) + "]: no uri (only the first buffer of a GLB may omit it)");
        continue;
      }
      const std::string uri = item["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) {
        if (uri.find(";base64,") == std::string::npos) invalid(file, where + ": data URI is not base64");
        continue;
      }
      if (!options.side_files)
        invalid(file, where + ": '" + uri + "' names a file beside the model, which a stream does not have "
                      "(send a .glb, or a .gltf with data: URIs)");
      const fs::path rel = safe_relative_path(file, uri, where);
      std::error_code ec;
      if (!fs::is_regular_file(folder / rel, ec))
        io_error(file, where + ": file '" + rel.string() + "' not found in " + folder.string());
      read.side_files.push_back(folder / rel);
    }
  }
  if (binary && doc.contains("buffers") && !doc["buffers"].empty() && !doc["buffers"][0].contains("uri")) {
    const long long need = doc["buffers"][0]["byteLength"].get<long long>();
    if (static_cast<long long>(bin_chunk) < need)
      invalid(file, "buffers[0].byteLength = " + std::to_string(need) + " but the GLB BIN chunk has " +
                        std::to_string(bin_chunk) + " bytes");
  }

  return folder;
}

// tinygltf's model of the document, its files read only inside folder. tinygltf 2.7 refuses
// index accessors without a bufferView (Draco, zero-filled): it gets a copy without those
// "indices", restored afterwards.
std::shared_ptr<tinygltf::Model> load_model(const fs::path& file, const std::vector<unsigned char>& bytes,
                                            const GltfText& in, const json& doc, bool repaired, const fs::path& folder) {
  const bool binary = in.binary;
  const std::string& text = in.text;
  auto model = std::make_shared<tinygltf::Model>();
  tinygltf::TinyGLTF loader;
  Sandbox box{folder, folder.string()};
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &box});
  loader.SetImageLoader(&keep_image_bytes, nullptr);
  json for_tinygltf = doc;
  std::vector<std::tuple<size_t, size_t, int>> hidden_indices;
  if (for_tinygltf.contains("meshes"))
    for (size_t m = 0; m < for_tinygltf["meshes"].size(); ++m) {
      json& prims = for_tinygltf["meshes"][m]["primitives"];
      for (size_t p = 0; p < prims.size(); ++p)
        if (prims[p].contains("indices")) {
          const int a = prims[p]["indices"].get<int>();
          if (!doc.at("accessors")[a].contains("bufferView")) {
            hidden_indices.emplace_back(m, p, a);
            prims[p].erase("indices");
          }
        }
    }
  std::string err, warn;
  bool ok = false;
  if (binary) {
    std::vector<unsigned char> glb = bytes;
    if (!hidden_indices.empty() || repaired) {  // rebuild the GLB with the edited JSON chunk
      std::string t = for_tinygltf.dump();
      t.resize((t.size() + 3) / 4 * 4, ' ');
      const size_t old_json = 20ull + ((text.size() + 3) & ~size_t{3});
      glb.assign(bytes.begin(), bytes.begin() + 20);
      glb.insert(glb.end(), t.begin(), t.end());
      glb.insert(glb.end(), bytes.begin() + std::min(old_json, bytes.size()), bytes.end());
      const uint32_t total = static_cast<uint32_t>(glb.size()), json_len = static_cast<uint32_t>(t.size());
      std::memcpy(glb.data() + 8, &total, 4);
      std::memcpy(glb.data() + 12, &json_len, 4);
    }
    ok = loader.LoadBinaryFromMemory(model.get(), &err, &warn, glb.data(), static_cast<unsigned>(glb.size()), box.base);
  } else {
    const std::string t = hidden_indices.empty() && !repaired ? text : for_tinygltf.dump();
    ok = loader.LoadASCIIFromString(model.get(), &err, &warn, t.data(), static_cast<unsigned>(t.size()), box.base);
  }
  if (ok)
    for (const auto& [m, p, a] : hidden_indices) model->meshes[m].primitives[p].indices = a;
  if (!ok) {
    while (!err.empty() && err.back() == '\n') err.pop_back();
    invalid(file, "tinygltf: " + (err.empty() ? std::string("load failed") : err));
  }
  return model;
}

// Buffers as long as declared and every referenced image read.
void check_loaded_data(const fs::path& file, const tinygltf::Model& m, const json& j) {
  for (size_t i = 0; i < m.buffers.size(); ++i)
    if (m.buffers[i].data.size() < j["buffers"][i]["byteLength"].get<size_t>())
      invalid(file, "buffers[" + std::to_string(i) + "]: " + std::to_string(m.buffers[i].data.size()) +
                        " bytes, but byteLength is " + j["buffers"][i]["byteLength"].dump());
  for (size_t i = 0; i < m.images.size(); ++i)
    if (j["images"][i].contains("uri") && m.images[i].image.empty()) io_error(file, "images[" + std::to_string(i) + "]: image data could not be read");
}

// Meshes of the default scene, in node order (each mesh once), iteratively: (mesh, first node).
std::vector<std::pair<int, int>> scene_meshes(const fs::path& file, const tinygltf::Model& gltf, const json& j,
                                              ReadResult& read) {
  const tinygltf::Model* model = &gltf;
  std::vector<std::pair<int, int>> meshes;  // (mesh, first node)
  std::vector<bool> mesh_seen(model->meshes.size(), false);
  if (model->scenes.empty()) {
    if (j.contains("scene")) invalid(file, "scene: refers to a scene, but there are no scenes");
    for (size_t m = 0; m < model->meshes.size(); ++m) meshes.emplace_back(static_cast<int>(m), -1);
    if (!meshes.empty()) read.warnings.push_back("no scenes: loading all " + std::to_string(meshes.size()) + " meshes");
  } else {
    const int scene = j.contains("scene") ? j["scene"].get<int>() : 0;
    std::vector<int> stack(model->scenes[scene].nodes.rbegin(), model->scenes[scene].nodes.rend());
    std::vector<bool> visited(model->nodes.size(), false);
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      if (visited[n]) continue;  // the checker refuses cycles; this keeps the walk finite regardless
      visited[n] = true;
      const tinygltf::Node& node = model->nodes[n];
      if (node.mesh >= 0 && !mesh_seen[node.mesh]) {
        mesh_seen[node.mesh] = true;
        meshes.emplace_back(node.mesh, n);
      }
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back(*it);
    }
    if (meshes.empty()) {
      if (model->meshes.empty()) read.no_faces_reason = "no meshes";
      else read.no_faces_reason = "no node of scene " + std::to_string(scene) + " has a mesh";
      if (model->scenes[scene].nodes.empty()) read.no_faces_reason = "scene " + std::to_string(scene) + " has no nodes: nothing to texture";
    }
  }

  return meshes;
}

}  // namespace

ReadResult read_gltf(const fs::path& file, const std::vector<unsigned char>& bytes, const LoadOptions& options) {
  const GltfText in = gltf_text(file, bytes);
  json doc = parse_document(file, in.text, options);
  auto source = std::make_shared<SourceData>();
  source->is_gltf = true;
  ReadResult read;
  const bool repaired = repair_gltf_json(doc, read.warnings);
  bool quantization = false;
  const std::set<std::string> required = required_extensions(file, doc, options, quantization);
  const fs::path folder = resolve_uris(file, doc, in, options, read);
  std::shared_ptr<tinygltf::Model> model = load_model(file, bytes, in, doc, repaired, folder);
  source->json = std::move(doc);
  const json& j = source->json;
  check_loaded_data(file, *model, j);
  for (const tinygltf::Material& m : model->materials) read.materials.push_back(m.name);

  const std::vector<std::pair<int, int>> meshes = scene_meshes(file, *model, j, read);
  read_primitives({file, options, *model, j, required, quantization, bytes.size()}, meshes, read);
  read.source = source;
  source->gltf = model;
  read.document = std::shared_ptr<const void>(model, model.get());
  return read;
}

}  // namespace io::detail
