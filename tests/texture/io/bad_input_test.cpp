// Bad input: the project's own generated copies of each defect of data/bad/README.md,
// then every file of data/bad/ with the outcome its README names (loader's part:
// an error with a clear message, or loading for the cases that mesh::repair handles).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "seams/mesh/errors.h"
#include "texture/io/load_model.h"
#include "texture/io/base64.h"
#include "tests/support/data.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Files go into <tmp>/asset/; <tmp>/ itself is "outside the asset folder".
class AssetDir {
 public:
  AssetDir() { fs::create_directories(dir_ / "asset"); }
  fs::path file(const std::string& name, const std::string& content) const { return dir_.file("asset/" + name, content); }
  fs::path outside(const std::string& name, const std::string& content) const { return dir_.file(name, content); }

 private:
  test_support::TempDir dir_{"texflat_bad_"};
};

enum class Kind { Invalid, Io };

// Expects the exception type, a message starting with the file name, and every fragment.
void expect_error(const fs::path& file, Kind kind, const std::vector<std::string>& fragments) {
  SCOPED_TRACE(file.string());
  std::string what;
  try {
    io::load_model(file);
    ADD_FAILURE() << "loaded, expected an error";
    return;
  } catch (const mesh::InvalidInput& e) {
    what = e.what();
    EXPECT_EQ(kind, Kind::Invalid) << what;
  } catch (const mesh::IoError& e) {
    what = e.what();
    EXPECT_EQ(kind, Kind::Io) << what;
  }
  EXPECT_EQ(what.rfind(file.filename().string() + ": ", 0), 0u) << what;
  for (const std::string& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
}

// A valid one-triangle glTF (float positions, ushort indices) as JSON, data-URI buffer.
json triangle_gltf(std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0}, std::vector<uint16_t> indices = {0, 1, 2}) {
  std::vector<unsigned char> buf(positions.size() * 4 + indices.size() * 2);
  std::memcpy(buf.data(), positions.data(), positions.size() * 4);
  std::memcpy(buf.data() + positions.size() * 4, indices.data(), indices.size() * 2);
  const size_t pos_len = positions.size() * 4;
  return {{"asset", {{"version", "2.0"}}},
          {"scene", 0},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes", {{{"mesh", 0}}}},
          {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
          {"accessors",
           {{{"bufferView", 0}, {"componentType", 5126}, {"count", positions.size() / 3}, {"type", "VEC3"}},
            {{"bufferView", 1}, {"componentType", 5123}, {"count", indices.size()}, {"type", "SCALAR"}}}},
          {"bufferViews",
           {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", pos_len}},
            {{"buffer", 0}, {"byteOffset", pos_len}, {"byteLength", indices.size() * 2}}}},
          {"buffers", {{{"byteLength", buf.size()}, {"uri", "data:application/octet-stream;base64," + io::base64(buf)}}}}};
}

}  // namespace

TEST(BadGltf, UrisMayNotLeaveTheAssetFolder) {
  AssetDir dir;
  json base = triangle_gltf();
  const std::string data = base["buffers"][0]["uri"];
  // A real file outside the folder: refusing it must not depend on it being missing.
  dir.outside("outside.bin", std::string(42, '\0'));
  struct Case {
    std::string uri, fragment;
  };
  for (const Case& c : std::vector<Case>{{"../outside.bin", "'..'"},
                                         {"sub/../../outside.bin", "'..'"},
                                         {"%2E%2E/outside.bin", "'..'"},
                                         {"/etc/passwd", "absolute path"},
                                         {"http://example.com/x.bin", "scheme"},
                                         {"file:///etc/passwd", "scheme"}}) {
    json doc = base;
    doc["buffers"][0]["uri"] = c.uri;
    expect_error(dir.file("escape.gltf", doc.dump()), Kind::Invalid, {"buffers[0].uri", c.fragment});
    doc = base;
    doc["images"] = {{{"uri", c.uri}}};
    expect_error(dir.file("escape_image.gltf", doc.dump()), Kind::Invalid, {"images[0].uri", c.fragment});
  }
  json doc = base;
  doc["buffers"][0]["uri"] = "missing.bin";
  expect_error(dir.file("missing.gltf", doc.dump()), Kind::Io, {"buffers[0].uri", "missing.bin", "not found"});
  // A buffer in a subfolder is fine.
  fs::create_directories(dir.file("x", "").parent_path() / "sub");
  fs::remove(dir.file("x", ""));
  doc = base;
  {
    std::ofstream bin(dir.file("x", "").parent_path() / "sub" / "tri.bin", std::ios::binary);
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint16_t i[3] = {0, 1, 2};
    bin.write(reinterpret_cast<const char*>(p), 36);
    bin.write(reinterpret_cast<const char*>(i), 6);
  }
  doc["buffers"][0]["uri"] = "sub/tri.bin";
  EXPECT_EQ(io::load_model(dir.file("sub.gltf", doc.dump())).mesh.num_faces(), 1);
}

