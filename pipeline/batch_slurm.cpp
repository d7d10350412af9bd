#include "pipeline/batch_slurm.h"

#include <sstream>

namespace pipeline {
namespace {

std::string joined(const std::vector<std::string>& words) {
  std::string line;
  for (const std::string& w : words) line += (line.empty() ? "" : " ") + shell_quote(w);
  return line;
}

std::string header(const SlurmScriptOptions& options, const std::string& name, const std::string& log) {
  std::ostringstream s;
  s << "#!/bin/bash\n#SBATCH --job-name=" << name << "\n#SBATCH --output=" << options.log_dir << "/" << log << "\n";
  for (const std::string& arg : options.sbatch_args) s << "#SBATCH " << arg << "\n";
  return s.str();
}

}  // namespace

std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_./=:,+@%") ==
                           std::string::npos)
    return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string slurm_array_script(const SlurmScriptOptions& options) {
  std::ostringstream s;
  s << header(options, options.job_name, "%A_%a.out") << "#SBATCH --array=0-" << options.shards - 1;
  if (options.max_running > 0) s << "%" << options.max_running;
  // A task killed (scancel, time limit) and requeued or resubmitted redoes only what is missing.
  // The shard count is written out, not taken from the environment: a task resubmitted alone
  // (sbatch --array=3) runs in an array of one task but is still shard 3 of N.
  s << "\n# One shard per array task.\n"
    << "exec " << joined(options.command) << " --shard \"${SLURM_ARRAY_TASK_ID}/" << options.shards << "\"\n";
  return s.str();
}

std::string slurm_collect_script(const SlurmScriptOptions& options) {
  return header(options, options.job_name + "-collect", "%j-collect.out") + "exec " + joined(options.collect_command) + "\n";
}

}  // namespace pipeline
