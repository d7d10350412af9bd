#include "pipeline/cli/batch_manifest_command.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "pipeline/bake_atlas.h"
#include "pipeline/batch_collect.h"
#include "pipeline/batch_manifest.h"
#include "pipeline/batch_slurm.h"
#include "pipeline/cli/batch_command.h"
#include "pipeline/cli/run_summary.h"
#include "pipeline/report/render.h"
#include "texture/io/image_io.h"
#include "texture/io/safe_output.h"
#include "seams/mesh/errors.h"

namespace cli {
namespace {

namespace fs = std::filesystem;

std::vector<std::string>& command_line() {
  static std::vector<std::string> args;
  return args;
}

// A small picture of the result: the textured model (the baked or transferred baseColor), or
// shaded when nothing was baked or the atlas has several pages (one texture per picture).
io::Image draw_thumbnail(const io::Model&, const pipeline::RunResult& r) {
  report::RenderOptions view;
  view.width = view.height = 160;
  view.threads = 1;  // the jobs are the parallelism
  view.camera = report::frame_model(r.layout_mesh);
  const io::Image* texture = r.pages == 1 ? pipeline::baked_base_color(r) : nullptr;
  return texture ? report::render_textured(r.layout_mesh, r.layout.uv, *texture, view)
                 : report::render_shaded(r.layout_mesh, view);
}

void run_shard(const ManifestFlags& flags, const BatchFlagValues& batch, const RunFlags& run_flags) {
  const std::vector<pipeline::ManifestAsset> assets = pipeline::read_manifest(flags.manifest);
  pipeline::ManifestBatchOptions options;
  options.output_dir = batch.dir;
  options.shard = pipeline::parse_shard(flags.shard);
  options.jobs = batch.jobs;
  options.force = batch.force;
  options.asset_timeout = flags.asset_timeout;
  options.version = TEXFLAT_VERSION;
  // Each asset's record holds every run flag's value: changing one redoes the assets.
  options.shared_options = run_flags.values_text();
  options.run = run_flags.run_options();
  options.run.refine_options.threads = 1;  // the jobs are the parallelism
  options.write = run_flags.write_options();
  options.metrics_json = [](const pipeline::RunSummary& s, double seconds) {
    return summary_json(s, {-1.0, -1.0, -1.0, seconds}).dump();
  };
  options.thumbnail = draw_thumbnail;
  if (!batch.quiet)
    options.on_result = [](const pipeline::AssetResult& r, int ended, int total) {
      std::cerr << "[" << ended << "/" << total << "] " << r.asset.input.string() << " " << to_string(r.status)
                << (r.error.empty() ? "" : ": " + r.error) << "\n";
    };
  int failed = 0;
  for (const auto& r : pipeline::run_manifest_shard(assets, options))
    failed += r.status != pipeline::AssetStatus::done && r.status != pipeline::AssetStatus::skipped;
  if (failed > 0) throw BatchFailed{failed};
}

void run_collect(const ManifestFlags& flags, const BatchFlagValues& batch) {
  pipeline::CollectOptions options;
  options.output_dir = flags.collect;
  options.manifest = flags.manifest;
  const pipeline::CollectResult r = pipeline::collect_results(options);
  pipeline::write_collected(r, options.output_dir);
  if (!batch.quiet)
    std::cout << pipeline::counts_line(r) << " -> " << (options.output_dir / "index.html").string() << "\n";
}

// The shard command of the array's tasks: this command line with --slurm M as --manifest M
// (absolute paths) and the Slurm-only flags left out.
std::vector<std::string> task_command(const ManifestFlags& flags, const std::string& dir) {
  std::vector<std::string> words = {fs::canonical("/proc/self/exe").string()};
  const std::vector<std::string> with_value = {"--slurm", "--shards", "--max-running", "--sbatch-arg", "-o", "--output"};
  const auto& args = command_line();
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string name = args[i].substr(0, args[i].find('='));
    const bool has_value = std::find(with_value.begin(), with_value.end(), name) != with_value.end();
    if (has_value && name == args[i]) ++i;  // "--flag value"
    if (has_value || name == "--dry-run") continue;
    words.push_back(args[i]);
  }
  words.insert(words.end(), {"--manifest", fs::absolute(flags.slurm).string(), "-o", fs::absolute(dir).string()});
  return words;
}

// Runs `command` and returns its stdout, trimmed; throws mesh::IoError when it fails.
std::string output_of(const std::string& command) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) throw mesh::IoError("cannot run " + command);
  std::string out;
  char buffer[256];
  while (fgets(buffer, sizeof buffer, pipe)) out += buffer;
  if (::pclose(pipe) != 0) throw mesh::IoError("'" + command + "' failed: " + out);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

