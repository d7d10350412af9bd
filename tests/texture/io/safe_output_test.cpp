// Outputs never overwrite an input (any spelling), never replace a file without `replace`,
// and a .gltf + .bin pair is replaced as one unit.
#include "texture/io/safe_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "seams/mesh/errors.h"
#include "tests/support/temp_dir.h"
#include "texture/io/load_model.h"
#include "texture/io/write_gltf.h"

namespace fs = std::filesystem;
using test_support::TempDir;

namespace {

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string buffer_uri(const fs::path& gltf) { return nlohmann::json::parse(bytes_of(gltf))["buffers"][0]["uri"]; }

// A one-quad OBJ in the folder, loaded.
io::Model quad(const TempDir& dir) {
  return io::load_model(dir.file("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
}

io::WriteOptions replacing() {
  io::WriteOptions o;
  o.replace = true;
  return o;
}

}  // namespace

TEST(SafeOutput, TheInputIsNeverWrittenUnderAnySpelling) {
  TempDir dir;
  io::write_gltf(quad(dir), nullptr, dir / "in.gltf");
  const io::Model model = io::load_model(dir / "in.gltf");
  const std::string before = bytes_of(dir / "in.gltf"), bin_before = bytes_of(dir / "in.bin");
  fs::create_symlink(dir / "in.gltf", dir / "link.gltf");
  fs::create_hard_link(dir / "in.gltf", dir / "hard.gltf");
  fs::create_directories(dir / "sub");
  for (const fs::path& out : {dir / "in.gltf", dir / "sub" / ".." / "in.gltf", dir / "link.gltf", dir / "hard.gltf"}) {
    try {
      io::write_gltf(model, nullptr, out, replacing());
      ADD_FAILURE() << out << " was written";
    } catch (const mesh::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("is the input in.gltf"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(bytes_of(dir / "in.gltf"), before);
  // The input's own buffer is not the output's sidecar either: out.gltf gets out-1.bin when
  // the input uses out.bin.
  fs::rename(dir / "in.bin", dir / "out.bin");
  nlohmann::json doc = nlohmann::json::parse(before);
  doc["buffers"][0]["uri"] = "out.bin";
  std::ofstream(dir / "in.gltf", std::ios::trunc) << doc.dump();
  const io::Model uses_out_bin = io::load_model(dir / "in.gltf");
  io::write_gltf(uses_out_bin, nullptr, dir / "out.gltf", replacing());
  EXPECT_EQ(buffer_uri(dir / "out.gltf"), "out-1.bin");
  EXPECT_EQ(bytes_of(dir / "out.bin"), bin_before);
}

TEST(SafeOutput, ExistingOutputsAndSidecarsNeedReplace) {
  TempDir dir;
  const io::Model model = quad(dir);
  std::ofstream(dir / "a.glb") << "old";
  EXPECT_THROW(io::write_gltf(model, nullptr, dir / "a.glb"), mesh::InvalidInput);
  EXPECT_EQ(bytes_of(dir / "a.glb"), "old");
  std::ofstream(dir / "b.bin") << "someone's buffer";  // a sidecar name taken, no b.gltf
  EXPECT_THROW(io::check_gltf_output(model, dir / "b.gltf", false), mesh::InvalidInput);
  EXPECT_THROW(io::write_gltf(model, nullptr, dir / "b.gltf"), mesh::InvalidInput);
  EXPECT_FALSE(fs::exists(dir / "b.gltf"));
  EXPECT_EQ(bytes_of(dir / "b.bin"), "someone's buffer");
  io::write_gltf(model, nullptr, dir / "a.glb", replacing());
  EXPECT_EQ(bytes_of(dir / "a.glb").substr(0, 4), "glTF");
}

TEST(SafeOutput, GltfPairIsReplacedAsOneUnit) {
  TempDir dir;
  const io::Model model = quad(dir);
  io::write_gltf(model, nullptr, dir / "m.gltf");
  EXPECT_EQ(buffer_uri(dir / "m.gltf"), "m.bin");
  // The new buffer never takes the name the old .gltf uses: until the .gltf is renamed the
  // old pair is intact; afterwards the old .bin is removed.
  io::write_gltf(model, nullptr, dir / "m.gltf", replacing());
  EXPECT_EQ(buffer_uri(dir / "m.gltf"), "m-1.bin");
  EXPECT_FALSE(fs::exists(dir / "m.bin"));
  io::write_gltf(model, nullptr, dir / "m.gltf", replacing());
  EXPECT_EQ(buffer_uri(dir / "m.gltf"), "m.bin");
  EXPECT_FALSE(fs::exists(dir / "m-1.bin"));
  EXPECT_EQ(io::load_model(dir / "m.gltf").mesh.num_faces(), 2);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.path().filename().string()[0] == '.';
  EXPECT_EQ(files, 0);  // no temporary left
}

TEST(SafeOutput, AFileCreatedDuringTheRunIsNotReplaced) {
  TempDir dir;
  io::OutputPolicy policy;
  io::check_output(dir / "late.glb", policy, "test");  // free at the start
  const fs::path tmp = io::write_temporary(dir / "late.glb", "new", "test");
  std::ofstream(dir / "late.glb") << "created meanwhile";
  EXPECT_THROW(io::publish_file(tmp, dir / "late.glb", policy, "test"), mesh::InvalidInput);
  EXPECT_EQ(bytes_of(dir / "late.glb"), "created meanwhile");
  policy.replace = true;
  io::publish_file(tmp, dir / "late.glb", policy, "test");
  EXPECT_EQ(bytes_of(dir / "late.glb"), "new");
  EXPECT_FALSE(fs::exists(tmp));
}
