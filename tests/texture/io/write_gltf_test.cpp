// write_gltf: round trips, layouts, atomic failure, and the Khronos glTF-Validator on outputs.
#include "texture/io/write_gltf.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "seams/mesh/errors.h"
#include "seams/mesh/weld.h"
#include "tests/support/data.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test_support::TempDir;

// The regular files directly in `dir`.
int count_files(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

json read_json(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (b.size() >= 20 && std::memcmp(b.data(), "glTF", 4) == 0) {
    uint32_t n;
    std::memcpy(&n, b.data() + 12, 4);
    return json::parse(b.begin() + 20, b.begin() + 20 + n);
  }
  return json::parse(b.begin(), b.end());
}

// numErrors of the Khronos glTF-Validator (tests/validator) per file, or empty when it is not
// installed. One node process for all files (node starts in about a second).
std::vector<int> validator_errors(const std::vector<fs::path>& files, std::string* report = nullptr) {
  const fs::path tool = fs::path(TEXFLAT_SOURCE_DIR) / "tests/validator";
  if (files.empty() || !fs::exists(tool / "node_modules/gltf-validator") ||
      std::system("node --version > /dev/null 2>&1") != 0)
    return {};
  const fs::path out = files[0].string() + ".report.json";
  std::string cmd = "node '" + (tool / "validate.mjs").string() + "'";
  for (const fs::path& f : files) cmd += " '" + f.string() + "'";
  cmd += " > '" + out.string() + "'";
  if (std::system(cmd.c_str()) != 0) return std::vector<int>(files.size(), 1000);
  json r = read_json(out);
  fs::remove(out);
  if (files.size() == 1) r = json::array({r});
  std::vector<int> errors;
  for (size_t i = 0; i < files.size(); ++i) {
    errors.push_back(r[i]["issues"]["numErrors"].get<int>());
    if (report)
      for (const json& m : r[i]["issues"]["messages"])
        if (m["severity"] == 0)
          *report += files[i].filename().string() + ": " + m["code"].get<std::string>() + " " + m["pointer"].dump() + " " +
                     m["message"].get<std::string>() + "\n";
  }
  return errors;
}
int validator_errors(const fs::path& file, std::string* report = nullptr) {
  const std::vector<int> e = validator_errors(std::vector<fs::path>{file}, report);
  return e.empty() ? -1 : e[0];
}

#define EXPECT_VALID(file)                                                      \
  do {                                                                          \
    std::string report;                                                         \
    const int errors = validator_errors(file, &report);                         \
    if (errors >= 0) {                                                          \
      EXPECT_EQ(errors, 0) << (file) << "\n" << report;                        \
    }                                                                           \
  } while (0)


// Identity layout of a loaded model with a recognisable UV (x, y of each vertex).
io::UvLayout planar_layout(const io::Model& m) {
  io::UvLayout L;
  const int n = m.mesh.num_vertices();
  L.source_vertex = Eigen::VectorXi::LinSpaced(n, 0, n - 1);
  L.uv = m.mesh.V.leftCols(2);
  L.F = m.mesh.F;
  L.face_primitive = m.mesh.face_primitive;
  return L;
}

// A valid 1x1 RGB PNG (stored deflate block, real CRCs), for embedding tests.
std::vector<unsigned char> tiny_png(unsigned char r, unsigned char g, unsigned char b) {
  auto crc32 = [](const unsigned char* d, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
      c ^= d[i];
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  std::vector<unsigned char> out = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  auto be32 = [](std::vector<unsigned char>& v, uint32_t x) {
    for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<unsigned char>(x >> s));
  };
  auto chunk = [&](const char* type, const std::vector<unsigned char>& data) {
    be32(out, static_cast<uint32_t>(data.size()));
    std::vector<unsigned char> body(type, type + 4);
    body.insert(body.end(), data.begin(), data.end());
    out.insert(out.end(), body.begin(), body.end());
    be32(out, crc32(body.data(), body.size()));
  };
  std::vector<unsigned char> ihdr;
  be32(ihdr, 1);
  be32(ihdr, 1);
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});
  chunk("IHDR", ihdr);
  const unsigned char raw[4] = {0, r, g, b};
  uint32_t a = 1, bsum = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, bsum = (bsum + a) % 65521;
  std::vector<unsigned char> z = {0x78, 0x01, 0x01, 4, 0, 0xFB, 0xFF, raw[0], raw[1], raw[2], raw[3]};
  be32(z, (bsum << 16) | a);
  chunk("IDAT", z);
  chunk("IEND", {});
  return out;
}

}  // namespace

