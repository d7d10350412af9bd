// Loaders on files written by the test and on real files (assimp-testmodels, data/models).
#include "texture/io/load_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "texture/io/base64.h"
#include "tests/support/data.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test_support::TempDir;
using io::base64;

template <class T>
void put(std::vector<unsigned char>& buf, T v) {
  const size_t at = buf.size();
  buf.resize(at + sizeof(T));
  std::memcpy(buf.data() + at, &v, sizeof(T));
}

double total_area(const mesh::TriMesh& m) { return mesh::face_areas(m).sum(); }

}  // namespace

TEST(LoadObj, GroupsMaterialsNegativeIndicesAndUvFlip) {
  TempDir dir;
  dir.file("m.mtl", "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n");
  const fs::path obj = dir.file("m.obj",
                                "mtllib m.mtl\n"
                                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                "vt 0.25 0.75\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                "g first\nusemtl red\nf 1/1 2/2 3/3 4/4\n"
                                "g second\nusemtl blue\nv 0 0 1\nf -5 -4 -1\n");
  const io::Model m = io::load_model(obj);
  ASSERT_EQ(m.primitives.size(), 2u);
  EXPECT_EQ(m.mesh.num_faces(), 3);         // quad -> 2, triangle -> 1
  EXPECT_EQ(m.mesh.num_vertices(), 4 + 3);  // unwelded per primitive
  EXPECT_EQ(m.primitives[0].name, "first");
  EXPECT_EQ(m.primitives[1].name, "second");
  ASSERT_EQ(m.materials, (std::vector<std::string>{"red", "blue"}));
  EXPECT_EQ(m.primitives[0].material, 0);
  EXPECT_EQ(m.primitives[1].material, 1);
  EXPECT_TRUE(m.primitives[0].has_texcoord0);
  ASSERT_EQ(m.mesh.UV.size(), 1u);
  EXPECT_DOUBLE_EQ(m.mesh.UV[0](0, 0), 0.25);
  EXPECT_DOUBLE_EQ(m.mesh.UV[0](0, 1), 0.25);  // v flipped to the glTF convention
  // Negative indices: -5 -4 -1 are vertices 1, 2 and 5.
  const int f = m.primitives[1].first_face;
  EXPECT_EQ(m.mesh.V.row(m.mesh.F(f, 0)), Eigen::RowVector3d(0, 0, 0));
  EXPECT_EQ(m.mesh.V.row(m.mesh.F(f, 2)), Eigen::RowVector3d(0, 0, 1));
  EXPECT_EQ(m.mesh.face_primitive(f), 1);
  EXPECT_NEAR(total_area(m.mesh), 1.0 + 0.5, 1e-12);
}

