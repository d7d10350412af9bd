// Hostile and huge inputs (issue 19): generated in the test, never committed. The sizes are
// chosen so that the former quadratic code would run for minutes under the ctest timeout.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "gltf_validator.h"
#include "texture/io/base64.h"
#include "tests/support/temp_dir.h"
#include "texture/io/load_model.h"
#include "texture/io/write_gltf.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test_support::TempDir;
using io::base64;

// The message of the InvalidInput that loading `file` throws ("" when it loads).
std::string load_error(const fs::path& file) {
  try {
    io::load_model(file);
  } catch (const mesh::InvalidInput& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

bool any_warning(const io::Model& m, const std::string& part) {
  for (const std::string& w : m.warnings)
    if (has(w, part)) return true;
  return false;
}

// One OBJ polygon: n corners on a circle (every other one pulled in to radius `inner`).
std::string polygon_obj(int n, double inner) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n, r = i % 2 ? inner : 1.0;
    s << "v " << r * std::cos(t) << " " << r * std::sin(t) << " 0\n";
  }
  s << "f";
  for (int i = 1; i <= n; ++i) s << " " << i;
  s << "\n";
  return s.str();
}

double shoelace_area(int n, double inner) {
  double area = 0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const double ti = 2 * M_PI * i / n, tj = 2 * M_PI * j / n, ri = i % 2 ? inner : 1.0, rj = j % 2 ? inner : 1.0;
    area += ri * std::cos(ti) * rj * std::sin(tj) - rj * std::cos(tj) * ri * std::sin(ti);
  }
  return area / 2;
}

// The triangulation covers the polygon exactly once: n - 2 triangles, all wound as the
// polygon (+z), summing to its area.
void expect_exact_triangulation(const io::Model& m, int n, double inner) {
  ASSERT_EQ(m.mesh.num_faces(), n - 2);
  int wrong_winding = 0;
  for (int f = 0; f < m.mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = m.mesh.V.row(m.mesh.F(f, 0)), b = m.mesh.V.row(m.mesh.F(f, 1)), c = m.mesh.V.row(m.mesh.F(f, 2));
    wrong_winding += (b - a).cross(c - a).z() <= 0;
  }
  EXPECT_EQ(wrong_winding, 0);
  EXPECT_NEAR(mesh::face_areas(m.mesh).sum(), shoelace_area(n, inner), 1e-9);
}

}  // namespace

TEST(HostileJson, NestingDeeperThanTheLimitIsRefusedWithItsPointer) {
  TempDir dir;
  const std::string tri =
      R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
      R"("accessors":[{"componentType":5126,"count":3,"type":"VEC3"}],"extras":{"a":)";
  // 20,000 levels overflowed the stack in tinygltf's recursive conversion.
  const std::string deep = tri + std::string(20000, '[') + std::string(20000, ']') + "}}";
  const std::string what = load_error(dir.file("deep.gltf", deep));
  EXPECT_TRUE(has(what, "deep.gltf: JSON nested deeper than 128 levels at /extras/a/0/0/0")) << what;
  // Brackets inside strings do not count; 100 levels are fine for the depth check.
  const std::string ok = tri + std::string(100, '[') + "\"[[[[{{{{\"" + std::string(100, ']') + "}}";
  EXPECT_FALSE(has(load_error(dir.file("ok.gltf", ok)), "nested")) << load_error(dir / "ok.gltf");
}

// Found by fuzz_gltf: a number beyond double's range is a JSON error of the file (exit 2), not
// an internal one.
TEST(HostileJson, NumberBeyondDoubleRangeIsRefused) {
  TempDir dir;
  const std::string doc =
      R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
      R"("accessors":[{"componentType":5126,"count":3,"type":"VEC3"}],"extras":8.97931867e3973543})";
  const std::string what = load_error(dir.file("huge_number.gltf", doc));
  EXPECT_TRUE(has(what, "huge_number.gltf: JSON number out of range")) << what;
}

// Found by fuzz_ply: an element whose entries have no properties takes no bytes, so its count
// was not bounded by the file's size (5e12 vertices reserved).
TEST(HostilePly, ElementWithoutPropertiesAndAHugeCountIsRefused) {
  TempDir dir;
  const std::string what = load_error(dir.file(
      "empty_element.ply", "ply\nformat ascii 1.0\nelement vertex 4999999999999\nelement face 0\n"
                           "property list uchar int vertex_indices\nend_header\n"));
  EXPECT_TRUE(has(what, "empty_element.ply: element 'vertex' claims 4999999999999 entries but has no properties"))
      << what;
}

TEST(HostilePolygon, ConvexPolygonOf300000CornersIsTriangulatedExactly) {
  TempDir dir;
  const int n = 300000;  // the former ear clipping was cubic: no answer in 120 s
  const io::Model m = io::load_model(dir.file("disk.obj", polygon_obj(n, 1.0)));
  expect_exact_triangulation(m, n, 1.0);
}

