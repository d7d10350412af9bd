// io::load_model_from_bytes: the readers on bytes in memory (texflat's stdin), the same model as
// from the file, and no file beside it read when side_files is off.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "tests/support/data.h"
#include "texture/io/load_model.h"

namespace {

std::vector<unsigned char> bytes_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The InvalidInput message of loading `text` as `format` from a stream ("" when it loads).
std::string refusal(const std::string& text, const std::string& format) {
  io::LoadOptions options;
  options.side_files = false;
  try {
    io::load_model_from_bytes({text.begin(), text.end()}, format, "<stdin>", options);
  } catch (const mesh::InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(LoadFromBytes, SameModelAsTheFile) {
  for (const char* name : {"suzanne.obj", "cat.off", "igea.ply"}) {
    const std::filesystem::path file = test_support::model_file(name);
    const io::Model from_file = io::load_model(file);
    const io::Model from_bytes = io::load_model_from_bytes(bytes_of(file), file.extension().string().substr(1), "<stdin>");
    EXPECT_EQ(from_bytes.source, "<stdin>");
    EXPECT_EQ(from_bytes.mesh.V, from_file.mesh.V) << name;
    EXPECT_EQ(from_bytes.mesh.F, from_file.mesh.F) << name;
  }
}

TEST(LoadFromBytes, AStreamNamesNoOtherFile) {
  EXPECT_EQ(refusal("mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "obj").rfind("<stdin>: line 1: mtllib 'a.mtl' names a file", 0), 0u);
  const std::string gltf = R"({"asset":{"version":"2.0"},"buffers":[{"uri":"a.bin","byteLength":4}]})";
  EXPECT_EQ(refusal(gltf, "gltf").rfind("<stdin>: buffers[0].uri: 'a.bin' names a file", 0), 0u);
  EXPECT_EQ(refusal("", "off"), "<stdin>: empty input (0 bytes)");
  EXPECT_EQ(refusal("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "stl").rfind("<stdin>: unknown format 'stl'", 0), 0u);
  EXPECT_EQ(refusal("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "off"), "");
}

}  // namespace