TEST(BadGltf, StructureAndTypes) {
  AssetDir dir;
  const json base = triangle_gltf();
  auto with = [&](const std::string& name, auto edit) {
    json doc = base;
    edit(doc);
    return dir.file(name, doc.dump());
  };
  expect_error(with("cycle.gltf", [](json& d) { d["nodes"] = {{{"children", {1}}}, {{"children", {0}}, {"mesh", 0}}}; }),
               Kind::Invalid, {"cycle"});
  expect_error(with("self.gltf", [](json& d) { d["nodes"][0]["children"] = {0}; }), Kind::Invalid, {"nodes[0]", "cycle"});
  expect_error(with("array.gltf", [](json& d) { d["meshes"][0]["primitives"] = d["meshes"][0]["primitives"][0]; }),
               Kind::Invalid, {"meshes[0].primitives", "not an array"});
  expect_error(with("object.gltf", [](json& d) { d["materials"] = {{{"pbrMetallicRoughness", json::array()}}}; }),
               Kind::Invalid, {"materials[0].pbrMetallicRoughness", "not an object"});
  expect_error(with("uint.gltf",
                    [](json& d) { d["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", -1}}}}}}}; }),
               Kind::Invalid, {"materials[0].pbrMetallicRoughness.baseColorTexture.index", "-1"});
  expect_error(with("number.gltf", [](json& d) { d["materials"] = {{{"normalTexture", {{"scale", "1"}}}}}; }),
               Kind::Invalid, {"materials[0].normalTexture"});
  expect_error(with("ext.gltf",
                    [](json& d) {
                      d["textures"] = {{{"source", 0}}};
                      d["images"] = {{{"uri", "data:image/png;base64,AAAA"}}};
                      d["materials"] = {{{"pbrMetallicRoughness",
                                          {{"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", "x"}}}}}}}}};
                    }),
               Kind::Invalid, {"KHR_texture_transform", "not an object"});
  expect_error(with("string.gltf", [](json& d) { d["nodes"][0]["name"] = 42; }), Kind::Invalid, {"nodes[0].name", "not a string"});
  expect_error(with("scene.gltf", [](json& d) { d["scene"] = "hello"; }), Kind::Invalid, {"scene", "not an integer"});
  expect_error(with("noscene.gltf", [](json& d) { d.erase("scenes"); }), Kind::Invalid, {"scene"});
  expect_error(with("required.gltf", [](json& d) { d["extensionsRequired"] = {"EXT_unknown_thing"}; }), Kind::Invalid,
               {"required extension EXT_unknown_thing not supported"});
  expect_error(with("view.gltf", [](json& d) { d["bufferViews"][1]["byteLength"] = 600; }), Kind::Invalid,
               {"bufferViews[1]", "exceeds buffers[0].byteLength"});
  expect_error(with("hugecount.gltf", [](json& d) { d["accessors"][0]["count"] = 1ll << 40; }), Kind::Invalid,
               {"accessors[0]", "exceed bufferViews[0].byteLength"});
  expect_error(with("hugezero.gltf",
                    [](json& d) {
                      d["accessors"][0].erase("bufferView");
                      d["accessors"][0]["count"] = 1ll << 40;
                    }),
               Kind::Invalid, {"accessors[0]", "no bufferView and no sparse values: all 1099511627776 positions"});
  expect_error(dir.file("syntax.gltf", "{\"asset\": {\"version\": \"2.0\"},"), Kind::Invalid, {"JSON syntax error"});
  expect_error(dir.file("trunc.glb", std::string("glTF\x02\0\0\0", 8)), Kind::Invalid, {"GLB header truncated"});
}

