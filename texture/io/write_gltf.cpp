// glTF writer: edits the input's raw JSON (so unknown extensions and extras survive exactly),
// rewrites the loaded primitives from Model::mesh (+ layout), embeds images, repacks all data
// into one buffer, and writes atomically.
#include "texture/io/write_gltf.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <unordered_map>

#include "seams/mesh/errors.h"
#include "texture/io/gltf_buffer_refs.h"
#include "texture/io/gltf_texture_refs.h"
#include "texture/io/readers.h"
#include "texture/io/safe_output.h"

namespace io {
namespace {

using nlohmann::json;
using detail::AttributeData;
using detail::AttributeList;
using detail::compaction_safe;
using detail::for_each_accessor_ref;
using detail::for_each_view_ref;
namespace fs = std::filesystem;

[[noreturn]] void bad_layout(const std::string& what) { throw mesh::InvalidInput("write_gltf: " + what); }

struct View {
  json meta = json::object();       // bufferView fields except buffer/byteOffset/byteLength
  std::vector<unsigned char> data;
  size_t phase = 0;                 // byteOffset % 4 to keep (old views keep accessor alignment)
};

class Writer {
 public:
  Writer(const Model& model, const UvLayout* layout, const WriteOptions& options)
      : model_(model), layout_(layout), options_(options) {
    for (const BakedTexture& b : options.baked)
      drop_tangents_ |= b.kind == TextureKind::kNormal || b.kind == TextureKind::kDirection;
    if (!options.old_uv_textures.empty() && !options.keep_old_uv_as_texcoord1)
      bad_layout("old_uv_textures need keep_old_uv_as_texcoord1 (the old UVs they read)");
    src_ = std::static_pointer_cast<const detail::SourceData>(model.writer_data);
    if (!src_) bad_layout("the model has no writer data (it was not made by load_model)");
    if (src_->primitives.size() != model.primitives.size())
      bad_layout("Model::primitives (" + std::to_string(model.primitives.size()) + ") does not match the loaded data (" +
                 std::to_string(src_->primitives.size()) + ")");
  }

  // Returns the JSON document and the single binary buffer.
  std::pair<json, std::vector<unsigned char>> build() {
    check_layout();
    index_layout_faces();
    doc_ = src_->json;
    // Existing bufferViews keep their bytes.
    if (doc_.contains("bufferViews")) {
      for (const json& bv : doc_["bufferViews"]) {
        View v;
        v.meta = bv;
        const size_t b = bv["buffer"].get<size_t>();
        const size_t off = bv.value("byteOffset", size_t{0});
        const size_t len = bv["byteLength"].get<size_t>();
        const std::vector<unsigned char>& data = src_->gltf->buffers.at(b).data;
        if (off + len <= data.size()) v.data.assign(data.begin() + off, data.begin() + off + len);
        else v.data.assign(len, 0);
        v.phase = off % 4;
        v.meta.erase("buffer");
        v.meta.erase("byteOffset");
        v.meta.erase("byteLength");
        views_.push_back(std::move(v));
      }
    }
    const detail::AddView add = [this](const std::vector<unsigned char>& bytes) { return add_view(bytes, 0); };
    if (src_->gltf) detail::embed_images(doc_, *src_->gltf, add);
    for (size_t p = 0; p < model_.primitives.size(); ++p) rewrite_primitive(static_cast<int>(p));
    detail::add_baked_textures(doc_, options_, rewritten_, page_materials_, add);
    if (!options_.baked.empty() && compaction_safe(doc_)) detail::drop_unused_textures(doc_);
    drop_unused_draco();
    if (src_->is_gltf && compaction_safe(doc_)) compact();
    return {doc_, assemble()};
  }

