#pragma once
// Progress of parts of one call solved side by side (charts, refinement parts): each part's
// fraction weighed by its share of the work, reported one call at a time, so that a caller's
// callback need not be thread-safe. Once a call returned false every part is told to stop.
#include <algorithm>
#include <functional>
#include <mutex>
#include <vector>

namespace abf {

class SharedProgress {
 public:
  // progress: the call's callback (may be empty); parts: how many report.
  SharedProgress(const std::function<bool(double)>& progress, int parts) : progress_(progress), fraction_(parts, 0.0) {}

  // The callback of part `part`, whose work is `share` of the whole; empty when the call has none.
  std::function<bool(double)> part(int part, double share) {
    if (!progress_) return {};
    return [this, part, share](double fraction) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (cancelled_) return false;
      done_ += share * (fraction - fraction_[part]);
      fraction_[part] = fraction;
      cancelled_ = !progress_(std::clamp(done_, 0.0, 1.0));
      return !cancelled_;
    };
  }

 private:
  const std::function<bool(double)>& progress_;
  std::mutex mutex_;
  std::vector<double> fraction_;
  double done_ = 0.0;
  bool cancelled_ = false;
};

}  // namespace abf
