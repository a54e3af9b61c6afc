#include "mmx/experiment/thread_tuner.hpp"

#include <algorithm>

namespace mmx {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

ThreadTuner::ThreadTuner(int cap) : cap_(std::max(1, cap)), current_(cap_) {}

void ThreadTuner::report(double seconds) {
  (current_ == 1 ? with_one_ : with_cap_) += 1;
  if (cap_ == 1) return;
  if (step_ < kProbeSteps) {
    (current_ == 1 ? one_ : many_).push_back(seconds);
    ++step_;
    if (step_ < kProbeSteps) {
      current_ = step_ % 2 == 0 ? cap_ : 1;  // alternate: neighbouring steps cost alike
    } else {
      // Ties go to one thread: it leaves the other cores to whatever else runs.
      current_ = median(many_) < median(one_) ? cap_ : 1;
      one_.clear();
      many_.clear();
    }
    return;
  }
  if (++step_ == kProbeSteps + kHoldSteps) {
    step_ = 0;
    current_ = cap_;
  }
}

}  // namespace mmx
