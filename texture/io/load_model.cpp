#include "texture/io/load_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

#include "seams/mesh/errors.h"
#include "texture/io/read_regular_file.h"
#include "texture/io/readers.h"

namespace io {
namespace detail {

int component_size(int component_type) {
  switch (component_type) {
    case kByte:
    case kUnsignedByte: return 1;
    case kShort:
    case kUnsignedShort: return 2;
    case kUnsignedInt:
    case kFloat: return 4;
    default: return 0;
  }
}

int type_components(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

std::string type_name(int num_components) {
  switch (num_components) {
    case 1: return "SCALAR";
    case 2: return "VEC2";
    case 3: return "VEC3";
    case 4: return "VEC4";
    default: return "SCALAR";
  }
}

namespace {

// A stored integer component as glTF defines it: normalized ones mapped to [-1,1] (signed)
// or [0,1] (unsigned).
template <class T>
double integer_value(const unsigned char* p, bool normalized) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  constexpr double max = std::numeric_limits<T>::max();
  if (!normalized) return v;
  if constexpr (std::is_signed_v<T>) return std::max(v / max, -1.0);
  else return v / max;
}

}  // namespace

double AttributeData::value(int i, int c) const {
  const unsigned char* p = bytes.data() + static_cast<size_t>(i) * element_size() +
                           static_cast<size_t>(c) * component_size(component_type);
  switch (component_type) {
    case kByte: return integer_value<int8_t>(p, normalized);
    case kUnsignedByte: return integer_value<uint8_t>(p, normalized);
    case kShort: return integer_value<int16_t>(p, normalized);
    case kUnsignedShort: return integer_value<uint16_t>(p, normalized);
    case kUnsignedInt: return integer_value<uint32_t>(p, normalized);
    case kFloat: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: return 0.0;
  }
}

std::string message(const std::filesystem::path& file, const std::string& what) {
  return file.filename().string() + ": " + what;
}

void invalid(const std::filesystem::path& file, const std::string& what) {
  throw mesh::InvalidInput(message(file, what));
}

void io_error(const std::filesystem::path& file, const std::string& what) {
  throw mesh::IoError(message(file, what));
}

std::vector<unsigned char> read_file_bytes(const std::filesystem::path& file) {
  ReadFileResult r = read_regular_file(file);
  if (r.status == ReadFileStatus::kNotFound) io_error(file, "file not found: " + file.string());
  if (r.status != ReadFileStatus::kOk) io_error(file, "cannot read " + file.string() + ": " + r.message);
  return std::move(r.bytes);
}

namespace {

void append_utf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

}  // namespace

std::string decode_text(const std::vector<unsigned char>& bytes) {
  const size_t n = bytes.size();
  if (n >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF)
    return std::string(bytes.begin() + 3, bytes.end());
  const bool le = n >= 2 && bytes[0] == 0xFF && bytes[1] == 0xFE;
  const bool be = n >= 2 && bytes[0] == 0xFE && bytes[1] == 0xFF;
  if (!le && !be) return std::string(bytes.begin(), bytes.end());
  std::string out;
  out.reserve(n / 2);
  auto unit = [&](size_t i) -> uint32_t {
    return le ? (bytes[i] | (bytes[i + 1] << 8)) : ((bytes[i] << 8) | bytes[i + 1]);
  };
  for (size_t i = 2; i + 1 < n; i += 2) {
    uint32_t cp = unit(i);
    if (cp >= 0xD800 && cp < 0xDC00 && i + 3 < n) {
      const uint32_t lo = unit(i + 2);
      if (lo >= 0xDC00 && lo < 0xE000) {
        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        i += 2;
      }
    }
    append_utf8(out, cp);
  }
  return out;
}

namespace {

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

AttributeData float_attribute(const Eigen::MatrixXd& M) {
  AttributeData a;
  a.component_type = kFloat;
  a.num_components = static_cast<int>(M.cols());
  a.bytes.resize(static_cast<size_t>(M.rows()) * M.cols() * 4);
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index c = 0; c < M.cols(); ++c) {
      const float v = static_cast<float>(M(i, c));
      std::memcpy(a.bytes.data() + (static_cast<size_t>(i) * M.cols() + c) * 4, &v, 4);
    }
  return a;
}

// OBJ/PLY/OFF: a glTF document with one node and one mesh, one accessor-less primitive per
// loaded primitive (write_gltf fills them), and materials from the names (and OBJ colours).
void synthesize_document(const std::filesystem::path& file, ReadResult& read, SourceData& source) {
  using nlohmann::json;
  const std::string stem = file.stem().string();
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "texflat"}}},
              {"scene", 0},
              {"scenes", json::array({json{{"nodes", json::array({0})}}})},
              {"nodes", json::array({json{{"mesh", 0}, {"name", stem}}})}};
  json prims = json::array();
  for (const PrimitiveGeometry& p : read.primitives) {
    json prim = {{"attributes", json::object()}};
    if (p.info.material >= 0) prim["material"] = p.info.material;
    if (!p.info.name.empty()) prim["extras"] = {{"name", p.info.name}};
    prims.push_back(prim);
  }
  doc["meshes"] = json::array({json{{"name", stem}, {"primitives", prims}}});
  if (!read.materials.empty()) {
    json mats = json::array();
    for (size_t m = 0; m < read.materials.size(); ++m) {
      Eigen::Vector4d color(0.8, 0.8, 0.8, 1.0);
      if (m < read.material_colors.size()) color = read.material_colors[m];
      json pbr = {{"baseColorFactor", {color[0], color[1], color[2], color[3]}},
                  {"metallicFactor", 0.0},
                  {"roughnessFactor", 1.0}};
      json mat = {{"pbrMetallicRoughness", pbr}};
      if (!read.materials[m].empty()) mat["name"] = read.materials[m];
      if (color[3] < 1.0) mat["alphaMode"] = "BLEND";
      mats.push_back(mat);
    }
    doc["materials"] = mats;
  }
  source.json = std::move(doc);
  for (PrimitiveGeometry& p : read.primitives) {
    PrimitiveData d;
    d.attributes.emplace_back("POSITION", float_attribute(p.V));
    if (p.N.rows()) d.attributes.emplace_back("NORMAL", float_attribute(p.N));
    for (size_t k = 0; k < p.UV.size(); ++k)
      if (p.UV[k].rows()) d.attributes.emplace_back("TEXCOORD_" + std::to_string(k), float_attribute(p.UV[k]));
    if (p.C.rows()) d.attributes.emplace_back("COLOR_0", float_attribute(p.C));
    p.data = std::move(d);
  }
}

