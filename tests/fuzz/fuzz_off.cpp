// libFuzzer target: the .off reader (tests/fuzz/README.md).
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::load_as_file(data, size, ".off");
}
