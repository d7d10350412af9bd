// glTF 2.0 reader: strict JSON checks (nlohmann), loading via tinygltf with a file-system
// sandbox, our own accessor decoding (strides, normalization, sparse) and Draco decoding.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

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

// ---- Accessors -------------------------------------------------------------------------

class AccessorReader {
 public:
  // budget: bytes all decoded accessors may take together (see kBytesPerInputByte).
  AccessorReader(const fs::path& file, const tinygltf::Model& model, size_t budget)
      : file_(file), model_(model), budget_(budget) {}

  // Dense bytes of accessor a (count x element), strides resolved, sparse applied.
  AttributeData raw(int a, const std::string& where) const {
    const tinygltf::Accessor& acc = model_.accessors.at(a);
    const std::string ap = where + " (accessors[" + std::to_string(a) + "])";
    AttributeData out;
    out.component_type = acc.componentType;
    out.num_components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type));
    out.normalized = acc.normalized;
    const int elem = out.element_size();
    if (elem <= 0 || out.num_components > 4) invalid(file_, ap + ": unsupported accessor type for vertex data");
    const size_t count = acc.count;
    if (acc.bufferView >= 0) {
      const tinygltf::BufferView& bv = model_.bufferViews.at(acc.bufferView);
      if (bv.byteStride != 0 && bv.byteStride < static_cast<size_t>(elem))
        invalid(file_, ap + ": bufferViews[" + std::to_string(acc.bufferView) + "].byteStride " +
                           std::to_string(bv.byteStride) + " is smaller than the element (" + std::to_string(elem) +
                           " bytes): elements would overlap");
      const size_t stride = bv.byteStride ? bv.byteStride : elem;
      if (count > 0 && (count - 1 > bv.byteLength / stride || acc.byteOffset + stride * (count - 1) + elem > bv.byteLength))
        invalid(file_, ap + ": " + std::to_string(count) + " elements of " + std::to_string(elem) + " bytes (stride " +
                           std::to_string(stride) + ", offset " + std::to_string(acc.byteOffset) + ") exceed bufferViews[" +
                           std::to_string(acc.bufferView) + "].byteLength = " + std::to_string(bv.byteLength));
    }
    // Checked before allocating: a bogus count (accessors without a bufferView are
    // zero-filled, so a 1 KB file can ask for gigabytes) is refused from the budget.
    if (count > (budget_ - used_) / elem)
      invalid(file_, ap + ": count " + std::to_string(count) + " (" + std::to_string(count * elem) +
                         " bytes) exceeds the memory budget for this input (" + std::to_string(budget_) +
                         " bytes for all accessors: 20 x the input's size + 200 MB)");
    used_ += count * elem;
    out.bytes.assign(count * elem, 0);
    if (acc.bufferView >= 0) {
      const tinygltf::BufferView& bv = model_.bufferViews.at(acc.bufferView);
      const std::vector<unsigned char>& buf = model_.buffers.at(bv.buffer).data;
      const size_t stride = bv.byteStride ? bv.byteStride : elem;
      if (bv.byteOffset + bv.byteLength > buf.size())
        invalid(file_, ap + ": bufferViews[" + std::to_string(acc.bufferView) + "] ends at byte " +
                           std::to_string(bv.byteOffset + bv.byteLength) + ", past the end of its buffer (" +
                           std::to_string(buf.size()) + " bytes)");
      if (count > 0 && acc.byteOffset + stride * (count - 1) + elem > bv.byteLength)
        invalid(file_, ap + ": " + std::to_string(count) + " elements of " + std::to_string(elem) + " bytes (stride " +
                           std::to_string(stride) + ", offset " + std::to_string(acc.byteOffset) + ") exceed bufferViews[" +
                           std::to_string(acc.bufferView) + "].byteLength = " + std::to_string(bv.byteLength));
      const unsigned char* base = buf.data() + bv.byteOffset + acc.byteOffset;
      for (size_t i = 0; i < count; ++i) std::memcpy(out.bytes.data() + i * elem, base + i * stride, elem);
    }
    if (acc.sparse.isSparse) {
      const int n = acc.sparse.count;
      if (n < 0 || static_cast<size_t>(n) > count) invalid(file_, ap + ": sparse.count " + std::to_string(n) + " exceeds count");
      const int ict = acc.sparse.indices.componentType;
      const int isz = component_size(ict);
      if (ict != kUnsignedByte && ict != kUnsignedShort && ict != kUnsignedInt)
        invalid(file_, ap + ": sparse.indices.componentType " + std::to_string(ict) + " is not an unsigned integer type");
      const unsigned char* ind = view(acc.sparse.indices.bufferView, acc.sparse.indices.byteOffset,
                                      static_cast<size_t>(n) * isz, ap + ".sparse.indices");
      const unsigned char* val = view(acc.sparse.values.bufferView, acc.sparse.values.byteOffset,
                                      static_cast<size_t>(n) * elem, ap + ".sparse.values");
      for (int s = 0; s < n; ++s) {
        uint32_t k = 0;
        if (isz == 1) k = ind[s];
        if (isz == 2) { uint16_t v; std::memcpy(&v, ind + 2 * s, 2); k = v; }
        if (isz == 4) std::memcpy(&k, ind + 4 * s, 4);
        if (k >= count) invalid(file_, ap + ": sparse index " + std::to_string(k) + " out of range (count " + std::to_string(count) + ")");
        std::memcpy(out.bytes.data() + static_cast<size_t>(k) * elem, val + static_cast<size_t>(s) * elem, elem);
      }
    }
    return out;
  }

  Eigen::MatrixXd doubles(int a, const std::string& where, int expect_components = 0) const {
    const AttributeData d = raw(a, where);
    if (expect_components && d.num_components != expect_components)
      invalid(file_, where + " (accessors[" + std::to_string(a) + "]): type " + type_name(d.num_components) + ", expected " +
                         type_name(expect_components));
    Eigen::MatrixXd M(d.count(), d.num_components);
    for (int i = 0; i < d.count(); ++i)
      for (int c = 0; c < d.num_components; ++c) M(i, c) = d.value(i, c);
    return M;
  }

  std::vector<uint32_t> indices(int a, const std::string& where) const {
    const AttributeData d = raw(a, where);
    const std::string ap = where + " (accessors[" + std::to_string(a) + "])";
    if (d.num_components != 1) invalid(file_, ap + ": indices must be SCALAR");
    if (d.component_type != kUnsignedByte && d.component_type != kUnsignedShort && d.component_type != kUnsignedInt)
      invalid(file_, ap + ": index componentType " + std::to_string(d.component_type) + " is not an unsigned integer type");
    std::vector<uint32_t> out(d.count());
    for (int i = 0; i < d.count(); ++i) out[i] = static_cast<uint32_t>(d.value(i, 0));
    return out;
  }

 private:
  const unsigned char* view(int bv_index, size_t offset, size_t bytes, const std::string& where) const {
    if (bv_index < 0 || bv_index >= static_cast<int>(model_.bufferViews.size()))
      invalid(file_, where + ": invalid bufferView " + std::to_string(bv_index));
    const tinygltf::BufferView& bv = model_.bufferViews[bv_index];
    const std::vector<unsigned char>& buf = model_.buffers.at(bv.buffer).data;
    if (bv.byteOffset + bv.byteLength > buf.size() || offset + bytes > bv.byteLength)
      invalid(file_, where + ": data exceeds bufferViews[" + std::to_string(bv_index) + "]");
    return buf.data() + bv.byteOffset + offset;
  }

  const fs::path& file_;
  const tinygltf::Model& model_;
  size_t budget_ = 0;
  mutable size_t used_ = 0;  // bytes of the accessors decoded so far
};