TEST(BadGltf, GeometryDefects) {
  AssetDir dir;
  const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
  expect_error(dir.file("oob.gltf", triangle_gltf({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 255}).dump()), Kind::Invalid,
               {"mesh 0 primitive 0", "index 255 out of range (3 vertices)"});
  expect_error(dir.file("count.gltf", triangle_gltf({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2, 0}).dump()), Kind::Invalid,
               {"invalid vertex count for mode TRIANGLES", "4 is not a multiple of 3"});
  expect_error(dir.file("nan.gltf", triangle_gltf({0, 0, 0, nan, 0, 0, 0, 1, 0}).dump()), Kind::Invalid,
               {"mesh 0 primitive 0", "non-finite vertex coordinates: vertex 1"});
  expect_error(dir.file("inf.gltf", triangle_gltf({0, 0, 0, 1, 0, 0, 0, -inf, 0}).dump()), Kind::Invalid,
               {"non-finite", "vertex 2"});
  // A non-finite vertex no face uses is not an error (repair leaves it out).
  EXPECT_EQ(io::load_model(dir.file("unused.gltf", triangle_gltf({0, 0, 0, 1, 0, 0, 0, 1, 0, nan, 0, 0}).dump()))
                .mesh.num_vertices(),
            4);
  json lines = triangle_gltf();
  lines["meshes"][0]["primitives"][0]["mode"] = 1;
  lines["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 0}});
  expect_error(dir.file("lines.gltf", lines.dump()), Kind::Invalid, {"no faces", "no triangles", "2 point/line primitives"});
  json empty = triangle_gltf();
  empty.erase("meshes");
  empty["nodes"][0].erase("mesh");
  expect_error(dir.file("nomesh.gltf", empty.dump()), Kind::Invalid, {"no faces", "no meshes"});
  empty["scenes"][0]["nodes"] = json::array();
  expect_error(dir.file("nonodes.gltf", empty.dump()), Kind::Invalid, {"no faces", "nothing to texture"});
}

TEST(BadObjPlyOff, Defects) {
  AssetDir dir;
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_error(dir.file("empty.obj", ""), Kind::Invalid, {"empty file"});
  expect_error(dir.file("empty.ply", ""), Kind::Invalid, {"empty file"});
  expect_error(dir.file("empty.off", ""), Kind::Invalid, {"empty file"});
  expect_error(dir.file("number.obj", tri + "v 3.1+e2 0 0\nf 1 2 3\n"), Kind::Invalid, {"line 4", "invalid number '3.1+e2'"});
  expect_error(dir.file("range.obj", tri + "f 1 2 3\nf 1 2 9\n"), Kind::Invalid, {"line 5", "vertex index 9 out of range (3 defined)"});
  expect_error(dir.file("zero.obj", tri + "f 0 1 2\n"), Kind::Invalid, {"line 4", "index 0"});
  expect_error(dir.file("negative.obj", tri + "f -1 -2 -100\n"), Kind::Invalid, {"line 4", "index -100 out of range"});
  expect_error(dir.file("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), Kind::Invalid, {"non-finite", "vertex 1"});
  expect_error(dir.file("cloud.obj", tri + "vn 0 0 1\n"), Kind::Invalid, {"no faces (point cloud"});
  expect_error(dir.file("lines.obj", tri + "l 1 2 3\n"), Kind::Invalid, {"no faces (lines only"});
  expect_error(dir.file("points.obj", tri + "p 1 2 3\n"), Kind::Invalid, {"no faces (points only"});
  // Repairable: an empty face record is skipped with a warning; points and lines are ignored.
  const io::Model ok = io::load_model(dir.file("mixed.obj", tri + "f\np 1\nl 1 2\nusemtl nowhere\nf 1 2 3\n"));
  EXPECT_EQ(ok.mesh.num_faces(), 1);
  EXPECT_EQ(ok.primitives[0].material, -1);
  EXPECT_EQ(ok.warnings.size(), 3u);  // empty face record, points/lines, unknown material

  expect_error(dir.file("bogus.off", "OFF\n353535235358 6 0\n0 0 0\n"), Kind::Invalid, {"bogus counts", "353535235358"});
  expect_error(dir.file("face.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n0\n2\r20\n"), Kind::Invalid, {"face record 1"});
  expect_error(dir.file("faceidx.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), Kind::Invalid,
               {"face record 0", "index 7 out of range (3 vertices)"});
  expect_error(dir.file("short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"), Kind::Invalid, {"2 of 3 vertex records"});
  expect_error(dir.file("cloud.off", "NOFF\n2 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 0 1\n"), Kind::Invalid,
               {"no faces (point cloud: 2 vertices"});

  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n";
  ply += std::string(24, '\0');
  expect_error(dir.file("bogus.ply", ply), Kind::Invalid, {"element 'vertex' claims 4000000000 entries"});
  expect_error(dir.file("idx.ply",
                        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
               Kind::Invalid, {"face 0", "vertex index 3 out of range (3 vertices)"});
  expect_error(dir.file("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"), Kind::Invalid, {"end_header"});
  expect_error(dir.file("x.stl", "solid"), Kind::Invalid, {"unsupported file extension"});
  expect_error(dir.file("x", "").parent_path() / "absent.obj", Kind::Io, {"not found"});
}

namespace {

// One file of data/bad/ and the loader's part of its outcome.
struct Row {
  std::string file;
  Kind kind;                       // when faces < 0
  std::vector<std::string> error;  // fragments of the message (ERROR rows)
  int faces = -1;                  // REPAIR rows (and errors left to mesh::repair): faces loaded
};

// The files of data/bad/ named one by one, with their outcome.
std::vector<Row> documented_rows() {
  const Kind I = Kind::Invalid;
  const std::vector<Row> table = {
      {"assimp/glTF2/IndexOutOfRange/IndexOutOfRange.gltf", I, {"index 255 out of range (24 vertices)", "mesh 0 primitive 0"}},
      {"assimp/glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf", I, {"out of range", "36 of 36 indices"}},
      {"assimp/glTF2/wrongTypes/badArray.gltf", I, {"meshes[0].primitives", "not an array"}},
      {"assimp/glTF2/wrongTypes/badExtension.gltf", I, {"KHR_texture_transform", "not an object"}},
      {"assimp/glTF2/wrongTypes/badNumber.gltf", I, {"materials[0].normalTexture"}},
      {"assimp/glTF2/wrongTypes/badObject.gltf", I, {"materials[0].pbrMetallicRoughness", "not an object"}},
      {"assimp/glTF2/wrongTypes/badString.gltf", I, {"scenes[0].name", "not a string"}},
      {"assimp/glTF2/wrongTypes/badUint.gltf", I, {"materials[0].pbrMetallicRoughness.baseColorTexture.index", "-1"}},
      {"assimp/glTF2/SchemaFailures/sceneWrongType.gltf", I, {"scene", "not an integer"}},
      {"assimp/glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", I, {"non-finite vertex coordinates", "24 non-finite"}},
      {"assimp/glTF2/MissingBin/BoxTextured.gltf", Kind::Io, {"BoxTextured0.bin", "not found"}},
      {"assimp/glTF2/RecursiveNodes/RecursiveNodes.gltf", I, {"node hierarchy has a cycle"}},
      {"assimp/glTF2/TestNoRootNode/NoScene.gltf", I, {"scene", "scenes"}},
      {"assimp/glTF2/TestNoRootNode/SceneWithoutNodes.gltf", I, {"no faces", "nothing to texture"}},
      {"assimp/glTF2/IncorrectVertexArrays/Cube.gltf", I, {"bufferViews[2]", "exceeds buffers[0].byteLength"}},
      {"assimp/glTF2/BoxBadNormals-glTF-Binary/BoxBadNormals.glb", I, {}, 12},
      {"assimp/glTF2/issue_3269/texcoord_crash.gltf", I, {}, 10},
      {"assimp/glTF2/draco/2CylinderEngine.gltf", I, {}, 65311},
      {"assimp/invalid/malformed.obj", I, {"line 28", "index 0"}},
      {"assimp/invalid/malformed2.obj", I, {}, 10},
      {"assimp/invalid/OutOfMemory.off", I, {"bogus counts", "353535235358"}},
      {"assimp/invalid/empty.obj", I, {"empty file"}},
      {"assimp/invalid/empty.off", I, {"empty file"}},
      {"assimp/invalid/empty.ply", I, {"empty file"}},
      {"assimp/OFF/invalid.off", I, {"face record 1"}},
      {"assimp/OBJ/point_cloud.obj", I, {"no faces (point cloud"}},
      {"assimp/OBJ/box_UTF16BE.obj", I, {}, 12},
      {"assimp/OBJ/concave_polygon.obj", I, {}, 64},
      {"assimp/OBJ/testline.obj", I, {"no faces (lines only"}},
      {"assimp/OBJ/testpoints.obj", I, {"no faces (points only"}},
      {"assimp/OBJ/testmixed.obj", I, {}, 12},
      {"assimp/OBJ/number_formats.obj", I, {"line 11", "invalid number '3.1+e2'"}},
      {"assimp/PLY/points.ply", I, {"no faces"}},
      {"draco/inf_nan.obj", I, {"non-finite vertex coordinates"}},
      {"draco/deg_faces.obj", I, {}, 4},          // repair drops the degenerate one
      {"draco/degenerate_mesh.obj", I, {}, 1},    // repair refuses: no non-degenerate face
      {"draco/non_manifold_wrap.obj", I, {}, 12},
      {"realworld/bunny-1000_pointcloud.off", I, {"no faces (point cloud"}},
      {"generated/no_meshes.gltf", I, {"no faces", "no meshes"}},
  };
  return table;
}

std::vector<Row> generated_rows() {
  const Kind I = Kind::Invalid;
  // Generated pairs (.obj and .gltf have the same geometry).
  struct Pair {
    const char* name;
    std::vector<std::string> error;
    int faces;
  };
  const std::vector<Pair> pairs = {
      {"nonmanifold_edge", {}, 33},         {"bowtie_vertex", {}, 16},          {"degenerate_faces", {}, 22},
      {"duplicate_faces", {}, 15},          {"nan_coords", {"non-finite", "vertex 5"}, -1},
      {"inf_coords", {"non-finite", "vertex 6"}, -1},
      {"empty_mesh", {}, -1},               {"isolated_vertices", {}, 18},      {"inconsistent_orientation", {}, 32},
      {"mobius_nonorientable", {}, 48},     {"out_of_range_indices", {}, -1},   {"lines_points_only", {"no faces"}, -1},
      {"triangle_soup", {}, 320},           {"slivers", {}, 2001},              {"huge_valence", {}, 2000},
  };
  std::vector<Row> rows;
  for (const Pair& p : pairs)
    for (const char* ext : {".obj", ".gltf"}) rows.push_back({std::string("generated/") + p.name + ext, I, p.error, p.faces});
  return rows;
}

// Loads the row's file and checks its outcome.
void expect_outcome(const fs::path& file, const Row& row) {
  if (row.faces >= 0) {
    SCOPED_TRACE(file.string());
    const io::Model m = io::load_model(file);
    EXPECT_EQ(m.mesh.num_faces(), row.faces);
  } else {
    std::vector<std::string> fragments = row.error;
    if (row.file.find("out_of_range_indices") != std::string::npos) fragments = {"index", row.file.ends_with(".obj") ? "line" : "out of range"};
    if (row.file.find("empty_mesh") != std::string::npos) fragments = {};
    expect_error(file, row.kind, fragments);
  }
}

// No corpus file without an expectation.
void expect_all_covered(const fs::path& root, const std::set<std::string>& covered) {
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".gltf" || ext == ".glb" || ext == ".obj" || ext == ".ply" || ext == ".off") {
      EXPECT_TRUE(covered.count(fs::relative(e.path(), root).string())) << "no expectation for " << e.path();
    }
  }
}

}  // namespace

// Every file of data/bad/ with the loader's part of the README's outcome.
TEST(BadCorpus, EveryFileGetsItsDocumentedOutcome) {
  const fs::path root = test_support::data_file("bad");
  ASSERT_TRUE(fs::is_directory(root)) << root;
  std::vector<Row> rows = documented_rows();
  for (const Row& r : generated_rows()) rows.push_back(r);

  std::set<std::string> covered;
  for (size_t i = 0; i < rows.size(); ++i) {
    const fs::path file = root / rows[i].file;
    covered.insert(fs::relative(file, root).string());
    if (!fs::exists(file)) {
      ADD_FAILURE() << "missing corpus file " << file;
      continue;
    }
    expect_outcome(file, rows[i]);
  }
  expect_all_covered(root, covered);
}
