// --bake transfer end to end: the input's textures, seen through the old UVs, against the
// written output's textures seen through its new UVs, at random surface points (both read
// back from files); the output's structure, validity and determinism.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <cstdlib>
#include <unistd.h>

#include "gltf_validator.h"
#include "pipeline/run.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "texture/bake/bake.h"
#include "texture/io/material_textures.h"
#include "texture/io/write_gltf.h"
#include "tests/support/data.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using io::TextureSlot;

const fs::path kAssimp = "/usr/share/assimp/models/glTF2";

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("texflat_transfer_" + std::to_string(::getpid()) + "_" + name);
}

std::string file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

json glb_json(const fs::path& file) {
  const std::string b = file_bytes(file);
  uint32_t n = 0;
  std::memcpy(&n, b.data() + 12, 4);
  return json::parse(b.begin() + 20, b.begin() + 20 + n);
}

// The stored bytes of image `image` of a GLB (its bufferView in the BIN chunk).
std::string glb_image_bytes(const fs::path& file, int image) {
  const std::string b = file_bytes(file);
  uint32_t n = 0;
  std::memcpy(&n, b.data() + 12, 4);
  const json doc = json::parse(b.begin() + 20, b.begin() + 20 + n);
  const json& view = doc["bufferViews"][doc["images"][image]["bufferView"].get<int>()];
  const size_t bin = 20 + n + 8;  // after the JSON chunk and the BIN chunk's header
  return b.substr(bin + view.value("byteOffset", 0), view["byteLength"].get<size_t>());
}

struct Transferred {
  io::Model in, out;
  pipeline::RunResult result;
  fs::path file;
};

Transferred transfer(const fs::path& input, const std::string& name, int resolution = 1024, bool keep_old_uvs = false) {
  Transferred t;
  t.in = io::load_model(input);
  pipeline::RunOptions options;
  options.bake = pipeline::BakeMode::transfer;
  options.pack.resolution = resolution;
  t.result = pipeline::run(t.in, options);
  t.file = temp_path(name + ".glb");
  pipeline::WriteResultOptions write_options;
  write_options.keep_old_uvs = keep_old_uvs;
  pipeline::write_result(t.in, t.result, t.file, write_options);
  t.out = io::load_model(t.file);
  return t;
}

struct SlotImage {
  io::TextureReference ref;
  io::Image image;
};

// Decoded texture of `slot` of every material (nullopt where unset).
std::vector<std::optional<SlotImage>> slot_images(const io::Model& model, TextureSlot slot) {
  std::vector<std::optional<SlotImage>> out;
  for (const io::MaterialTextures& m : io::material_textures(model)) {
    out.emplace_back();
    for (const io::TextureReference& ref : m.slots)
      if (ref.slot == slot) out.back() = SlotImage{ref, io::material_image(model, ref.image)};
  }
  return out;
}

Eigen::Vector3d decode_normal(const Eigen::VectorXf& v) {
  const Eigen::Vector3d n(2.0 * v[0] - 1.0, 2.0 * v[1] - 1.0, 2.0 * v[2] - 1.0);
  return n.normalized();
}

struct Fidelity {
  int samples = 0;
  double psnr_db = 0.0;            // colour/data slots: over the old image's channels
  std::vector<double> angles_deg;  // normal slot: object-space angle per sample, sorted
  double angle_quantile(double q) const { return angles_deg[static_cast<size_t>(q * (angles_deg.size() - 1))]; }
};

