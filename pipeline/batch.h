#pragma once
// `texflat batch`: many assets, each independent; a failure is reported and skipped.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/run.h"
#include "pipeline/summary.h"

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
  RunSummary summary;              // done: the run's figures (pipeline/summary.h)
  double seconds = 0;
};

// One model of a batch and its output, relative to BatchOptions::output_dir.
struct BatchInput {
  std::filesystem::path input, output;
};

// The models the arguments name. A file is itself, its output "<stem>.glb". A folder is every
// .glb .gltf .obj .ply .off below it (recursively, extension in any case; folder symlinks not
// followed; nothing under `output_dir`), sorted by path relative to the folder, each output
// at that relative path with the extension ".glb". Throws mesh::InvalidInput for a folder
// without models, and for two inputs whose outputs would be one file (naming both).
std::vector<BatchInput> batch_inputs(const std::vector<std::filesystem::path>& args,
                                     const std::filesystem::path& output_dir);

// Each input run and written to output_dir / output (folders created); an output newer than
// its input is up to date. Entries are in input order whatever the number of jobs.
std::vector<BatchEntry> run_batch(const std::vector<BatchInput>& inputs, const BatchOptions& options);

}  // namespace pipeline