std::string format_vertex(const Eigen::MatrixXd& V, int v) {
  std::ostringstream s;
  s << "(" << V(v, 0) << ", " << V(v, 1) << ", " << V(v, 2) << ")";
  return s.str();
}

}  // namespace
}  // namespace detail

namespace detail {
namespace {

bool supported(const std::string& ext) {
  return ext == ".gltf" || ext == ".glb" || ext == ".obj" || ext == ".ply" || ext == ".off";
}

// The reader of format `ext` (supported: ".obj", ...) on the whole input.
Model load_bytes(const std::filesystem::path& file, const std::string& ext, const std::vector<unsigned char>& bytes,
                 const LoadOptions& options) {
  ReadResult read;
  if (ext == ".gltf" || ext == ".glb") read = read_gltf(file, bytes, options);
  else if (ext == ".obj") read = read_obj(file, bytes, options);
  else if (ext == ".ply") read = read_ply(file, bytes);
  else read = read_off(file, bytes);
  return model_from_read(file, read);
}

}  // namespace
}  // namespace detail

Model load_model(const std::filesystem::path& file, const LoadOptions& options) {
  using namespace detail;
  const std::string ext = lower_extension(file);
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) io_error(file, "file not found: " + file.string());
  if (!std::filesystem::is_regular_file(file, ec)) io_error(file, "not a regular file: " + file.string());
  if (std::filesystem::file_size(file, ec) == 0) invalid(file, "empty file (0 bytes)");
  if (!supported(ext))
    invalid(file, "unsupported file extension '" + file.extension().string() +
                      "' (expected .gltf, .glb, .obj, .ply or .off)");
  return load_bytes(file, ext, read_file_bytes(file), options);
}

Model load_model_from_bytes(const std::vector<unsigned char>& bytes, const std::string& format, const std::string& name,
                            const LoadOptions& options) {
  using namespace detail;
  if (!supported("." + format))
    invalid(name, "unknown format '" + format + "' (expected gltf, glb, obj, ply or off)");
  if (bytes.empty()) invalid(name, "empty input (0 bytes)");
  return load_bytes(name, "." + format, bytes, options);
}

