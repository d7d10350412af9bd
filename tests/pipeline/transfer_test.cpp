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
#include <sstream>
#include <cstdlib>
#include <unistd.h>

#include "gltf_validator.h"
#include "pipeline/transfer_support.h"
#include "pipeline/run.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "texture/bake/bake.h"
#include "texture/io/material_textures.h"
#include "texture/io/write_gltf.h"
#include "tests/support/data.h"

namespace {

using namespace transfer_support;

// ---- core: a generated textured asset -----------------------------------------------------

// A bumpy grid (smooth normals, TEXCOORD_0 = (x, y), TEXCOORD_1 = a shrunk copy) as .gltf with
// external images: baseColor RGBA with KHR_texture_transform under a mirrored-repeat / clamp
// sampler, a tangent-space normal map (scale 0.7), metallicRoughness (also the occlusion, read
// through TEXCOORD_1), and a JPEG emissive map.
fs::path textured_grid(const fs::path& dir) {
  json doc = grid_document(dir);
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

// Every slot of textured_grid's output reads as the input's, at 3000 random surface points:
// PSNR >= 35 dB for the colour and data slots, normals within 1 degree (median) and 3 (95%).
void expect_faithful_slots(const Transferred& t) {
  for (TextureSlot slot : {io::kBaseColorSlot, io::kMetallicRoughnessSlot, io::kOcclusionSlot,
                           io::kEmissiveSlot}) {
    const Fidelity f = fidelity(t, slot, 3000);
    EXPECT_EQ(f.samples, 3000);
    EXPECT_GE(f.psnr_db, 35.0) << io::slot_name(slot);
    ::testing::Test::RecordProperty(io::slot_name(slot) + "_psnr_db", std::to_string(f.psnr_db));
  }
  const Fidelity n = fidelity(t, io::kNormalSlot, 3000);
  ASSERT_EQ(n.angles_deg.size(), 3000u);
  EXPECT_LE(n.angle_quantile(0.5), 1.0);
  EXPECT_LE(n.angle_quantile(0.95), 3.0);
  ::testing::Test::RecordProperty("normal_median_deg", std::to_string(n.angle_quantile(0.5)));
  ::testing::Test::RecordProperty("normal_p95_deg", std::to_string(n.angle_quantile(0.95)));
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
  EXPECT_EQ(slots, (std::vector<TextureSlot>{io::kBaseColorSlot, io::kMetallicRoughnessSlot,
                                             io::kNormalSlot, io::kOcclusionSlot, io::kEmissiveSlot}));
  EXPECT_EQ(t.result.transferred[0].image.channels, 4);  // alpha kept
  expect_faithful_slots(t);

  const json doc = glb_json(t.file);
  expect_rewritten_materials(doc);
  const json& mat = doc["materials"][0];
  EXPECT_EQ(mat["pbrMetallicRoughness"]["baseColorFactor"], json({0.9, 0.8, 0.7, 1.0}));
  EXPECT_EQ(mat["emissiveFactor"], json({1.0, 1.0, 1.0}));
  EXPECT_EQ(mat["normalTexture"]["scale"], 0.7);
  EXPECT_EQ(mat["occlusionTexture"]["strength"], 0.5);
  // The emissive atlas is opaque colour from a JPEG: JPEG like its input; the others PNG.
  const auto mime = [&](const json& info) {
    return doc["images"][doc["textures"][info["index"].get<int>()]["source"].get<int>()]["mimeType"];
  };
  EXPECT_EQ(mime(mat["emissiveTexture"]), "image/jpeg");
  EXPECT_EQ(mime(mat["pbrMetallicRoughness"]["baseColorTexture"]), "image/png");
  // Occlusion and metallicRoughness read one image through different UV sets: two images.
  // With the old four dropped, five slots make five images, none sampled through a sampler.
  EXPECT_EQ(count_images(doc), 5);
  // One sampler for the atlases: clamp to edge, no filters (the input set none).
  EXPECT_EQ(doc["samplers"], json::parse(R"([{"wrapS": 33071, "wrapT": 33071}])"));
  EXPECT_FALSE(doc.contains("extensionsUsed"));
  expect_valid(t.file, in);
  fs::remove(t.file);
  fs::remove_all(dir);
}

// --texels-per-unit beyond one page: the charts keep the asked density on several pages, each
// page's primitive gets its own copy of the material pointing at that page's images, and every
// slot still reads as the input did.
TEST(Transfer, PagesKeepTheDensityAndEverySlot) {
  const fs::path dir = temp_path("pages");
  const fs::path in = textured_grid(dir);
  pipeline::RunOptions options;
  options.pack.resolution = 128;
  options.max_page_resolution = 128;
  options.texels_per_unit = 150.0;
  const Transferred t = transfer(in, "pages", options);
  ASSERT_GE(t.result.pages, 3);
  EXPECT_EQ(t.result.atlas_resolution, 128);
  EXPECT_NEAR(t.result.packing.texel_density, 150.0, 1e-9);
  RecordProperty("pages", t.result.pages);
  // The result holds the first page's images; write_result baked the others.
  for (const pipeline::TransferredTexture& x : t.result.transferred) EXPECT_EQ(x.page, 0);
  EXPECT_EQ(t.result.transferred.size(), 5u);
  // Each page's UVs in [0, 1]^2, and every page has faces.
  std::vector<int> faces_on(t.result.pages, 0);
  const io::UvLayout& L = t.result.layout;
  for (int f = 0; f < L.F.rows(); ++f) {
    ++faces_on.at(L.face_page(f));
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) {
        EXPECT_GE(L.uv(L.F(f, k), c), 0.0);
        EXPECT_LE(L.uv(L.F(f, k), c), 1.0);
      }
  }
  for (int page = 0; page < t.result.pages; ++page) EXPECT_GT(faces_on[page], 0) << page;
  expect_faithful_slots(t);
  // One primitive and one material per page, the copies named after it with its factors.
  const json doc = glb_json(t.file);
  ASSERT_EQ(doc["meshes"][0]["primitives"].size(), static_cast<size_t>(t.result.pages));
  ASSERT_EQ(doc["materials"].size(), static_cast<size_t>(t.result.pages));
  for (int page = 1; page < t.result.pages; ++page) {
    const json& mat = doc["materials"][doc["meshes"][0]["primitives"][page]["material"].get<int>()];
    EXPECT_EQ(mat["name"], "textured page " + std::to_string(page));
    EXPECT_EQ(mat["normalTexture"]["scale"], 0.7);
    EXPECT_NE(mat["pbrMetallicRoughness"]["baseColorTexture"]["index"],
              doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"]);
  }
  expect_rewritten_materials(doc);
  // The input's one warning (a normal map without TANGENT) once per page's primitive, no other.
  const auto issues = test_support::validate_gltf(t.file);
  if (issues) {
    EXPECT_EQ(issues->errors, 0) << issues->messages;
    EXPECT_EQ(issues->warnings, t.result.pages) << issues->messages;
    std::istringstream lines(issues->messages);
    for (std::string line; std::getline(lines, line);)
      EXPECT_EQ(line.rfind("MESH_PRIMITIVE_GENERATED_TANGENT_SPACE", 0), 0u) << line;
  }
  fs::remove(t.file);
  fs::remove_all(dir);
}

TEST(Transfer, RerunsAreByteIdenticalAndOldUvsCanBeKept) {
  const fs::path in = kAssimp / "BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  const Transferred a = transfer(in, "box_a", 512, true);
  const Transferred b = transfer(in, "box_b", 512, true);
  EXPECT_EQ(file_bytes(a.file), file_bytes(b.file));
  EXPECT_GE(fidelity(a, io::kBaseColorSlot, 2000).psnr_db, 35.0);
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
  // png: one value per channel (auto would write the logo's palette, which snaps the fill).
  const fs::path png8 = bake("png8.glb", "--texture-format png"), png16 = bake("png16.glb", "--texture-bits 16"),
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
  const Fidelity f = fidelity(t, io::kBaseColorSlot, 3000);
  EXPECT_EQ(f.samples, 3000);
  EXPECT_GE(f.psnr_db, 35.0);
  RecordProperty("base_color_psnr_db", std::to_string(f.psnr_db));
  // Every face alike (small faces, e.g. the Duck's eyes, which the old UVs magnify, weigh more).
  RecordProperty("base_color_psnr_db_per_face", std::to_string(fidelity(t, io::kBaseColorSlot, 3000, false).psnr_db));
  expect_rewritten_materials(glb_json(t.file));
  expect_valid(t.file, in);
  fs::remove(t.file);
}

// The truck's texture is a palette PNG of 2048^2: its atlas at that size is one too, of the
// input's colours, and stays within 1.1x the input image's bytes (a truecolour PNG was 2.4x,
// a palette PNG with the "up" filter 1.25x).
TEST(Transfer, PaletteInputGivesAPaletteAtlasOfItsSize) {
  const fs::path in = test_support::model_file("CesiumMilkTruck/CesiumMilkTruck.gltf");
  ASSERT_TRUE(fs::exists(in)) << in;
  const Transferred t = transfer(in, "palette_truck", 2048);
  const std::string atlas = glb_image_bytes(t.file, 0);
  const std::vector<std::uint8_t> atlas_bytes(atlas.begin(), atlas.end());
  const std::vector<io::Rgba8> input_palette = io::image_palette(t.in, 0);
  ASSERT_FALSE(input_palette.empty());
  EXPECT_EQ(io::png_palette(atlas_bytes), input_palette);
  const double input_bytes = static_cast<double>(fs::file_size(in.parent_path() / "CesiumMilkTruck.png"));
  EXPECT_LE(atlas.size(), 1.1 * input_bytes);
  RecordProperty("atlas_over_input_bytes", std::to_string(atlas.size() / input_bytes));
  fs::remove(t.file);
}

INSTANTIATE_TEST_SUITE_P(Models, SharedTransfer,
                         ::testing::Values("Duck/Duck.gltf", "BoxTextured/BoxTextured.gltf",
                                           "CesiumMilkTruck/CesiumMilkTruck.gltf"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

}  // namespace
