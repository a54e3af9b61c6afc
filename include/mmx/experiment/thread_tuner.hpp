#pragma once
// How many OpenMP threads a run's planning steps use, chosen by timing them.
//
// Two threads are faster than one only on an idle machine: beside another busy process, a
// thread that the OS takes off its core while it holds a piece of a parallel region holds
// up the whole region (measured: 2 threads at 0.6x the speed of one while a busy loop
// occupied one core, scripts/bench.sh). Results never depend on the choice: every parallel
// region gives the same bytes for any number of threads.
#include <utility>
#include <vector>

namespace mmx {

/// Chooses between one thread and `cap` threads for each planning step. A probe of
/// kProbeSteps steps alternates the two; the one with the smaller median wall time is then
/// used for `hold` steps (kHoldSteps by default); then it probes again (the machine's load
/// changes). With a cap
/// of 1 it always answers 1.
class ThreadTuner {
 public:
  static constexpr int kProbeSteps = 8;
  static constexpr int kHoldSteps = 40;

  explicit ThreadTuner(int cap, int hold = kHoldSteps);
  /// Threads for the next step.
  int next() const { return current_; }
  /// The wall time (s) of the step just made with next() threads, and its work (any unit):
  /// the probe compares the work-weighted medians of seconds per unit of work, so that steps
  /// of different sizes compare and the large ones decide. A step not reported does not
  /// advance the probe or the hold.
  void report(double seconds, double work = 1.0);
  int cap() const { return cap_; }
  /// Steps made with `cap` threads and with one, over the run.
  long stepsWithCap() const { return with_cap_; }
  long stepsWithOne() const { return with_one_; }

 private:
  int cap_;
  int hold_;
  int current_;
  int step_ = 0;     // position in the probe + hold cycle
  long probes_ = 0;  // cycles completed
  long with_cap_ = 0, with_one_ = 0;
  std::vector<std::pair<double, double>> one_, many_;  // (seconds per unit of work, work)
};

}  // namespace mmx
