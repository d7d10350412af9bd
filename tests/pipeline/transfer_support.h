#pragma once
// Helpers of the texture-transfer tests: run + write + read back, and the fidelity of a slot
// (the input's texture through the old UVs against the output's through the new UVs, at
// random surface points).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <unistd.h>

#include "gltf_validator.h"
#include "pipeline/run.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "tests/support/data.h"
#include "texture/bake/bake.h"
#include "texture/io/material_textures.h"
#include "texture/io/write_gltf.h"

namespace transfer_support {

namespace fs = std::filesystem;
using nlohmann::json;
using TextureSlot = std::string;  // a slot: a JSON pointer inside the material

inline const fs::path kAssimp = "/usr/share/assimp/models/glTF2";

inline fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("texflat_transfer_" + std::to_string(::getpid()) + "_" + name);
}

inline std::string file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline json glb_json(const fs::path& file) {
  const std::string b = file_bytes(file);
  uint32_t n = 0;
  std::memcpy(&n, b.data() + 12, 4);
  return json::parse(b.begin() + 20, b.begin() + 20 + n);
}

// The stored bytes of image `image` of a GLB (its bufferView in the BIN chunk).
inline std::string glb_image_bytes(const fs::path& file, int image) {
  const std::string b = file_bytes(file);
  uint32_t n = 0;
  std::memcpy(&n, b.data() + 12, 4);
  const json doc = json::parse(b.begin() + 20, b.begin() + 20 + n);
  const json& view = doc["bufferViews"][doc["images"][image]["bufferView"].get<int>()];
  const size_t bin = 20 + n + 8;  // after the JSON chunk and the BIN chunk's header
  return b.substr(bin + view.value("byteOffset", 0), view["byteLength"].get<size_t>());
}

// The vertex of face f of `mesh` nearest to p (the first of equally near ones).
inline int nearest_corner(const mesh::TriMesh& mesh, int f, const Eigen::RowVector3d& p) {
  int best = mesh.F(f, 0);
  for (int c = 0; c < 3; ++c)
    if ((mesh.V.row(mesh.F(f, c)) - p).squaredNorm() < (mesh.V.row(best) - p).squaredNorm()) best = mesh.F(f, c);
  return best;
}

// pipeline::run of `options` on the model, written to temp_path(name).
struct Written {
  pipeline::RunResult result;
  fs::path file;
};

inline Written run_and_write(const io::Model& model, const pipeline::RunOptions& options, const std::string& name) {
  Written w;
  w.result = pipeline::run(model, options);
  w.file = temp_path(name);
  pipeline::write_result(model, w.result, w.file);
  return w;
}

struct Transferred {
  io::Model in, out;
  pipeline::RunResult result;
  fs::path file;
};

// pipeline::run of `options` (bake: transfer) on the input, written as temp_path(name.glb)
// and read back.
inline Transferred transfer(const fs::path& input, const std::string& name, pipeline::RunOptions options,
                            bool keep_old_uvs = false) {
  Transferred t;
  t.in = io::load_model(input);
  options.bake = pipeline::BakeMode::transfer;
  t.result = pipeline::run(t.in, options);
  t.file = temp_path(name + ".glb");
  pipeline::WriteResultOptions write_options;
  write_options.keep_old_uvs = keep_old_uvs;
  pipeline::write_result(t.in, t.result, t.file, write_options);
  t.out = io::load_model(t.file);
  return t;
}

inline Transferred transfer(const fs::path& input, const std::string& name, int resolution = 1024, bool keep_old_uvs = false) {
  pipeline::RunOptions options;
  options.pack.resolution = resolution;
  return transfer(input, name, options, keep_old_uvs);
}

struct SlotImage {
  io::TextureReference ref;
  io::Image image;
};

// Decoded texture of `slot` of every material (nullopt where unset).
inline std::vector<std::optional<SlotImage>> slot_images(const io::Model& model, TextureSlot slot) {
  std::vector<std::optional<SlotImage>> out;
  for (const io::MaterialTextures& m : io::material_textures(model)) {
    out.emplace_back();
    for (const io::TextureReference& ref : m.slots)
      if (ref.slot == slot) out.back() = SlotImage{ref, io::material_image(model, ref.image)};
  }
  return out;
}