// The accessor budget: 20 bytes per byte of input (the file and its buffers) + 200 MB.
size_t accessor_budget(size_t file_bytes, const tinygltf::Model& model) {
  size_t input = file_bytes;
  for (const tinygltf::Buffer& b : model.buffers) input += b.data.size();
  return 20 * input + (size_t{200} << 20);
}

std::string mode_name(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case 3: return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES: return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP: return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN: return "TRIANGLE_FAN";
    default: return "mode " + std::to_string(mode);
  }
}

// Triangles of a TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN index list.
std::vector<std::array<uint32_t, 3>> triangles(const fs::path& file, const std::vector<uint32_t>& idx, int mode,
                                               const std::string& where) {
  std::vector<std::array<uint32_t, 3>> out;
  const size_t n = idx.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0)
      invalid(file, where + ": invalid vertex count for mode TRIANGLES: " + std::to_string(n) + " is not a multiple of 3");
    for (size_t i = 0; i + 2 < n; i += 3) out.push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < n; ++i) {
      if (i % 2 == 0) out.push_back({idx[i], idx[i + 1], idx[i + 2]});
      else out.push_back({idx[i + 1], idx[i], idx[i + 2]});
    }
  } else {
    for (size_t i = 1; i + 1 < n; ++i) out.push_back({idx[0], idx[i], idx[i + 1]});
  }
  return out;
}

