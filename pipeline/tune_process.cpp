#include "pipeline/tune_process.h"

#include <SuiteSparse_config.h>
#include <dlfcn.h>
#include <malloc.h>
#include <atomic>
#include <cstdint>
#include <cstdlib>

#include "seams/mesh/huge_pages.h"

// OpenBLAS's and OpenMP's own entry points; weak, so the program still links and runs with
// another BLAS or OpenMP runtime.
extern "C" void openblas_set_num_threads(int threads) __attribute__((weak));
extern "C" void omp_set_max_active_levels(int levels) __attribute__((weak));

namespace pipeline {
namespace {

// Set by tune_process when it serializes OpenMP: GOMP_parallel below then runs each region
// on the calling thread.
std::atomic<bool> serial_openmp_regions{false};

}  // namespace
}  // namespace pipeline

// GCC compiles `#pragma omp parallel` into a call of libgomp's GOMP_parallel, and CHOLMOD's
// supernodal factorization makes one for each supernode of every factorization. Through
// libgomp even a region that no active level reduces to one thread sets up a team and makes
// futex calls, and in TBB's workers, whose OpenMP setting is their own, it starts CHOLMOD's
// four threads. Defined in the program that links this file, this function takes those calls
// first (the dynamic linker's lookup finds the program before libgomp): once tune_process has
// serialized OpenMP it runs the region's body on the calling thread, which is what a team of
// one does, without the team (inside it omp_get_num_threads() is 1 and omp_get_thread_num()
// 0, as CHOLMOD's loops expect); until then it hands the call to libgomp.
extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags) {
  using Entry = void (*)(void (*)(void*), void*, unsigned, unsigned);
  static const auto libgomp = reinterpret_cast<Entry>(dlvsym(RTLD_NEXT, "GOMP_parallel", "GOMP_4.0"));
  if (pipeline::serial_openmp_regions.load(std::memory_order_relaxed) || libgomp == nullptr) {
    fn(data);
  } else {
    libgomp(fn, data, num_threads, flags);
  }
}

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
  if (omp_set_max_active_levels != nullptr && !omp_configured) {
    omp_set_max_active_levels(0);
    serial_openmp_regions.store(true, std::memory_order_relaxed);
  }
}

}  // namespace

void tune_process() {
  tune_malloc();
  use_huge_pages_in_suitesparse();
  use_single_threaded_factorization();
}

}  // namespace pipeline
