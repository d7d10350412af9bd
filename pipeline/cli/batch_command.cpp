#include "pipeline/cli/batch_command.h"

#include <CLI/CLI.hpp>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "pipeline/batch.h"
#include "pipeline/cli/batch_manifest_command.h"
#include "pipeline/cli/cli_flags.h"
#include "pipeline/cli/run_summary.h"
#include "pipeline/report/report.h"
#include "seams/mesh/errors.h"
#include "texture/io/load_model.h"

namespace cli {
namespace {

// One line per model: the same figures as run's summary (pipeline::summarize), rounded.
void print_table(const std::vector<pipeline::BatchEntry>& entries) {
  std::cout << std::left << std::setw(32) << "input" << std::setw(12) << "status" << std::right << std::setw(9)
            << "faces" << std::setw(8) << "charts" << std::setw(8) << "seams" << std::setw(10) << "angle" << std::setw(9)
            << "stretch" << std::setw(11) << "time" << "  bake\n";
  for (const auto& e : entries) {
    const pipeline::RunSummary& s = e.summary;
    const bool done = e.status == pipeline::BatchStatus::done;
    std::cout << std::left << std::setw(32) << e.input.filename().string() << std::setw(12) << to_string(e.status)
              << std::right << std::setw(9) << s.faces << std::setw(8) << s.charts << std::setw(8) << s.seam_edges
              << std::setw(10) << (fixed(s.metrics.angle_distortion_mean, 2) + "\u00B0") << std::setw(9)
              << fixed(s.metrics.stretch_l2, 3) << std::setw(11) << seconds_text(e.seconds) << "  "
              << (done ? pipeline::to_string(s.bake) : "") << "\n";
    if (!e.error.empty()) std::cout << "  error: " << e.error << "\n";
  }
}

// --json: one object per model, run --json's summary for those done.
nlohmann::json entries_json(const std::vector<pipeline::BatchEntry>& entries) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& e : entries) {
    nlohmann::json j = {{"input", e.input.string()}, {"output", e.output.string()},
                        {"status", to_string(e.status)}, {"seconds", e.seconds}};
    if (e.status == pipeline::BatchStatus::done) j["summary"] = summary_json(e.summary, {-1.0, -1.0, -1.0, e.seconds});
    if (!e.error.empty()) j["error"] = e.error;
    list.push_back(j);
  }
  return list;
}

// --report DIR: a model's report goes to DIR / its output's relative path without ".glb".
std::filesystem::path report_folder(const std::string& dir, const pipeline::BatchInput& input) {
  return std::filesystem::path(dir) / std::filesystem::path(input.output).replace_extension();
}

// The reports of the models just done (up-to-date ones keep theirs); returns how many failed,
// each named on stderr.
int write_reports(const std::vector<pipeline::BatchInput>& inputs, const std::vector<pipeline::BatchEntry>& entries,
                  const std::string& dir, const RunFlags& flags, Progress& progress) {
  int failed = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].status != pipeline::BatchStatus::done) continue;
    try {
      report::ReportOptions options;
      options.run = flags.run_options();
      options.radii = {flags.seams.r};
      options.replace = true;  // the model was redone: so is its report
      progress.message("report " + inputs[i].input.string());
      report_with_progress(progress, io::load_model(inputs[i].input), options, report_folder(dir, inputs[i]));
    } catch (const std::exception& e) {
      ++failed;
      std::cerr << "texflat: " << inputs[i].input.string() << ": report failed: " << e.what() << "\n";
    }
  }
  return failed;
}

}  // namespace

void add_batch(CLI::App& app) {
  auto* cmd = app.add_subcommand("batch", "Texture many models (files, or folders searched recursively); failures are reported and skipped");
  static std::vector<std::string> inputs;
  static std::string dir, report_dir;
  static int jobs = 1;
  static bool force = false, json = false;
  static RunFlags run_flags;
  static ProgressFlags progress_flags;
  static ManifestFlags manifest_flags;
  cmd->add_option("INPUTS", inputs,
                  "Models, or folders: their .glb .gltf .obj .ply .off files below, recursively, in sorted order "
                  "(or --manifest)");
  cmd->add_option("-o,--output", dir, "Output folder: <stem>.glb per file, a folder's files at their relative paths");
  cmd->add_option("--jobs", jobs, "Models processed at once")->check(CLI::Range(1, 64));
  cmd->add_flag("--force", force, "Redo outputs that are up to date");
  cmd->add_flag("--json", json, "Print a JSON array on stdout: per model its status and run --json's summary");
  run_flags.add(cmd);
  progress_flags.add(cmd, "No progress on stderr (one line per model otherwise)");
  cmd->add_option("--report", report_dir,
                  "Also write each model's distortion report into this folder, at its output's relative path "
                  "without .glb");
  manifest_flags.add(cmd);
  cmd->callback([] {
    if (manifest_flags.active() && (json || !report_dir.empty() || !inputs.empty()))
      throw mesh::InvalidInput("batch: INPUTS, --json and --report go with a list of models; with --manifest, "
                               "--collect or --slurm the results are DIR/results/*.jsonl and DIR/summary.json");
    if (manifest_flags.active())
      return run_manifest_command(manifest_flags, {dir, jobs, force, progress_flags.quiet}, run_flags);
    if (inputs.empty() || dir.empty()) throw mesh::InvalidInput("batch: INPUTS and -o DIR are required (or --manifest)");
    const auto progress = progress_flags.make();
    pipeline::BatchOptions options;
    if (progress->enabled())
      options.on_entry = [&progress](const pipeline::BatchEntry& e, int ended, int total) {
        std::ostringstream line;
        line << "[" << ended << "/" << total << "] " << e.input.filename().string() << " " << to_string(e.status);
        if (e.status == pipeline::BatchStatus::done) line << " in " << format_duration(e.seconds);
        progress->message(line.str());
      };
    options.output_dir = dir;
    options.jobs = jobs;
    options.force = force;
    options.run = run_flags.run_options();
    options.write = run_flags.write_options();
    options.run.refine_options.threads = 1;  // the jobs are the parallelism
    const std::vector<std::filesystem::path> args(inputs.begin(), inputs.end());
    const std::vector<pipeline::BatchInput> list = pipeline::batch_inputs(args, options.output_dir);
    if (!report_dir.empty())
      for (const pipeline::BatchInput& input : list) report::check_report_folder(report_folder(report_dir, input), true);
    const auto entries = pipeline::run_batch(list, options);
    int failed = report_dir.empty() ? 0 : write_reports(list, entries, report_dir, run_flags, *progress);
    for (const auto& e : entries) failed += e.status == pipeline::BatchStatus::failed;
    if (json) {
      std::cout << entries_json(entries).dump(2) << "\n";
    } else {
      print_table(entries);
      std::cout << entries.size() - failed << " succeeded, " << failed << " failed\n";
    }
    if (failed > 0) throw BatchFailed{failed};
  });
}

}  // namespace cli