// `samples` random points of the output: a random face among those whose material has the
// slot (by_area: with probability proportional to its area, so points are uniform on the
// surface; else every face alike), then uniform barycentrics. Output face i of primitive p is the i-th layout face of p
// (write_gltf keeps their order); its corners are matched to the input face by position.
Fidelity fidelity(const Transferred& t, TextureSlot slot, int samples, bool by_area = true) {
  const auto old_images = slot_images(t.in, slot);
  const auto new_images = slot_images(t.out, slot);
  const io::UvLayout& L = t.result.layout;
  EXPECT_EQ(t.out.primitives.size(), t.in.primitives.size());
  std::vector<int> out_to_layout(t.out.mesh.num_faces(), -1);
  std::vector<int> seen(t.in.primitives.size(), 0);
  for (int f = 0; f < L.F.rows(); ++f) {
    const int p = L.face_primitive(f);
    out_to_layout[t.out.primitives[p].first_face + seen[p]++] = f;
  }
  std::vector<int> candidates;
  std::vector<double> weights;
  for (int f = 0; f < t.out.mesh.num_faces(); ++f) {
    const int m = t.out.primitives[t.out.mesh.face_primitive(f)].material;
    if (m < 0 || !old_images[m] || out_to_layout[f] < 0) continue;
    candidates.push_back(f);
    weights.push_back(by_area ? mesh::triangle_area(t.out.mesh.V.row(t.out.mesh.F(f, 0)), t.out.mesh.V.row(t.out.mesh.F(f, 1)),
                                                     t.out.mesh.V.row(t.out.mesh.F(f, 2)))
                              : 1.0);
  }
  Fidelity result;
  if (candidates.empty()) return result;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::discrete_distribution<size_t> pick(weights.begin(), weights.end());
  double squared_error = 0.0;
  long long values = 0;
  for (int s = 0; s < samples; ++s) {
    const int f = candidates[pick(rng)];
    const int m = t.out.primitives[t.out.mesh.face_primitive(f)].material;
    const int sf = L.source_face(out_to_layout[f]);
    const double r1 = std::sqrt(uniform(rng)), r2 = uniform(rng);
    const Eigen::Vector3d b(1.0 - r1, r1 * (1.0 - r2), r1 * r2);
    const SlotImage& o = *old_images[m];
    if (!new_images[m]) {
      ADD_FAILURE() << "material " << m << " lost its " << io::to_string(slot);
      return result;
    }
    const SlotImage& n = *new_images[m];
    EXPECT_EQ(n.ref.texcoord, 0);
    EXPECT_FALSE(n.ref.has_transform);
    Eigen::Vector3d P[3];
    Eigen::Vector2d uv_old[3], uv_new[3];
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const int ov = t.out.mesh.F(f, k);
      P[k] = t.out.mesh.V.row(ov).transpose();
      uv_new[k] = t.out.mesh.UV[0].row(ov).transpose();
      normal += b[k] * t.out.mesh.N.row(ov).transpose();
      int best = t.in.mesh.F(sf, 0);
      for (int c = 0; c < 3; ++c)
        if ((t.in.mesh.V.row(t.in.mesh.F(sf, c)) - t.out.mesh.V.row(ov)).squaredNorm() <
            (t.in.mesh.V.row(best) - t.out.mesh.V.row(ov)).squaredNorm())
          best = t.in.mesh.F(sf, c);
      uv_old[k] = t.in.mesh.UV[o.ref.texcoord].row(best).transpose();
    }
    const Eigen::Vector2d old_uv = b[0] * uv_old[0] + b[1] * uv_old[1] + b[2] * uv_old[2];
    const Eigen::Vector2d new_uv = b[0] * uv_new[0] + b[1] * uv_new[1] + b[2] * uv_new[2];
    const Eigen::VectorXf a = bake::sample_bilinear(o.image, bake::apply_texture_transform(o.ref.transform, old_uv),
                                                       o.ref.wrap_u, o.ref.wrap_v);
    const Eigen::VectorXf z = bake::sample_bilinear(n.image, new_uv, n.ref.wrap_u, n.ref.wrap_v);
    ++result.samples;
    if (slot == TextureSlot::kNormal) {
      const Eigen::Matrix3d frame_old = bake::uv_tangent_frame(P[0], P[1], P[2], uv_old[0], uv_old[1], uv_old[2], normal.normalized());
      const Eigen::Matrix3d frame_new = bake::uv_tangent_frame(P[0], P[1], P[2], uv_new[0], uv_new[1], uv_new[2], normal.normalized());
      const Eigen::Vector3d n_old = (frame_old * decode_normal(a)).normalized();
      const Eigen::Vector3d n_new = (frame_new * decode_normal(z)).normalized();
      result.angles_deg.push_back(std::acos(std::clamp(n_old.dot(n_new), -1.0, 1.0)) * 180.0 / mesh::kPi);
      continue;
    }
    for (int c = 0; c < o.image.channels; ++c) {
      // A grey old image is widened to RGB: its value is the new red channel.
      const double e = a[c] - z[std::min(c, n.image.channels - 1)];
      squared_error += e * e;
      ++values;
    }
  }
  std::sort(result.angles_deg.begin(), result.angles_deg.end());
  const double mse = values ? squared_error / values : 0.0;
  result.psnr_db = mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
  return result;
}

