// The command line as a user meets it: exit codes, no partial outputs, JSON keys, and
// agreement with the independent judge ../shared/tools/uveval.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/support/data.h"

namespace {

namespace fs = std::filesystem;

struct Output {
  int code = -1;
  std::string out;
};

Output run(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("texflat_cli_" + std::to_string(::getpid()) + ".out");
  const std::string command = std::string(TEXFLAT_BINARY) + " " + args + " > " + log.string() + " 2>/dev/null";
  const int status = std::system(command.c_str());
  Output o;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  o.out = text.str();
  fs::remove(log);
  return o;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("texflat_cli_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(Cli, VersionAndUsageNameTheProgram) {
  const Output version = run("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_EQ(version.out, std::string("texflat ") + TEXFLAT_VERSION + "\n");
  const Output help = run("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("Usage: texflat"), std::string::npos) << help.out;
}

TEST_F(Cli, SampleInfoAndRun) {
  ASSERT_EQ(run("sample " + path("spiky.glb") + " --subdivisions 3").code, 0);
  const Output info = run("info --json " + path("spiky.glb"));
  ASSERT_EQ(info.code, 0);
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["faces"], 1280);
  EXPECT_EQ(j["vertices"], 642);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["boundary_loops"], 0);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["non_manifold_edges"], 0);
  EXPECT_EQ(j["degenerate_faces"], 0);
  ASSERT_EQ(j["component_list"].size(), 1u);

  const Output seams = run("seams --json " + path("spiky.glb"));
  ASSERT_EQ(seams.code, 0);
  const auto s = nlohmann::json::parse(seams.out);
  EXPECT_EQ(s["selected_nodes"], 6);  // the six horn tips
  EXPECT_GT(s["seam_edges"].get<int>(), 0);
  for (const char* key : {"faces", "selected_nodes", "seam_edges", "seam_length", "seconds"}) EXPECT_TRUE(s.contains(key));

  const Output done = run(path("spiky.glb") + " -o " + path("out.glb") + " --resolution 512 --json -q");
  ASSERT_EQ(done.code, 0);
  const auto r = nlohmann::json::parse(done.out);
  // One chart per component, plus the pieces the packer cut for utilization (in this packing,
  // or in an earlier round's, whose cuts the next round's seams start from).
  EXPECT_GE(r["charts"].get<int>(), 1 + r["neck_pieces"].get<int>() + r["overlap_pieces"].get<int>());
  EXPECT_EQ(r["flipped_triangles"], 0);
  EXPECT_LT(r["stretch_l2"].get<double>(), 1.1);
  EXPECT_TRUE(fs::exists(path("out.glb")));
  // --max-splits 0: one chart per component, whatever the utilization.
  const Output one = run(path("spiky.glb") + " -o " + path("one.glb") + " --resolution 512 --max-splits 0 --json -q");
  ASSERT_EQ(one.code, 0);
  const auto o = nlohmann::json::parse(one.out);
  EXPECT_EQ(o["neck_pieces"], 0);
  EXPECT_EQ(o["charts"], 1 + o["overlap_pieces"].get<int>());
  EXPECT_LE(o["seam_edges"].get<int>(), r["seam_edges"].get<int>());
  // An existing output is replaced only with --force.
  EXPECT_EQ(run(path("spiky.glb") + " -o " + path("out.glb") + " -q").code, 2);
  EXPECT_EQ(run(path("spiky.glb") + " -o " + path("out.glb") + " --resolution 512 -q --force").code, 0);
}

struct Glb {
  nlohmann::json doc;
  std::string bin;  // the BIN chunk
};

Glb read_glb(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  uint32_t n = 0;
  std::memcpy(&n, b.data() + 12, 4);
  return {nlohmann::json::parse(b.begin() + 20, b.begin() + 20 + n), b.size() > 28 + n ? b.substr(28 + n) : ""};
}

// PNG IHDR of image 0: width (bytes 16-19, big endian) and bit depth (byte 24).
std::pair<int, int> png_width_and_depth(const Glb& glb) {
  const nlohmann::json& view = glb.doc["bufferViews"][glb.doc["images"][0]["bufferView"].get<int>()];
  const std::string png = glb.bin.substr(view.value("byteOffset", 0), view["byteLength"].get<size_t>());
  const auto byte = [&](int i) { return static_cast<unsigned char>(png.at(i)); };
  return {(byte(16) << 24) | (byte(17) << 16) | (byte(18) << 8) | byte(19), byte(24)};
}

// --bake auto picks by what the model has, says so in --json; batch takes run's options.
TEST_F(Cli, BakeAutoAndBatchTakesRunOptions) {
  const fs::path box = test_support::model_file("BoxTextured/BoxTextured.gltf");
  ASSERT_EQ(run("sample " + path("spiky.glb") + " --subdivisions 2").code, 0);
  const Output plain = run(path("spiky.glb") + " -o " + path("plain.glb") + " --resolution 256 --json -q");
  ASSERT_EQ(plain.code, 0);
  EXPECT_EQ(nlohmann::json::parse(plain.out)["bake"], "checker");
  const Output textured = run(box.string() + " -o " + path("box_run.glb") + " --resolution 256 --json -q");
  ASSERT_EQ(textured.code, 0);
  EXPECT_EQ(nlohmann::json::parse(textured.out)["bake"], "transfer");
  EXPECT_EQ(read_glb(path("box_run.glb")).doc["images"][0]["name"], "texflat_baseColorTexture");

  const Output batch = run("batch " + box.string() + " " + path("spiky.glb") + " -o " + path("batch") +
                           " --resolution 256 --texture-bits 16 --keep-old-uvs --max-distortion 0 -q");
  ASSERT_EQ(batch.code, 0) << batch.out;
  EXPECT_NE(batch.out.find("transfer"), std::string::npos) << batch.out;
  EXPECT_NE(batch.out.find("checker"), std::string::npos) << batch.out;
  const Glb box_out = read_glb(path("batch/BoxTextured.glb")), spiky_out = read_glb(path("batch/spiky.glb"));
  EXPECT_EQ(box_out.doc["images"][0]["name"], "texflat_baseColorTexture");
  EXPECT_TRUE(box_out.doc["meshes"][0]["primitives"][0]["attributes"].contains("TEXCOORD_1"));
  EXPECT_EQ(png_width_and_depth(box_out), std::make_pair(256, 16));
  EXPECT_EQ(png_width_and_depth(spiky_out), std::make_pair(256, 16));
  EXPECT_EQ(run("batch " + path("spiky.glb") + " -o " + path("batch2") + " --bake nonsense -q").code, 2);
}

TEST_F(Cli, BadInputExitsTwoWithoutOutput) {
  {
    std::ofstream bad(path("nan.obj"));
    bad << "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n";
  }
  EXPECT_EQ(run(path("nan.obj") + " -o " + path("nan.glb") + " -q").code, 2);
  EXPECT_FALSE(fs::exists(path("nan.glb")));
  { std::ofstream empty(path("empty.off")); }
  EXPECT_EQ(run("info " + path("empty.off")).code, 2);
  EXPECT_EQ(run("info " + path("missing.glb")).code, 2);
  EXPECT_EQ(run("flatten --method nonsense " + path("nan.obj") + " -o " + path("x.glb")).code, 2);
  EXPECT_EQ(run("").code, 2);  // a subcommand or an input is required
  // Nothing but the inputs is left in the folder: no temporary files either.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

// texflat's own numbers for the cow with the default distortion bound, as `run` and
// `flatten --max-distortion` report them.
TEST_F(Cli, CowMeetsTheDistortionBound) {
  const std::string cow = test_support::model_file("cow.obj").string();
  const Output done = run(cow + " -o " + path("cow.glb") + " --resolution 1024 --json -q");
  ASSERT_EQ(done.code, 0);
  const auto ours = nlohmann::json::parse(done.out);
  EXPECT_EQ(ours["max_distortion"], 4.1);
  EXPECT_TRUE(ours["bound_met"].get<bool>());
  EXPECT_LE(ours["E_d"].get<double>(), 4.1);
  EXPECT_LE(ours["neck_cut_length"].get<double>(), ours["seam_length"].get<double>());
  EXPECT_LE(ours["flatten_solves"].get<int>(), 2 * ours["charts"].get<int>());
  for (const char* stage : {"startup", "load", "prepare", "seams", "flatten", "refine", "pack", "bake", "write", "total"})
    EXPECT_TRUE(ours["seconds"].contains(stage)) << stage;

  const Output flat = run("flatten " + cow + " -o " + path("cow_flat.glb") + " --max-distortion 4.1 --json -q");
  ASSERT_EQ(flat.code, 0);
  const auto f = nlohmann::json::parse(flat.out);
  EXPECT_TRUE(f["bound_met"].get<bool>());
  EXPECT_LE(f["E_d"].get<double>(), 4.1);
  // A bound at or below isometry is refused.
  EXPECT_EQ(run(cow + " -o " + path("bad.glb") + " --max-distortion 3.9 -q").code, 2);
  EXPECT_FALSE(fs::exists(path("bad.glb")));
}

// uveval, run on texflat's output, must agree with texflat's own numbers. The one test that
// needs ../shared: uveval is a shared tool, not part of the repository.
TEST_F(Cli, AgreesWithUveval) {
  const std::optional<fs::path> uveval = test_support::shared_tool("uveval/uveval");
  if (!uveval) GTEST_SKIP() << "no uveval in " << test_support::shared_dir() / "tools";
  if (std::system("command -v node > /dev/null 2>&1") != 0) GTEST_SKIP() << "node is absent";
  const std::string cow = test_support::model_file("cow.obj").string();
  const Output done = run(cow + " -o " + path("cow.glb") + " --resolution 1024 --json -q");
  ASSERT_EQ(done.code, 0);
  const auto ours = nlohmann::json::parse(done.out);
  const std::string command = uveval->string() + " --json --res 1024 " + path("cow.glb") + " > " + path("uveval.json");
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(path("uveval.json"));
  const auto judge = nlohmann::json::parse(in);
  const auto& file = judge["files"][0];
  const auto& total = file["total"];
  EXPECT_EQ(file["validation"]["numErrors"], 0);
  EXPECT_EQ(total["flippedTriangles"], 0);
  EXPECT_EQ(total["mirroredCharts"], 0);
  EXPECT_EQ(total["charts"], ours["charts"]);
  EXPECT_EQ(total["seamEdges"], ours["seam_edges"]);
  // The GLB stores float32 positions and UVs; texflat computed in double: 1e-6 relative.
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b)); };
  EXPECT_PRED2(near, total["seamLength"].get<double>(), ours["seam_length"].get<double>());
  EXPECT_PRED2(near, total["angleDistortionMean"].get<double>(), ours["angle_distortion_mean"].get<double>());
  EXPECT_PRED2(near, total["areaDistortionMean"].get<double>(), ours["area_distortion_mean"].get<double>());
  EXPECT_PRED2(near, total["stretchL2"].get<double>(), ours["stretch_l2"].get<double>());
  EXPECT_PRED2(near, total["symmetricDirichletMean"].get<double>(), ours["symmetric_dirichlet_mean"].get<double>());
  // The seams to the bound: E_d and the normalized seam length as uveval measures them.
  EXPECT_PRED2(near, 4.0 * total["symmetricDirichletMean"].get<double>(), ours["E_d"].get<double>());
  EXPECT_PRED2(near, total["seamLengthNormalized"].get<double>(), ours["seam_length_normalized"].get<double>());

  // texflat flatten --max-distortion: the same search, the charts side by side.
  const Output flat = run("flatten " + cow + " -o " + path("cow_flat.glb") + " --max-distortion 4.1 --json -q");
  ASSERT_EQ(flat.code, 0);
  const auto f = nlohmann::json::parse(flat.out);
  const std::string flat_command =
      uveval->string() + " --json --no-validate " + path("cow_flat.glb") + " > " + path("uveval_flat.json");
  ASSERT_EQ(std::system(flat_command.c_str()), 0);
  std::ifstream flat_in(path("uveval_flat.json"));
  const auto flat_judge = nlohmann::json::parse(flat_in)["files"][0]["total"];
  EXPECT_PRED2(near, 4.0 * flat_judge["symmetricDirichletMean"].get<double>(), f["E_d"].get<double>());
  EXPECT_LE(4.0 * flat_judge["symmetricDirichletMean"].get<double>(), 4.1 + 1e-6);
}

}  // namespace

