#pragma once
// What `texflat run` prints when it is done: the summary as JSON (--json) or as a few lines of
// text for stderr. Internal to the CLI.
#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/run.h"
#include "texture/io/load_model.h"

namespace cli {

// Seconds since this process started (Linux: /proc), so that reported totals include what
// runs before main, loading the shared libraries; -1 where it cannot be read.
double seconds_since_process_start();

// The command's own stages around pipeline::run's.
struct CommandSeconds {
  double startup = -1.0;  // before run_cli began (seconds_since_process_start then); < 0: unknown
  double load = 0.0;
  double write = 0.0;
};

// Counts, distortion, the bake used, warnings and "seconds": the run's stages plus the
// command's, and "total" (since the process started, else the sum).
nlohmann::json summary_json(const io::Model& model, const pipeline::RunResult& r, const CommandSeconds& seconds);

// "texflat: IN -> OUT" and the summary's main figures, the bake (with the transferred slots),
// the time per stage and one line per warning.
std::string summary_text(const std::string& in, const std::string& out, const pipeline::RunResult& r,
                         const nlohmann::json& summary);

}  // namespace cli
