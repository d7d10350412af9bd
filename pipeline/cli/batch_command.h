#pragma once
// `texflat batch`: many models, files or folders, with run's options; a failure is reported
// and skipped. Internal to the CLI.

namespace CLI {
class App;
}

namespace cli {

// Some models of a batch failed: reported already, the exit code (2) says it.
struct BatchFailed {
  int failed = 0;
};

void add_batch(CLI::App& app);

}  // namespace cli
