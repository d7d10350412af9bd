#pragma once
// `texflat batch`: many assets, each independent; a failure is reported and skipped.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/run.h"

namespace pipeline {

struct BatchEntry;

struct BatchOptions {
  std::filesystem::path output_dir;
  int jobs = 1;                    // assets processed at once (>= 1)
  bool force = false;              // redo outputs that are up to date
  RunOptions run;
  WriteResultOptions write;
  // Called as each asset ends (done, skipped or failed) with the number ended so far and
  // the number of inputs; from the asset's worker thread, one call at a time. May be empty.
  std::function<void(const BatchEntry& entry, int ended, int total)> on_entry;
};

enum class BatchStatus { done, skipped_up_to_date, failed };
std::string to_string(BatchStatus status);

struct BatchEntry {
  std::filesystem::path input, output;
  BatchStatus status = BatchStatus::failed;
  std::string error;               // failed: the message
  int faces = 0, charts = 0, seam_edges = 0;
  double angle_distortion_mean = 0, stretch_l2 = 0;
  double seconds = 0;
  BakeMode bake = BakeMode::none;  // done: the bake mode used
};

// Output of IN is output_dir / (stem of IN + ".glb"); an output newer than its input is up
// to date. Entries are in input order whatever the number of jobs.
std::vector<BatchEntry> run_batch(const std::vector<std::filesystem::path>& inputs, const BatchOptions& options);

}  // namespace pipeline
