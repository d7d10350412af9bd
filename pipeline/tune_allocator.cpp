#include "pipeline/tune_allocator.h"

#include <malloc.h>

#include "abf/sparse_cholesky.h"

namespace pipeline {

void tune_allocator() {
  constexpr int kMmapThreshold = 32 << 20;   // glibc's maximum on 64-bit systems
  constexpr int kTrimThreshold = 512 << 20;  // keep up to this much freed memory
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
  abf::use_huge_pages_in_suitesparse();
}

}  // namespace pipeline