// Decodes a KHR_draco_mesh_compression primitive into indices and attributes stored in the
// component types its accessors declare.
void decode_draco(const fs::path& file, const tinygltf::Model& model, const tinygltf::Primitive& prim,
                  const tinygltf::Value& ext, const std::string& where, std::vector<uint32_t>& indices,
                  AttributeList& attributes) {
  const std::string ep = where + ".extensions.KHR_draco_mesh_compression";
  if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsInt() || !ext.Has("attributes") ||
      !ext.Get("attributes").IsObject())
    invalid(file, ep + ": needs an integer bufferView and an attributes object");
  const int bv_index = ext.Get("bufferView").GetNumberAsInt();
  if (bv_index < 0 || bv_index >= static_cast<int>(model.bufferViews.size()))
    invalid(file, ep + ".bufferView: " + std::to_string(bv_index) + " is not a valid index");
  const tinygltf::BufferView& bv = model.bufferViews[bv_index];
  const std::vector<unsigned char>& buf = model.buffers.at(bv.buffer).data;
  if (bv.byteOffset + bv.byteLength > buf.size()) invalid(file, ep + ": bufferView exceeds its buffer");
  draco::DecoderBuffer db;
  db.Init(reinterpret_cast<const char*>(buf.data() + bv.byteOffset), bv.byteLength);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&db);
  if (!decoded.ok()) invalid(file, ep + ": Draco decoding failed: " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  const uint32_t points = mesh->num_points();
  indices.clear();
  indices.reserve(static_cast<size_t>(mesh->num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
    for (int k = 0; k < 3; ++k) indices.push_back(mesh->face(f)[k].value());
  const tinygltf::Value& ids = ext.Get("attributes");
  for (const auto& [name, accessor] : prim.attributes) {
    if (!ids.Has(name)) continue;  // not compressed: read from its accessor by the caller
    const tinygltf::Accessor& acc = model.accessors.at(accessor);
    const tinygltf::Value& id = ids.Get(name);
    if (!id.IsInt()) invalid(file, ep + ".attributes." + name + ": not an integer");
    const draco::PointAttribute* att = mesh->GetAttributeByUniqueId(static_cast<uint32_t>(id.GetNumberAsInt()));
    if (!att) invalid(file, ep + ".attributes." + name + ": Draco attribute id " + std::to_string(id.GetNumberAsInt()) + " not found");
    AttributeData d;
    d.component_type = acc.componentType;
    d.num_components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type));
    d.normalized = acc.normalized;
    if (d.element_size() <= 0 || d.num_components > 4) invalid(file, ep + ": unsupported accessor type for " + name);
    if (acc.count != points)
      invalid(file, where + ": accessor of " + name + " has count " + std::to_string(acc.count) + " but the Draco mesh has " +
                        std::to_string(points) + " points");
    d.bytes.resize(static_cast<size_t>(points) * d.element_size());
    const int8_t nc = static_cast<int8_t>(d.num_components);
    bool ok = true;
    for (uint32_t p = 0; p < points && ok; ++p) {
      unsigned char* dst = d.bytes.data() + static_cast<size_t>(p) * d.element_size();
      const draco::AttributeValueIndex vi = att->mapped_index(draco::PointIndex(p));
      switch (d.component_type) {
        case kFloat: ok = att->ConvertValue<float>(vi, nc, reinterpret_cast<float*>(dst)); break;
        case kByte: ok = att->ConvertValue<int8_t>(vi, nc, reinterpret_cast<int8_t*>(dst)); break;
        case kUnsignedByte: ok = att->ConvertValue<uint8_t>(vi, nc, dst); break;
        case kShort: ok = att->ConvertValue<int16_t>(vi, nc, reinterpret_cast<int16_t*>(dst)); break;
        case kUnsignedShort: ok = att->ConvertValue<uint16_t>(vi, nc, reinterpret_cast<uint16_t*>(dst)); break;
        case kUnsignedInt: ok = att->ConvertValue<uint32_t>(vi, nc, reinterpret_cast<uint32_t*>(dst)); break;
        default: ok = false;
      }
    }
    if (!ok) invalid(file, ep + ": cannot convert Draco attribute " + name);
    attributes.emplace_back(name, std::move(d));
  }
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

}  // namespace