TEST(WriteGltf, RoundTripKeepsMaterialsNodesTexturesAndExtras) {
  const fs::path in = test_support::model_file("CesiumMilkTruck/CesiumMilkTruck.gltf");
  TempDir dir;
  const io::Model m = io::load_model(in);
  const json before = read_json(in);
  for (const char* name : {"truck.glb", "truck.gltf"}) {
    SCOPED_TRACE(name);
    const fs::path out = dir / name;
    io::write_gltf(m, nullptr, out);
    const json after = read_json(out);
    EXPECT_EQ(after["nodes"], before["nodes"]);  // names, children, transforms, meshes unchanged
    EXPECT_EQ(after["materials"], before["materials"]);
    EXPECT_EQ(after["textures"], before["textures"]);
    EXPECT_EQ(after["scenes"], before["scenes"]);
    EXPECT_EQ(after["animations"].size(), before["animations"].size());
    EXPECT_EQ(after["images"].size(), before["images"].size());
    EXPECT_FALSE(after["images"][0].contains("uri"));  // embedded
    EXPECT_EQ(after["buffers"].size(), 1u);
    const io::Model back = io::load_model(out);
    EXPECT_EQ(back.mesh.num_faces(), m.mesh.num_faces());
    EXPECT_EQ(back.mesh.num_vertices(), m.mesh.num_vertices());
    EXPECT_EQ(back.materials, m.materials);
    EXPECT_TRUE(back.mesh.V.isApprox(m.mesh.V));
    EXPECT_EQ(back.mesh.F, m.mesh.F);
    ASSERT_EQ(back.mesh.UV.size(), m.mesh.UV.size());
    EXPECT_TRUE(back.mesh.UV[0].isApprox(m.mesh.UV[0]));
    EXPECT_VALID(out);
  }
  EXPECT_TRUE(fs::exists(dir / "truck.bin"));
  EXPECT_EQ(count_files(dir.path()), 3);  // truck.glb, truck.gltf, truck.bin: no temporaries left
  // A name that needs percent-encoding in the buffer URI.
  io::write_gltf(m, nullptr, dir / "my truck.gltf");
  EXPECT_EQ(read_json(dir / "my truck.gltf")["buffers"][0]["uri"], "my%20truck.bin");
  EXPECT_EQ(io::load_model(dir / "my truck.gltf").mesh.num_faces(), m.mesh.num_faces());
}

TEST(WriteGltf, LayoutReplacesTexcoord0AndCanKeepTheOldOne) {
  const fs::path in = "/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  TempDir dir;
  const io::Model m = io::load_model(in);
  const io::UvLayout L = planar_layout(m);
  io::write_gltf(m, &L, dir / "new.glb");
  const io::Model a = io::load_model(dir / "new.glb");
  EXPECT_EQ(a.mesh.num_faces(), 12);
  EXPECT_EQ(a.mesh.num_vertices(), 24);
  ASSERT_EQ(a.mesh.UV.size(), 1u);
  EXPECT_TRUE(a.mesh.UV[0].isApprox(m.mesh.V.leftCols(2), 1e-7));
  EXPECT_VALID(dir / "new.glb");

  io::WriteOptions keep;
  keep.keep_old_uv_as_texcoord1 = true;
  io::write_gltf(m, &L, dir / "both.gltf", keep);
  const io::Model b = io::load_model(dir / "both.gltf");
  ASSERT_EQ(b.mesh.UV.size(), 2u);
  EXPECT_TRUE(b.mesh.UV[0].isApprox(m.mesh.V.leftCols(2), 1e-7));
  EXPECT_TRUE(b.mesh.UV[1].isApprox(m.mesh.UV[0], 1e-7));
  EXPECT_VALID(dir / "both.gltf");
}

