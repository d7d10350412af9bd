#pragma once
// Command-line flags that several texflat commands share, bound to the options structs'
// fields (defaults shown from them) and range-checked in one place. Internal to the CLI.
#include <memory>
#include <string>
#include <vector>

#include "pipeline/cli/progress.h"
#include "pipeline/report/report.h"
#include "pipeline/run.h"
#include "seams/compute_seams.h"

namespace CLI {
class App;
class Option;
}

namespace cli {

// The seams stage: the paper's thresholds (section 2).
struct SeamFlags {
  double r = 1.0, c0 = 0.9, c00 = 0.95, cr = 0.9;
  bool saddles = false, reference = false;
  void add(CLI::App* cmd);
  // Throws mesh::InvalidInput for c00 <= c0.
  seams::SeamOptions options() const;
};

// E_d is at least 4 (isometry): a bound must lie above it, or be 0 (none).
// Throws mesh::InvalidInput otherwise.
void check_max_distortion(double bound);

// Seams where nobody looks: --hide-seams G, --views, --up (visibility::HideOptions).
struct HideFlags {
  visibility::HideOptions hide;
  std::string views = visibility::to_string(hide.visibility.views), up = visibility::to_string(hide.visibility.up);
  void add(CLI::App* cmd);
  visibility::HideOptions options() const;
};

// Everything `texflat run` and `texflat batch` both take: the pipeline's options and how
// the result is written.
struct RunFlags {
  pipeline::RunOptions run;
  pipeline::WriteResultOptions write;
  SeamFlags seams;
  HideFlags hide;
  std::string bake = "auto", texture_format = "auto";
  bool no_refine = false;
  void add(CLI::App* cmd);
  // run and write with the flags' values. Throws mesh::InvalidInput for a bad combination.
  pipeline::RunOptions run_options() const;
  pipeline::WriteResultOptions write_options() const;
  // Every flag add() made, "--name=value" each (the value given, else the default), in one
  // line: what a result depends on, so that a batch record can tell a rerun with other flags.
  std::string values_text() const;

 private:
  std::vector<const CLI::Option*> options_;  // the flags add() made
};

// --progress auto|always|never and -q/--quiet (= never): the bars on stderr.
struct ProgressFlags {
  std::string mode = "auto";
  bool quiet = false;
  void add(CLI::App* cmd, const std::string& quiet_help = "No progress on stderr");
  std::unique_ptr<Progress> make() const;
};

// Draws the stages of pipeline::run (and of each run of a report) on `progress`: one line
// per stage, moving forward only (RunOptions::on_stage and on_progress).
void show_progress(Progress& progress, pipeline::RunOptions& options);

// report::make_report and write_report into `dir` with the report's runs on `progress` one
// after the other ("report run k" before each), then the pictures as one stage.
report::Report report_with_progress(Progress& progress, const io::Model& model, report::ReportOptions options,
                                    const std::filesystem::path& dir);

}  // namespace cli
