// The bake stage's choices: what --bake auto stands for, and the lightmap mode (--uv-set N),
// which keeps TEXCOORD_0, the materials and the images as they are.
#include "pipeline/bake_atlas.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "pipeline/transfer_support.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/shapes.h"

namespace {

using namespace transfer_support;

TEST(BakeAtlas, AutomaticPicksWhatTheModelHas) {
  mesh::TriMesh sphere = mesh::make_icosphere(2);
  EXPECT_EQ(pipeline::automatic_bake(io::model_from_mesh(sphere, "plain"), 0), pipeline::BakeMode::checker);
  sphere.C = Eigen::MatrixXd::Ones(sphere.num_vertices(), 4);
  const io::Model colored = io::model_from_mesh(sphere, "colored");
  EXPECT_EQ(pipeline::automatic_bake(colored, 0), pipeline::BakeMode::vertex_colors);
  EXPECT_EQ(pipeline::automatic_bake(colored, 1), pipeline::BakeMode::none);
  const fs::path duck = test_support::model_file("Duck/Duck.gltf");
  EXPECT_EQ(pipeline::automatic_bake(io::load_model(duck), 0), pipeline::BakeMode::transfer);
}

// The baseColor atlas a thumbnail or preview shows: the transferred slot's image for a
// transfer, the baked image for the checker, nothing when nothing is baked.
TEST(BakeAtlas, BakedBaseColorIsTheTransferredSlotOrTheBakedImage) {
  const io::Model duck = io::load_model(test_support::model_file("Duck/Duck.gltf"));
  pipeline::RunOptions options;
  options.pack.resolution = 256;
  options.bake = pipeline::BakeMode::transfer;
  const pipeline::RunResult transfer = pipeline::run(duck, options);
  ASSERT_NE(pipeline::baked_base_color(transfer), nullptr);
  EXPECT_EQ(pipeline::baked_base_color(transfer), &transfer.transferred.front().image);
  EXPECT_EQ(transfer.transferred.front().slot, io::kBaseColorSlot);
  options.bake = pipeline::BakeMode::checker;
  const pipeline::RunResult checker = pipeline::run(duck, options);
  EXPECT_EQ(pipeline::baked_base_color(checker), &checker.base_color);
  options.bake = pipeline::BakeMode::none;
  EXPECT_EQ(pipeline::baked_base_color(pipeline::run(duck, options)), nullptr);
}

TEST(BakeAtlas, LightmapModeRefusesWhatItCannotDo) {
  const io::Model plain = io::model_from_mesh(mesh::make_icosphere(1), "plain");
  pipeline::RunOptions options;
  options.uv_set = 1;
  EXPECT_THROW(pipeline::check_uv_set(plain, options), mesh::InvalidInput);  // no TEXCOORD_0 to follow
  mesh::TriMesh with_uv = mesh::make_icosphere(1);
  with_uv.UV = {with_uv.V.leftCols(2)};
  const io::Model uv = io::model_from_mesh(with_uv, "uv");
  EXPECT_NO_THROW(pipeline::check_uv_set(uv, options));
  options.uv_set = 2;
  EXPECT_THROW(pipeline::check_uv_set(uv, options), mesh::InvalidInput);  // TEXCOORD_1 missing
  options.uv_set = 1;
  options.bake = pipeline::BakeMode::checker;
  EXPECT_THROW(pipeline::check_uv_set(uv, options), mesh::InvalidInput);
}

// --uv-set 1 on the Duck: TEXCOORD_0 of every corner, the materials, textures, samplers and
// image bytes are the input's; TEXCOORD_1 is a valid atlas (uveval: no overlap, no flip).
TEST(BakeAtlas, LightmapKeepsTheLook) {
  const fs::path in = test_support::model_file("Duck/Duck.gltf");
  const io::Model model = io::load_model(in);
  pipeline::RunOptions options;
  options.uv_set = 1;
  options.pack.resolution = 1024;
  const auto [r, out] = run_and_write(model, options, "duck_lightmap.glb");
  EXPECT_EQ(r.bake, pipeline::BakeMode::none);
  const json input = json::parse(file_bytes(in)), doc = glb_json(out);
  for (const char* list : {"materials", "textures", "samplers"}) EXPECT_EQ(doc[list], input[list]) << list;
  ASSERT_EQ(doc["images"].size(), input["images"].size());
  for (size_t i = 0; i < input["images"].size(); ++i)
    EXPECT_EQ(glb_image_bytes(out, static_cast<int>(i)),
              file_bytes(in.parent_path() / input["images"][i]["uri"].get<std::string>()));
  // TEXCOORD_0 per corner, bit for bit: output face i of a primitive is its i-th layout face.
  const io::Model written = io::load_model(out);
  ASSERT_EQ(written.mesh.UV.size(), 2u);
  ASSERT_EQ(written.mesh.num_faces(), r.layout.F.rows());
  long long differing = 0;
  for (int f = 0; f < written.mesh.num_faces(); ++f) {
    const int source = r.layout.source_face(f);
    for (int k = 0; k < 3; ++k) {
      const int v = written.mesh.F(f, k);
      const int best = nearest_corner(model.mesh, source, written.mesh.V.row(v));
      differing += written.mesh.UV[0].row(v) != model.mesh.UV[0].row(best);
    }
  }
  EXPECT_EQ(differing, 0);
  expect_valid(out, in);
  const std::optional<fs::path> uveval = test_support::shared_tool("uveval/uveval");
  if (uveval && std::system("command -v node > /dev/null 2>&1") == 0) {
    const fs::path report = temp_path("duck_lightmap.json");
    const std::string command = uveval->string() + " --json --no-validate --uv 1 " + out.string() + " > " + report.string();
    ASSERT_EQ(std::system(command.c_str()), 0);
    const json total = json::parse(file_bytes(report))["files"][0]["total"];
    EXPECT_EQ(total["flippedTriangles"], 0);
    EXPECT_EQ(total["overlapTexels"], 0) << total.dump();
    RecordProperty("uveval_uv1", total.dump());
    fs::remove(report);
  }
  fs::remove(out);
}

// A skinned, animated model through the default run keeps its skin, joints, weights and
// animation (the atlas only adds a material and the new UVs).
TEST(BakeAtlas, SkinnedAnimatedModelKeepsSkinAndAnimation) {
  const fs::path in = kAssimp / "simple_skin/simple_skin.gltf";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels not installed";
  const io::Model model = io::load_model(in);
  pipeline::RunOptions options;
  options.pack.resolution = 256;
  const auto [r, out] = run_and_write(model, options, "skin.glb");
  EXPECT_EQ(r.bake, pipeline::BakeMode::checker);
  const json input = json::parse(file_bytes(in)), doc = glb_json(out);
  EXPECT_EQ(doc["skins"].size(), input["skins"].size());
  ASSERT_EQ(doc["animations"].size(), input["animations"].size());
  EXPECT_EQ(doc["animations"][0]["channels"], input["animations"][0]["channels"]);
  EXPECT_EQ(doc["nodes"], input["nodes"]);
  const json& attributes = doc["meshes"][0]["primitives"][0]["attributes"];
  for (const char* name : {"JOINTS_0", "WEIGHTS_0", "TEXCOORD_0"}) EXPECT_TRUE(attributes.contains(name)) << name;
  expect_valid(out, in);
  fs::remove(out);
}

}  // namespace
