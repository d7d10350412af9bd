#pragma once
// `texflat batch --collect DIR`: the results every shard appended (DIR/results/*.jsonl)
// merged into DIR/summary.json, DIR/summary.md and DIR/index.html, failures first.
#include <filesystem>
#include <string>
#include <vector>

namespace pipeline {

struct CollectedAsset {
  int line = 0;
  std::string input, output, status, error, shard;
  int exit_code = 0;
  double seconds = 0, peak_memory_mb = 0;
  std::string metrics = "null";        // JSON
  std::string thumbnail;               // relative to DIR (pipeline::thumbnail_path); empty: none
};

struct CollectOptions {
  std::filesystem::path output_dir;
  // The manifest the results came from: its assets without a result count as "missing".
  // Empty: only the results are known.
  std::filesystem::path manifest;
};

struct CollectResult {
  int total = 0, done = 0, skipped = 0, failed = 0, timed_out = 0, killed = 0, missing = 0;
  int unreadable_lines = 0;            // a line cut short by a kill, or not a result
  double seconds = 0, peak_memory_mb = 0;  // the sum of the assets' run times; the largest peak
  std::vector<CollectedAsset> assets;  // failures first (failed, timed_out, killed, missing), then by line
};

// An asset's latest result (by finished_at) wins: a resubmission's results replace the
// killed task's. Throws mesh::InvalidInput when DIR has no results folder.
CollectResult collect_results(const CollectOptions& options);

// "N assets: D done, S up to date, F failed, T timed out, K killed, M missing".
std::string counts_line(const CollectResult& r);

// Writes summary.json, summary.md and index.html into DIR (each atomically; they are derived
// from the results and replaced on every collect).
void write_collected(const CollectResult& result, const std::filesystem::path& output_dir);

}  // namespace pipeline
