// Every texture slot a material references, extensions included, transferred end to end
// (tests/pipeline/transfer_support.h measures it); textures texflat cannot move; the sampler
// filters; the textured shared models not covered by transfer_test.
#include <gtest/gtest.h>

#include <set>

#include "pipeline/transfer_support.h"
#include "seams/mesh/shapes.h"
#include "texture/io/image_io.h"
#include "texture/bake/mip_pyramid.h"
#include "texture/bake/rasterize.h"

namespace {

using namespace transfer_support;

// A smooth pattern of `channels` channels, different for each seed.
io::Image pattern(int size, int channels, int seed) {
  io::Image image(size, size, channels);
  const double two_pi = 2.0 * mesh::kPi;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      for (int c = 0; c < channels; ++c) {
        const double u = (x + 0.5) / size, v = (y + 0.5) / size;
        image.at(x, y, c) = static_cast<float>(0.5 + 0.35 * std::sin(two_pi * ((1 + (seed + c) % 3) * u + (1 + seed % 2) * v) + seed + c));
      }
  return image;
}

// Tangent-space normals of a height field (tilts up to ~30 degrees).
io::Image normal_pattern(int size) {
  io::Image image(size, size, 3);
  const double two_pi = 2.0 * mesh::kPi;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const Eigen::Vector3d n =
          Eigen::Vector3d(-0.5 * std::cos(two_pi * 2 * u), -0.4 * std::sin(two_pi * v), 1.0).normalized();
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = static_cast<float>(0.5 * (n[c] + 1.0));
    }
  return image;
}

// Anisotropy: RG a unit direction turning across the image, B the strength.
io::Image direction_pattern(int size) {
  io::Image image(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double angle = 2.0 * mesh::kPi * (x + 0.5) / size * 0.5 + 0.3;
      image.at(x, y, 0) = static_cast<float>(0.5 * (std::cos(angle) + 1.0));
      image.at(x, y, 1) = static_cast<float>(0.5 * (std::sin(angle) + 1.0));
      image.at(x, y, 2) = static_cast<float>(0.3 + 0.6 * (y + 0.5) / size);
    }
  return image;
}

struct ExtensionSlot {
  const char* extension;
  const char* property;
  int texcoord;
};

// Every texture slot of the KHR_materials_* extensions the issue names, one image each; the
// clearcoat roughness reads TEXCOORD_1, the anisotropy has a KHR_texture_transform.
const ExtensionSlot kExtensionSlots[] = {
    {"KHR_materials_sheen", "sheenColorTexture", 0},
    {"KHR_materials_sheen", "sheenRoughnessTexture", 0},
    {"KHR_materials_clearcoat", "clearcoatTexture", 0},
    {"KHR_materials_clearcoat", "clearcoatRoughnessTexture", 1},
    {"KHR_materials_clearcoat", "clearcoatNormalTexture", 0},
    {"KHR_materials_transmission", "transmissionTexture", 0},
    {"KHR_materials_volume", "thicknessTexture", 0},
    {"KHR_materials_specular", "specularTexture", 0},
    {"KHR_materials_specular", "specularColorTexture", 0},
    {"KHR_materials_iridescence", "iridescenceTexture", 0},
    {"KHR_materials_iridescence", "iridescenceThicknessTexture", 0},
    {"KHR_materials_anisotropy", "anisotropyTexture", 0},
};

