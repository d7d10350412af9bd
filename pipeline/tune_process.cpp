#include "pipeline/tune_process.h"

#include <SuiteSparse_config.h>
#include <malloc.h>
#include <cstdint>
#include <cstdlib>

#include "seams/mesh/huge_pages.h"

// OpenBLAS's and OpenMP's own entry points; weak, so the program still links and runs with
// another BLAS or OpenMP runtime.
extern "C" void openblas_set_num_threads(int threads) __attribute__((weak));
extern "C" void omp_set_max_active_levels(int levels) __attribute__((weak));

namespace pipeline {
namespace {

void* huge_malloc(size_t bytes) {
  void* p = std::malloc(bytes);
  mesh::advise_huge_pages(p, bytes);
  return p;
}
void* huge_calloc(size_t count, size_t size) {
  void* p = std::calloc(count, size);
  if (size != 0 && count <= SIZE_MAX / size) mesh::advise_huge_pages(p, count * size);
  return p;
}
void* huge_realloc(void* old, size_t bytes) {
  void* p = std::realloc(old, bytes);
  mesh::advise_huge_pages(p, bytes);
  return p;
}

void tune_malloc() {
  constexpr int kMmapThreshold = 32 << 20;   // glibc's maximum on 64-bit systems
  constexpr int kTrimThreshold = 512 << 20;  // keep up to this much freed memory
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
}

void use_huge_pages_in_suitesparse() {
  SuiteSparse_config.malloc_func = huge_malloc;
  SuiteSparse_config.calloc_func = huge_calloc;
  SuiteSparse_config.realloc_func = huge_realloc;
  SuiteSparse_config.free_func = std::free;
}

void use_single_threaded_factorization() {
  if (openblas_set_num_threads != nullptr && std::getenv("OPENBLAS_NUM_THREADS") == nullptr)
    openblas_set_num_threads(1);
  // No active level: every parallel region, whatever its num_threads clause, runs on the
  // thread that meets it.
  const bool omp_configured = std::getenv("OMP_NUM_THREADS") != nullptr ||
                              std::getenv("OMP_THREAD_LIMIT") != nullptr ||
                              std::getenv("OMP_MAX_ACTIVE_LEVELS") != nullptr;
  if (omp_set_max_active_levels != nullptr && !omp_configured) omp_set_max_active_levels(0);
}

}  // namespace

void tune_process() {
  tune_malloc();
  use_huge_pages_in_suitesparse();
  use_single_threaded_factorization();
}

}  // namespace pipeline