inline Eigen::Vector3d decode_normal(const Eigen::VectorXf& v) {
  const Eigen::Vector3d n(2.0 * v[0] - 1.0, 2.0 * v[1] - 1.0, 2.0 * v[2] - 1.0);
  return n.normalized();
}

struct Fidelity {
  int samples = 0;
  double psnr_db = 0.0;            // colour/data slots: over the old image's channels
  std::vector<double> angles_deg;  // normal/direction slots: object-space angle per sample, sorted
  double angle_quantile(double q) const { return angles_deg[static_cast<size_t>(q * (angles_deg.size() - 1))]; }
};

namespace detail {

// Output face -> its layout face (-1 where none). write_gltf writes input primitive p once per
// atlas page it has faces on (layout.face_page; one page without it), pages in order: the first
// in p's place, the others appended to p's mesh in the order the primitives are rewritten;
// output face i of each is the i-th layout face of p on that page.
inline std::vector<int> output_to_layout(const Transferred& t) {
  const io::UvLayout& L = t.result.layout;
  const bool paged = L.face_page.size() > 0;
  auto page_of = [&](int f) { return paged ? L.face_page(f) : 0; };
  std::map<int, int> next;  // mesh -> index of the next appended primitive
  for (const io::PrimitiveInfo& p : t.in.primitives) next[p.mesh] = std::max(next[p.mesh], p.primitive + 1);
  std::map<std::pair<int, int>, std::pair<int, int>> where;  // (input primitive, page) -> (mesh, primitive)
  for (int p = 0; p < static_cast<int>(t.in.primitives.size()); ++p) {
    std::set<int> pages;
    for (int f = 0; f < L.F.rows(); ++f)
      if (L.face_primitive(f) == p) pages.insert(page_of(f));
    const io::PrimitiveInfo& info = t.in.primitives[p];
    for (int page : pages)
      where[{p, page}] = page == *pages.begin() ? std::pair{info.mesh, info.primitive} : std::pair{info.mesh, next[info.mesh]++};
  }
  std::map<std::pair<int, int>, int> output;  // (mesh, primitive) -> primitive of t.out
  for (int q = 0; q < static_cast<int>(t.out.primitives.size()); ++q)
    output[{t.out.primitives[q].mesh, t.out.primitives[q].primitive}] = q;
  std::vector<int> out_to_layout(t.out.mesh.num_faces(), -1);
  std::vector<int> seen(t.out.primitives.size(), 0);
  for (int f = 0; f < L.F.rows(); ++f) {
    const int q = output.at(where.at({L.face_primitive(f), page_of(f)}));
    out_to_layout[t.out.primitives[q].first_face + seen[q]++] = f;
  }
  return out_to_layout;
}

// The input material of output face f (the one its layout face's primitive had).
inline int input_material(const Transferred& t, const std::vector<int>& out_to_layout, int f) {
  return t.in.primitives[t.result.layout.face_primitive(out_to_layout[f])].material;
}

// The output faces whose material has the slot, with their weights for sampling.
struct Candidates {
  std::vector<int> faces;
  std::vector<double> weights;
};

inline Candidates sample_candidates(const Transferred& t, const std::vector<std::optional<SlotImage>>& old_images,
                                    const std::vector<int>& out_to_layout, bool by_area) {
  Candidates c;
  for (int f = 0; f < t.out.mesh.num_faces(); ++f) {
    if (out_to_layout[f] < 0) continue;
    const int m = input_material(t, out_to_layout, f);
    if (m < 0 || !old_images[m]) continue;
    c.faces.push_back(f);
    c.weights.push_back(by_area ? mesh::triangle_area(t.out.mesh.V.row(t.out.mesh.F(f, 0)), t.out.mesh.V.row(t.out.mesh.F(f, 1)),
                                                       t.out.mesh.V.row(t.out.mesh.F(f, 2)))
                                : 1.0);
  }
  return c;
}

// The corners of output face f: positions, new UVs, the old UVs of the input face sf's corners
// nearest to them, and the normal interpolated at barycentrics b.
struct Corners {
  Eigen::Vector3d P[3];
  Eigen::Vector2d uv_old[3], uv_new[3];
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

inline Corners corners_of(const Transferred& t, int f, int sf, const Eigen::Vector3d& b, int old_texcoord) {
  Corners c;
  for (int k = 0; k < 3; ++k) {
    const int ov = t.out.mesh.F(f, k);
    c.P[k] = t.out.mesh.V.row(ov).transpose();
    c.uv_new[k] = t.out.mesh.UV[0].row(ov).transpose();
    if (t.out.mesh.N.rows() == t.out.mesh.num_vertices()) c.normal += b[k] * t.out.mesh.N.row(ov).transpose();
    const int best = nearest_corner(t.in.mesh, sf, t.out.mesh.V.row(ov));
    c.uv_old[k] = t.in.mesh.UV[old_texcoord].row(best).transpose();
  }
  return c;
}

inline Eigen::Vector2d interpolate(const Eigen::Vector2d (&uv)[3], const Eigen::Vector3d& b) {
  return b[0] * uv[0] + b[1] * uv[1] + b[2] * uv[2];
}

// Object-space normals, or object-space directions of the tangent plane (RG): the angle in
// degrees between the old texel a and the new texel z.
inline double object_space_angle_deg(io::TextureKind kind, const Corners& c, const Eigen::VectorXf& a,
                                     const Eigen::VectorXf& z) {
  const Eigen::Matrix3d frame_old =
      bake::uv_tangent_frame(c.P[0], c.P[1], c.P[2], c.uv_old[0], c.uv_old[1], c.uv_old[2], c.normal.normalized());
  const Eigen::Matrix3d frame_new =
      bake::uv_tangent_frame(c.P[0], c.P[1], c.P[2], c.uv_new[0], c.uv_new[1], c.uv_new[2], c.normal.normalized());
  const auto decode = [&](const Eigen::VectorXf& v) {
    return kind == io::TextureKind::kNormal ? decode_normal(v)
                                                 : Eigen::Vector3d(2.0 * v[0] - 1.0, 2.0 * v[1] - 1.0, 0.0).normalized();
  };
  const Eigen::Vector3d n_old = (frame_old * decode(a)).normalized();
  const Eigen::Vector3d n_new = (frame_new * decode(z)).normalized();
  return std::acos(std::clamp(n_old.dot(n_new), -1.0, 1.0)) * 180.0 / mesh::kPi;
}

}  // namespace detail

// `samples` random points of the output: a random face among those whose material has the
// slot (by_area: with probability proportional to its area, so points are uniform on the
// surface; else every face alike), then uniform barycentrics. Output face i of primitive p is the i-th layout face of p
// (write_gltf keeps their order); its corners are matched to the input face by position.
inline Fidelity fidelity(const Transferred& t, TextureSlot slot, int samples, bool by_area = true) {
  const auto old_images = slot_images(t.in, slot);
  const auto new_images = slot_images(t.out, slot);
  const io::UvLayout& L = t.result.layout;
  if (t.result.pages == 1) {
    EXPECT_EQ(t.out.primitives.size(), t.in.primitives.size());
  }
  const std::vector<int> out_to_layout = detail::output_to_layout(t);
  const detail::Candidates candidates = detail::sample_candidates(t, old_images, out_to_layout, by_area);
  Fidelity result;
  if (candidates.faces.empty()) return result;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::discrete_distribution<size_t> pick(candidates.weights.begin(), candidates.weights.end());
  double squared_error = 0.0;
  long long values = 0;
  for (int s = 0; s < samples; ++s) {
    const int f = candidates.faces[pick(rng)];
    const int m = t.out.primitives[t.out.mesh.face_primitive(f)].material;
    const int sf = L.source_face(out_to_layout[f]);
    const double r1 = std::sqrt(uniform(rng)), r2 = uniform(rng);
    const Eigen::Vector3d b(1.0 - r1, r1 * (1.0 - r2), r1 * r2);
    const SlotImage& o = *old_images[detail::input_material(t, out_to_layout, f)];
    if (m < 0 || !new_images[m]) {
      ADD_FAILURE() << "material " << m << " lost its " << io::slot_name(slot);
      return result;
    }
    const SlotImage& n = *new_images[m];
    EXPECT_EQ(n.ref.texcoord, 0);
    EXPECT_FALSE(n.ref.has_transform);
    const detail::Corners c = detail::corners_of(t, f, sf, b, o.ref.texcoord);
    const Eigen::Vector2d old_uv = detail::interpolate(c.uv_old, b);
    const Eigen::Vector2d new_uv = detail::interpolate(c.uv_new, b);
    const Eigen::VectorXf a = bake::sample_bilinear(o.image, bake::apply_texture_transform(o.ref.transform, old_uv),
                                                       o.ref.wrap_u, o.ref.wrap_v);
    const Eigen::VectorXf z = bake::sample_bilinear(n.image, new_uv, n.ref.wrap_u, n.ref.wrap_v);
    ++result.samples;
    const io::TextureKind kind = io::texture_kind(slot);
    if (kind == io::TextureKind::kNormal || kind == io::TextureKind::kDirection) {
      result.angles_deg.push_back(detail::object_space_angle_deg(kind, c, a, z));
      continue;
    }
    for (int ch = 0; ch < o.image.channels; ++ch) {
      // A grey old image is widened to RGB: its value is the new red channel.
      const double e = a[ch] - z[std::min(ch, n.image.channels - 1)];
      squared_error += e * e;
      ++values;
    }
  }
  std::sort(result.angles_deg.begin(), result.angles_deg.end());
  const double mse = values ? squared_error / values : 0.0;
  result.psnr_db = mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
  return result;
}

inline int count_images(const json& doc) { return doc.contains("images") ? static_cast<int>(doc["images"].size()) : 0; }

// No rewritten texture info keeps a texCoord or KHR_texture_transform; factors are unchanged.
inline void expect_rewritten_materials(const json& out) {
  for (size_t m = 0; m < out["materials"].size(); ++m) {
    const json& mat = out["materials"][m];
    for (const char* key : {"normalTexture", "occlusionTexture", "emissiveTexture"})
      if (mat.contains(key)) {
        EXPECT_FALSE(mat[key].contains("texCoord")) << m << " " << key;
        EXPECT_FALSE(mat[key].contains("extensions")) << m << " " << key;
      }
    if (mat.contains("pbrMetallicRoughness"))
      for (const char* key : {"baseColorTexture", "metallicRoughnessTexture"})
        if (mat["pbrMetallicRoughness"].contains(key)) {
          EXPECT_FALSE(mat["pbrMetallicRoughness"][key].contains("texCoord")) << m << " " << key;
          EXPECT_FALSE(mat["pbrMetallicRoughness"][key].contains("extensions")) << m << " " << key;
        }
  }
}

// 0 errors, and no warning the input did not have.
inline void expect_valid(const fs::path& file, const fs::path& input) {
  const auto issues = test_support::validate_gltf(file);
  if (!issues) return;
  const auto input_issues = test_support::validate_gltf(input);
  EXPECT_EQ(issues->errors, 0) << file << "\n" << issues->messages;
  EXPECT_LE(issues->warnings, input_issues->warnings) << file << "\n" << issues->messages << "input:\n" << input_issues->messages;
}

// A bumpy grid with smooth normals, TEXCOORD_0 = (x, y) and TEXCOORD_1 a shrunk copy, written
// as .gltf into dir.
inline json grid_document(const fs::path& dir) {
  fs::create_directories(dir);
  mesh::TriMesh mesh = mesh::make_grid(24, 24, 0.06, 2);
  mesh.N = Eigen::MatrixXd::Zero(mesh.num_vertices(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    for (int k = 0; k < 3; ++k) mesh.N.row(mesh.F(f, k)) += (b - a).cross(c - a).transpose();
  }
  mesh.N.rowwise().normalize();
  mesh.UV = {mesh.V.leftCols(2), (mesh.V.leftCols(2).array() * 0.5 + 0.25).matrix()};
  io::write_gltf(io::model_from_mesh(mesh, "grid"), nullptr, dir / "grid.gltf");
  return json::parse(file_bytes(dir / "grid.gltf"));
}

}  // namespace transfer_support
