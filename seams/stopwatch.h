#pragma once
// Wall-clock seconds for the stages' timing fields (and the ABF++ solver's choice between a
// refactorization and CG, abf/flatten_angles.cpp).
#include <chrono>

namespace seams {

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace seams