ReadResult read_gltf(const fs::path& file, const LoadOptions& options) {
  const std::vector<unsigned char> bytes = read_file_bytes(file);
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;

  // The JSON text: the whole file, or the GLB's first chunk.
  std::string text;
  size_t bin_chunk = 0;
  if (binary) {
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
  check_json_depth(file, text, options.max_json_depth);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    invalid(file, std::string("JSON syntax error: ") + e.what());
  }
  check_gltf_json(file, doc);

  auto source = std::make_shared<SourceData>();
  source->is_gltf = true;
  ReadResult read;
  const bool repaired = repair_gltf_json(doc, read.warnings);

  // Required extensions.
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
  bool quantization = false;  // KHR_mesh_quantization declared: integer positions are valid
  if (doc.contains("extensionsUsed"))
    for (const json& e : doc["extensionsUsed"]) {
      if (e == "EXT_meshopt_compression") invalid(file, "extension EXT_meshopt_compression not supported");
      quantization |= e == "KHR_mesh_quantization";
    }

  // URIs: check and resolve before tinygltf opens anything, so missing files are named and
  // nothing outside the folder is read.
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

  auto model = std::make_shared<tinygltf::Model>();
  {
    tinygltf::TinyGLTF loader;
    Sandbox box{folder, folder.string()};
    loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &box});
    loader.SetImageLoader(&keep_image_bytes, nullptr);
    // tinygltf 2.7 refuses index accessors without a bufferView (Draco, zero-filled): give it
    // a copy without those "indices" and restore them afterwards.
    json for_tinygltf = doc;
    std::vector<std::tuple<size_t, size_t, int>> hidden_indices;
    if (for_tinygltf.contains("meshes"))
      for (size_t m = 0; m < for_tinygltf["meshes"].size(); ++m) {
        json& prims = for_tinygltf["meshes"][m]["primitives"];
        for (size_t p = 0; p < prims.size(); ++p)
          if (prims[p].contains("indices")) {
            const int a = prims[p]["indices"].get<int>();
            if (!doc["accessors"][a].contains("bufferView")) {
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
  }
  source->json = std::move(doc);
  const json& j = source->json;
  for (size_t i = 0; i < model->buffers.size(); ++i)
    if (model->buffers[i].data.size() < j["buffers"][i]["byteLength"].get<size_t>())
      invalid(file, "buffers[" + std::to_string(i) + "]: " + std::to_string(model->buffers[i].data.size()) +
                        " bytes, but byteLength is " + j["buffers"][i]["byteLength"].dump());
  for (size_t i = 0; i < model->images.size(); ++i)
    if (j["images"][i].contains("uri") && model->images[i].image.empty()) io_error(file, "images[" + std::to_string(i) + "]: image data could not be read");

  for (const tinygltf::Material& m : model->materials) read.materials.push_back(m.name);

  // Meshes of the default scene, in node order (each mesh once), iteratively.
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

  AccessorReader reader(file, *model, accessor_budget(bytes.size(), *model));
  int skipped_non_triangles = 0;
  for (const auto& [m, node] : meshes) {
    const tinygltf::Mesh& mesh = model->meshes[m];
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = mesh.primitives[pi];
      const std::string where = "mesh " + std::to_string(m) + " primitive " + std::to_string(pi);
      const std::string jpath = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(pi) + "]";
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          prim.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        read.warnings.push_back(where + ": mode " + mode_name(prim.mode) + " skipped");
        ++skipped_non_triangles;
        continue;
      }
      auto pos = prim.attributes.find("POSITION");
      if (pos == prim.attributes.end()) {
        read.warnings.push_back(where + ": no POSITION attribute, skipped");
        continue;
      }
      PrimitiveGeometry g;
      g.info.mesh = m;
      g.info.primitive = static_cast<int>(pi);
      g.info.node = node;
      g.info.name = mesh.name;
      g.info.material = prim.material;
      g.where = where;

      std::vector<uint32_t> idx;
      auto draco_ext = prim.extensions.find("KHR_draco_mesh_compression");
      const bool draco = draco_ext != prim.extensions.end() && options.draco;
      if (draco_ext != prim.extensions.end() && !options.draco && required.count("KHR_draco_mesh_compression"))
        invalid(file, where + ": KHR_draco_mesh_compression not supported");
      if (draco) decode_draco(file, *model, prim, draco_ext->second, jpath, idx, g.data.attributes);
      std::set<std::string> decoded;
      for (const auto& a : g.data.attributes) decoded.insert(a.first);
      // Remaining attributes in their accessors, in JSON order.
      const json& jattrs = j["meshes"][m]["primitives"][pi]["attributes"];
      for (auto it = jattrs.begin(); it != jattrs.end(); ++it)
        if (!decoded.count(it.key()))
          g.data.attributes.emplace_back(it.key(), reader.raw(it.value().get<int>(), jpath + ".attributes." + it.key()));
      // Keep the JSON order for Draco-decoded attributes too.
      AttributeList ordered;
      for (auto it = jattrs.begin(); it != jattrs.end(); ++it)
        for (auto& a : g.data.attributes)
          if (a.first == it.key()) ordered.push_back(std::move(a));
      g.data.attributes = std::move(ordered);
      for (auto& [name, a] : g.data.attributes)
        repair_attribute_type(name, quantization, jpath + ".attributes." + name, a, read.warnings);

      int count = -1;
      for (const auto& [name, a] : g.data.attributes) {
        if (count >= 0 && a.count() != count)
          invalid(file, where + ": attribute " + name + " has " + std::to_string(a.count()) + " elements, POSITION " +
                            std::to_string(count));
        if (name == "POSITION") count = a.count();
      }
      for (const auto& [name, a] : g.data.attributes)
        if (a.count() != count)
          invalid(file, where + ": attribute " + name + " has " + std::to_string(a.count()) + " elements, POSITION " +
                            std::to_string(count));
      for (size_t t = 0; t < prim.targets.size(); ++t) {
        AttributeList target;
        for (const auto& [name, acc] : prim.targets[t]) {
          const std::string tpath = jpath + ".targets[" + std::to_string(t) + "]." + name;
          target.emplace_back(name, reader.raw(acc, tpath));
          repair_attribute_type(name, quantization, tpath, target.back().second, read.warnings);
          if (target.back().second.count() != count)
            invalid(file, where + ": morph target " + std::to_string(t) + " " + name + " has " +
                              std::to_string(target.back().second.count()) + " elements, expected " + std::to_string(count));
        }
        g.data.targets.push_back(std::move(target));
      }

      if (!draco) {
        if (prim.indices >= 0) {
          idx = reader.indices(prim.indices, jpath + ".indices");
        } else {
          idx.resize(count);
          for (int i = 0; i < count; ++i) idx[i] = static_cast<uint32_t>(i);
        }
      }
      size_t out_of_range = 0, first_bad = 0;
      for (size_t i = 0; i < idx.size(); ++i)
        if (idx[i] >= static_cast<uint32_t>(count)) {
          if (out_of_range == 0) first_bad = i;
          ++out_of_range;
        }
      if (out_of_range > 0)
        invalid(file, where + ": index " + std::to_string(idx[first_bad]) + " out of range (" + std::to_string(count) +
                          " vertices) at position " + std::to_string(first_bad) + " of the index list; " +
                          std::to_string(out_of_range) + " of " + std::to_string(idx.size()) + " indices out of range");
      const auto tris = triangles(file, idx, prim.mode, where);
      g.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
      for (size_t f = 0; f < tris.size(); ++f)
        for (int k = 0; k < 3; ++k) g.F(static_cast<Eigen::Index>(f), k) = static_cast<int>(tris[f][k]);

      auto to_matrix = [&](const AttributeData& a, int cols) {
        Eigen::MatrixXd M = Eigen::MatrixXd::Zero(a.count(), cols);
        for (int i = 0; i < a.count(); ++i)
          for (int c = 0; c < std::min(cols, a.num_components); ++c) M(i, c) = a.value(i, c);
        return M;
      };
      for (const auto& [name, a] : g.data.attributes) {
        if (name == "POSITION") {
          if (a.num_components != 3) invalid(file, where + ": POSITION is " + type_name(a.num_components) + ", expected VEC3");
          g.V = to_matrix(a, 3);
        } else if (name == "NORMAL" && a.num_components == 3) {
          g.N = to_matrix(a, 3);
        } else if (name == "COLOR_0" && (a.num_components == 3 || a.num_components == 4)) {
          g.C = to_matrix(a, 4);
          if (a.num_components == 3) g.C.col(3).setOnes();
        } else if (name.rfind("TEXCOORD_", 0) == 0 && a.num_components == 2) {
          const int k = std::atoi(name.c_str() + 9);
          if (k >= 0 && k < 16) {
            if (static_cast<int>(g.UV.size()) <= k) g.UV.resize(k + 1);
            g.UV[k] = to_matrix(a, 2);
          }
        }
      }
      read.primitives.push_back(std::move(g));
    }
  }
  if (read.primitives.empty() && skipped_non_triangles > 0)
    read.no_faces_reason = "no triangles: " + std::to_string(skipped_non_triangles) + " point/line primitives skipped";
  read.source = source;
  source->gltf = model;
  read.document = std::shared_ptr<const void>(model, model.get());
  return read;
}

}  // namespace io::detail
