#pragma once
// The texflat command line: parses arguments and calls the stages. Exit codes: 0 ok,
// 2 bad input or usage, 1 internal error.

namespace cli {

int run_cli(int argc, char** argv);

}  // namespace cli
