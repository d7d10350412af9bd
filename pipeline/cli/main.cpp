#include "pipeline/cli/cli.h"
#include "pipeline/tune_process.h"

int main(int argc, char** argv) {
  pipeline::tune_process();
  return cli::run_cli(argc, argv);
}
