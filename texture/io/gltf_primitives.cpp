#include "texture/io/gltf_primitives.h"

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

namespace io::detail {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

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

// The document and its accessor reader, for one primitive's steps.
struct PrimitiveContext : GltfDocument {
  AccessorReader* reader;
};


// A primitive's attributes, Draco-decoded or from their accessors, in JSON order, their types
// repaired where the reader documents it; a Draco primitive's indices go to idx. Returns
// whether it was Draco-decoded.
bool primitive_attributes(const PrimitiveContext& ctx, const tinygltf::Primitive& prim, int m, size_t pi,
                          const std::string& where, const std::string& jpath, std::vector<uint32_t>& idx,
                          PrimitiveGeometry& g, ReadResult& read) {
  const fs::path& file = ctx.file;
  const LoadOptions& options = ctx.options;
  const tinygltf::Model* model = &ctx.gltf;
  const json& j = ctx.j;
  AccessorReader& reader = *ctx.reader;
  auto draco_ext = prim.extensions.find("KHR_draco_mesh_compression");
  const bool draco = draco_ext != prim.extensions.end() && options.draco;
  if (draco_ext != prim.extensions.end() && !options.draco && ctx.required.count("KHR_draco_mesh_compression"))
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
    repair_attribute_type(name, ctx.quantization, jpath + ".attributes." + name, a, read.warnings);

  return draco;
}

// The primitive's vertex count: POSITION's, which every attribute must have.
int vertex_count(const fs::path& file, const std::string& where, const PrimitiveGeometry& g) {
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
  return count;
}

// The primitive's morph targets, each attribute as many elements as the vertices.
void morph_targets(const PrimitiveContext& ctx, const tinygltf::Primitive& prim, const std::string& where,
                   const std::string& jpath, int count, PrimitiveGeometry& g, ReadResult& read) {
  const fs::path& file = ctx.file;
  AccessorReader& reader = *ctx.reader;
  for (size_t t = 0; t < prim.targets.size(); ++t) {
    AttributeList target;
    for (const auto& [name, acc] : prim.targets[t]) {
      const std::string tpath = jpath + ".targets[" + std::to_string(t) + "]." + name;
      target.emplace_back(name, reader.raw(acc, tpath));
      repair_attribute_type(name, ctx.quantization, tpath, target.back().second, read.warnings);
      if (target.back().second.count() != count)
        invalid(file, where + ": morph target " + std::to_string(t) + " " + name + " has " +
                          std::to_string(target.back().second.count()) + " elements, expected " + std::to_string(count));
    }
    g.data.targets.push_back(std::move(target));
  }

}

// The primitive's triangles from its indices (or 0..count-1), every index checked.
void primitive_faces(const PrimitiveContext& ctx, const tinygltf::Primitive& prim, bool draco, int count,
                     const std::string& where, const std::string& jpath, std::vector<uint32_t>& idx,
                     PrimitiveGeometry& g) {
  const fs::path& file = ctx.file;
  AccessorReader& reader = *ctx.reader;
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

}

// V, N, C and the TEXCOORD sets of the primitive from its attributes.
void attribute_matrices(const fs::path& file, const std::string& where, PrimitiveGeometry& g) {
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
}

// POSITION without a bufferView and without sparse values is all zeros: no face can have area.
// Told before anything is decoded, so its count (up to the budget) costs nothing: why the
// primitive has nothing to texture, or empty when its positions have data.
std::string positions_without_data(const PrimitiveContext& ctx, const tinygltf::Primitive& prim, const std::string& jpath) {
  const auto position = prim.attributes.find("POSITION");
  if (prim.extensions.count("KHR_draco_mesh_compression") || position == prim.attributes.end() ||
      position->second < 0 || position->second >= static_cast<int>(ctx.gltf.accessors.size()))
    return "";
  const tinygltf::Accessor& acc = ctx.gltf.accessors[position->second];
  if (acc.bufferView >= 0 || acc.sparse.isSparse || acc.count == 0) return "";
  return jpath + ".attributes.POSITION (accessors[" + std::to_string(position->second) +
         "]): no bufferView and no sparse values: all " + std::to_string(acc.count) +
         " positions are (0, 0, 0), so no face has area";
}

// One triangle primitive of mesh m, first instanced at node.
PrimitiveGeometry read_primitive(const PrimitiveContext& ctx, int m, size_t pi, int node, const std::string& where,
                                 ReadResult& read) {
  const tinygltf::Mesh& mesh = ctx.gltf.meshes[m];
  const tinygltf::Primitive& prim = mesh.primitives[pi];
  const std::string jpath = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(pi) + "]";
  PrimitiveGeometry g;
  g.info.mesh = m;
  g.info.primitive = static_cast<int>(pi);
  g.info.node = node;
  g.info.name = mesh.name;
  g.info.material = prim.material;
  g.where = where;
  std::vector<uint32_t> idx;
  const bool draco = primitive_attributes(ctx, prim, m, pi, where, jpath, idx, g, read);
  const int count = vertex_count(ctx.file, where, g);
  morph_targets(ctx, prim, where, jpath, count, g, read);
  primitive_faces(ctx, prim, draco, count, where, jpath, idx, g);
  attribute_matrices(ctx.file, where, g);
  return g;
}

}  // namespace

void read_primitives(const GltfDocument& doc, const std::vector<std::pair<int, int>>& meshes, ReadResult& read) {
  AccessorReader reader(doc.file, doc.gltf, accessor_budget(doc.file_bytes, doc.gltf));
  const PrimitiveContext ctx{doc, &reader};
  int skipped_non_triangles = 0;
  std::string without_data;  // the first primitive skipped for positions without data
  for (const auto& [m, node] : meshes) {
    for (size_t pi = 0; pi < doc.gltf.meshes[m].primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = doc.gltf.meshes[m].primitives[pi];
      const std::string where = "mesh " + std::to_string(m) + " primitive " + std::to_string(pi);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          prim.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        read.warnings.push_back(where + ": mode " + mode_name(prim.mode) + " skipped");
        ++skipped_non_triangles;
      } else if (prim.attributes.find("POSITION") == prim.attributes.end()) {
        read.warnings.push_back(where + ": no POSITION attribute, skipped");
      } else if (const std::string why = positions_without_data(
                     ctx, prim, "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(pi) + "]");
                 !why.empty()) {
        read.warnings.push_back(why + "; skipped");
        if (without_data.empty()) without_data = why;
      } else {
        read.primitives.push_back(read_primitive(ctx, m, pi, node, where, read));
      }
    }
  }
  // Nothing else to texture: the file is refused for it, naming the accessor.
  if (read.primitives.empty() && !without_data.empty()) invalid(doc.file, without_data);
  if (read.primitives.empty() && skipped_non_triangles > 0)
    read.no_faces_reason = "no triangles: " + std::to_string(skipped_non_triangles) + " point/line primitives skipped";
}

}  // namespace io::detail
