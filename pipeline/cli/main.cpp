#include "pipeline/cli/cli.h"
#include "pipeline/tune_allocator.h"

int main(int argc, char** argv) {
  pipeline::tune_allocator();
  return cli::run_cli(argc, argv);
}