fs::path extension_grid(const fs::path& dir) {
  json doc = grid_document(dir);
  doc["images"] = json::array();
  doc["textures"] = json::array();
  json extensions = json::object();
  std::set<std::string> used;
  int seed = 0;
  for (const ExtensionSlot& s : kExtensionSlots) {
    const std::string name = std::string(s.property) + ".png";
    const std::string slot = std::string("/extensions/") + s.extension + "/" + s.property;
    const io::TextureKind kind = io::texture_kind(slot);
    const io::Image image = kind == io::TextureKind::kNormal      ? normal_pattern(64)
                                 : kind == io::TextureKind::kDirection ? direction_pattern(64)
                                                                            : pattern(48 + 8 * (seed % 3), seed % 2 ? 1 : 3, seed);
    io::WriteImageOptions options;
    options.srgb = kind == io::TextureKind::kColor;
    io::write_image((dir / name).string(), image, options);
    doc["images"].push_back({{"uri", name}});
    doc["textures"].push_back({{"source", seed}});
    json info = {{"index", seed}};
    if (s.texcoord) info["texCoord"] = s.texcoord;
    if (kind == io::TextureKind::kDirection)
      info["extensions"] = {{"KHR_texture_transform", {{"offset", {0.1, 0.05}}, {"scale", {0.8, 0.9}}}}};
    extensions[s.extension][s.property] = info;
    used.insert(s.extension);
    ++seed;
  }
  extensions["KHR_materials_anisotropy"]["anisotropyStrength"] = 0.8;
  // A core normal map too: it gives the anisotropy its tangent space (the validator asks for one).
  io::WriteImageOptions linear;
  linear.srgb = false;
  io::write_image((dir / "normal.png").string(), normal_pattern(64), linear);
  doc["images"].push_back({{"uri", "normal.png"}});
  doc["textures"].push_back({{"source", seed}});
  doc["materials"] = {{{"name", "extended"}, {"extensions", extensions}, {"normalTexture", {{"index", seed}}}}};
  doc["meshes"][0]["primitives"][0]["material"] = 0;
  doc["extensionsUsed"] = json(used);
  doc["extensionsUsed"].push_back("KHR_texture_transform");
  std::ofstream(dir / "grid.gltf") << doc.dump(2);
  return dir / "grid.gltf";
}

TEST(TransferredTextures, EveryExtensionSlot) {
  const fs::path dir = temp_path("extensions");
  const fs::path in = extension_grid(dir);
  const Transferred t = transfer(in, "extensions", 1024);
  ASSERT_EQ(t.result.transferred.size(), std::size(kExtensionSlots) + 1);
  EXPECT_TRUE(t.result.kept_textures.empty());
  for (const ExtensionSlot& s : kExtensionSlots) {
    const std::string slot = std::string("/extensions/") + s.extension + "/" + s.property;
    const Fidelity f = fidelity(t, slot, 3000);
    ASSERT_EQ(f.samples, 3000) << slot;
    const io::TextureKind kind = io::texture_kind(slot);
    if (kind == io::TextureKind::kNormal || kind == io::TextureKind::kDirection) {
      EXPECT_LE(f.angle_quantile(0.5), 1.0) << slot;
      EXPECT_LE(f.angle_quantile(0.95), 3.0) << slot;
      RecordProperty(std::string(s.property) + "_median_deg", std::to_string(f.angle_quantile(0.5)));
    } else {
      EXPECT_GE(f.psnr_db, 35.0) << slot;
      RecordProperty(std::string(s.property) + "_psnr_db", std::to_string(f.psnr_db));
    }
  }
  const json doc = glb_json(t.file);
  // Every info points at an atlas with texCoord 0 and no transform (fidelity checks it too);
  // the extension's factors are unchanged, and KHR_texture_transform is no longer declared.
  EXPECT_EQ(doc["materials"][0]["extensions"]["KHR_materials_anisotropy"]["anisotropyStrength"], 0.8);
  EXPECT_FALSE(doc["materials"][0]["extensions"]["KHR_materials_clearcoat"]["clearcoatRoughnessTexture"].contains("texCoord"));
  EXPECT_EQ(std::count(doc["extensionsUsed"].begin(), doc["extensionsUsed"].end(), "KHR_texture_transform"), 0);
  // One atlas per slot; the two normal maps come from equal images through the same UVs: one.
  EXPECT_EQ(count_images(doc), static_cast<int>(std::size(kExtensionSlots)));
  expect_valid(t.file, in);
  fs::remove(t.file);
  fs::remove_all(dir);
}

