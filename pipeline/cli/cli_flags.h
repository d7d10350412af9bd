#pragma once
// Command-line flags that several texflat commands share, bound to the options structs'
// fields (defaults shown from them) and range-checked in one place. Internal to the CLI.
#include <string>

#include "pipeline/run.h"
#include "seams/compute_seams.h"

namespace CLI {
class App;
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

// Everything `texflat run` and `texflat batch` both take: the pipeline's options and how
// the result is written.
struct RunFlags {
  pipeline::RunOptions run;
  pipeline::WriteResultOptions write;
  SeamFlags seams;
  std::string bake = "auto", texture_format = "auto";
  bool no_refine = false;
  void add(CLI::App* cmd);
  // run and write with the flags' values. Throws mesh::InvalidInput for a bad combination.
  pipeline::RunOptions run_options() const;
  pipeline::WriteResultOptions write_options() const;
};

}  // namespace cli
