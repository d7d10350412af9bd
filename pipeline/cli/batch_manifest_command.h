#pragma once
// `texflat batch --manifest / --collect / --slurm`: manifest batches, sharded, resumable
// (pipeline/batch_manifest.h), their collect step and their Slurm job array. Internal to the CLI.
#include <string>
#include <vector>

#include "pipeline/cli/cli_flags.h"

namespace CLI {
class App;
}

namespace cli {

struct ManifestFlags {
  std::string manifest, collect, slurm, shard = "0/1";
  int shards = 4, max_running = 0;
  std::vector<std::string> sbatch_args;
  bool dry_run = false;
  double asset_timeout = 0;
  void add(CLI::App* cmd);
  bool active() const { return !manifest.empty() || !collect.empty() || !slurm.empty(); }
};

// What batch's other flags say, for the manifest commands.
struct BatchFlagValues {
  std::string dir;
  int jobs = 1;
  bool force = false, quiet = false;
};

// Runs the one of --manifest, --collect and --slurm given. Throws BatchFailed when assets failed.
void run_manifest_command(const ManifestFlags& flags, const BatchFlagValues& batch, const RunFlags& run_flags);

// The arguments texflat was started with (after argv[0]): --slurm's tasks repeat them.
void remember_command_line(const std::vector<std::string>& args);

}  // namespace cli