 private:
  // TEXCOORD sets must stay contiguous: uv_set N needs TEXCOORD_0 .. N-1 in every primitive.
  void check_uv_set() const {
    if (options_.uv_set < 0 || (options_.uv_set > 0 && options_.keep_old_uv_as_texcoord1))
      bad_layout("uv_set " + std::to_string(options_.uv_set) + " must be >= 0 and cannot be combined with keep_old_uv_as_texcoord1");
    for (size_t p = 0; p < src_->primitives.size() && options_.uv_set > 0; ++p) {
      const std::string needed = "TEXCOORD_" + std::to_string(options_.uv_set - 1);
      bool found = false;
      for (const auto& attribute : src_->primitives[p].attributes) found |= attribute.first == needed;
      if (!found)
        bad_layout("uv_set " + std::to_string(options_.uv_set) + ": mesh " + std::to_string(model_.primitives[p].mesh) +
                   " primitive " + std::to_string(model_.primitives[p].primitive) + " has no " + needed +
                   " (the TEXCOORD sets must stay contiguous)");
    }
  }

  void check_layout() const {
    check_uv_set();
    if (!layout_) return;
    const UvLayout& L = *layout_;
    const Eigen::Index nv = L.source_vertex.size();
    if (L.uv.rows() != nv || L.uv.cols() != 2)
      bad_layout("uv is " + std::to_string(L.uv.rows()) + " x " + std::to_string(L.uv.cols()) + ", expected " +
                 std::to_string(nv) + " x 2");
    if (L.F.cols() != 3 && L.F.rows() > 0) bad_layout("F must have 3 columns");
    if (L.face_primitive.size() != L.F.rows())
      bad_layout("face_primitive has " + std::to_string(L.face_primitive.size()) + " entries for " +
                 std::to_string(L.F.rows()) + " faces");
    if (L.face_page.size() != 0 && L.face_page.size() != L.F.rows())
      bad_layout("face_page has " + std::to_string(L.face_page.size()) + " entries for " + std::to_string(L.F.rows()) +
                 " faces");
    if (L.source_face.size() != 0 && L.source_face.size() != L.F.rows())
      bad_layout("source_face has " + std::to_string(L.source_face.size()) + " entries for " + std::to_string(L.F.rows()) +
                 " faces");
    for (Eigen::Index v = 0; v < nv; ++v) {
      if (L.source_vertex(v) < 0 || L.source_vertex(v) >= model_.mesh.num_vertices())
        bad_layout("source_vertex(" + std::to_string(v) + ") = " + std::to_string(L.source_vertex(v)) + " is out of range");
      if (!L.uv.row(v).allFinite()) bad_layout("uv of vertex " + std::to_string(v) + " is not finite");
    }
    for (Eigen::Index f = 0; f < L.F.rows(); ++f) {
      for (int k = 0; k < 3; ++k)
        if (L.F(f, k) < 0 || L.F(f, k) >= nv)
          bad_layout("F(" + std::to_string(f) + ", " + std::to_string(k) + ") = " + std::to_string(L.F(f, k)) +
                     " is out of range (" + std::to_string(nv) + " vertices)");
      if (L.face_primitive(f) < 0 || L.face_primitive(f) >= static_cast<int>(model_.primitives.size()))
        bad_layout("face_primitive(" + std::to_string(f) + ") = " + std::to_string(L.face_primitive(f)) + " is out of range");
      if (L.source_face.size() && (L.source_face(f) < 0 || L.source_face(f) >= model_.mesh.num_faces()))
        bad_layout("source_face(" + std::to_string(f) + ") is out of range");
      if (L.face_page.size() && L.face_page(f) < 0) bad_layout("face_page(" + std::to_string(f) + ") is negative");
    }
  }

  int add_view(std::vector<unsigned char> data, int target, int stride = 0) {
    View v;
    v.data = std::move(data);
    if (target) v.meta["target"] = target;
    if (stride) v.meta["byteStride"] = stride;
    views_.push_back(std::move(v));
    return static_cast<int>(views_.size()) - 1;
  }

