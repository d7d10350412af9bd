#pragma once
// Wall-clock seconds for the stages' timing fields. Reported only: beyond the time limits a
// user sets, no result may depend on the machine's speed.
#include <chrono>

namespace mesh {

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace mesh
