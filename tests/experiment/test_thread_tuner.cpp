// The planning-thread tuner: probes both settings, keeps the faster, probes again later.
#include <gtest/gtest.h>

#include "mmx/experiment/thread_tuner.hpp"

namespace mmx {
namespace {

// Feeds `steps` steps whose wall time is `one` s with one thread and `many` s with the cap;
// returns the threads of each step.
std::vector<int> drive(ThreadTuner& tuner, int steps, double one, double many) {
  std::vector<int> used;
  for (int i = 0; i < steps; ++i) {
    used.push_back(tuner.next());
    tuner.report(used.back() == 1 ? one : many);
  }
  return used;
}

TEST(ThreadTuner, KeepsTheCapWhenItIsFaster) {
  ThreadTuner tuner(2);
  const std::vector<int> used = drive(tuner, ThreadTuner::kProbeSteps, 0.010, 0.006);
  // The probe alternates, starting with the cap.
  for (int i = 0; i < ThreadTuner::kProbeSteps; ++i) EXPECT_EQ(used[i], i % 2 == 0 ? 2 : 1) << i;
  for (int u : drive(tuner, ThreadTuner::kHoldSteps, 0.010, 0.006)) EXPECT_EQ(u, 2);
}

TEST(ThreadTuner, FallsBackToOneThreadOnALoadedMachineAndProbesAgain) {
  ThreadTuner tuner(2);
  drive(tuner, ThreadTuner::kProbeSteps, 0.010, 0.017);  // a busy process on the other core
  for (int u : drive(tuner, ThreadTuner::kHoldSteps, 0.010, 0.017)) EXPECT_EQ(u, 1);
  // The load goes away: the next probe finds the cap faster again.
  drive(tuner, ThreadTuner::kProbeSteps, 0.010, 0.006);
  for (int u : drive(tuner, ThreadTuner::kHoldSteps, 0.010, 0.006)) EXPECT_EQ(u, 2);
  const long total = 2 * (ThreadTuner::kProbeSteps + ThreadTuner::kHoldSteps);
  EXPECT_EQ(tuner.stepsWithCap() + tuner.stepsWithOne(), total);
  EXPECT_EQ(tuner.stepsWithOne(), ThreadTuner::kProbeSteps + ThreadTuner::kHoldSteps);
}

TEST(ThreadTuner, MedianIgnoresAnOutlierAndTiesGoToOneThread) {
  ThreadTuner tuner(4);
  // One slow step with the cap (a global search) does not decide the probe ...
  std::vector<double> many = {0.006, 0.5, 0.006, 0.006};
  for (int i = 0; i < ThreadTuner::kProbeSteps; ++i)
    tuner.report(tuner.next() == 1 ? 0.010 : many[static_cast<std::size_t>(i / 2)]);
  EXPECT_EQ(tuner.next(), 4);
  // ... and equal medians keep one thread.
  ThreadTuner tie(2);
  drive(tie, ThreadTuner::kProbeSteps, 0.010, 0.010);
  EXPECT_EQ(tie.next(), 1);
  // A cap of one never probes.
  ThreadTuner single(1);
  for (int u : drive(single, 100, 0.010, 0.001)) EXPECT_EQ(u, 1);
}

TEST(ThreadTuner, WeighsStepsByTheirWork) {
  // Steps alternate large (150 views) and small (2 views, whose fixed costs dominate). The
  // cap is faster on the large ones, one thread on the small ones: per step the medians would
  // pick one thread; weighted by work, the large steps decide.
  ThreadTuner tuner(2);
  const double seconds[2][2] = {{0.0065, 0.0003}, {0.0040, 0.0005}};  // [cap][large, small]
  const double work[2] = {150.0, 2.0};
  for (int i = 0; i < ThreadTuner::kProbeSteps; ++i) {
    const int size = (i / 2) % 2;  // each pair (cap, one) has the same size
    tuner.report(seconds[tuner.next() == 2 ? 1 : 0][size], work[size]);
  }
  EXPECT_EQ(tuner.next(), 2);
}

TEST(ThreadTuner, HoldsLongerAfterTheFirstCycle) {
  // The first hold is kHoldSteps (a run's first steps are atypical), the later ones `hold`.
  const int hold = 3 * ThreadTuner::kHoldSteps;
  ThreadTuner tuner(2, hold);
  std::vector<int> used =
      drive(tuner, ThreadTuner::kProbeSteps + ThreadTuner::kHoldSteps, 0.010, 0.006);
  EXPECT_EQ(tuner.next(), 2);  // a probe starts with the cap ...
  used = drive(tuner, ThreadTuner::kProbeSteps + hold, 0.010, 0.006);
  // ... alternates, then holds the cap for `hold` steps; the next probe's second step is one.
  EXPECT_EQ(used[1], 1);
  for (int k = ThreadTuner::kProbeSteps; k < ThreadTuner::kProbeSteps + hold; ++k)
    EXPECT_EQ(used[static_cast<std::size_t>(k)], 2) << k;
  used = drive(tuner, 2, 0.010, 0.006);
  EXPECT_EQ(used[1], 1);
}

}  // namespace
}  // namespace mmx
