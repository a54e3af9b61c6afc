// The escape of a recovery: from a pose where the strict rule leaves nothing feasible, the
// nearest clear pose through known-free cells, a path that keeps the true vehicle clear of
// occupied cells, and nothing when the vehicle is boxed in.
#include <gtest/gtest.h>

#include "state_map.hpp"

#include "mmx/planning/escape.hpp"
#include "mmx/planning/lattice.hpp"

namespace mmx {
namespace {

using TestMap = test::StateMap;

const Vec3 kAxes(0.34, 0.34, 0.1);

TEST(Escape, FromANookToTheNearestClearPose) {
  // Free space, with an uncertain slab 0.4 m beside the vehicle (y in [0.35, 0.45]) and an
  // occupied wall beyond it: the inflated vehicle (0.42) overlaps the slab, the true one plus
  // the tracking bound (0.37) does not: the start is in contact by the strict rule.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  map.paint(Vec3(-3, 0.35, 0), Vec3(3, 0.45, 3.5), 3);
  map.paint(Vec3(-3, 0.55, 0), Vec3(3, 0.65, 3.5), 2);
  const Vec3 start(0.05, 0.05, 1.55);
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  const std::vector<Vec3> w = escapeWaypoints(map, checker, start, 1.5);
  ASSERT_GE(w.size(), 2u);
  EXPECT_LT((w.front() - start).norm(), 1e-12);
  // The goal is clear by the strict rule and away from the slab.
  LocalBlockedGrid local = checker.localBox(map.geometry(), w.back(), {w.back()}, {});
  FeasibilityChecker::fill(map, local);
  EXPECT_GE(FeasibilityChecker::depthNear(local, w.back(), checker.semiAxes()), 1.0);
  EXPECT_LT(w.back().y(), start.y());
  // The nearest: the slab's face is at y = 0.35 and the goal keeps a cell to spare beyond
  // the inflated radius, so its centre is within a cell of y = 0.35 - 0.42 - 0.1.
  EXPECT_LE(w.back().y(), 0.35 - 0.42 - 0.1 + 1e-9);
  EXPECT_GT(w.back().y(), 0.35 - 0.42 - 0.1 - 0.1 - 1e-9);
  // The flown path keeps to the relaxed rule.
  const Trajectory path = restToRestPath(w, 0.0, MotionLimits{}, 1.0);
  EXPECT_TRUE(checker.escapeClear(map, pathSamples(path, 0.0, 0.025, 1.0)));
  const FlatState end = path.sample(path.duration());
  EXPECT_LT((end.p - w.back()).norm(), 1e-9);
  EXPECT_LT(end.v.norm(), 1e-9);
}

TEST(Escape, BoxedInFindsNothing) {
  // Known free only in the vehicle's own cell row; everything else uncertain: no clear pose.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 3);
  map.paint(Vec3(-0.3, -0.05, 1.5), Vec3(0.3, 0.15, 1.6), 1);
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  EXPECT_TRUE(escapeWaypoints(map, checker, Vec3(0.05, 0.05, 1.55), 1.5).empty());
}

TEST(Escape, TheRelaxedRuleStillKeepsTheTrueVehicleOffOccupiedCells) {
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  map.paint(Vec3(0.5, -3, 0), Vec3(0.6, 3, 3.5), 2);  // a wall at x in [0.5, 0.6]
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  std::vector<Vec3> towards, along;
  for (int k = 0; k <= 10; ++k) towards.push_back(Vec3(0.02 * k, 0.05, 1.55));
  for (int k = 0; k <= 10; ++k) along.push_back(Vec3(-0.3, 0.05 + 0.02 * k, 1.55));
  EXPECT_FALSE(checker.escapeClear(map, towards));  // its last 0.07 m come within 0.37 m
  EXPECT_TRUE(checker.escapeClear(map, along));
}

}  // namespace
}  // namespace mmx
