#pragma once
// `texflat batch --manifest M.jsonl`: a list of assets that any scheduler can split into
// shards, resumable after a crash or a kill. Each asset runs in a child process of its own,
// so that a per-asset time limit can stop it and its peak memory is its own; its output and
// then its record (DIR/records/<output>.json: the input's SHA-256, texflat's version and the
// options) are written atomically, so an output with a matching record is complete. A
// pending record is written before the output: an existing output without any record is
// not the batch's and is replaced only with force.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/run.h"
#include "pipeline/summary.h"

namespace pipeline {

// One line of a manifest: {"input": ..., "output": ..., "bake": ..., "resolution": ...,
// "max_distortion": ...}, all but input optional.
struct ManifestAsset {
  int line = 0;                        // 1-based line of the manifest
  std::filesystem::path input;         // relative paths resolved against the manifest's folder
  std::filesystem::path output;        // relative to the output folder; "<stem>.glb" by default
  std::optional<BakeMode> bake;
  std::optional<int> resolution;
  std::optional<double> max_distortion;
  std::string options;                 // the line's own options as canonical JSON ("{}": none)
};

// The assets of a manifest (blank lines skipped, still counted). Throws mesh::InvalidInput
// naming the file, the line and the problem (bad JSON, unknown key, bad value, two assets
// writing one output, no assets).
std::vector<ManifestAsset> read_manifest(const std::filesystem::path& manifest);

// Shard I of N: the assets whose 0-based position p has p % N == I, so that every asset is
// in exactly one shard and shards stay balanced when assets are sorted by size.
struct Shard {
  int index = 0, count = 1;
};
Shard parse_shard(const std::string& text);  // "I/N", 0 <= I < N; throws mesh::InvalidInput
std::string shard_name(const Shard& shard);  // "I-of-N": its results file's name
std::vector<size_t> shard_positions(size_t assets, const Shard& shard);

// The run's options for one asset: the defaults with the line's own options applied.
RunOptions asset_run_options(const RunOptions& defaults, const ManifestAsset& asset);

// What an output was made from. Equal records mean the output is up to date.
struct AssetRecord {
  std::string input_sha256, version, options;
  std::string metrics = "null";        // JSON of the run's figures, copied to skipped results
  // The other files the input named and its load read (glTF buffers and images, an OBJ's
  // .mtl): path and SHA-256 each, as they were when the output was made.
  std::vector<std::pair<std::string, std::string>> inputs;
};
// Hex; a regular file only (a FIFO or device is refused, never waited on); throws mesh::IoError.
std::string sha256_file(const std::filesystem::path& file);
// DIR/thumbnails/<output>.png: the picture ManifestBatchOptions::thumbnail draws.
std::filesystem::path thumbnail_path(const std::filesystem::path& output_dir, const std::filesystem::path& output);
std::filesystem::path record_path(const std::filesystem::path& output_dir, const std::filesystem::path& output);
std::optional<AssetRecord> read_record(const std::filesystem::path& file);  // nullopt: missing or unreadable
void write_record(const std::filesystem::path& file, const AssetRecord& record);  // atomic
// The output exists, its record has the same hash, version and options, and every other input
// file the record lists still has its recorded hash.
bool up_to_date(const std::filesystem::path& output, const std::optional<AssetRecord>& record,
                const AssetRecord& wanted);

enum class AssetStatus { done, skipped, failed, timed_out, killed };
std::string to_string(AssetStatus status);

struct AssetResult {
  ManifestAsset asset;
  AssetStatus status = AssetStatus::failed;
  int exit_code = 0;                   // the child's: 0 done, 2 bad input, 124 timed out, 128+signal
  std::string error;
  std::string metrics = "null";        // JSON (ManifestBatchOptions::metrics_json)
  double seconds = 0, peak_memory_mb = 0;
};

struct ManifestBatchOptions {
  std::filesystem::path output_dir;
  Shard shard;
  int jobs = 1;                        // children at once
  bool force = false;                  // redo up-to-date assets
  double asset_timeout = 0;            // seconds per asset (0: none); the child is killed after
  std::string version;                 // texflat's, part of each record
  std::string shared_options;          // the run's defaults as text, part of each record's options
  RunOptions run;
  WriteResultOptions write;
  // The figures of a finished run as JSON text (the CLI's --json summary).
  std::function<std::string(const RunSummary& summary, double seconds)> metrics_json;
  // A picture of a finished run, written as a PNG in the child before the record (a failure
  // only leaves the picture out). May be empty.
  std::function<io::Image(const io::Model& model, const RunResult& result)> thumbnail;
  // Called in the parent as each asset ends, with the number ended and the shard's size.
  std::function<void(const AssetResult& result, int ended, int total)> on_result;
};

// One result as a JSON line (no newline): line, input, output, shard, status, exit_code,
// error, seconds, peak_memory_mb, metrics, finished_at (Unix seconds).
std::string result_line(const AssetResult& result, const Shard& shard);

// Runs this shard's assets, appending each one's result line to
// output_dir/results/<shard_name>.jsonl as it ends. Returns the shard's results in manifest order.
std::vector<AssetResult> run_manifest_shard(const std::vector<ManifestAsset>& assets,
                                            const ManifestBatchOptions& options);

}  // namespace pipeline