int count_images(const json& doc) { return doc.contains("images") ? static_cast<int>(doc["images"].size()) : 0; }

// No rewritten texture info keeps a texCoord or KHR_texture_transform; factors are unchanged.
void expect_rewritten_materials(const json& out) {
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
void expect_valid(const fs::path& file, const fs::path& input) {
  const auto issues = test_support::validate_gltf(file);
  if (!issues) return;
  const auto input_issues = test_support::validate_gltf(input);
  EXPECT_EQ(issues->errors, 0) << file << "\n" << issues->messages;
  EXPECT_LE(issues->warnings, input_issues->warnings) << file << "\n" << issues->messages << "input:\n" << input_issues->messages;
}

// ---- core: a generated textured asset -----------------------------------------------------

// A bumpy grid (smooth normals, TEXCOORD_0 = (x, y), TEXCOORD_1 = a shrunk copy) as .gltf with
// external images: baseColor RGBA with KHR_texture_transform under a mirrored-repeat / clamp
// sampler, a tangent-space normal map (scale 0.7), metallicRoughness (also the occlusion, read
// through TEXCOORD_1), and a JPEG emissive map.
fs::path textured_grid(const fs::path& dir) {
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

  const double two_pi = 2.0 * mesh::kPi;
  io::Image base(128, 128, 4), normal(128, 128, 3), mr(96, 96, 3), emissive(64, 64, 3);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      const double u = (x + 0.5) / 128, v = (y + 0.5) / 128;
      base.at(x, y, 0) = static_cast<float>(0.5 + 0.4 * std::sin(two_pi * 3 * u));
      base.at(x, y, 1) = static_cast<float>(0.5 + 0.4 * std::cos(two_pi * 2 * v));
      base.at(x, y, 2) = static_cast<float>(0.5 + 0.4 * std::sin(two_pi * 2 * (u + v)));
      base.at(x, y, 3) = static_cast<float>(0.6 + 0.3 * u);
      // Height 0.02 sin(3 2pi u) sin(2 2pi v): n = (-dh/du, -dh/dv, 1 / 8) normalized (tilts up to ~35 deg).
      const double du = 0.02 * two_pi * 3 * std::cos(two_pi * 3 * u) * std::sin(two_pi * 2 * v);
      const double dv = 0.02 * two_pi * 2 * std::sin(two_pi * 3 * u) * std::cos(two_pi * 2 * v);
      const Eigen::Vector3d n = Eigen::Vector3d(-du, -dv, 0.125).normalized();
      for (int c = 0; c < 3; ++c) normal.at(x, y, c) = static_cast<float>(0.5 * (n[c] + 1.0));
    }
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      mr.at(x, y, 0) = static_cast<float>(0.3 + 0.6 * x / 95.0);
      mr.at(x, y, 1) = static_cast<float>(0.5 + 0.4 * std::sin(two_pi * 2 * y / 96.0));
      mr.at(x, y, 2) = static_cast<float>(0.2 + 0.7 * y / 95.0);
    }
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) emissive.at(x, y, c) = static_cast<float>(0.5 + 0.3 * std::sin(two_pi * (x + 2 * c * y) / 64.0));
  io::write_image((dir / "base.png").string(), base);
  io::WriteImageOptions linear;
  linear.srgb = false;
  io::write_image((dir / "normal.png").string(), normal, linear);
  io::write_image((dir / "mr.png").string(), mr, linear);
  io::write_image((dir / "emissive.jpg").string(), emissive);

  json doc = json::parse(file_bytes(dir / "grid.gltf"));
  doc["images"] = {{{"uri", "base.png"}}, {{"uri", "normal.png"}}, {{"uri", "mr.png"}}, {{"uri", "emissive.jpg"}}};
  doc["samplers"] = {{{"wrapS", 33648}, {"wrapT", 33071}}};
  doc["textures"] = {{{"source", 0}, {"sampler", 0}}, {{"source", 1}}, {{"source", 2}}, {{"source", 3}}};
  const json transform = {{"offset", {0.1, -0.2}}, {"rotation", 0.4}, {"scale", {1.3, 0.9}}};
  doc["materials"] = {{{"name", "textured"},
                       {"pbrMetallicRoughness",
                        {{"baseColorFactor", {0.9, 0.8, 0.7, 1.0}},
                         {"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}}},
                         {"metallicRoughnessTexture", {{"index", 2}}}}},
                       {"normalTexture", {{"index", 1}, {"scale", 0.7}}},
                       {"occlusionTexture", {{"index", 2}, {"texCoord", 1}, {"strength", 0.5}}},
                       {"emissiveTexture", {{"index", 3}}},
                       {"emissiveFactor", {1.0, 1.0, 1.0}}}};
  doc["meshes"][0]["primitives"][0]["material"] = 0;
  doc["extensionsUsed"] = {"KHR_texture_transform"};
  std::ofstream(dir / "grid.gltf") << doc.dump(2);
  return dir / "grid.gltf";
}

