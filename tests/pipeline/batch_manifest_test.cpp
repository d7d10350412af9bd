// Manifest batches: sharding, the records that decide what reruns, and the collect step.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "pipeline/batch_collect.h"
#include "pipeline/batch_manifest.h"
#include "pipeline/batch_slurm.h"
#include "seams/mesh/errors.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// An n x n grid of squares, two triangles each, lifted into a bump (a disk: quick to texture).
std::string grid_obj(int n, double height) {
  std::ostringstream s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n - 0.5, y = double(j) / n - 0.5;
      s << "v " << x << " " << y << " " << height * (0.25 - x * x - y * y) << "\n";
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 1, d = c + 1;
      s << "f " << a << " " << b << " " << d << "\nf " << a << " " << d << " " << c << "\n";
    }
  return s.str();
}

TEST(BatchShards, EveryPositionInExactlyOneShard) {
  for (size_t assets : {0, 1, 7, 20, 101})
    for (int n = 1; n <= 9; ++n) {
      std::vector<int> seen(assets, 0);
      size_t largest = 0, smallest = assets;
      for (int i = 0; i < n; ++i) {
        const auto mine = pipeline::shard_positions(assets, {i, n});
        for (size_t p : mine) ++seen.at(p);
        largest = std::max(largest, mine.size());
        smallest = std::min(smallest, mine.size());
      }
      for (size_t p = 0; p < assets; ++p) EXPECT_EQ(seen[p], 1) << "position " << p << " of " << assets << ", N=" << n;
      EXPECT_LE(largest - smallest, 1u) << assets << " assets in " << n << " shards";
    }
  EXPECT_EQ(pipeline::shard_positions(10, {2, 4}), (std::vector<size_t>{2, 6}));
}

TEST(BatchShards, ParsesAndRefusesShardText) {
  const pipeline::Shard s = pipeline::parse_shard("3/4");
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
  EXPECT_EQ(pipeline::shard_name(s), "3-of-4");
  for (const char* bad : {"4/4", "-1/4", "1/0", "1", "1/4x", "a/b", ""})
    EXPECT_THROW(pipeline::parse_shard(bad), mesh::InvalidInput) << bad;
}

TEST(BatchManifest, ReadsLinesWithOptionsAndDefaults) {
  const test_support::TempDir scratch("texflat_manifest_read_");
  const fs::path& dir = scratch.path();
  write_text(dir / "m.jsonl",
             "{\"input\": \"a/x.obj\"}\n\n{\"input\": \"/abs/y.off\", \"output\": \"sub/y2.glb\", \"bake\": \"checker\", "
             "\"resolution\": 256, \"max_distortion\": 0}\n");
  const auto assets = pipeline::read_manifest(dir / "m.jsonl");
  ASSERT_EQ(assets.size(), 2u);
  EXPECT_EQ(assets[0].line, 1);
  EXPECT_EQ(assets[0].input, dir / "a/x.obj");
  EXPECT_EQ(assets[0].output, "x.glb");
  EXPECT_EQ(assets[0].options, "{}");
  EXPECT_EQ(assets[1].line, 3);
  EXPECT_EQ(assets[1].input, "/abs/y.off");
  EXPECT_EQ(assets[1].output, "sub/y2.glb");
  EXPECT_EQ(assets[1].options, "{\"bake\":\"checker\",\"max_distortion\":0,\"resolution\":256}");
  const pipeline::RunOptions o = pipeline::asset_run_options({}, assets[1]);
  EXPECT_EQ(o.bake, pipeline::BakeMode::checker);
  EXPECT_EQ(o.pack.resolution, 256);
  EXPECT_EQ(o.max_distortion, 0.0);
  EXPECT_EQ(pipeline::asset_run_options({}, assets[0]).max_distortion, pipeline::RunOptions{}.max_distortion);
}

