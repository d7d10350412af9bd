#include "pipeline/tune_process.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

extern "C" int omp_get_max_active_levels() __attribute__((weak));
extern "C" int omp_get_num_threads() __attribute__((weak));
extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags);

namespace {

bool environment_configures_openmp() {
  return std::getenv("OMP_NUM_THREADS") || std::getenv("OMP_THREAD_LIMIT") || std::getenv("OMP_MAX_ACTIVE_LEVELS");
}

// tune_process serializes OpenMP (no active parallel level) unless the environment configures
// OpenMP, and calling it again changes nothing.
TEST(TuneProcess, SerializesOpenMpUnlessTheEnvironmentConfiguresIt) {
  if (omp_get_max_active_levels == nullptr) GTEST_SKIP() << "no OpenMP runtime";
  const int before = omp_get_max_active_levels();
  const bool configured = environment_configures_openmp();
  pipeline::tune_process();
  EXPECT_EQ(omp_get_max_active_levels(), configured ? before : 0);
  pipeline::tune_process();
  EXPECT_EQ(omp_get_max_active_levels(), configured ? before : 0);
}

// What one region of CHOLMOD's saw: how often its body ran, on which threads, in teams of
// what size.
struct Region {
  std::atomic<int> bodies{0}, elsewhere{0}, largest_team{0};
  std::thread::id caller;
};

// most = max(most, value), for threads that share it.
void raise_to(std::atomic<int>& most, int value) {
  int seen = most.load();
  while (value > seen && !most.compare_exchange_weak(seen, value)) {
  }
}

void body(void* data) {
  auto& region = *static_cast<Region*>(data);
  ++region.bodies;
  if (std::this_thread::get_id() != region.caller) ++region.elsewhere;
  raise_to(region.largest_team, omp_get_num_threads());
}

// A region as CHOLMOD opens it (GCC's call for `#pragma omp parallel num_threads(4)`).
void open_region(Region& region) {
  region.caller = std::this_thread::get_id();
  GOMP_parallel(body, &region, 4, 0);
}

// Once tune_process has serialized OpenMP, each region's body runs once, on the thread that
// opens it, in a team of one: on the main thread and in TBB's workers alike, where the
// searches, chart solves and refinements factorize.
TEST(TuneProcess, OpenMpRegionsRunOnTheirCallerInMainAndTbbWorkers) {
  if (omp_get_num_threads == nullptr) GTEST_SKIP() << "no OpenMP runtime";
  if (environment_configures_openmp()) GTEST_SKIP() << "the environment configures OpenMP";
  pipeline::tune_process();
  Region on_main;
  open_region(on_main);
  EXPECT_EQ(on_main.bodies.load(), 1);
  EXPECT_EQ(on_main.elsewhere.load(), 0);
  EXPECT_EQ(on_main.largest_team.load(), 1);

  const std::thread::id main_thread = std::this_thread::get_id();
  std::atomic<int> worker_regions{0}, bodies{0}, elsewhere{0}, largest_team{0};
  tbb::parallel_for(0, 200, [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // long enough for a worker to steal some
    if (std::this_thread::get_id() == main_thread) return;
    Region region;
    open_region(region);
    ++worker_regions;
    bodies += region.bodies;
    elsewhere += region.elsewhere;
    raise_to(largest_team, region.largest_team);
  });
  ASSERT_GT(worker_regions.load(), 0) << "no TBB worker opened a region";
  EXPECT_EQ(bodies.load(), worker_regions.load());
  EXPECT_EQ(elsewhere.load(), 0);
  EXPECT_EQ(largest_team.load(), 1);
}

}  // namespace
