#pragma once
// `texflat batch --slurm`: the sbatch scripts of a Slurm job array running a manifest's
// shards (one array task per shard) and of the collect job that runs after it.
#include <string>
#include <vector>

namespace pipeline {

struct SlurmScriptOptions {
  int shards = 4;                      // array tasks 0 .. shards-1
  int max_running = 0;                 // tasks at once (the array's %K); 0: Slurm's limit
  std::vector<std::string> sbatch_args;  // extra "#SBATCH" options, e.g. "--time=1:00:00"
  std::string job_name = "texflat";
  std::string log_dir;                 // the tasks' stdout and stderr go there
  // The shard command without --shard: each task appends
  // --shard $SLURM_ARRAY_TASK_ID/<shards>.
  std::vector<std::string> command;
  std::vector<std::string> collect_command;
};

std::string shell_quote(const std::string& word);

// The array job: "#SBATCH --array=0-(shards-1)[%max_running]" and the shard command.
std::string slurm_array_script(const SlurmScriptOptions& options);
// The collect job, to be submitted with --dependency=afterany:<array job>.
std::string slurm_collect_script(const SlurmScriptOptions& options);

}  // namespace pipeline