TEST(BatchManifest, BadLinesNameFileAndLine) {
  const test_support::TempDir scratch("texflat_manifest_bad_");
  const fs::path& dir = scratch.path();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"input\": \"a.obj\"}\n{nope\n", ":2: not JSON"},
      {"{\"input\": \"a.obj\", \"colour\": 1}\n", ":1: unknown key 'colour'"},
      {"{\"output\": \"a.glb\"}\n", ":1: 'input' must be"},
      {"{\"input\": \"a.obj\", \"bake\": \"paint\"}\n", ":1: bake: 'paint' is not a bake mode"},
      {"{\"input\": \"a.obj\", \"resolution\": 8}\n", ":1: resolution must be"},
      {"{\"input\": \"a.obj\", \"max_distortion\": 3}\n", ":1: max_distortion must be"},
      {"{\"input\": \"a.obj\", \"output\": \"../a.glb\"}\n", ":1: 'output' must be a relative path"},
      {"{\"input\": \"a.obj\"}\n{\"input\": \"b/a.off\"}\n", ":2: output a.glb is also line 1's"},
      {"\n\n", "no assets"}};
  for (const auto& [text, message] : cases) {
    write_text(dir / "m.jsonl", text);
    try {
      pipeline::read_manifest(dir / "m.jsonl");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const mesh::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find((dir / "m.jsonl").string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST(BatchRecords, OnlyHashVersionOrOptionChangesRerun) {
  const test_support::TempDir scratch("texflat_manifest_records_");
  const fs::path& dir = scratch.path();
  write_text(dir / "in.obj", "v 0 0 0\n");
  write_text(dir / "out/x.glb", "glb");
  const pipeline::AssetRecord wanted{pipeline::sha256_file(dir / "in.obj"), "1.0", "bake=auto {}", "{\"faces\":1}", {}};
  EXPECT_EQ(wanted.input_sha256.size(), 64u);
  const fs::path record = pipeline::record_path(dir / "out", "x.glb");
  EXPECT_EQ(record, dir / "out/records/x.glb.json");
  EXPECT_FALSE(pipeline::up_to_date(dir / "out/x.glb", pipeline::read_record(record), wanted));  // no record
  pipeline::write_record(record, wanted);
  const auto read = pipeline::read_record(record);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->metrics, "{\"faces\":1}");
  EXPECT_TRUE(pipeline::up_to_date(dir / "out/x.glb", read, wanted));
  EXPECT_FALSE(pipeline::up_to_date(dir / "out/missing.glb", read, wanted));
  for (int change = 0; change < 3; ++change) {
    pipeline::AssetRecord other = wanted;
    (change == 0 ? other.input_sha256 : change == 1 ? other.version : other.options) += "x";
    EXPECT_FALSE(pipeline::up_to_date(dir / "out/x.glb", read, other)) << "change " << change;
  }
  // A file the input named (a .bin, a texture, a .mtl) counts too.
  write_text(dir / "in.mtl", "newmtl a\n");
  pipeline::AssetRecord with_mtl = wanted;
  with_mtl.inputs = {{(dir / "in.mtl").string(), pipeline::sha256_file(dir / "in.mtl")}};
  pipeline::write_record(record, with_mtl);
  EXPECT_TRUE(pipeline::up_to_date(dir / "out/x.glb", pipeline::read_record(record), wanted));
  write_text(dir / "in.mtl", "newmtl b\n");
  EXPECT_FALSE(pipeline::up_to_date(dir / "out/x.glb", pipeline::read_record(record), wanted));
  fs::remove(dir / "in.mtl");
  EXPECT_FALSE(pipeline::up_to_date(dir / "out/x.glb", pipeline::read_record(record), wanted));
  write_text(dir / "in.obj", "v 0 0 1\n");
  EXPECT_NE(pipeline::sha256_file(dir / "in.obj"), wanted.input_sha256);
  write_text(record, "{\"input_sha256\": 3");
  EXPECT_FALSE(pipeline::read_record(record));
}

TEST(BatchRecords, Sha256MatchesKnownDigest) {
  const test_support::TempDir scratch("texflat_manifest_sha_");
  const fs::path& dir = scratch.path();
  write_text(dir / "abc", "abc");
  EXPECT_EQ(pipeline::sha256_file(dir / "abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_THROW(pipeline::sha256_file(dir / "none"), mesh::IoError);
  // A FIFO is refused at once, not read (a read would wait for a writer forever).
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_THROW(pipeline::sha256_file(dir / "fifo"), mesh::IoError);
}

std::string result(int line, const std::string& output, const std::string& status, double finished_at,
                   double seconds = 1.0) {
  return json{{"line", line}, {"input", "in/" + output}, {"output", output}, {"status", status},
              {"exit_code", status == "done" ? 0 : 2}, {"seconds", seconds}, {"peak_memory_mb", 10.0 * line},
              {"metrics", status == "done" ? json{{"faces", line}} : json()}, {"finished_at", finished_at},
              {"shard", "0-of-2"}}
      .dump();
}

TEST(BatchCollect, LatestResultWinsFailuresFirstMissingCounted) {
  const test_support::TempDir scratch("texflat_manifest_collect_");
  const fs::path& dir = scratch.path();
  write_text(dir / "results/0-of-2.jsonl", result(1, "a.glb", "killed", 100) + "\n" + result(3, "c.glb", "done", 101) +
                                               "\n" + result(1, "a.glb", "done", 200) + "\n{\"output\": \"cut");
  write_text(dir / "results/1-of-2.jsonl", result(2, "b.glb", "failed", 150) + "\n" + result(4, "d.glb", "skipped", 160, 0) + "\n");
  write_text(dir / "m.jsonl", "{\"input\": \"a.obj\"}\n{\"input\": \"b.obj\"}\n{\"input\": \"c.obj\"}\n"
                              "{\"input\": \"d.obj\"}\n{\"input\": \"e.obj\"}\n");
  write_text(dir / "thumbnails/c.glb.png", "png");
  pipeline::CollectOptions options;
  options.output_dir = dir;
  options.manifest = dir / "m.jsonl";
  const pipeline::CollectResult r = pipeline::collect_results(options);
  EXPECT_EQ(r.total, 5);
  EXPECT_EQ(r.done, 2);
  EXPECT_EQ(r.skipped, 1);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.killed, 0);  // the resubmission's result replaced it
  EXPECT_EQ(r.missing, 1);
  EXPECT_EQ(r.unreadable_lines, 1);
  EXPECT_DOUBLE_EQ(r.seconds, 3.0);
  EXPECT_DOUBLE_EQ(r.peak_memory_mb, 40.0);
  std::vector<std::string> order;
  for (const auto& a : r.assets) order.push_back(a.output + ":" + a.status);
  EXPECT_EQ(order, (std::vector<std::string>{"b.glb:failed", "e.glb:missing", "a.glb:done", "c.glb:done", "d.glb:skipped"}));
  pipeline::write_collected(r, dir);
  const json summary = json::parse(read_text(dir / "summary.json"));
  EXPECT_EQ(summary["counts"]["total"], 5);
  EXPECT_EQ(summary["counts"]["failed"], 1);
  EXPECT_EQ(summary["assets"][0]["output"], "b.glb");
  EXPECT_EQ(summary["assets"][2]["metrics"]["faces"], 1);
  const std::string html = read_text(dir / "index.html");
  EXPECT_LT(html.find("b.glb"), html.find("c.glb"));
  EXPECT_NE(html.find("class=\"bad\""), std::string::npos);
  EXPECT_NE(html.find("<img src=\"thumbnails/c.glb.png\""), std::string::npos);
  EXPECT_EQ(summary["assets"][3]["thumbnail"], "thumbnails/c.glb.png");
  EXPECT_FALSE(summary["assets"][2].contains("thumbnail"));
  EXPECT_NE(read_text(dir / "summary.md").find("| 2 | in/b.glb | b.glb | failed |"), std::string::npos);
  EXPECT_THROW(pipeline::collect_results({dir / "none", {}}), mesh::InvalidInput);
}

TEST(BatchSlurm, ArrayScriptRunsOneShardPerTask) {
  pipeline::SlurmScriptOptions o;
  o.shards = 4;
  o.max_running = 2;
  o.sbatch_args = {"--time=0:10:00"};
  o.log_dir = "/d/slurm";
  o.command = {"/bin/texflat", "batch", "--manifest", "/m dir/m.jsonl", "-o", "/d"};
  const std::string s = pipeline::slurm_array_script(o);
  EXPECT_NE(s.find("#SBATCH --array=0-3%2\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --time=0:10:00\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --output=/d/slurm/%A_%a.out\n"), std::string::npos) << s;
  EXPECT_NE(s.find("exec /bin/texflat batch --manifest '/m dir/m.jsonl' -o /d --shard "
                   "\"${SLURM_ARRAY_TASK_ID}/4\"\n"),
            std::string::npos)
      << s;
  EXPECT_EQ(pipeline::shell_quote("it's"), "'it'\\''s'");
}

// The command line end to end: a rerun skips, an option change reruns that asset alone, a
// timeout is recorded and the batch goes on.
struct BatchRun {
  int code;
  std::vector<json> results;  // this run's new result lines
};

BatchRun batch(const std::string& args, const fs::path& results, size_t& seen) {
  const int status = std::system((std::string(TEXFLAT_BINARY) + " batch -q " + args + " 2>/dev/null").c_str());
  std::ifstream in(results);
  BatchRun run{WIFEXITED(status) ? WEXITSTATUS(status) : -1, {}};
  std::string text;
  for (size_t k = 0; std::getline(in, text); ++k)
    if (k >= seen) run.results.push_back(json::parse(text));
  seen += run.results.size();
  return run;
}

std::set<std::string> with_status(const BatchRun& run, const std::string& status) {
  std::set<std::string> outputs;
  for (const json& r : run.results)
    if (r["status"] == status) outputs.insert(r["output"].get<std::string>());
  return outputs;
}

TEST(BatchManifestCommand, ResumesRerunningOnlyChangedAssets) {
  const test_support::TempDir scratch("texflat_manifest_command_");
  const fs::path& dir = scratch.path();
  write_text(dir / "in/a.obj", grid_obj(4, 0.5));
  write_text(dir / "in/b.obj", grid_obj(5, 0.8));
  write_text(dir / "in/bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  write_text(dir / "m.jsonl", "{\"input\": \"in/a.obj\"}\n{\"input\": \"in/b.obj\", \"resolution\": 256}\n"
                              "{\"input\": \"in/bad.obj\"}\n");
  const std::string args = "--manifest " + (dir / "m.jsonl").string() + " -o " + (dir / "out").string() + " --shard 0/1";
  const fs::path results = dir / "out/results/0-of-1.jsonl";
  size_t seen = 0;
  const BatchRun first = batch(args, results, seen);
  EXPECT_EQ(first.code, 2);  // bad.obj failed
  EXPECT_EQ(with_status(first, "done"), (std::set<std::string>{"a.glb", "b.glb"}));
  EXPECT_EQ(with_status(first, "failed"), (std::set<std::string>{"bad.glb"}));
  EXPECT_TRUE(fs::exists(dir / "out/a.glb"));
  EXPECT_FALSE(fs::exists(dir / "out/bad.glb"));
  EXPECT_GT(first.results[0]["metrics"]["faces"].get<int>(), 0);
  EXPECT_GT(first.results[0]["peak_memory_mb"].get<double>(), 1.0);

  const BatchRun second = batch(args, results, seen);
  EXPECT_EQ(with_status(second, "skipped"), (std::set<std::string>{"a.glb", "b.glb"}));
  EXPECT_EQ(second.results[0]["metrics"], first.results[0]["metrics"]);

  write_text(dir / "m.jsonl", "{\"input\": \"in/a.obj\"}\n{\"input\": \"in/b.obj\", \"resolution\": 512}\n");
  EXPECT_EQ(with_status(batch(args, results, seen), "done"), (std::set<std::string>{"b.glb"}));
  write_text(dir / "in/a.obj", grid_obj(4, 0.6));
  EXPECT_EQ(with_status(batch(args, results, seen), "done"), (std::set<std::string>{"a.glb"}));
  EXPECT_EQ(with_status(batch(args + " --resolution 128", results, seen), "done"), (std::set<std::string>{"a.glb", "b.glb"}));
  // Every run flag counts, not a chosen few: --padding and --hide-seams change outputs too.
  EXPECT_EQ(with_status(batch(args + " --resolution 128 --padding 2", results, seen), "done"),
            (std::set<std::string>{"a.glb", "b.glb"}));
  EXPECT_EQ(with_status(batch(args + " --resolution 128 --padding 2 --hide-seams 1", results, seen), "done"),
            (std::set<std::string>{"a.glb", "b.glb"}));
  EXPECT_EQ(with_status(batch(args + " --resolution 128 --padding 2 --hide-seams 1", results, seen), "skipped"),
            (std::set<std::string>{"a.glb", "b.glb"}));
  // Flags of the plain batch are refused, not ignored.
  EXPECT_EQ(batch(args + " --json", results, seen).code, 2);
  EXPECT_EQ(batch(args + " --report " + (dir / "reports").string(), results, seen).code, 2);
  EXPECT_EQ(batch(args + " " + (dir / "in/a.obj").string(), results, seen).code, 2);
  const BatchRun stopped = batch(args + " --force --asset-timeout 0.001", results, seen);
  EXPECT_EQ(stopped.code, 2);
  EXPECT_EQ(with_status(stopped, "timed_out"), (std::set<std::string>{"a.glb", "b.glb"}));
  EXPECT_EQ(stopped.results[0]["exit_code"], 124);
}

}  // namespace

namespace {

TEST(BatchManifestCommand, LeavesAnOutputWithoutRecordAloneUnlessForced) {
  const test_support::TempDir scratch("texflat_manifest_foreign_");
  const fs::path& dir = scratch.path();
  write_text(dir / "a.obj", grid_obj(3, 0.5));
  write_text(dir / "m.jsonl", "{\"input\": \"a.obj\"}\n");
  write_text(dir / "out/a.glb", "mine");
  const std::string args = "--manifest " + (dir / "m.jsonl").string() + " -o " + (dir / "out").string();
  size_t seen = 0;
  const BatchRun refused = batch(args, dir / "out/results/0-of-1.jsonl", seen);
  EXPECT_EQ(refused.code, 2);
  ASSERT_EQ(refused.results.size(), 1u);
  EXPECT_EQ(refused.results[0]["status"], "failed");
  EXPECT_NE(refused.results[0]["error"].get<std::string>().find("--force replaces it"), std::string::npos);
  EXPECT_EQ(read_text(dir / "out/a.glb"), "mine");
  const BatchRun forced = batch(args + " --force", dir / "out/results/0-of-1.jsonl", seen);
  EXPECT_EQ(forced.code, 0);
  EXPECT_EQ(with_status(forced, "done"), (std::set<std::string>{"a.glb"}));
  EXPECT_NE(read_text(dir / "out/a.glb"), "mine");
}

}  // namespace