TEST(WriteGltf, WeldedLayoutWithSourceFaceKeepsHardNormals) {
  // The box has 24 vertices (4 per side, flat normals) welded to 8 corners. A layout on the
  // welded mesh must still write 6 flat-shaded sides: each corner copies the normal of its
  // original face's corner, so 24 vertices come back (uv equal per welded vertex).
  const fs::path in = "/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  TempDir dir;
  const io::Model m = io::load_model(in);
  const mesh::WeldResult w = mesh::weld(m.mesh);
  ASSERT_EQ(w.mesh.num_vertices(), 8);
  io::UvLayout L;
  L.source_vertex = w.to_original;
  L.uv = w.mesh.V.leftCols(2);
  L.F = w.mesh.F;
  L.face_primitive = Eigen::VectorXi::Zero(w.mesh.num_faces());
  L.source_face = Eigen::VectorXi::LinSpaced(m.mesh.num_faces(), 0, m.mesh.num_faces() - 1);
  io::write_gltf(m, &L, dir / "welded.glb");
  const io::Model back = io::load_model(dir / "welded.glb");
  EXPECT_EQ(back.mesh.num_vertices(), 24);
  ASSERT_EQ(back.mesh.N.rows(), 24);
  for (int f = 0; f < back.mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = back.mesh.V.row(back.mesh.F(f, 0)), b = back.mesh.V.row(back.mesh.F(f, 1)),
                          c = back.mesh.V.row(back.mesh.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back.mesh.N.row(back.mesh.F(f, k)).dot(n), 1.0, 1e-6) << "face " << f;
  }
  EXPECT_VALID(dir / "welded.glb");

  // Without source_face the 8 welded vertices are written (attributes of source_vertex).
  L.source_face.resize(0);
  io::write_gltf(m, &L, dir / "smooth.glb");
  EXPECT_EQ(io::load_model(dir / "smooth.glb").mesh.num_vertices(), 8);
}

