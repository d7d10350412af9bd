// The command line as gltf-transform users expect it (issue 21): defaults in every --help,
// models through stdin and stdout, folders in batch, one summary for run and batch, rounded
// numbers on stderr.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/support/data.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;

struct Output {
  int code = -1;
  std::string out, err;
};

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class CliStreams : public ::testing::Test {
 protected:
  // texflat `args` run by the shell in the test's folder (so `< file` and `|` work).
  Output texflat(const std::string& args, const std::string& before = "") const {
    const std::string command = "cd " + dir_.path().string() + " && " + before + std::string(TEXFLAT_BINARY) + " " +
                                args + " > stdout.bin 2> stderr.txt";
    const int status = std::system(command.c_str());
    Output o;
    o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.out = read_bytes(dir_ / "stdout.bin");
    o.err = read_bytes(dir_ / "stderr.txt");
    return o;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  test_support::TempDir dir_;
};

std::string model(const std::string& name) { return test_support::model_file(name).string(); }

// Every option of every subcommand that takes a value shows its default (CLI11: "TYPE=value")
// unless it is required or has none (a path or format that is empty unless given).
TEST_F(CliStreams, EveryHelpShowsTheDefaults) {
  // "  --jobs INT:INT in [1 - 64]=1   Models ...": names, then the type up to two spaces.
  const std::regex option_line(R"(^\s+(-\S+) ((?:TEXT|INT|FLOAT|UINT)(?:\S| (?! ))*)(.*)$)");
  const std::vector<std::string> no_default = {"--input-format", "--report", "-o,--output", "--manifest", "--collect",
                                               "--slurm"};
  int checked = 0;
  for (const char* sub : {"info", "convert", "seams", "flatten", "run", "sample", "report", "batch"}) {
    const Output help = texflat(std::string(sub) + " --help");
    ASSERT_EQ(help.code, 0) << sub;
    std::istringstream lines(help.out);
    for (std::string line; std::getline(lines, line);) {
      std::smatch m;
      if (!std::regex_match(line, m, option_line)) continue;
      const std::string names = m[1], type = m[2];
      if (type.find("REQUIRED") != std::string::npos) continue;
      bool exempt = false;
      for (const std::string& n : no_default) exempt |= names.rfind(n, 0) == 0;
      if (exempt) continue;
      ++checked;
      // TYPE[:{a,b}|:CHECK[ in [lo - hi]]]=default
      EXPECT_TRUE(std::regex_search(type, std::regex(R"(^[A-Z]+(:(\{[^}]*\}|[A-Z]+( in \[[^\]]*\])?))?=\S)")))
          << sub << ": " << line;
    }
  }
  EXPECT_GE(checked, 40);  // run and batch alone share some twenty
  const Output batch = texflat("batch --help");
  EXPECT_NE(batch.out.find("--jobs INT:INT in [1 - 64]=1"), std::string::npos) << batch.out;
}

// A model through stdin and the GLB through stdout: the same bytes as from and to files.
TEST_F(CliStreams, StdinAndStdoutCarryTheModel) {
  ASSERT_EQ(texflat("convert " + model("BoxTextured/BoxTextured.gltf") + " box.glb").code, 0);
  ASSERT_EQ(texflat("box.glb -o file.glb --resolution 256 -q").code, 0);
  const Output piped = texflat("- --input-format glb -o - --resolution 256 --progress never", "cat box.glb | ");
  ASSERT_EQ(piped.code, 0) << piped.err;
  EXPECT_EQ(piped.out, read_bytes(dir_ / "file.glb"));  // stdout holds the GLB and nothing else
  EXPECT_NE(piped.err.find("texflat: <stdin> -> <stdout>"), std::string::npos) << piped.err;
  // An OBJ read from stdin: the summary's figures are the file's.
  const Output from_file = texflat(model("suzanne.obj") + " -o a.glb --resolution 256 --json -q");
  const Output from_stdin = texflat("run - --input-format obj -o b.glb --resolution 256 --json -q < " + model("suzanne.obj"));
  ASSERT_EQ(from_file.code, 0);
  ASSERT_EQ(from_stdin.code, 0) << from_stdin.err;
  const auto a = nlohmann::json::parse(from_file.out), b = nlohmann::json::parse(from_stdin.out);
  EXPECT_EQ(b["file"], "<stdin>");
  for (const char* key : {"faces", "seam_edges", "charts", "E_d", "utilization"}) EXPECT_EQ(a[key], b[key]) << key;
  EXPECT_EQ(texflat("convert - c.glb --input-format off < " + model("cat.off")).code, 0);
  EXPECT_EQ(texflat("info --json c.glb").code, 0);
}

TEST_F(CliStreams, BadStreamsExitTwoNamingStdin) {
  const auto refused = [&](const std::string& args, const std::string& before, const std::string& says) {
    const Output o = texflat(args, before);
    EXPECT_EQ(o.code, 2) << args;
    EXPECT_NE(o.err.find(says), std::string::npos) << args << "\n" << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.glb")) << args;
  };
  refused("- -o x.glb -q", "cat " + model("cow.obj") + " | ", "<stdin>: a model read from stdin needs --input-format");
  refused("- -o x.glb --input-format obj -q < /dev/null", "", "<stdin>: empty input (0 bytes)");
  refused("- -o x.glb --input-format ply -q", "echo garbage | ", "<stdin>: ");
  refused("- -o x.glb --input-format obj -q", "printf 'mtllib a.mtl\\nv 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 3\\n' | ",
          "<stdin>: line 1: mtllib 'a.mtl' names a file beside the model");
  refused("- -o x.glb --input-format gltf -q", "cat " + model("Duck/Duck.gltf") + " | ",
          "<stdin>: buffers[0].uri: 'Duck0.bin' names a file beside the model");
  refused("- -o - --json --input-format obj", "cat " + model("suzanne.obj") + " | ", "--json cannot share it");
  refused(model("cow.obj") + " -o x.glb --input-format obj -q", "", "is for a model read from stdin");
}

// Folders: every model below, sorted, outputs at their relative paths; batch and run print
// one summary (pipeline::summarize), so their seam counts agree.
TEST_F(CliStreams, BatchTakesFoldersAndAgreesWithRun) {
  fs::create_directories(dir_ / "in/b/deeper");
  fs::create_directories(dir_ / "in/a");
  fs::copy_file(model("cow.obj"), dir_ / "in/b/deeper/cow.obj");
  fs::copy_file(model("cat.off"), dir_ / "in/a/cat.OFF");
  dir_.file("in/a/notes.txt", "not a model");
  const Output batch = texflat("batch in -o out --resolution 256 --json -q");
  ASSERT_EQ(batch.code, 0) << batch.err;
  const auto entries = nlohmann::json::parse(batch.out);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0]["input"], "in/a/cat.OFF");
  EXPECT_EQ(entries[1]["input"], "in/b/deeper/cow.obj");
  EXPECT_TRUE(fs::exists(dir_ / "out/a/cat.glb"));
  EXPECT_TRUE(fs::exists(dir_ / "out/b/deeper/cow.glb"));
  const Output run = texflat(model("cow.obj") + " -o cow.glb --resolution 256 --json -q");
  ASSERT_EQ(run.code, 0);
  const auto cow = nlohmann::json::parse(run.out);
  EXPECT_EQ(entries[1]["summary"]["seam_edges"], cow["seam_edges"]);
  EXPECT_EQ(entries[1]["summary"]["charts"], cow["charts"]);
  EXPECT_EQ(read_bytes(dir_ / "out/b/deeper/cow.glb"), read_bytes(dir_ / "cow.glb"));
  // The table's seams column is the same count.
  const Output table = texflat("batch in/b -o out2 --resolution 256 -q");
  ASSERT_EQ(table.code, 0);
  EXPECT_TRUE(std::regex_search(table.out, std::regex("cow\\.obj +done +" + std::to_string(cow["faces"].get<int>()) +
                                                      " +" + std::to_string(cow["charts"].get<int>()) + " +" +
                                                      std::to_string(cow["seam_edges"].get<int>()) + " ")))
      << table.out;
  // Up to date the second time; two inputs for one output are refused before any work.
  const Output again = texflat("batch in -o out --resolution 256 -q");
  EXPECT_TRUE(std::regex_search(again.out, std::regex("cat\\.OFF +up to date[\\s\\S]*cow\\.obj +up to date"))) << again.out;
  fs::copy_file(model("cat.off"), dir_ / "in/a/cat.off");
  const Output clash = texflat("batch in -o out3 -q");
  EXPECT_EQ(clash.code, 2);
  EXPECT_NE(clash.err.find("would both write"), std::string::npos) << clash.err;
  EXPECT_FALSE(fs::exists(dir_ / "out3"));
  EXPECT_EQ(texflat("batch in -o out4 -q --max-distortion 3").code, 2);  // run's checks apply
  // run's --report too: one report per model, at its output's relative path.
  fs::remove(dir_ / "in/a/cat.off");
  const Output reports = texflat("batch in/a -o out5 --report reports --resolution 256 -q");
  ASSERT_EQ(reports.code, 0) << reports.err;
  EXPECT_TRUE(fs::exists(dir_ / "reports/cat/report.html"));
}

// The summary on stderr: rounded numbers with their units, never raw doubles.
TEST_F(CliStreams, SummaryNumbersAreRoundedWithUnits) {
  const Output o = texflat(model("suzanne.obj") + " -o s.glb --resolution 256 --progress never");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(o.out.empty());
  for (const char* pattern : {R"(utilization \d\.\d\d\n)", R"(seam \d+\.\d\d √area)", R"(angle error \d+\.\d\d°)",
                              R"(time startup \d+\.\d+ s load \d+\.\d+ s prepare \d+\.\d+ s)", R"(E_d \d\.\d\d\d[, ])"})
    EXPECT_TRUE(std::regex_search(o.err, std::regex(pattern))) << pattern << "\n" << o.err;
  EXPECT_FALSE(std::regex_search(o.err, std::regex(R"(\d\.\d{4,})"))) << o.err;
}

}  // namespace