TEST(LoadObj, ConcavePolygonIsEarClipped) {
  // An L-shaped hexagon (area 3) and a 'U' octagon (area 7); a fan from corner 0 overlaps itself.
  TempDir dir;
  const fs::path obj = dir.file("l.obj",
                                "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
                                "v 0 0 1\nv 3 0 1\nv 3 3 1\nv 2 3 1\nv 2 1 1\nv 1 1 1\nv 1 3 1\nv 0 3 1\n"
                                "f 1 2 3 4 5 6\nf 7 8 9 10 11 12 13 14\n");
  const io::Model m = io::load_model(obj);
  EXPECT_EQ(m.mesh.num_faces(), 4 + 6);
  EXPECT_NEAR(total_area(m.mesh), 3.0 + 7.0, 1e-12);  // two routes: shoelace vs triangle sum
  for (int f = 0; f < m.mesh.num_faces(); ++f) {     // every triangle keeps the polygon's winding (+z)
    const Eigen::Vector3d a = m.mesh.V.row(m.mesh.F(f, 0)), b = m.mesh.V.row(m.mesh.F(f, 1)),
                          c = m.mesh.V.row(m.mesh.F(f, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0.0) << "face " << f;
  }
}

TEST(LoadObj, Utf16WithBomDecodes) {
  TempDir dir;
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::string be = "\xFE\xFF", le = "\xFF\xFE";
  for (char c : text) be += std::string{'\0', c}, le += std::string{c, '\0'};
  for (const auto& [name, content] : {std::pair{"be.obj", be}, std::pair{"le.obj", le}}) {
    const io::Model m = io::load_model(dir.file(name, content));
    EXPECT_EQ(m.mesh.num_vertices(), 3) << name;
    EXPECT_EQ(m.mesh.num_faces(), 1) << name;
    EXPECT_NEAR(total_area(m.mesh), 0.5, 1e-15);
  }
}

TEST(LoadPly, AsciiAndBinaryEndiannessAgree) {
  TempDir dir;
  const double P[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5}};
  const unsigned char rgb[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  auto header = [](const std::string& fmt) {
    return "ply\nformat " + fmt + " 1.0\ncomment test\nelement vertex 4\nproperty float x\nproperty float y\n"
           "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  };
  std::string ascii = header("ascii");
  for (int i = 0; i < 4; ++i)
    ascii += std::to_string(P[i][0]) + " " + std::to_string(P[i][1]) + " " + std::to_string(P[i][2]) + " " +
             std::to_string(rgb[i][0]) + " " + std::to_string(rgb[i][1]) + " " + std::to_string(rgb[i][2]) + "\n";
  ascii += "4 0 1 2 3\n";
  auto binary = [&](bool big) {
    std::string s = header(big ? "binary_big_endian" : "binary_little_endian");
    auto raw = [&](const void* p, size_t n) {
      std::string b(static_cast<const char*>(p), n);
      if (big) std::reverse(b.begin(), b.end());
      s += b;
    };
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 3; ++k) {
        const float f = static_cast<float>(P[i][k]);
        raw(&f, 4);
      }
      for (int k = 0; k < 3; ++k) s += static_cast<char>(rgb[i][k]);
    }
    s += static_cast<char>(4);
    for (int32_t v = 0; v < 4; ++v) raw(&v, 4);
    return s;
  };
  const io::Model a = io::load_model(dir.file("a.ply", ascii));
  const io::Model le = io::load_model(dir.file("le.ply", binary(false)));
  const io::Model be = io::load_model(dir.file("be.ply", binary(true)));
  for (const io::Model* m : {&a, &le, &be}) {
    EXPECT_EQ(m->mesh.num_vertices(), 4);
    EXPECT_EQ(m->mesh.num_faces(), 2);
    EXPECT_TRUE(m->mesh.V.isApprox(a.mesh.V));
    EXPECT_EQ(m->mesh.F, a.mesh.F);
    ASSERT_EQ(m->mesh.C.rows(), 4);
    EXPECT_DOUBLE_EQ(m->mesh.C(0, 0), 1.0);
    EXPECT_DOUBLE_EQ(m->mesh.C(2, 2), 1.0);
    EXPECT_DOUBLE_EQ(m->mesh.C(1, 0), 0.0);
  }
}

TEST(LoadOff, Variants) {
  TempDir dir;
  const io::Model off = io::load_model(dir.file("a.off", "OFF\n# comment\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"));
  EXPECT_EQ(off.mesh.num_vertices(), 4);
  EXPECT_EQ(off.mesh.num_faces(), 2);
  EXPECT_NEAR(total_area(off.mesh), 1.0, 1e-15);
  const io::Model coff = io::load_model(
      dir.file("c.off", "COFF 4 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 9 9 9 255\n4 0 1 2 3\n"));
  EXPECT_EQ(coff.mesh.num_faces(), 2);
  ASSERT_EQ(coff.mesh.C.rows(), 4);
  EXPECT_DOUBLE_EQ(coff.mesh.C(1, 1), 1.0);
  const io::Model noff =
      io::load_model(dir.file("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"));
  ASSERT_EQ(noff.mesh.N.rows(), 3);
  EXPECT_DOUBLE_EQ(noff.mesh.N(2, 2), 1.0);
}