// A texture whose image cannot be decoded stays, reading the input's UVs kept as TEXCOORD_1.
TEST(TransferredTextures, TextureThatCannotMoveReadsTheOldUvs) {
  const fs::path dir = temp_path("kept");
  json doc = grid_document(dir);
  io::write_image((dir / "base.png").string(), pattern(64, 3, 1));
  std::ofstream(dir / "broken.png") << "not a png";
  doc["images"] = {{{"uri", "base.png"}}, {{"uri", "broken.png"}, {"mimeType", "image/png"}}};
  doc["textures"] = {{{"source", 0}}, {{"source", 1}}};
  doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                       {"extensions", {{"KHR_materials_sheen", {{"sheenRoughnessTexture", {{"index", 1}}}}}}}}};
  doc["meshes"][0]["primitives"][0]["material"] = 0;
  doc["extensionsUsed"] = {"KHR_materials_sheen"};
  std::ofstream(dir / "grid.gltf") << doc.dump(2);
  const Transferred t = transfer(dir / "grid.gltf", "kept", 512);
  ASSERT_EQ(t.result.kept_textures.size(), 1u);
  EXPECT_EQ(t.result.kept_textures[0].slot, "/extensions/KHR_materials_sheen/sheenRoughnessTexture");
  EXPECT_TRUE(std::any_of(t.result.warnings.begin(), t.result.warnings.end(), [](const std::string& w) {
    return w.find("sheenRoughnessTexture") != std::string::npos && w.find("kept") != std::string::npos;
  }));
  EXPECT_GE(fidelity(t, io::kBaseColorSlot, 2000).psnr_db, 35.0);
  const json out = glb_json(t.file);
  const json& kept = out["materials"][0]["extensions"]["KHR_materials_sheen"]["sheenRoughnessTexture"];
  EXPECT_EQ(kept["texCoord"], 1);
  // The kept texture's image is the input's bytes; TEXCOORD_1 holds the input's TEXCOORD_0.
  const int image = out["textures"][kept["index"].get<int>()]["source"].get<int>();
  EXPECT_EQ(glb_image_bytes(t.file, image), "not a png");
  ASSERT_GE(t.out.mesh.UV.size(), 2u);
  double worst = 0.0;
  for (int f = 0; f < t.out.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = t.out.mesh.F(f, k);
      worst = std::max(worst, (t.out.mesh.UV[1].row(v) - t.out.mesh.V.row(v).leftCols(2)).norm());
    }
  EXPECT_LT(worst, 1e-6);
  fs::remove(t.file);
  fs::remove_all(dir);
}

// A base colour tiled 30 times: the warning names the repeat and the resolution that keeps
// the texel density (the bake itself is prefiltered: tests/texture/bake_test.cpp).
// The grid with one base colour texture, `size`^2 of pattern seed 2 (scaled `tiling` times by
// KHR_texture_transform when not 1), its transfer into a `resolution`^2 atlas, and the
// warning that contains `part` ("" if none).
struct BaseColorGrid {
  fs::path dir;
  Transferred t;
  std::string warning;
};

BaseColorGrid base_color_grid(const std::string& name, int size, double tiling, int resolution, const std::string& part) {
  BaseColorGrid g{temp_path(name), {}, {}};
  json doc = grid_document(g.dir);
  io::write_image((g.dir / "base.png").string(), pattern(size, 3, 2));
  doc["images"] = {{{"uri", "base.png"}}};
  doc["textures"] = {{{"source", 0}}};
  json info = {{"index", 0}};
  if (tiling != 1.0) {
    info["extensions"] = {{"KHR_texture_transform", {{"scale", {tiling, tiling}}}}};
    doc["extensionsUsed"] = {"KHR_texture_transform"};
  }
  doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", info}}}}};
  doc["meshes"][0]["primitives"][0]["material"] = 0;
  std::ofstream(g.dir / "grid.gltf") << doc.dump(2);
  g.t = transfer(g.dir / "grid.gltf", name, resolution);
  for (const std::string& w : g.t.result.warnings)
    if (w.find(part) != std::string::npos) g.warning = w;
  return g;
}

TEST(TransferredTextures, TiledTextureWarnsWithTheResolution) {
  const BaseColorGrid g = base_color_grid("tiled", 64, 30.0, 256, "baseColorTexture repeats 30.0x: ");
  ASSERT_FALSE(g.warning.empty());
  EXPECT_NE(g.warning.find("^2 keeps its texel density (the atlas is 256^2"), std::string::npos) << g.warning;
  RecordProperty("warning", g.warning);
  fs::remove(g.t.file);
  fs::remove_all(g.dir);
}

// Issue 19: a texture much denser than the atlas is decoded at the size the bake can use (a
// 1 MB PNG of 16384^2 took 8.4 GB): 2048^2 into a 256^2 atlas is read at about 1/8 per side, yet
// the warning measures the file's own density and the atlas matches the texture.
TEST(TransferredTextures, DenseTextureIsDecodedAtTheAtlasSize) {
  const BaseColorGrid g = base_color_grid("dense", 2048, 1.0, 256, "baseColorTexture is minified ");
  ASSERT_FALSE(g.warning.empty());
  EXPECT_NE(g.warning.find("is minified 8.3x into the atlas: 4096^2 keeps its texel density (the atlas is 256^2"),
            std::string::npos)
      << g.warning;
  EXPECT_GE(fidelity(g.t, io::kBaseColorSlot, 2000).psnr_db, 35.0);
  fs::remove(g.t.file);
  fs::remove_all(g.dir);
}