void run_slurm(const ManifestFlags& flags, const BatchFlagValues& batch) {
  pipeline::read_manifest(flags.slurm);  // a bad manifest fails here, not in every task
  const fs::path slurm_dir = fs::absolute(batch.dir) / "slurm";
  pipeline::SlurmScriptOptions options;
  options.shards = flags.shards;
  options.max_running = flags.max_running;
  options.sbatch_args = flags.sbatch_args;
  options.log_dir = slurm_dir.string();
  options.command = task_command(flags, batch.dir);
  options.collect_command = {options.command[0], "batch", "--collect", fs::absolute(batch.dir).string(), "--manifest",
                             fs::absolute(flags.slurm).string()};
  const std::string array = pipeline::slurm_array_script(options), collect = pipeline::slurm_collect_script(options);
  if (flags.dry_run) {
    std::cout << array << "\n# then, with --dependency=afterany:<array job id>:\n" << collect;
    return;
  }
  fs::create_directories(slurm_dir);
  io::write_file_safely(slurm_dir / "array.sbatch", array, {true, {}}, "batch --slurm");
  io::write_file_safely(slurm_dir / "collect.sbatch", collect, {true, {}}, "batch --slurm");
  const std::string job = output_of("sbatch --parsable " + pipeline::shell_quote((slurm_dir / "array.sbatch").string()));
  const std::string array_id = job.substr(0, job.find(';'));
  const std::string collect_job = output_of("sbatch --parsable --dependency=afterany:" + array_id + " " +
                                            pipeline::shell_quote((slurm_dir / "collect.sbatch").string()));
  std::cout << "array job " << array_id << " (" << flags.shards << " tasks), collect job "
            << collect_job.substr(0, collect_job.find(';')) << "\n";
}

}  // namespace

void ManifestFlags::add(CLI::App* cmd) {
  auto* m = cmd->add_option("--manifest", manifest,
                            "JSON Lines manifest, one asset a line: {\"input\", \"output\", \"bake\", \"resolution\", "
                            "\"max_distortion\"} (input alone required; relative to the manifest's folder)");
  auto* c = cmd->add_option("--collect", collect,
                            "Merge DIR/results/*.jsonl into DIR/summary.json, summary.md and index.html (failures first; "
                            "with --manifest, assets without results count as missing)");
  auto* s = cmd->add_option("--slurm", slurm, "Submit this manifest as a Slurm job array (one shard per task) and a "
                                              "dependent collect job");
  c->excludes(s);
  s->excludes(m);
  cmd->add_option("--shard", shard, "With --manifest: run the I-th of N slices (the assets at positions p with p % N == I)");
  cmd->add_option("--shards", shards, "With --slurm: array tasks (shards)")->check(CLI::Range(1, 100000));
  cmd->add_option("--max-running", max_running, "With --slurm: tasks running at once (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--sbatch-arg", sbatch_args, "With --slurm: an extra #SBATCH option (e.g. --sbatch-arg=--time=1:00:00)");
  cmd->add_flag("--dry-run", dry_run, "With --slurm: print the sbatch scripts, submit nothing");
  cmd->add_option("--asset-timeout", asset_timeout,
                  "With --manifest: seconds an asset may take before it is stopped and recorded as timed_out (0: none)")
      ->check(CLI::NonNegativeNumber);
}

void run_manifest_command(const ManifestFlags& flags, const BatchFlagValues& batch, const RunFlags& run_flags) {
  if (!flags.collect.empty()) return run_collect(flags, batch);
  if (batch.dir.empty()) throw mesh::InvalidInput("batch: -o DIR is required with --manifest and --slurm");
  if (!flags.slurm.empty()) return run_slurm(flags, batch);
  run_shard(flags, batch, run_flags);
}

void remember_command_line(const std::vector<std::string>& args) { command_line() = args; }

}  // namespace cli