namespace {

// A glTF with one embedded buffer: interleaved POSITION+NORMAL (stride 24) of a 4-vertex strip
// square, a ushort index list for TRIANGLE_STRIP, TRIANGLE_FAN and LINES primitives, a sparse
// POSITION accessor, and KHR_mesh_quantization-style normalized short positions.
std::string test_gltf() {
  std::vector<unsigned char> buf;
  const float P[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  for (auto& p : P) {
    for (float c : p) put(buf, c);
    for (float c : {0.f, 0.f, 1.f}) put(buf, c);
  }
  const size_t idx_off = buf.size();  // 96
  for (uint16_t i : {0, 1, 2, 3}) put(buf, i);
  const size_t fan_off = buf.size();  // 104: fan 0 1 3 2 (square)
  for (uint16_t i : {0, 1, 3, 2}) put(buf, i);
  const size_t sp_idx = buf.size();   // 112: sparse: vertex 3 -> (2, 2, 0)
  put(buf, uint16_t{3});
  put(buf, uint16_t{0});
  const size_t sp_val = buf.size();   // 116
  for (float c : {2.f, 2.f, 0.f}) put(buf, c);
  const size_t q_off = buf.size();    // 128: normalized shorts, padded to 8 bytes
  const int16_t Q[3][4] = {{0, 0, 0, 0}, {32767, 0, 0, 0}, {0, -32767, 0, 0}};
  for (auto& q : Q)
    for (int16_t c : q) put(buf, c);
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"extensionsUsed", {"KHR_mesh_quantization"}},
      {"extensionsRequired", {"KHR_mesh_quantization"}},
      {"scene", 1},
      {"scenes", {{{"nodes", {0}}}, {{"nodes", {1, 2}}}}},
      {"nodes", {{{"mesh", 2}}, {{"mesh", 0}, {"children", {3}}}, {{"mesh", 1}}, {{"mesh", 0}, {"translation", {5, 0, 0}}}}},
      {"meshes",
       {{{"name", "square"},
         {"primitives",
          {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}, {"mode", 5}},
           {{"attributes", {{"POSITION", 0}}}, {"indices", 3}, {"mode", 6}},
           {{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"mode", 1}}}}},
        {{"name", "sparse"}, {"primitives", {{{"attributes", {{"POSITION", 4}}}, {"indices", 3}, {"mode", 6}}}}},
        {{"name", "quantized"}, {"primitives", {{{"attributes", {{"POSITION", 5}}}}}}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
        {{"bufferView", 0}, {"byteOffset", 12}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 4}, {"type", "SCALAR"}},
        {{"bufferView", 2}, {"componentType", 5123}, {"count", 4}, {"type", "SCALAR"}},
        {{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"sparse",
          {{"count", 1},
           {"indices", {{"bufferView", 3}, {"componentType", 5123}}},
           {"values", {{"bufferView", 4}}}}}},
        {{"bufferView", 5}, {"componentType", 5122}, {"normalized", true}, {"count", 3}, {"type", "VEC3"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 96}, {"byteStride", 24}},
        {{"buffer", 0}, {"byteOffset", idx_off}, {"byteLength", 8}},
        {{"buffer", 0}, {"byteOffset", fan_off}, {"byteLength", 8}},
        {{"buffer", 0}, {"byteOffset", sp_idx}, {"byteLength", 2}},
        {{"buffer", 0}, {"byteOffset", sp_val}, {"byteLength", 12}},
        {{"buffer", 0}, {"byteOffset", q_off}, {"byteLength", 24}, {"byteStride", 8}}}},
      {"buffers", {{{"byteLength", buf.size()}, {"uri", "data:application/octet-stream;base64," + base64(buf)}}}}};
  return doc.dump();
}

}  // namespace