// The atlas textures keep the input's filters and clamp to the edge.
TEST(TransferredTextures, SamplersKeepTheFilters) {
  const fs::path in = test_support::model_file("Duck/Duck.gltf");
  const json input = json::parse(file_bytes(in));
  const Transferred t = transfer(in, "duck_sampler", 512);
  const json out = glb_json(t.file);
  const json& texture = out["textures"][out["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"].get<int>()];
  const json& sampler = out["samplers"][texture["sampler"].get<int>()];
  EXPECT_EQ(sampler["magFilter"], input["samplers"][0]["magFilter"]);
  EXPECT_EQ(sampler["minFilter"], input["samplers"][0]["minFilter"]);
  EXPECT_EQ(sampler["wrapS"], 33071);
  EXPECT_EQ(sampler["wrapT"], 33071);
  fs::remove(t.file);
}

// spot (OBJ + a PNG beside it) as glTF with its texture as baseColor.
TEST(TransferredTextures, Spot) {
  const fs::path obj = test_support::model_file("spot/spot.obj");
  const fs::path dir = temp_path("spot");
  fs::create_directories(dir);
  io::write_gltf(io::load_model(obj), nullptr, dir / "spot.gltf");
  fs::copy_file(test_support::model_file("spot/spot_texture.png"), dir / "spot_texture.png");
  json doc = json::parse(file_bytes(dir / "spot.gltf"));
  doc["images"] = {{{"uri", "spot_texture.png"}}};
  doc["textures"] = {{{"source", 0}}};
  doc["materials"] = {{{"name", "spot"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  for (json& p : doc["meshes"][0]["primitives"]) p["material"] = 0;
  std::ofstream(dir / "spot.gltf") << doc.dump(2);
  const Transferred t = transfer(dir / "spot.gltf", "spot", 2048);
  const Fidelity f = fidelity(t, io::kBaseColorSlot, 3000);
  EXPECT_EQ(f.samples, 3000);
  EXPECT_GE(f.psnr_db, 35.0);
  RecordProperty("base_color_psnr_db", std::to_string(f.psnr_db));
  expect_valid(t.file, dir / "spot.gltf");
  fs::remove(t.file);
  fs::remove_all(dir);
}

// ---- far view: the coarse mip levels along the seams ---------------------------------------

// Texels of a size x size image that faces F with UV cover.
std::vector<bool> covered_texels(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, int width, int height) {
  bake::RasterOptions options;
  options.width = width;
  options.height = height;
  const bake::RasterResult raster = bake::rasterize(F, UV, options);
  std::vector<bool> covered(raster.face.size());
  for (Eigen::Index i = 0; i < raster.face.size(); ++i) covered[i] = raster.face(i) >= 0;
  return covered;
}

// The faces of `model` whose material's baseColor reads the image `image` reads (#F' x 3).
Eigen::MatrixXi faces_reading(const io::Model& model, const std::vector<std::optional<SlotImage>>& images, int image) {
  std::vector<int> kept;
  for (int f = 0; f < model.mesh.num_faces(); ++f) {
    const int m = model.primitives[model.mesh.face_primitive(f)].material;
    if (m >= 0 && images[m] && images[m]->ref.image == image) kept.push_back(f);
  }
  Eigen::MatrixXi F(kept.size(), 3);
  for (size_t i = 0; i < kept.size(); ++i) F.row(i) = model.mesh.F.row(kept[i]);
  return F;
}

// Mean |mip level - level 0| (RGB) over the covered texels whose level-`level` texel also
// covers uncovered ones: what a far view shows along the chart borders instead of the surface.
double far_view_error(const std::vector<io::Image>& levels, const std::vector<bool>& covered, int level,
                      io::WrapMode wrap) {
  const io::Image& base = levels[0];
  const int block = 1 << level;
  double sum = 0.0;
  long long n = 0;
  for (int by = 0; by < base.height; by += block)
    for (int bx = 0; bx < base.width; bx += block) {
      bool any_covered = false, any_empty = false;
      for (int y = by; y < std::min(by + block, base.height); ++y)
        for (int x = bx; x < std::min(bx + block, base.width); ++x)
          (covered[static_cast<size_t>(y) * base.width + x] ? any_covered : any_empty) = true;
      if (!any_covered || !any_empty) continue;
      for (int y = by; y < std::min(by + block, base.height); ++y)
        for (int x = bx; x < std::min(bx + block, base.width); ++x) {
          if (!covered[static_cast<size_t>(y) * base.width + x]) continue;
          const Eigen::Vector2d uv((x + 0.5) / base.width, (y + 0.5) / base.height);
          const Eigen::VectorXf far = bake::sample_trilinear(levels, uv, level, wrap, wrap);
          for (int c = 0; c < 3; ++c) sum += std::abs(far[c] - base.at(x, y, std::min(c, base.channels - 1)));
          n += 3;
        }
    }
  return n ? sum / n : 0.0;
}

// `image` with every texel farther than `rings` (Chebyshev) from a covered one set to 0: the
// atlas as a gutter-only fill would leave it.
io::Image gutter_only(const io::Image& image, const std::vector<bool>& covered, int rings) {
  io::Image out = image;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      bool near = false;
      for (int dy = -rings; dy <= rings && !near; ++dy)
        for (int dx = -rings; dx <= rings && !near; ++dx) {
          const int nx = x + dx, ny = y + dy;
          near = nx >= 0 && ny >= 0 && nx < image.width && ny < image.height &&
                 covered[static_cast<size_t>(ny) * image.width + nx];
        }
      if (!near)
        for (int c = 0; c < image.channels; ++c) out.at(x, y, c) = 0.0f;
    }
  return out;
}

class FarView : public ::testing::TestWithParam<const char*> {};

// The atlas's three coarsest levels from 8 x 8 up, against the input's levels of the same
// footprint on the surface (texel density matched): the atlas differs from the surface colour
// along its seams by no more than the input does along its own.
TEST_P(FarView, CoarseLevelsAlongSeams) {
  const fs::path in = test_support::model_file(GetParam());
  const int resolution = 512;
  const Transferred t = transfer(in, fs::path(GetParam()).stem().string() + "_far", resolution);
  const auto old_images = slot_images(t.in, io::kBaseColorSlot);
  const auto new_images = slot_images(t.out, io::kBaseColorSlot);
  const size_t m = std::find_if(old_images.begin(), old_images.end(), [](const auto& i) { return i.has_value(); }) -
                   old_images.begin();
  ASSERT_TRUE(m < old_images.size() && new_images[m]);
  const io::Image& old_image = old_images[m]->image;
  const io::Image& atlas = new_images[m]->image;
  const std::vector<bool> old_covered = covered_texels(faces_reading(t.in, old_images, old_images[m]->ref.image), t.in.mesh.UV[0], old_image.width, old_image.height);
  const std::vector<bool> new_covered = covered_texels(faces_reading(t.out, new_images, new_images[m]->ref.image), t.out.mesh.UV[0], atlas.width, atlas.height);
  const auto count = [](const std::vector<bool>& v) { return static_cast<double>(std::count(v.begin(), v.end(), true)); };
  // Texels per unit of surface, linear: the input's over the atlas's.
  const double density = std::sqrt(count(old_covered) / count(new_covered));
  const auto clamp = io::WrapMode::kClampToEdge;
  const auto old_levels = bake::mip_pyramid(old_image, clamp, clamp), new_levels = bake::mip_pyramid(atlas, clamp, clamp);
  const auto black_levels = bake::mip_pyramid(gutter_only(atlas, new_covered, 8), clamp, clamp);
  const int coarsest = static_cast<int>(new_levels.size()) - 4;  // 8 x 8 for a 512 atlas
  for (int level = coarsest - 2; level <= coarsest; ++level) {
    const int old_level = std::clamp(static_cast<int>(std::lround(level + std::log2(density))), 0,
                                     static_cast<int>(old_levels.size()) - 1);
    const double e_atlas = far_view_error(new_levels, new_covered, level, clamp);
    const double e_input = far_view_error(old_levels, old_covered, old_level, clamp);
    const double e_gutter = far_view_error(black_levels, new_covered, level, clamp);
    EXPECT_LE(e_atlas, e_input) << "level " << level;
    EXPECT_LE(e_atlas, e_gutter) << "level " << level;  // no worse than leaving the background
    RecordProperty("level_" + std::to_string(level) + "_atlas_input_gutter_only",
                   std::to_string(e_atlas) + " " + std::to_string(e_input) + " " + std::to_string(e_gutter));
  }
  fs::remove(t.file);
}

INSTANTIATE_TEST_SUITE_P(Models, FarView, ::testing::Values("Duck/Duck.gltf", "CesiumMilkTruck/CesiumMilkTruck.gltf"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

}  // namespace
