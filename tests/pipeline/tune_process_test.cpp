#include "pipeline/tune_process.h"

#include <gtest/gtest.h>

#include <cstdlib>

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

}  // namespace