TEST(WriteGltf, ObjBecomesOnePrimitivePerGroupWithMaterials) {
  TempDir dir;
  std::ofstream(dir / "m.mtl") << "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n";
  std::ofstream(dir / "m.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 2\n"
                                  "g a\nusemtl red\nf 1//1 2//1 3//1 4//1\ng b\nusemtl blue\nf 1//1 3//1 4//1\n";
  const io::Model m = io::load_model(dir / "m.obj");
  EXPECT_EQ(m.document, nullptr);
  io::write_gltf(m, nullptr, dir / "m.glb");
  const json doc = read_json(dir / "m.glb");
  ASSERT_EQ(doc["meshes"][0]["primitives"].size(), 2u);
  EXPECT_EQ(doc["materials"][0]["name"], "red");
  EXPECT_EQ(doc["materials"][1]["pbrMetallicRoughness"]["baseColorFactor"], json({0.0, 0.0, 1.0, 1.0}));
  EXPECT_EQ(doc["meshes"][0]["primitives"][1]["material"], 1);
  const io::Model back = io::load_model(dir / "m.glb");
  EXPECT_EQ(back.mesh.num_faces(), 3);
  EXPECT_EQ(back.materials, m.materials);
  EXPECT_NEAR(back.mesh.N(0, 2), 1.0, 1e-7);  // the (0,0,2) normal is written unit length
  EXPECT_VALID(dir / "m.glb");

  // With a layout and a baked texture for material 0.
  const io::UvLayout L = planar_layout(m);
  io::WriteOptions o;
  const std::vector<unsigned char> png = tiny_png(255, 0, 0);
  o.baked.push_back({0, "image/png", png, "atlas"});
  io::write_gltf(m, &L, dir / "baked.gltf", o);
  const json baked = read_json(dir / "baked.gltf");
  EXPECT_EQ(baked["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"], 0);
  EXPECT_EQ(baked["images"][0]["mimeType"], "image/png");
  EXPECT_VALID(dir / "baked.gltf");
}

TEST(WriteGltf, DracoInputIsWrittenDecoded) {
  const fs::path in = test_support::data_file("bad/assimp/glTF2/draco/2CylinderEngine.gltf");
  TempDir dir;
  const io::Model m = io::load_model(in);
  io::write_gltf(m, nullptr, dir / "engine.glb");
  const json doc = read_json(dir / "engine.glb");
  EXPECT_FALSE(doc.contains("extensionsRequired"));
  EXPECT_FALSE(doc.contains("extensionsUsed"));
  EXPECT_EQ(doc["nodes"].size(), 82u);
  const io::Model back = io::load_model(dir / "engine.glb");
  EXPECT_EQ(back.mesh.num_faces(), m.mesh.num_faces());
  EXPECT_TRUE(back.mesh.V.isApprox(m.mesh.V));
  EXPECT_VALID(dir / "engine.glb");
}

TEST(WriteGltf, BadNormalsAreRepairedToUnitLength) {
  const fs::path in = test_support::data_file("bad/assimp/glTF2/BoxBadNormals-glTF-Binary/BoxBadNormals.glb");
  TempDir dir;
  const io::Model m = io::load_model(in);
  int bad = 0;
  for (int v = 0; v < m.mesh.N.rows(); ++v) bad += std::abs(m.mesh.N.row(v).norm() - 1.0) > 1e-3;
  EXPECT_EQ(bad, 8);
  const io::UvLayout L = planar_layout(m);
  io::write_gltf(m, &L, dir / "box.glb");
  const io::Model back = io::load_model(dir / "box.glb");
  for (int v = 0; v < back.mesh.N.rows(); ++v) EXPECT_NEAR(back.mesh.N.row(v).norm(), 1.0, 1e-6) << v;
  EXPECT_VALID(dir / "box.glb");
}

TEST(WriteGltf, FailuresLeaveNoOutput) {
  TempDir dir;
  std::ofstream(dir / "t.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const io::Model m = io::load_model(dir / "t.obj");
  io::UvLayout L = planar_layout(m);
  L.uv(1, 0) = std::nan("");
  EXPECT_THROW(io::write_gltf(m, &L, dir / "nan.glb"), mesh::InvalidInput);
  L = planar_layout(m);
  L.F(0, 2) = 7;
  EXPECT_THROW(io::write_gltf(m, &L, dir / "range.gltf"), mesh::InvalidInput);
  EXPECT_THROW(io::write_gltf(m, nullptr, dir / "missing_dir" / "x.glb"), mesh::IoError);
  EXPECT_THROW(io::write_gltf(m, nullptr, dir / "x.fbx"), mesh::InvalidInput);
  EXPECT_EQ(count_files(dir.path()), 1);  // only t.obj
}

TEST(WriteGltf, EveryReadableModelWritesValidGlb) {
  std::vector<fs::path> files;
  for (const char* rel : {"models/Duck/Duck.gltf", "models/2CylinderEngine.glb", "models/suzanne.obj", "models/cat.off",
                          "bad/assimp/glTF2/issue_3269/texcoord_crash.gltf", "bad/generated/isolated_vertices.gltf",
                          "bad/assimp/OBJ/concave_polygon.obj"})
    files.push_back(test_support::data_file(rel));
  for (const char* a : {"glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf",
                        "glTF2/simple_skin/simple_skin.gltf", "glTF2/textureTransform/TextureTransformTest.gltf",
                        "glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_06.gltf",
                        "PLY/Wuson.ply", "OBJ/spider.obj"})
    if (fs::exists(fs::path("/usr/share/assimp/models") / a)) files.push_back(fs::path("/usr/share/assimp/models") / a);
  if (files.empty()) GTEST_SKIP() << "no models";
  TempDir dir;
  std::vector<fs::path> outputs;
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    const io::Model m = io::load_model(f);
    const fs::path out = dir / (f.stem().string() + ".glb");
    const io::UvLayout L = planar_layout(m);
    io::write_gltf(m, &L, out);
    const io::Model back = io::load_model(out);
    EXPECT_EQ(back.mesh.num_faces(), m.mesh.num_faces());
    outputs.push_back(out);
  }
  std::string report;
  const std::vector<int> errors = validator_errors(outputs, &report);
  for (size_t i = 0; i < errors.size(); ++i) EXPECT_EQ(errors[i], 0) << outputs[i] << "\n" << report;
}

TEST(WriteGltf, AddsNoValidatorErrorsToAnInputThatHasOne) {
  // ClearCoatTest.gltf itself has one error (MESH_PRIMITIVE_NO_TANGENT_SPACE: a clearcoat
  // normal map without TANGENT); the writer must not add any.
  const fs::path in = "/usr/share/assimp/models/glTF2/ClearCoat-glTF/ClearCoatTest.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  const int input_errors = validator_errors(in);
  if (input_errors < 0) GTEST_SKIP() << "validator not installed";
  EXPECT_EQ(input_errors, 1);
  TempDir dir;
  const io::Model m = io::load_model(in);
  const io::UvLayout L = planar_layout(m);
  io::write_gltf(m, &L, dir / "clearcoat.glb");
  EXPECT_EQ(validator_errors(dir / "clearcoat.glb"), input_errors);
  EXPECT_EQ(io::load_model(dir / "clearcoat.glb").mesh.num_faces(), 37116);
}