TEST(HostilePolygon, StarPolygonOf300000CornersIsTriangulatedExactly) {
  TempDir dir;
  const int n = 300000;  // half the corners reflex
  const io::Model m = io::load_model(dir.file("star.obj", polygon_obj(n, 0.5)));
  expect_exact_triangulation(m, n, 0.5);
}

TEST(HostileSideFiles, MtllibNamingAFifoOrAFolderIsNotOpened) {
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "fifo.mtl").c_str(), 0600), 0);
  fs::create_directories(dir / "folder.mtl");
  const io::Model m = io::load_model(
      dir.file("m.obj", "mtllib fifo.mtl\nmtllib folder.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_EQ(m.mesh.num_faces(), 1);
  EXPECT_TRUE(any_warning(m, "m.obj: line 1: mtllib 'fifo.mtl' is a FIFO, not a regular file")) << m.warnings.size();
  EXPECT_TRUE(any_warning(m, "m.obj: line 2: mtllib 'folder.mtl' is a directory"));
  // The model itself as a FIFO: refused without waiting for a writer.
  ASSERT_EQ(::mkfifo((dir / "pipe.obj").c_str(), 0600), 0);
  EXPECT_THROW(io::load_model(dir / "pipe.obj"), mesh::IoError);
}

TEST(HostileObj, ShortFacesAndMissingMtlAreWarnedWithFileAndLine) {
  TempDir dir;
  const io::Model m =
      io::load_model(dir.file("w.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf\nf 1\nf 1 2\nf 1 2 3\n"));
  EXPECT_EQ(m.mesh.num_faces(), 1);
  EXPECT_TRUE(any_warning(m, "w.obj: line 1: mtllib 'gone.mtl' not found"));
  EXPECT_TRUE(any_warning(m, "w.obj: line 5: empty face record skipped"));
  EXPECT_TRUE(any_warning(m, "w.obj: line 6: face record with 1 corners skipped"));
  EXPECT_TRUE(any_warning(m, "w.obj: line 7: face record with 2 corners skipped"));
}

TEST(HostileCoordinates, BeyondFloatRangeIsRefused) {
  TempDir dir;
  // 1e39 is a finite double but Inf as the float glTF stores.
  const std::string what = load_error(dir.file("far.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 1e39\nf 1 2 3\nf 1 3 4\n"));
  EXPECT_TRUE(has(what, "far.obj: primitive 0: vertex coordinates beyond the float range of glTF")) << what;
  EXPECT_TRUE(has(what, "vertex 3 = (0, 1, 1e+39)")) << what;
}

namespace {

// A one-triangle glTF whose POSITION accessor is `position` (bufferView 0 holds `data`).
json triangle(const json& position, const std::string& data, const json& view = json::object()) {
  json v = view;
  v["buffer"] = 0;
  v["byteLength"] = data.size();
  return {{"asset", {{"version", "2.0"}}},
          {"scene", 0},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes", {{{"mesh", 0}}}},
          {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
          {"accessors", {position}},
          {"bufferViews", {v}},
          {"buffers", {{{"byteLength", data.size()}, {"uri", "data:application/octet-stream;base64," + base64(data)}}}}};
}

template <class T>
std::string packed(std::initializer_list<T> values) {
  std::string s;
  for (T v : values) s.append(reinterpret_cast<const char*>(&v), sizeof v);
  return s;
}

// Loads `doc`, writes it back, and returns the validator's error count (-1: no validator).
int written_validator_errors(const TempDir& dir, const json& doc, io::Model& model) {
  model = io::load_model(dir.file("in.gltf", doc.dump()));
  io::WriteOptions replace;
  replace.replace = true;
  io::write_gltf(model, nullptr, dir / "out.glb", replace);
  const auto issues = test_support::validate_gltf(dir / "out.glb");
  if (!issues) return -1;
  EXPECT_EQ(issues->errors, 0) << issues->messages;
  return issues->errors;
}

}  // namespace

TEST(HostileGltf, InvalidAttributeFormatsAndRotationsAreRepairedForTheValidator) {
  TempDir dir;
  const std::string floats = packed<float>({0, 0, 0, 1, 0, 0, 0, 1, 0});
  io::Model m;
  // FLOAT marked normalized: the flag is dropped.
  json a = {{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"normalized", true},
            {"min", {0, 0, 0}}, {"max", {1, 1, 0}}};
  written_validator_errors(dir, triangle(a, floats), m);
  EXPECT_TRUE(any_warning(m, "accessors[0]: normalized is not allowed for FLOAT components: ignored"));
  // UNSIGNED_SHORT normalized positions without KHR_mesh_quantization: converted to FLOAT.
  const std::string shorts = packed<uint16_t>({0, 0, 0, 0, 65535, 0, 0, 0, 0, 65535, 0, 0});
  json q = {{"bufferView", 0}, {"componentType", 5123}, {"count", 3}, {"type", "VEC3"}, {"normalized", true},
            {"min", {0, 0, 0}}, {"max", {65535, 65535, 0}}};
  written_validator_errors(dir, triangle(q, shorts, {{"byteStride", 8}}), m);
  EXPECT_TRUE(any_warning(m, "needs KHR_mesh_quantization, which the file does not declare: converted to FLOAT"));
  EXPECT_DOUBLE_EQ(m.mesh.V(1, 0), 1.0);
  // A zero rotation quaternion: the identity; a non-unit one: normalized.
  json r = triangle(a, floats);
  r["accessors"][0].erase("normalized");
  r["nodes"][0]["rotation"] = {0, 0, 0, 0};
  written_validator_errors(dir, r, m);
  EXPECT_TRUE(any_warning(m, "nodes[0].rotation [0,0,0,0] is no rotation: replaced by the identity"));
  r["nodes"][0]["rotation"] = {0, 0, 0, 2};
  written_validator_errors(dir, r, m);
  EXPECT_TRUE(any_warning(m, "nodes[0].rotation [0,0,0,2] is not a unit quaternion: normalized"));
}

TEST(HostileGltf, ByteStrideSmallerThanTheElementIsRefused) {
  TempDir dir;
  json a = {{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}};
  const std::string what =
      load_error(dir.file("stride.gltf", triangle(a, packed<float>({0, 0, 0, 1, 0, 0, 0, 1, 0}), {{"byteStride", 4}}).dump()));
  EXPECT_TRUE(has(what, "stride.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0]): bufferViews[0].byteStride 4 "
                        "is smaller than the element (12 bytes)"))
      << what;
}

TEST(HostileGltf, AccessorsBeyondTheMemoryBudgetAreRefusedBeforeAllocating) {
  // No bufferView: zero-filled, so a 1 KB file could ask for gigabytes (3.3 GB and 35 s
  // before). 100M VEC3 floats = 1.2 GB > 20 x ~1 KB + 200 MB.
  TempDir dir;
  json doc = triangle({{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                      packed<float>({0, 0, 0, 1, 0, 0, 0, 1, 0}));
  // One sparse value, so that the positions are not all zero (refused before: the next test).
  const json one_value = {{"count", 1},
                          {"indices", {{"bufferView", 0}, {"byteOffset", 0}, {"componentType", 5121}}},
                          {"values", {{"bufferView", 0}, {"byteOffset", 12}}}};
  doc["accessors"][0] = {{"componentType", 5126}, {"count", 100000000}, {"type", "VEC3"}, {"sparse", one_value}};
  const std::string what = load_error(dir.file("huge.gltf", doc.dump()));
  EXPECT_TRUE(has(what, "huge.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0]): count 100000000 "
                        "(1200000000 bytes) exceeds the memory budget"))
      << what;
}

TEST(HostileGltf, PositionsWithoutDataAreRefusedBeforeDecoding) {
  // Within the budget (4M zero-filled VEC3, 48 MB) but all zeros: it took 728 MB and 8 s to
  // find that no face has area; now refused before any accessor is decoded.
  TempDir dir;
  json doc = triangle({{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                      packed<float>({0, 0, 0, 1, 0, 0, 0, 1, 0}));
  doc["accessors"][0] = {{"componentType", 5126}, {"count", 4000000}, {"type", "VEC3"}};
  const std::string what = load_error(dir.file("zeros.gltf", doc.dump()));
  EXPECT_TRUE(has(what, "zeros.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0]): no bufferView and no "
                        "sparse values: all 4000000 positions are (0, 0, 0), so no face has area"))
      << what;
  // Sparse values give positions: read as before.
  doc["accessors"][0] = {{"componentType", 5126},
                         {"count", 3},
                         {"type", "VEC3"},
                         {"sparse",
                          {{"count", 2},
                           {"indices", {{"bufferView", 0}, {"byteOffset", 0}, {"componentType", 5121}}},
                           {"values", {{"bufferView", 0}, {"byteOffset", 4}}}}}};
  EXPECT_FALSE(has(load_error(dir.file("sparse.gltf", doc.dump())), "no bufferView")) << load_error(dir / "sparse.gltf");
  // Beside a primitive with data, one whose POSITION has no data is skipped with a warning,
  // not the whole file refused.
  doc["accessors"][0] = {{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}};
  doc["accessors"][1] = {{"componentType", 5126}, {"count", 4000000}, {"type", "VEC3"}};
  doc["meshes"][0]["primitives"][1] = {{"attributes", {{"POSITION", 1}}}};
  const io::Model mixed = io::load_model(dir.file("mixed.gltf", doc.dump()));
  EXPECT_EQ(mixed.mesh.num_faces(), 1);
  EXPECT_TRUE(std::any_of(mixed.warnings.begin(), mixed.warnings.end(), [](const std::string& w) {
    return has(w, "meshes[0].primitives[1].attributes.POSITION (accessors[1]): no bufferView") && has(w, "skipped");
  }));
}
