#pragma once
// libFuzzer harness shared by the reader targets (tests/fuzz/README.md): the input is written
// to a file of the given extension in a folder of this process's own and loaded as a user's
// file would be. A refusal (mesh::InvalidInput, or mesh::IoError for a side file it names:
// the CLI's exit 2) is a right answer; any other exception, a crash or a sanitizer report is
// a bug the fuzzer stops on.
#include <cstddef>
#include <cstdint>

namespace fuzz {

int load_as_file(const uint8_t* data, size_t size, const char* extension);

}  // namespace fuzz
