#include "mmx/experiment/thread_tuner.hpp"

#include <algorithm>

namespace mmx {
namespace {

// Weighted median of (seconds per unit of work, work): the cost per unit of the steps that
// hold half the work, so that a few small steps (whose fixed costs dominate) or one odd step
// do not decide. With equal weights the plain median (the mean of the middle two of an even
// count).
double weightedMedian(std::vector<std::pair<double, double>> v) {
  std::sort(v.begin(), v.end());
  double total = 0.0;
  for (const auto& [x, w] : v) total += w;
  double below = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    below += v[k].second;
    if (below > 0.5 * total * (1.0 + 1e-12)) return v[k].first;
    if (below >= 0.5 * total * (1.0 - 1e-12))
      return k + 1 < v.size() ? 0.5 * (v[k].first + v[k + 1].first) : v[k].first;
  }
  return v.empty() ? 0.0 : v.back().first;
}

}  // namespace

ThreadTuner::ThreadTuner(int cap, int hold)
    : cap_(std::max(1, cap)), hold_(std::max(1, hold)), current_(cap_) {}

void ThreadTuner::report(double seconds, double work) {
  (current_ == 1 ? with_one_ : with_cap_) += 1;
  if (cap_ == 1) return;
  if (step_ < kProbeSteps) {
    const double w = std::max(work, 1e-12);
    (current_ == 1 ? one_ : many_).push_back({seconds / w, w});
    ++step_;
    if (step_ < kProbeSteps) {
      current_ = step_ % 2 == 0 ? cap_ : 1;  // alternate: neighbouring steps cost alike
    } else {
      // Ties go to one thread: it leaves the other cores to whatever else runs.
      current_ = weightedMedian(many_) < weightedMedian(one_) ? cap_ : 1;
      one_.clear();
      many_.clear();
    }
    return;
  }
  // The first hold is kHoldSteps at most: the first steps of a run (a fresh map, few
  // candidates) are not those of the rest.
  if (++step_ == kProbeSteps + (probes_ == 0 ? std::min(hold_, kHoldSteps) : hold_)) {
    step_ = 0;
    ++probes_;
    current_ = cap_;
  }
}

}  // namespace mmx