TEST_F(Cli, OutputsNeverReplaceTheInputOrExistingFilesWithoutForce) {
  ASSERT_EQ(run("sample " + path("in.gltf") + " --subdivisions 2").code, 0);
  std::ifstream in(path("in.gltf"));
  const std::string before((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::create_symlink(path("in.gltf"), path("link.gltf"));
  // The input under any spelling, even with --force: exit 2, the input unchanged.
  for (const std::string& out : {path("in.gltf"), dir_.string() + "/./in.gltf", path("link.gltf")}) {
    EXPECT_EQ(run(path("in.gltf") + " -o " + out + " --resolution 256 -q --force").code, 2) << out;
    EXPECT_EQ(run("convert " + path("in.gltf") + " " + out + " --force").code, 2) << out;
  }
  std::ifstream again(path("in.gltf"));
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>()), before);
  // convert replaces an existing output only with --force.
  EXPECT_EQ(run("convert " + path("in.gltf") + " " + path("c.glb")).code, 0);
  EXPECT_EQ(run("convert " + path("in.gltf") + " " + path("c.glb")).code, 2);
  EXPECT_EQ(run("convert " + path("in.gltf") + " " + path("c.glb") + " --force").code, 0);
  // --report naming a file: exit 2 before any work (no model written).
  { std::ofstream(path("report.txt")) << "x"; }
  EXPECT_EQ(run(path("in.gltf") + " -o " + path("r.glb") + " --resolution 256 -q --report " + path("report.txt")).code, 2);
  EXPECT_FALSE(fs::exists(path("r.glb")));
  // report -o DIR does not replace an existing report without --force.
  EXPECT_EQ(run("report " + path("in.gltf") + " -o " + path("rep") + " --no-pictures -q").code, 0);
  EXPECT_EQ(run("report " + path("in.gltf") + " -o " + path("rep") + " --no-pictures -q").code, 2);
  EXPECT_EQ(run("report " + path("in.gltf") + " -o " + path("rep") + " --no-pictures -q --force").code, 0);
}