TEST(LoadGltf, ModesStridesSparseQuantizationAndScenes) {
  TempDir dir;
  const io::Model m = io::load_model(dir.file("t.gltf", test_gltf()));
  // Scene 1: nodes 1 (mesh 0, child node 3 instances mesh 0 again) and 2 (mesh 1); mesh 2 is
  // only in scene 0. Mesh 0: strip (2 triangles) + fan (2 triangles) + LINES (skipped).
  ASSERT_EQ(m.primitives.size(), 3u);
  EXPECT_EQ(m.primitives[0].mesh, 0);
  EXPECT_EQ(m.primitives[0].node, 1);
  EXPECT_EQ(m.primitives[1].primitive, 1);
  EXPECT_EQ(m.primitives[2].mesh, 1);
  EXPECT_EQ(m.mesh.num_faces(), 2 + 2 + 2);
  EXPECT_EQ(m.mesh.num_vertices(), 4 + 4 + 4);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("mode LINES skipped"), std::string::npos) << m.warnings[0];
  // Strip and fan cover the unit square with consistent (+z) winding.
  for (int f = 0; f < 4; ++f) {
    const Eigen::Vector3d a = m.mesh.V.row(m.mesh.F(f, 0)), b = m.mesh.V.row(m.mesh.F(f, 1)), c = m.mesh.V.row(m.mesh.F(f, 2));
    EXPECT_NEAR((b - a).cross(c - a).z(), 1.0, 1e-12) << "face " << f;
  }
  // Interleaved normals (byteOffset 12 in a stride-24 view).
  ASSERT_EQ(m.mesh.N.rows(), 12);
  EXPECT_EQ(m.mesh.N.row(2), Eigen::RowVector3d(0, 0, 1));
  // Sparse: vertex 3 of mesh 1 replaced by (2, 2, 0).
  EXPECT_EQ(m.mesh.V.row(m.primitives[2].first_vertex + 3), Eigen::RowVector3d(2, 2, 0));
  EXPECT_EQ(m.mesh.V.row(m.primitives[2].first_vertex + 1), Eigen::RowVector3d(1, 0, 0));
}

TEST(LoadGltf, NormalizedShortPositionsWithoutScenes) {
  TempDir dir;
  json doc = json::parse(test_gltf());
  doc.erase("scene");
  doc.erase("scenes");
  const io::Model m = io::load_model(dir.file("q.gltf", doc.dump()));
  ASSERT_EQ(m.primitives.size(), 4u);  // no scenes: every mesh once
  const io::PrimitiveInfo& q = m.primitives[3];
  EXPECT_EQ(q.mesh, 2);
  EXPECT_EQ(q.num_faces, 1);  // non-indexed TRIANGLES
  EXPECT_DOUBLE_EQ(m.mesh.V(q.first_vertex + 1, 0), 1.0);
  EXPECT_DOUBLE_EQ(m.mesh.V(q.first_vertex + 2, 1), -1.0);  // max(-32767/32767, -1)
}

namespace {
struct Expect {
  const char* file;
  int vertices, faces, primitives, materials;
};
void check_table(const fs::path& root, const std::vector<Expect>& table) {
  for (const Expect& e : table) {
    SCOPED_TRACE(e.file);
    const io::Model m = io::load_model(root / e.file);
    EXPECT_EQ(m.mesh.num_vertices(), e.vertices);
    EXPECT_EQ(m.mesh.num_faces(), e.faces);
    EXPECT_EQ(static_cast<int>(m.primitives.size()), e.primitives);
    EXPECT_EQ(static_cast<int>(m.materials.size()), e.materials);
    EXPECT_TRUE(m.mesh.V.allFinite());
    EXPECT_EQ(m.mesh.face_primitive.size(), m.mesh.num_faces());
  }
}
}  // namespace

