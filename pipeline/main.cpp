#include "pipeline/cli.h"
#include "pipeline/tune_allocator.h"

int main(int argc, char** argv) {
  pipeline::tune_allocator();
  return pipeline::run_cli(argc, argv);
}
