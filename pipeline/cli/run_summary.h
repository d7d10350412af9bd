#pragma once
// How texflat run and batch print a pipeline::RunSummary: as JSON (--json) or as a few lines
// of rounded, unit-bearing text for stderr. Internal to the CLI.
#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/summary.h"

namespace cli {

// Seconds since this process started (Linux: /proc), so that reported totals include what
// runs before main, loading the shared libraries; -1 where it cannot be read.
double seconds_since_process_start();

// The command's own stages around pipeline::run's; < 0: not timed (left out).
struct CommandSeconds {
  double startup = -1.0;  // before run_cli began (seconds_since_process_start then)
  double load = -1.0;
  double write = -1.0;
  double total = -1.0;    // < 0: since the process started
};

// Counts, distortion, the bake used, warnings and "seconds": the run's stages plus the
// command's, and "total".
nlohmann::json summary_json(const pipeline::RunSummary& s, const CommandSeconds& seconds);

// "texflat: IN -> OUT" and the summary's main figures rounded with their units, the bake
// (with the transferred slots), the time per stage and one line per warning.
std::string summary_text(const std::string& in, const std::string& out, const pipeline::RunSummary& s,
                         const CommandSeconds& seconds);

// A number rounded to `decimals` places ("0.71"), and seconds as "0.01 s", "3.2 s", "42 s",
// "2 min 05 s" (hundredths below 1 s, then format_duration).
std::string fixed(double value, int decimals);
std::string seconds_text(double seconds);

}  // namespace cli
