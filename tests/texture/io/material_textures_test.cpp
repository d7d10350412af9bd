// material_textures / material_image on the assimp-testmodels glTF samples.
#include "texture/io/material_textures.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "seams/mesh/errors.h"
#include "seams/mesh/shapes.h"

namespace {

namespace fs = std::filesystem;
using TextureSlot = std::string;  // a slot: a JSON pointer inside the material
using io::WrapMode;

const fs::path kAssimp = "/usr/share/assimp/models/glTF2";

TEST(MaterialTextures, TransformsSamplersAndImages) {
  const fs::path file = kAssimp / "textureTransform/TextureTransformTest.gltf";
  if (!fs::exists(file)) GTEST_SKIP() << "assimp-testmodels not installed";
  const io::Model model = io::load_model(file);
  const auto materials = io::material_textures(model);
  ASSERT_EQ(materials.size(), 9u);
  for (const auto& m : materials) {
    ASSERT_EQ(m.slots.size(), 1u);
    EXPECT_EQ(m.slots[0].slot, io::kBaseColorSlot);
    EXPECT_EQ(m.slots[0].texcoord, 0);
  }
  // "All": offset (-0.2, -0.1), rotation 0.3, scale 1.5; texture 1 (Arrow.png) with sampler 0 (clamp).
  const io::TextureReference& all = materials[5].slots[0];
  EXPECT_EQ(all.texture, 1);
  EXPECT_EQ(all.image, 1);
  EXPECT_TRUE(all.has_transform);
  EXPECT_DOUBLE_EQ(all.transform.offset.x(), -0.2);
  EXPECT_DOUBLE_EQ(all.transform.offset.y(), -0.1);
  EXPECT_DOUBLE_EQ(all.transform.rotation, 0.3);
  EXPECT_DOUBLE_EQ(all.transform.scale.x(), 1.5);
  EXPECT_EQ(all.wrap_u, WrapMode::kClampToEdge);
  EXPECT_EQ(all.wrap_v, WrapMode::kClampToEdge);
  // "Correct": no transform, no sampler: identity and repeat.
  const io::TextureReference& plain = materials[6].slots[0];
  EXPECT_FALSE(plain.has_transform);
  EXPECT_EQ(plain.transform.scale, Eigen::Vector2d(1, 1));
  EXPECT_EQ(plain.wrap_u, WrapMode::kRepeat);
  // External files, decoded with their channel counts.
  const io::Image uv = io::material_image(model, 0), arrow = io::material_image(model, 1),
                       correct = io::material_image(model, 2);
  EXPECT_EQ(uv.width, 256);
  EXPECT_EQ(uv.channels, 4);
  EXPECT_EQ(arrow.width, 128);
  EXPECT_EQ(correct.channels, 3);
  EXPECT_THROW(io::material_image(model, 5), mesh::InvalidInput);
}

TEST(MaterialTextures, SecondTexcoordSetAndSlotNames) {
  const fs::path file = kAssimp / "BoxTexcoords-glTF/boxTexcoords.gltf";
  if (!fs::exists(file)) GTEST_SKIP() << "assimp-testmodels not installed";
  const auto materials = io::material_textures(io::load_model(file));
  ASSERT_EQ(materials.size(), 1u);
  ASSERT_EQ(materials[0].slots.size(), 2u);
  EXPECT_EQ(materials[0].slots[0].slot, io::kBaseColorSlot);
  EXPECT_EQ(materials[0].slots[0].texcoord, 0);
  EXPECT_EQ(materials[0].slots[1].slot, io::kMetallicRoughnessSlot);
  EXPECT_EQ(materials[0].slots[1].texcoord, 1);
  EXPECT_EQ(io::slot_name(io::kMetallicRoughnessSlot), "metallicRoughnessTexture");
  EXPECT_EQ(materials[0].slots[1].kind, io::TextureKind::kData);
  EXPECT_EQ(io::texture_kind(io::kEmissiveSlot), io::TextureKind::kColor);
  EXPECT_EQ(io::texture_kind("/extensions/KHR_materials_sheen/sheenColorTexture"), io::TextureKind::kColor);
  EXPECT_EQ(io::texture_kind("/extensions/KHR_materials_clearcoat/clearcoatNormalTexture"),
            io::TextureKind::kNormal);
  EXPECT_EQ(io::texture_kind("/extensions/KHR_materials_anisotropy/anisotropyTexture"),
            io::TextureKind::kDirection);
  EXPECT_EQ(io::texture_kind(io::kOcclusionSlot), io::TextureKind::kData);
}

TEST(MaterialTextures, ExtensionTexturesAreListedAndJpegsDecoded) {
  const fs::path file = kAssimp / "ClearCoat-glTF/ClearCoatTest.gltf";
  if (!fs::exists(file)) GTEST_SKIP() << "assimp-testmodels not installed";
  const io::Model model = io::load_model(file);
  const auto materials = io::material_textures(model);
  int clearcoat = 0, normals = 0;
  for (const auto& m : materials)
    for (const auto& s : m.slots) {
      normals += s.kind == io::TextureKind::kNormal;
      clearcoat += s.slot.rfind("/extensions/KHR_materials_clearcoat/", 0) == 0;
    }
  // BaseNorm_Base/_Coated, CoatNorm_Coating, SharedNorm_Base/_Coated/_Coating, and the
  // clearcoatNormalTextures.
  EXPECT_GT(normals, 6);
  EXPECT_GT(clearcoat, 0);
  // Core slots first, then the extensions' by slot.
  for (const auto& m : materials)
    for (size_t i = 1; i < m.slots.size(); ++i) EXPECT_TRUE(io::slot_less(m.slots[i - 1].slot, m.slots[i].slot));
  EXPECT_EQ(io::material_image(model, 4).channels, 3);  // the JPEG normal map
}

TEST(MaterialTextures, ModelsWithoutGltfHaveNone) {
  const io::Model model = io::model_from_mesh(mesh::make_tetrahedron(), "tet");
  for (const auto& m : io::material_textures(model)) EXPECT_TRUE(m.slots.empty());
  EXPECT_THROW(io::material_image(model, 0), mesh::InvalidInput);
}

}  // namespace