namespace detail {

namespace {

// Refuses used vertices with non-finite coordinates, then finite ones beyond the float
// range: glTF stores floats, so 1e39 would become Inf in the output.
void check_positions(const std::filesystem::path& file, const PrimitiveGeometry& p, const std::vector<bool>& used) {
  for (const bool finite_check : {true, false}) {
    int bad = 0, first_bad = -1;
    for (int v = 0; v < static_cast<int>(p.V.rows()); ++v) {
      const bool wrong = finite_check ? !p.V.row(v).allFinite()
                                      : p.V.row(v).cwiseAbs().maxCoeff() > std::numeric_limits<float>::max();
      if (used[v] && wrong) {
        if (first_bad < 0) first_bad = v;
        ++bad;
      }
    }
    if (bad == 0) continue;
    const int shown = p.file_vertex.empty() ? first_bad : p.file_vertex[first_bad];
    invalid(file, p.where + (finite_check ? ": non-finite vertex coordinates: vertex "
                                          : ": vertex coordinates beyond the float range of glTF (3.4e38): vertex ") +
                      std::to_string(shown) + " = " + format_vertex(p.V, first_bad) + " (" + std::to_string(bad) +
                      (finite_check ? " non-finite" : " such") + " vertices used by faces)");
  }
}

}  // namespace

Model model_from_read(const std::filesystem::path& file, ReadResult& read) {
  // Shared validation: index range, finite float-range positions of used vertices, at least one face.
  std::vector<PrimitiveGeometry> kept;
  for (PrimitiveGeometry& p : read.primitives) {
    const int nv = static_cast<int>(p.V.rows());
    for (int f = 0; f < p.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (p.F(f, k) < 0 || p.F(f, k) >= nv)
          invalid(file, p.where + ": triangle " + std::to_string(f) + " uses index " + std::to_string(p.F(f, k)) +
                            ", out of range (" + std::to_string(nv) + " vertices)");
    if (p.F.rows() == 0) {
      read.warnings.push_back(p.where + ": no triangles, skipped");
      continue;
    }
    std::vector<bool> used(nv, false);
    for (int f = 0; f < p.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) used[p.F(f, k)] = true;
    check_positions(file, p, used);
    kept.push_back(std::move(p));
  }
  read.primitives = std::move(kept);
  if (read.primitives.empty())
    invalid(file, "no faces" + (read.no_faces_reason.empty() ? std::string() : " (" + read.no_faces_reason + ")"));

  std::shared_ptr<SourceData> source = read.source ? read.source : std::make_shared<SourceData>();
  if (!source->is_gltf) synthesize_document(file, read, *source);

  Model model;
  model.source = file;
  model.input_files.push_back(file);
  model.input_files.insert(model.input_files.end(), read.side_files.begin(), read.side_files.end());
  model.materials = read.materials;
  for (const std::string& w : read.warnings) model.warnings.push_back(message(file, w));
  model.document = read.document;
  int nv = 0, nf = 0, uv_sets = 0;
  bool has_n = false, has_c = false;
  for (const PrimitiveGeometry& p : read.primitives) {
    nv += static_cast<int>(p.V.rows());
    nf += static_cast<int>(p.F.rows());
    has_n |= p.N.rows() > 0;
    has_c |= p.C.rows() > 0;
    for (size_t k = 0; k < p.UV.size(); ++k)
      if (p.UV[k].rows()) uv_sets = std::max(uv_sets, static_cast<int>(k) + 1);
  }
  mesh::TriMesh& mesh = model.mesh;
  mesh.V.resize(nv, 3);
  mesh.F.resize(nf, 3);
  mesh.face_primitive.resize(nf);
  if (has_n) mesh.N = Eigen::MatrixXd::Zero(nv, 3);
  if (has_c) mesh.C = Eigen::MatrixXd::Zero(nv, 4);
  mesh.UV.assign(uv_sets, Eigen::MatrixXd::Zero(nv, 2));
  int v0 = 0, f0 = 0;
  for (size_t i = 0; i < read.primitives.size(); ++i) {
    PrimitiveGeometry& p = read.primitives[i];
    const int pv = static_cast<int>(p.V.rows()), pf = static_cast<int>(p.F.rows());
    mesh.V.middleRows(v0, pv) = p.V;
    mesh.F.middleRows(f0, pf) = p.F.array() + v0;
    mesh.face_primitive.segment(f0, pf).setConstant(static_cast<int>(i));
    if (p.N.rows()) mesh.N.middleRows(v0, pv) = p.N;
    if (p.C.rows()) mesh.C.middleRows(v0, pv) = p.C;
    for (size_t k = 0; k < p.UV.size(); ++k)
      if (p.UV[k].rows()) mesh.UV[k].middleRows(v0, pv) = p.UV[k];
    PrimitiveInfo info = p.info;
    info.first_vertex = v0;
    info.num_vertices = pv;
    info.first_face = f0;
    info.num_faces = pf;
    info.has_texcoord0 = !p.UV.empty() && p.UV[0].rows() > 0;
    model.primitives.push_back(info);
    source->primitives.push_back(std::move(p.data));
    v0 += pv;
    f0 += pf;
  }
  model.writer_data = source;
  return model;
}

}  // namespace detail

Model model_from_mesh(const mesh::TriMesh& mesh, const std::string& name) {
  detail::ReadResult read;
  detail::PrimitiveGeometry p;
  p.info.mesh = 0;
  p.info.primitive = 0;
  p.info.name = name;
  p.V = mesh.V;
  p.F = mesh.F;
  p.N = mesh.N;
  p.C = mesh.C;
  p.UV = mesh.UV;
  p.where = "mesh 0 primitive 0";
  read.primitives.push_back(std::move(p));
  return detail::model_from_read(name + ".off", read);
}

}  // namespace io
