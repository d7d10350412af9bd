#include "pipeline/tune_process.h"

#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

extern "C" int omp_get_max_active_levels() __attribute__((weak));

namespace {

// tune_process serializes OpenMP (no active parallel level) unless the environment configures
// OpenMP, and calling it again changes nothing.
TEST(TuneProcess, SerializesOpenMpUnlessTheEnvironmentConfiguresIt) {
  if (omp_get_max_active_levels == nullptr) GTEST_SKIP() << "no OpenMP runtime";
  const int before = omp_get_max_active_levels();
  const bool configured =
      std::getenv("OMP_NUM_THREADS") || std::getenv("OMP_THREAD_LIMIT") || std::getenv("OMP_MAX_ACTIVE_LEVELS");
  pipeline::tune_process();
  EXPECT_EQ(omp_get_max_active_levels(), configured ? before : 0);
  pipeline::tune_process();
  EXPECT_EQ(omp_get_max_active_levels(), configured ? before : 0);
}

// OpenMP's setting is each thread's own: TBB's workers, where the searches, chart solves and
// refinements run CHOLMOD, get it too.
TEST(TuneProcess, SerializesOpenMpInTbbWorkersToo) {
  if (omp_get_max_active_levels == nullptr) GTEST_SKIP() << "no OpenMP runtime";
  if (std::getenv("OMP_NUM_THREADS") || std::getenv("OMP_THREAD_LIMIT") || std::getenv("OMP_MAX_ACTIVE_LEVELS"))
    GTEST_SKIP() << "the environment configures OpenMP";
  pipeline::tune_process();
  const std::thread::id main_thread = std::this_thread::get_id();
  std::atomic<int> worker_tasks{0}, worker_levels{0};
  tbb::parallel_for(0, 200, [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // long enough for a worker to steal some
    if (std::this_thread::get_id() == main_thread) return;
    ++worker_tasks;
    worker_levels += omp_get_max_active_levels();
  });
  ASSERT_GT(worker_tasks.load(), 0) << "no TBB worker ran a task";
  EXPECT_EQ(worker_levels.load(), 0);
}

}  // namespace
