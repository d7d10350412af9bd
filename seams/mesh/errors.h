#pragma once
// The project's exception types, in one place (see STYLE.md "Errors").
#include <stdexcept>
#include <string>

namespace mesh {

// Malformed or unusable input: the CLI maps it to exit code 2.
struct InvalidInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reading or writing a file failed (missing, unreadable, not writable): exit code 2.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A numerical solver could not produce a result at all: exit code 1.
struct SolverFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace mesh