  int owner(int v) const {
    int lo = 0, hi = static_cast<int>(model_.primitives.size()) - 1;
    while (lo < hi) {
      const int mid = (lo + hi + 1) / 2;
      if (model_.primitives[mid].first_vertex <= v) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  // The Model vertex whose attributes a corner of primitive p copies.
  int attribute_vertex(int p, int f, int k) {
    const UvLayout& L = *layout_;
    const int lv = L.F(f, k);
    const int s = L.source_vertex(lv);
    if (L.source_face.size()) {
      const int sf = L.source_face(f);
      int best = model_.mesh.F(sf, 0);
      double best_d = 1e300;
      for (int c = 0; c < 3; ++c) {
        const int cand = model_.mesh.F(sf, c);
        const double d = (model_.mesh.V.row(cand) - model_.mesh.V.row(s)).squaredNorm();
        if (d < best_d) best_d = d, best = cand;
      }
      return best;
    }
    if (owner(s) == p) return s;
    auto& map = position_maps_[p];
    if (map.empty()) {
      const PrimitiveInfo& info = model_.primitives[p];
      for (int v = info.first_vertex; v < info.first_vertex + info.num_vertices; ++v)
        map.emplace(key(v), v);
    }
    auto it = map.find(key(s));
    return it == map.end() ? s : it->second;
  }
  std::string key(int v) const {
    double x[3] = {model_.mesh.V(v, 0), model_.mesh.V(v, 1), model_.mesh.V(v, 2)};
    return std::string(reinterpret_cast<const char*>(x), sizeof x);
  }

  const AttributeData* find(const AttributeList& list, const std::string& name) const {
    for (const auto& [n, a] : list)
      if (n == name) return &a;
    return nullptr;
  }

  // Gathers attribute `name` (format of `like`) for the output vertices from their Model vertices.
  AttributeData gather(const std::string& name, const AttributeData& like, const std::vector<int>& verts, int target) const {
    AttributeData out;
    out.component_type = like.component_type;
    out.num_components = like.num_components;
    out.normalized = like.normalized;
    const size_t es = like.element_size();
    out.bytes.assign(verts.size() * es, 0);
    for (size_t i = 0; i < verts.size(); ++i) {
      const int v = verts[i];
      const int q = owner(v);
      const detail::PrimitiveData& d = src_->primitives[q];
      const AttributeData* a = nullptr;
      if (target < 0) a = find(d.attributes, name);
      else if (target < static_cast<int>(d.targets.size())) a = find(d.targets[target], name);
      if (!a || a->component_type != like.component_type || a->num_components != like.num_components) continue;
      const int local = v - model_.primitives[q].first_vertex;
      if (local < 0 || local >= a->count()) continue;
      std::memcpy(out.bytes.data() + i * es, a->bytes.data() + static_cast<size_t>(local) * es, es);
    }
    return out;
  }

  int add_accessor(const AttributeData& a, bool vertex_attribute, bool with_bounds) {
    const int es = a.element_size();
    const int stride = vertex_attribute ? (es + 3) / 4 * 4 : es;
    std::vector<unsigned char> data(static_cast<size_t>(a.count()) * stride, 0);
    for (int i = 0; i < a.count(); ++i)
      std::memcpy(data.data() + static_cast<size_t>(i) * stride, a.bytes.data() + static_cast<size_t>(i) * es, es);
    const int view = add_view(std::move(data), vertex_attribute ? 34962 : 34963, stride != es ? stride : 0);
    json acc = {{"bufferView", view}, {"componentType", a.component_type}, {"count", a.count()},
                {"type", detail::type_name(a.num_components)}};
    if (a.normalized) acc["normalized"] = true;
    if (with_bounds && a.count() > 0) {
      json mn = json::array(), mx = json::array();
      for (int c = 0; c < a.num_components; ++c) {
        double lo = 1e300, hi = -1e300;
        for (int i = 0; i < a.count(); ++i) {
          const double v = raw_value(a, i, c);
          lo = std::min(lo, v), hi = std::max(hi, v);
        }
        mn.push_back(lo);
        mx.push_back(hi);
      }
      acc["min"] = mn;
      acc["max"] = mx;
    }
    doc_["accessors"].push_back(acc);
    return static_cast<int>(doc_["accessors"].size()) - 1;
  }
  static double raw_value(const AttributeData& a, int i, int c) {
    AttributeData tmp;
    tmp.component_type = a.component_type;
    tmp.num_components = 1;
    tmp.normalized = false;
    const int cs = detail::component_size(a.component_type);
    tmp.bytes.assign(a.bytes.begin() + static_cast<size_t>(i) * a.element_size() + static_cast<size_t>(c) * cs,
                     a.bytes.begin() + static_cast<size_t>(i) * a.element_size() + static_cast<size_t>(c + 1) * cs);
    return tmp.value(0, 0);
  }

  static AttributeData floats(const Eigen::MatrixXd& M) {
    AttributeData a;
    a.component_type = detail::kFloat;
    a.num_components = static_cast<int>(M.cols());
    a.bytes.resize(static_cast<size_t>(M.size()) * 4);
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      for (Eigen::Index c = 0; c < M.cols(); ++c) {
        const float v = static_cast<float>(M(i, c));
        std::memcpy(a.bytes.data() + (static_cast<size_t>(i) * M.cols() + c) * 4, &v, 4);
      }
    return a;
  }
  static void set_float(AttributeData& a, int i, int c, float v) {
    std::memcpy(a.bytes.data() + (static_cast<size_t>(i) * a.num_components + c) * 4, &v, 4);
  }
  static float get_float(const AttributeData& a, int i, int c) {
    float v;
    std::memcpy(&v, a.bytes.data() + (static_cast<size_t>(i) * a.num_components + c) * 4, 4);
    return v;
  }

  // glTF requires unit float normals: renormalize, and recompute zero/non-finite ones from the faces.
  void fix_normals(AttributeData& n, const std::vector<std::array<int, 3>>& tris, const std::vector<int>& verts) const {
    if (n.component_type != detail::kFloat || n.num_components != 3) return;
    std::vector<int> bad;
    for (int i = 0; i < n.count(); ++i) {
      Eigen::Vector3d v(get_float(n, i, 0), get_float(n, i, 1), get_float(n, i, 2));
      const double len = v.norm();
      if (std::isfinite(len) && len > 1e-12) {
        if (std::abs(len - 1.0) > 1e-6)
          for (int c = 0; c < 3; ++c) set_float(n, i, c, static_cast<float>(v[c] / len));
      } else {
        bad.push_back(i);
      }
    }
    if (bad.empty()) return;
    std::vector<Eigen::Vector3d> acc(n.count(), Eigen::Vector3d::Zero());
    for (const auto& t : tris) {
      const Eigen::Vector3d a = model_.mesh.V.row(verts[t[0]]), b = model_.mesh.V.row(verts[t[1]]),
                            c = model_.mesh.V.row(verts[t[2]]);
      const Eigen::Vector3d fn = (b - a).cross(c - a);
      for (int k = 0; k < 3; ++k) acc[t[k]] += fn;
    }
    for (int i : bad) {
      Eigen::Vector3d v = acc[i];
      v = v.norm() > 0 && v.allFinite() ? v.normalized() : Eigen::Vector3d(0, 0, 1);
      for (int c = 0; c < 3; ++c) set_float(n, i, c, static_cast<float>(v[c]));
    }
  }

  // The output name of input attribute `name`, "" to drop it: with a layout, the TEXCOORD sets
  // make room for the new UVs.
  std::string output_attribute(const std::string& name) const {
    if (drop_tangents_ && name == "TANGENT") return "";
    const int set = name.rfind("TEXCOORD_", 0) == 0 ? std::atoi(name.c_str() + 9) : -1;
    if (!layout_ || set < 0) return name;
    if (options_.uv_set > 0) return set == options_.uv_set ? "" : name;
    if (options_.keep_old_uv_as_texcoord1) return "TEXCOORD_" + std::to_string(set + 1);
    return set == 0 ? "" : name;
  }

  // Output vertices: (layout vertex, Model vertex) pairs in order of first use.
  struct OutputMesh {
    std::vector<int> verts;     // Model vertex per output vertex (attributes)
    std::vector<int> uv_vertex; // layout vertex per output vertex (new TEXCOORD_0), -1 without layout
    std::vector<std::array<int, 3>> tris;
    std::unordered_map<long long, int> index;

    int vertex(int lv, int mv) {
      const long long k = (static_cast<long long>(lv + 1) << 32) | static_cast<unsigned>(mv);
      auto [it, inserted] = index.emplace(k, static_cast<int>(verts.size()));
      if (inserted) verts.push_back(mv), uv_vertex.push_back(lv);
      return it->second;
    }
  };

  int page_of(int f) const { return layout_->face_page.size() > 0 ? layout_->face_page(f) : 0; }

  // Each primitive's layout faces, by page and then in order, found in one pass over the layout.
  void index_layout_faces() {
    if (!layout_) return;
    faces_of_.assign(model_.primitives.size(), {});
    for (Eigen::Index f = 0; f < layout_->F.rows(); ++f) faces_of_[layout_->face_primitive(f)].push_back(static_cast<int>(f));
    for (std::vector<int>& faces : faces_of_)
      std::stable_sort(faces.begin(), faces.end(), [&](int a, int b) { return page_of(a) < page_of(b); });
  }

  // The layout's faces of primitive p on `page`, with their layout and Model vertices.
  void layout_triangles(int p, int page, OutputMesh& out) {
    for (int f : faces_of_[p]) {
      if (page_of(f) != page) continue;
      std::array<int, 3> t;
      for (int k = 0; k < 3; ++k) t[k] = out.vertex(layout_->F(f, k), attribute_vertex(p, f, k));
      out.tris.push_back(t);
    }
  }

  // Unchanged geometry; unused vertices are left out (they may hold non-finite values).
  void unchanged_triangles(const PrimitiveInfo& info, OutputMesh& out) const {
    std::vector<bool> used(info.num_vertices, false);
    for (int f = info.first_face; f < info.first_face + info.num_faces; ++f)
      for (int k = 0; k < 3; ++k) used[model_.mesh.F(f, k) - info.first_vertex] = true;
    for (int v = 0; v < info.num_vertices; ++v)
      if (used[v]) out.vertex(-1, info.first_vertex + v);
    for (int f = info.first_face; f < info.first_face + info.num_faces; ++f) {
      std::array<int, 3> t;
      for (int k = 0; k < 3; ++k) t[k] = out.vertex(-1, model_.mesh.F(f, k));
      out.tris.push_back(t);
    }
  }

  static void zero_non_finite(AttributeData& a) {
    for (int i = 0; i < a.count(); ++i)
      for (int c = 0; c < a.num_components; ++c)
        if (!std::isfinite(get_float(a, i, c))) set_float(a, i, c, 0.0f);
  }

  // The primitive's attributes as new accessors, and the layout's UVs.
  json rewrite_attributes(const detail::PrimitiveData& data, const OutputMesh& out) {
    json attributes = json::object();
    for (const auto& [name, like] : data.attributes) {
      const std::string out_name = output_attribute(name);
      if (out_name.empty()) continue;
      AttributeData a = gather(name, like, out.verts, -1);
      // POSITION comes from Model::mesh (identical to the input for float data).
      if (name == "NORMAL") fix_normals(a, out.tris, out.verts);
      if (a.component_type == detail::kFloat && name != "POSITION") zero_non_finite(a);
      attributes[out_name] = add_accessor(a, true, name == "POSITION");
    }
    if (layout_) {
      Eigen::MatrixXd uv(out.verts.size(), 2);
      for (size_t i = 0; i < out.verts.size(); ++i) uv.row(i) = layout_->uv.row(out.uv_vertex[i]);
      attributes["TEXCOORD_" + std::to_string(options_.uv_set)] = add_accessor(floats(uv), true, false);
    }
    return attributes;
  }

  // The morph targets as new accessors, or none.
  void rewrite_targets(json& prim, const detail::PrimitiveData& data, const std::vector<int>& verts) {
    if (data.targets.empty()) {
      prim.erase("targets");
      return;
    }
    json targets = json::array();
    for (size_t t = 0; t < data.targets.size(); ++t) {
      json target = json::object();
      for (const auto& [name, like] : data.targets[t]) {
        const std::string out_name = output_attribute(name);
        if (out_name.empty()) continue;
        target[out_name] = add_accessor(gather(name, like, verts, static_cast<int>(t)), true, name == "POSITION");
      }
      targets.push_back(target);
    }
    prim["targets"] = targets;
  }

  // The triangles' indices, 16-bit where the vertices allow it.
  static AttributeData index_data(const std::vector<std::array<int, 3>>& tris, size_t num_vertices) {
    AttributeData idx;
    const bool wide = num_vertices > 65535;
    idx.component_type = wide ? detail::kUnsignedInt : detail::kUnsignedShort;
    idx.num_components = 1;
    idx.bytes.resize(tris.size() * 3 * (wide ? 4 : 2));
    for (size_t f = 0; f < tris.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        if (wide) {
          const uint32_t v = static_cast<uint32_t>(tris[f][k]);
          std::memcpy(idx.bytes.data() + (f * 3 + k) * 4, &v, 4);
        } else {
          const uint16_t v = static_cast<uint16_t>(tris[f][k]);
          std::memcpy(idx.bytes.data() + (f * 3 + k) * 2, &v, 2);
        }
      }
    return idx;
  }

  // The pages primitive p's faces are on, in order ({0} without pages).
  std::vector<int> pages_of(int p) const {
    std::vector<int> pages;
    if (layout_)
      for (int f : faces_of_[p])
        if (pages.empty() || pages.back() != page_of(f)) pages.push_back(page_of(f));
    if (pages.empty()) pages.push_back(0);
    return pages;
  }

  // The material of `material`'s faces on `page`: itself on page 0, else a copy made once per
  // page (a new plain one for primitives without a material).
  int page_material(int material, int page) {
    if (page == 0) return material;
    auto [it, inserted] = page_materials_.try_emplace({material, page}, 0);
    if (!inserted) return it->second;
    if (!doc_.contains("materials")) doc_["materials"] = json::array();
    json copy = material >= 0 ? doc_["materials"][material] : detail::baked_material();
    copy["name"] = copy.value("name", "material " + std::to_string(material)) + " page " + std::to_string(page);
    doc_["materials"].push_back(copy);
    it->second = static_cast<int>(doc_["materials"].size()) - 1;
    return it->second;
  }

  // Primitive p written once per page it has faces on: the first page in its own place, the
  // others appended to its mesh with their page's material.
  void rewrite_primitive(int p) {
    const PrimitiveInfo& info = model_.primitives[p];
    const std::vector<int> pages = pages_of(p);
    json& primitives = doc_["meshes"][info.mesh]["primitives"];
    const json original = primitives[info.primitive];
    for (size_t k = 0; k < pages.size(); ++k) {
      const int index = k == 0 ? info.primitive : static_cast<int>(primitives.size());
      if (k > 0) primitives.push_back(original);
      json& prim = primitives[index];
      const int material = original.contains("material") ? original["material"].get<int>() : -1;
      if (pages[k] > 0) prim["material"] = page_material(material, pages[k]);
      rewrite_page(p, pages[k], prim);
      rewritten_.insert({info.mesh, index});
    }
  }

  void rewrite_page(int p, int page, json& prim) {
    const PrimitiveInfo& info = model_.primitives[p];
    const detail::PrimitiveData& data = src_->primitives[p];
    OutputMesh out;
    if (layout_) layout_triangles(p, page, out);
    else unchanged_triangles(info, out);

    if (!doc_.contains("accessors")) doc_["accessors"] = json::array();
    prim["attributes"] = rewrite_attributes(data, out);
    rewrite_targets(prim, data, out.verts);
    prim["indices"] = add_accessor(index_data(out.tris, out.verts.size()), false, false);
    prim.erase("mode");  // TRIANGLES
    if (prim.contains("extensions")) {
      prim["extensions"].erase("KHR_draco_mesh_compression");
      if (prim["extensions"].empty()) prim.erase("extensions");
    }
  }

  void drop_unused_draco() {
    bool used = false;
    if (doc_.contains("meshes"))
      for (const json& m : doc_["meshes"])
        for (const json& p : m["primitives"])
          used |= p.contains("extensions") && p["extensions"].contains("KHR_draco_mesh_compression");
    if (!used) detail::undeclare_extension(doc_, "KHR_draco_mesh_compression");
  }

  // Drops accessors and bufferViews nothing references any more, renumbering the rest.
  void compact() {
    if (doc_.contains("accessors")) {
      const size_t n = doc_["accessors"].size();
      std::vector<bool> used(n, false);
      for_each_accessor_ref(doc_, [&](json& r) { used[r.get<size_t>()] = true; });
      std::vector<int> remap(n, -1);
      json kept = json::array();
      for (size_t i = 0; i < n; ++i)
        if (used[i]) remap[i] = static_cast<int>(kept.size()), kept.push_back(doc_["accessors"][i]);
      for_each_accessor_ref(doc_, [&](json& r) { r = remap[r.get<size_t>()]; });
      doc_["accessors"] = kept;
      if (kept.empty()) doc_.erase("accessors");
    }
    std::vector<bool> used(views_.size(), false);
    for_each_view_ref(doc_, [&](json& r) { used[r.get<size_t>()] = true; });
    std::vector<int> remap(views_.size(), -1);
    std::vector<View> kept;
    for (size_t i = 0; i < views_.size(); ++i)
      if (used[i]) remap[i] = static_cast<int>(kept.size()), kept.push_back(std::move(views_[i]));
    for_each_view_ref(doc_, [&](json& r) { r = remap[r.get<size_t>()]; });
    views_ = std::move(kept);
  }

  std::vector<unsigned char> assemble() {
    std::vector<unsigned char> bin;
    json views = json::array();
    for (View& v : views_) {
      size_t off = (bin.size() + 3) / 4 * 4 + v.phase;
      bin.resize(off, 0);
      bin.insert(bin.end(), v.data.begin(), v.data.end());
      json meta = v.meta;
      meta["buffer"] = 0;
      if (off) meta["byteOffset"] = off;
      meta["byteLength"] = v.data.size();
      views.push_back(meta);
    }
    bin.resize((bin.size() + 3) / 4 * 4, 0);
    if (views.empty()) {
      doc_.erase("bufferViews");
      doc_.erase("buffers");
    } else {
      doc_["bufferViews"] = views;
      doc_["buffers"] = json::array({json{{"byteLength", bin.size()}}});
    }
    if (!doc_.contains("asset") || !doc_["asset"].is_object()) doc_["asset"] = {{"version", "2.0"}};
    doc_["asset"]["generator"] = "texflat";
    return bin;
  }

  const Model& model_;
  const UvLayout* layout_;
  const WriteOptions& options_;
  std::shared_ptr<const detail::SourceData> src_;
  json doc_;
  std::vector<View> views_;
  std::map<int, std::unordered_map<std::string, int>> position_maps_;
  std::set<std::pair<int, int>> rewritten_;
  detail::PageMaterials page_materials_;  // (material, page > 0) -> its copy
  std::vector<std::vector<int>> faces_of_;  // per primitive: its layout faces by page (index_layout_faces)
  bool drop_tangents_ = false;
};

}  // namespace

void check_gltf_output(const Model& model, const fs::path& out, bool replace) {
  OutputPolicy policy;
  policy.replace = replace;
  policy.protected_ = model.input_files;
  check_output(out, policy, "output");
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".gltf") detail::gltf_sidecar(out, policy);
}

void write_gltf(const Model& model, const UvLayout* layout, const fs::path& out, const WriteOptions& options) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".glb" && ext != ".gltf")
    throw mesh::InvalidInput("write_gltf: output " + out.string() + " must end in .glb or .gltf");
  const fs::path folder = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw mesh::IoError("write_gltf: folder " + folder.string() + " does not exist");

  OutputPolicy policy;
  policy.replace = options.replace;
  policy.protected_ = model.input_files;
  check_output(out, policy, "write_gltf");
  auto [doc, bin] = Writer(model, layout, options).build();
  detail::publish_gltf(out, doc, bin, policy, ext == ".glb");
}

}  // namespace io