// Face counts: glTF = index counts / 3 summed over the scene's meshes (read with Python's json);
// OBJ/OFF = polygon records triangulated (n - 2 each).
TEST(LoadReal, AssimpTestModels) {
  const fs::path root = "/usr/share/assimp/models";
  if (!fs::exists(root)) GTEST_SKIP() << "assimp-testmodels not installed";
  check_table(root, {
                        {"glTF2/BoxTextured-glTF/BoxTextured.gltf", 24, 12, 1, 1},
                        {"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", 24, 12, 1, 1},
                        {"glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf", 24, 12, 1, 1},
                        {"glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf", 24, 12, 1, 1},
                        {"glTF2/simple_skin/simple_skin.gltf", 10, 8, 1, 0},
                        {"glTF2/textureTransform/TextureTransformTest.gltf", 36, 18, 9, 9},
                        {"glTF2/ClearCoat-glTF/ClearCoatTest.gltf", 20106, 37116, 27, 19},
                        {"glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", 55843, 75730, 34, 34},
                        {"glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_04.gltf", 4, 2, 1, 0},
                        {"glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_05.gltf", 4, 2, 1, 0},
                        {"glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_06.gltf", 6, 2, 1, 0},
                        {"OBJ/box.obj", 8, 12, 1, 0},
                        {"OBJ/spider.obj", 974, 1368, 19, 4},
                        {"OBJ/cube_with_vertexcolors.obj", 24, 12, 1, 0},
                        {"OBJ/WusonOBJ.obj", 2117, 3732, 1, 0},
                        {"PLY/cube_binary.ply", 8, 12, 1, 0},
                        {"PLY/cube.ply", 8, 12, 1, 0},
                        {"PLY/Wuson.ply", 11184, 3732, 1, 0},
                        {"OFF/Cube.off", 8, 12, 1, 0},
                        {"OFF/Wuson.off", 3205, 3732, 1, 0},
                    });
  // Strip (mode 5) and fan (mode 6) versions of the Asset-Generator square agree in area.
  const fs::path gen = root / "glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode";
  const double tri = total_area(io::load_model(gen / "Mesh_PrimitiveMode_04.gltf").mesh);
  EXPECT_NEAR(total_area(io::load_model(gen / "Mesh_PrimitiveMode_05.gltf").mesh), tri, 1e-6);
  EXPECT_NEAR(total_area(io::load_model(gen / "Mesh_PrimitiveMode_06.gltf").mesh), tri, 1e-6);
}

TEST(LoadReal, SharedModels) {
  const fs::path root = test_support::data_file("models");
  check_table(root, {
                        {"BoxTextured/BoxTextured.gltf", 24, 12, 1, 1},
                        {"Duck/Duck.gltf", 2399, 4212, 1, 1},
                        {"CesiumMilkTruck/CesiumMilkTruck.gltf", 2978, 2856, 4, 4},
                        {"2CylinderEngine.glb", 55843, 75730, 34, 34},
                        {"cow.obj", 2903, 5804, 1, 0},
                        {"suzanne.obj", 507, 968, 1, 0},
                        {"kitten.off", 2500, 5000, 1, 0},
                        {"cat.off", 366, 698, 1, 0},
                        {"igea.ply", 134345, 268686, 1, 0},
                    });
}

TEST(LoadReal, DracoDecodesToTheSameGeometryAsTheGlb) {
  const fs::path draco = test_support::data_file("bad/assimp/glTF2/draco/2CylinderEngine.gltf");
  const fs::path glb = test_support::model_file("2CylinderEngine.glb");
  const io::Model a = io::load_model(draco);
  const io::Model b = io::load_model(glb);
  ASSERT_EQ(a.primitives.size(), b.primitives.size());
  // The Draco export dropped degenerate triangles, so face counts differ from the GLB's; each
  // decoded primitive must have exactly the triangle count its (accessor-only) JSON declares.
  json doc;
  std::ifstream(draco) >> doc;
  for (size_t p = 0; p < a.primitives.size(); ++p) {
    const io::PrimitiveInfo& info = a.primitives[p];
    const int declared = doc["accessors"][doc["meshes"][info.mesh]["primitives"][info.primitive]["indices"].get<int>()]["count"];
    EXPECT_EQ(info.num_faces * 3, declared) << p;
    EXPECT_EQ(info.mesh, b.primitives[p].mesh) << p;
    EXPECT_EQ(info.material, b.primitives[p].material) << p;
  }
  EXPECT_EQ(a.mesh.num_faces(), 65311);
  // Draco quantizes positions: same bounding box and area to within the quantization step.
  const double diag = mesh::bounding_box_diagonal(b.mesh);
  EXPECT_NEAR(mesh::bounding_box_diagonal(a.mesh), diag, 1e-3 * diag);
  EXPECT_NEAR(a.mesh.V.colwise().minCoeff().x(), b.mesh.V.colwise().minCoeff().x(), 1e-3 * diag);
  EXPECT_NEAR(total_area(a.mesh), total_area(b.mesh), 1e-3 * total_area(b.mesh));
  // With Draco decoding off, the file is refused with the README's message.
  try {
    io::load_model(draco, io::LoadOptions{.draco = false});
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const mesh::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("required extension KHR_draco_mesh_compression not supported"), std::string::npos);
  }
}