TEST(Transfer, EverySlotOfAGeneratedAsset) {
  const fs::path dir = temp_path("grid");
  const fs::path in = textured_grid(dir);
  // The input's one warning: a normal map without TANGENT (viewers generate the tangents).
  const auto input_issues = test_support::validate_gltf(in);
  if (input_issues) {
    ASSERT_EQ(input_issues->errors, 0) << input_issues->messages;
    ASSERT_EQ(input_issues->warnings, 1) << input_issues->messages;
  }
  const Transferred t = transfer(in, "grid", 1024);
  std::vector<TextureSlot> slots;
  for (const auto& x : t.result.transferred) slots.push_back(x.slot);
  EXPECT_EQ(slots, (std::vector<TextureSlot>{TextureSlot::kBaseColor, TextureSlot::kMetallicRoughness,
                                             TextureSlot::kNormal, TextureSlot::kOcclusion, TextureSlot::kEmissive}));
  EXPECT_EQ(t.result.transferred[0].image.channels, 4);  // alpha kept
  for (TextureSlot slot : {TextureSlot::kBaseColor, TextureSlot::kMetallicRoughness, TextureSlot::kOcclusion,
                           TextureSlot::kEmissive}) {
    const Fidelity f = fidelity(t, slot, 3000);
    EXPECT_EQ(f.samples, 3000);
    EXPECT_GE(f.psnr_db, 35.0) << io::to_string(slot);
    RecordProperty(io::to_string(slot) + "_psnr_db", std::to_string(f.psnr_db));
  }
  const Fidelity n = fidelity(t, TextureSlot::kNormal, 3000);
  ASSERT_EQ(n.angles_deg.size(), 3000u);
  EXPECT_LE(n.angle_quantile(0.5), 1.0);
  EXPECT_LE(n.angle_quantile(0.95), 3.0);
  RecordProperty("normal_median_deg", std::to_string(n.angle_quantile(0.5)));
  RecordProperty("normal_p95_deg", std::to_string(n.angle_quantile(0.95)));

  const json doc = glb_json(t.file);
  expect_rewritten_materials(doc);
  const json& mat = doc["materials"][0];
  EXPECT_EQ(mat["pbrMetallicRoughness"]["baseColorFactor"], json({0.9, 0.8, 0.7, 1.0}));
  EXPECT_EQ(mat["emissiveFactor"], json({1.0, 1.0, 1.0}));
  EXPECT_EQ(mat["normalTexture"]["scale"], 0.7);
  EXPECT_EQ(mat["occlusionTexture"]["strength"], 0.5);
  // Occlusion and metallicRoughness read one image through different UV sets: two images.
  // With the old four dropped, five slots make five images, none sampled through a sampler.
  EXPECT_EQ(count_images(doc), 5);
  EXPECT_FALSE(doc.contains("samplers"));
  EXPECT_FALSE(doc.contains("extensionsUsed"));
  expect_valid(t.file, in);
  fs::remove(t.file);
  fs::remove_all(dir);
}

