#include "pipeline/cli.h"

int main(int argc, char** argv) { return pipeline::run_cli(argc, argv); }