TEST(Transfer, RerunsAreByteIdenticalAndOldUvsCanBeKept) {
  const fs::path in = kAssimp / "BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  const Transferred a = transfer(in, "box_a", 512, true);
  const Transferred b = transfer(in, "box_b", 512, true);
  EXPECT_EQ(file_bytes(a.file), file_bytes(b.file));
  EXPECT_GE(fidelity(a, TextureSlot::kBaseColor, 2000).psnr_db, 35.0);
  // TEXCOORD_1 of each output corner is the input's TEXCOORD_0 at the same position.
  ASSERT_GE(a.out.mesh.UV.size(), 2u);
  int checked = 0;
  for (int f = 0; f < a.out.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = a.out.mesh.F(f, k);
      bool found = false;
      for (int g = 0; g < a.in.mesh.num_faces() && !found; ++g)
        for (int c = 0; c < 3; ++c) {
          const int u = a.in.mesh.F(g, c);
          found |= a.in.mesh.V.row(u) == a.out.mesh.V.row(v) &&
                   (a.in.mesh.UV[0].row(u) - a.out.mesh.UV[1].row(v)).norm() < 1e-6;
        }
      EXPECT_TRUE(found) << "face " << f << " corner " << k;
      ++checked;
    }
  EXPECT_EQ(checked, 36);
  expect_valid(a.file, in);
  fs::remove(a.file);
  fs::remove(b.file);
}

TEST(Transfer, CommandLine) {
  const fs::path in = kAssimp / "BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  const fs::path out = temp_path("cli.glb");
  const std::string command = std::string(TEXFLAT_BINARY) + " run '" + in.string() + "' -o '" + out.string() +
                              "' --bake transfer --keep-old-uvs --resolution 256 -q --force";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const json doc = glb_json(out);
  ASSERT_EQ(count_images(doc), 1);
  EXPECT_EQ(doc["images"][0]["name"], "texflat_baseColorTexture");
  EXPECT_TRUE(doc["meshes"][0]["primitives"][0]["attributes"].contains("TEXCOORD_1"));
  fs::remove(out);
}

// --texture-format jpeg and --texture-bits 16: the baked image is stored as asked and still
// decodes to the same picture (within JPEG's loss).
TEST(Transfer, ImageFormatsOnRequest) {
  const fs::path in = kAssimp / "BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  auto bake = [&](const std::string& name, const std::string& flags) {
    const fs::path out = temp_path(name);
    const std::string command = std::string(TEXFLAT_BINARY) + " run '" + in.string() + "' -o '" + out.string() +
                                "' --bake transfer --resolution 256 -q --force " + flags;
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return out;
  };
  const fs::path png8 = bake("png8.glb", ""), png16 = bake("png16.glb", "--texture-bits 16"),
                 jpeg = bake("jpeg.glb", "--texture-format jpeg");
  EXPECT_EQ(glb_json(png8)["images"][0]["mimeType"], "image/png");
  EXPECT_EQ(glb_json(png16)["images"][0]["mimeType"], "image/png");
  EXPECT_EQ(glb_json(jpeg)["images"][0]["mimeType"], "image/jpeg");
  // PNG IHDR bit depth (byte 24 of the file); JPEG's SOI marker.
  EXPECT_EQ(static_cast<unsigned char>(glb_image_bytes(png8, 0)[24]), 8);
  EXPECT_EQ(static_cast<unsigned char>(glb_image_bytes(png16, 0)[24]), 16);
  EXPECT_EQ(glb_image_bytes(jpeg, 0).substr(0, 2), std::string("\xFF\xD8"));
  const io::Image a = io::material_image(io::load_model(png8), 0);
  const io::Image b = io::material_image(io::load_model(png16), 0);
  const io::Image c = io::material_image(io::load_model(jpeg), 0);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  ASSERT_EQ(a.width, c.width);
  double worst16 = 0.0, mean_jpeg = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) worst16 = std::max(worst16, std::abs(double(a.pixels[i]) - b.pixels[i]));
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int k = 0; k < 3; ++k) mean_jpeg += std::abs(double(a.at(x, y, k)) - c.at(x, y, k));
  EXPECT_LE(worst16, 0.5 / 255.0 + 1e-6);  // the 8-bit file rounds what the 16-bit one keeps
  EXPECT_LT(mean_jpeg / (3.0 * a.width * a.height), 0.02);
  expect_valid(jpeg, in);
  for (const fs::path& f : {png8, png16, jpeg}) fs::remove(f);
}

TEST(Transfer, WithoutTexturesFallsBackWithAWarning) {
  mesh::TriMesh sphere = mesh::make_icosphere(2);
  const io::Model plain = io::model_from_mesh(sphere, "sphere");
  pipeline::RunOptions options;
  options.bake = pipeline::BakeMode::transfer;
  options.pack.resolution = 256;
  const pipeline::RunResult checker = pipeline::run(plain, options);
  EXPECT_TRUE(checker.transferred.empty());
  EXPECT_FALSE(checker.base_color.empty());
  EXPECT_TRUE(std::any_of(checker.warnings.begin(), checker.warnings.end(),
                          [](const std::string& w) { return w.find("baked the checker instead") != std::string::npos; }));

  sphere.C = Eigen::MatrixXd::Ones(sphere.num_vertices(), 4);
  sphere.C.col(0) = (sphere.V.col(0).array() + 1.0) / 2.0;
  const pipeline::RunResult colors = pipeline::run(io::model_from_mesh(sphere, "sphere"), options);
  EXPECT_TRUE(std::any_of(colors.warnings.begin(), colors.warnings.end(),
                          [](const std::string& w) { return w.find("baked the vertex colors instead") != std::string::npos; }));
  // Vertex colours, not the checker: the two bakes differ.
  EXPECT_NE(colors.base_color.pixels, checker.base_color.pixels);
}

// ---- the models of data/ ----------------------------------------

class SharedTransfer : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedTransfer, BaseColorPsnr) {
  const fs::path in = test_support::model_file(GetParam());
  ASSERT_TRUE(fs::exists(in)) << in;
  const Transferred t = transfer(in, fs::path(GetParam()).stem().string(), 2048);
  const Fidelity f = fidelity(t, TextureSlot::kBaseColor, 3000);
  EXPECT_EQ(f.samples, 3000);
  EXPECT_GE(f.psnr_db, 35.0);
  RecordProperty("base_color_psnr_db", std::to_string(f.psnr_db));
  // Every face alike (small faces, e.g. the Duck's eyes, which the old UVs magnify, weigh more).
  RecordProperty("base_color_psnr_db_per_face", std::to_string(fidelity(t, TextureSlot::kBaseColor, 3000, false).psnr_db));
  expect_rewritten_materials(glb_json(t.file));
  expect_valid(t.file, in);
  fs::remove(t.file);
}

INSTANTIATE_TEST_SUITE_P(Models, SharedTransfer,
                         ::testing::Values("Duck/Duck.gltf", "BoxTextured/BoxTextured.gltf",
                                           "CesiumMilkTruck/CesiumMilkTruck.gltf"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

}  // namespace
