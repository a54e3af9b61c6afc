// The pilot (experiment/planning_step.hpp) on real maps.
//
// Recovery: ToF frames of a wall integrated into a VoxelMap. A vehicle at rest whose
// inflated volume touches the wall (in contact by the strict rule, clear by the relaxed one)
// has no feasible translation; after `after_plans` such plans its recovery escapes at once,
// along a path the relaxed rule accepts, to a pose clear by the strict rule. Turning in place
// first (the recovery of a vehicle that is merely boxed in) would not move it off the wall:
// in the reference sweeps such turns kept a vehicle pinned for 16-20 s.
//
// Handback: during a global move a good local plan takes over only at the lattice's own
// speeds; from a cruise, the move goes on. The local plan of a global move is screened at
// global.handback_beam_stride and planned again at the planner's stride when it comes within
// half of taking over: that plan decides, and otherwise the screened one is the fallback.
#include <gtest/gtest.h>

#include <cmath>

#include "common/wall_frame.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/planning_step.hpp"
#include "mmx/planning/frontiers.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {
namespace {

// Eight frames 45 deg apart from `p` of a wall at x = wall_x (beams that miss it clear free
// space up to the maximum range), then the take-off volume marked free as the runner does
// (unknown cells only: the wall stays).
VoxelMap wallMap(const Vec3& p, double wall_x) {
  MapConfig mc;
  VoxelMap map(mc, Vec3(-3.0, -3.0, 0.0), Vec3(3.0, 3.0, 3.0));
  const CameraConfig cam = CameraConfig::tofDefaults();
  for (int k = 0; k < 8; ++k) {
    const CameraFrame frame = test::wallFrame(cam, poseFromXyzYaw(p, k * kPi / 4), wall_x, k);
    // Three passes: the free cells well below the free threshold, the wall well above.
    for (int pass = 0; pass < 3; ++pass) map.integrate(frame, nullptr);
  }
  map.markFree(p, Vec3(0.6, 0.6, 0.35), VoxelMap::FreeCells::kOverlapping);
  return map;
}

TEST(Recovery, FromAStartInContactItEscapesAtOnce) {
  ExperimentConfig config;
  const ExplorationPlanner planner(config);
  const Vec3 p(-0.03, 0.0, 1.55);
  // The wall's cells span x in [0.35, 0.45], 0.38 m ahead: the inflated vehicle (semi-axis
  // 0.34 + 0.05 + 0.03) reaches into them, the true one plus the tracking bound (0.37) does
  // not (a turn in place is feasible).
  const VoxelMap map = wallMap(p, 0.42);
  FlatState start;
  start.p = p;
  PilotState pilot;
  pilot.next_recovery_at = config.recovery.after_plans;  // as after a plan that moved
  for (int k = 0; k + 1 < config.recovery.after_plans; ++k) {
    const PlanOutcome out = planner.plan(map, start, pilot);
    ASSERT_LT(out.start_depth, 1.0) << "the start must be in contact";
    ASSERT_EQ(out.moves, 0) << "no translation may be feasible from contact";
    ASSERT_GT(out.feasible, 0) << "a turn in place must be (the old recovery turned)";
    EXPECT_NE(out.mode, FlightMode::kRecovery) << k;
  }
  // The plan that reaches after_plans starts the recovery: an escape, not a turn.
  const PlanOutcome out = planner.plan(map, start, pilot);
  EXPECT_EQ(pilot.recoveries, 1);
  EXPECT_EQ(out.mode, FlightMode::kRecovery);
  ASSERT_TRUE(out.escape);
  ASSERT_FALSE(out.committed.empty());
  const FlatState end = out.committed.sample(out.committed.duration());
  EXPECT_LT(end.p.x(), p.x());  // away from the wall
  EXPECT_LT(end.v.norm(), 1e-9);
  EXPECT_TRUE(planner.committedClear(map, out.committed, 0.0, true));
  // The escape's goal is clear by the strict rule: from there a plan has translations again.
  FlatState there;
  there.p = end.p;
  there.yaw = end.yaw;
  PilotState after;
  const PlanOutcome next = planner.plan(map, there, after);
  EXPECT_GE(next.start_depth, 1.0);
  EXPECT_GT(next.moves, 0);
}

TEST(Handback, OnlyAtTheLatticesSpeeds) {
  ExperimentConfig config;
  const ExplorationPlanner planner(config);
  // Known free 4 x 4 x 1.6 m around the vehicle, unknown beyond: local gain everywhere.
  MapConfig mc;
  VoxelMap map(mc, Vec3(-4.0, -4.0, 0.0), Vec3(4.0, 4.0, 3.0));
  map.markFree(Vec3(0.0, 0.0, 1.5), Vec3(2.0, 2.0, 0.8), VoxelMap::FreeCells::kContained);
  const FrontierTracker frontiers(config.global.target_variance);
  for (const double speed : {0.9, 0.25, 0.0}) {
    SCOPED_TRACE(::testing::Message() << "speed " << speed);
    FlatState start;
    start.p = Vec3(0.0, 0.0, 1.5);
    start.v = Vec3(speed, 0.0, 0.0);
    PilotState pilot;
    pilot.global_active = true;
    pilot.global_end_t = 100.0;
    pilot.reference_rate = 1e-9;  // any local plan would be good enough
    const PlanOutcome out = planner.plan(map, &frontiers, start, 10.0, pilot);
    ASSERT_GT(out.moves, 0);
    ASSERT_GE(out.chosen, 0);
    const bool handed_back = speed <= 0.25;
    EXPECT_EQ(pilot.global_active, !handed_back);
    EXPECT_EQ(out.mode, handed_back ? FlightMode::kLocal : FlightMode::kGlobal);
    EXPECT_EQ(out.keep_reference, !handed_back);
    EXPECT_EQ(pilot.global_handbacks, handed_back ? 1 : 0);
  }
}

// Known free 4 x 4 x 1.6 m around the vehicle, unknown beyond: local gain everywhere.
VoxelMap freeBoxMap() {
  MapConfig mc;
  VoxelMap map(mc, Vec3(-4.0, -4.0, 0.0), Vec3(4.0, 4.0, 3.0));
  map.markFree(Vec3(0.0, 0.0, 1.5), Vec3(2.0, 2.0, 0.8), VoxelMap::FreeCells::kContained);
  return map;
}

// One planning step of a global move from rest at (0, 0, 1.5) with this reference rate.
PlanOutcome globalStep(const ExperimentConfig& config, const VoxelMap& map, double reference_rate,
                       bool blocked = false) {
  const ExplorationPlanner planner(config);
  const FrontierTracker frontiers(config.global.target_variance);
  FlatState start;
  start.p = Vec3(0.0, 0.0, 1.5);
  PilotState pilot;
  pilot.global_active = true;
  pilot.global_end_t = 100.0;
  pilot.global_blocked = blocked;
  pilot.reference_rate = reference_rate;
  return planner.plan(map, &frontiers, start, 10.0, pilot);
}

TEST(Handback, ScreenedAtACoarseStrideDecidedAtTheFullStride) {
  const VoxelMap map = freeBoxMap();
  ExperimentConfig config;
  ASSERT_NE(config.global.handback_beam_stride, config.planner.beam_stride);
  const double fraction = config.global.handback_fraction;
  // The plans at either stride alone (no screening), and far from taking over.
  ExperimentConfig full_only = config, coarse_only = config;
  full_only.global.handback_beam_stride = 0;
  coarse_only.planner.beam_stride = config.global.handback_beam_stride;
  coarse_only.global.handback_beam_stride = 0;
  const PlanOutcome full = globalStep(full_only, map, 1e12);
  const PlanOutcome coarse = globalStep(coarse_only, map, 1e12);
  ASSERT_GE(full.chosen, 0);
  ASSERT_GE(coarse.chosen, 0);
  ASSERT_NE(coarse.rate, full.rate);
  ASSERT_GT(coarse.rate, 0.6 * full.rate) << "the cases below need the screen near the full rate";

  // The step's mode, whether the move goes on, and the plan it carries (chosen and rate).
  auto expectStep = [](const PlanOutcome& out, FlightMode mode, const PlanOutcome& like) {
    EXPECT_EQ(out.mode, mode);
    EXPECT_EQ(out.keep_reference, mode == FlightMode::kGlobal);
    EXPECT_EQ(out.chosen, like.chosen);
    EXPECT_EQ(out.rate, like.rate);
  };
  {
    SCOPED_TRACE("far from taking over: the screened plan alone, kept as the fallback");
    const PlanOutcome out = globalStep(config, map, 1e12);
    expectStep(out, FlightMode::kGlobal, coarse);
    EXPECT_EQ(out.views_scored, coarse.views_scored);
  }
  {
    SCOPED_TRACE("the full rate just reaches the threshold: the full-stride plan takes over");
    const PlanOutcome out = globalStep(config, map, 0.99 * full.rate / fraction);
    expectStep(out, FlightMode::kLocal, full);
    EXPECT_EQ(out.views_scored, coarse.views_scored + full.views_scored);  // both planned
  }
  {
    SCOPED_TRACE("the full rate just misses it: the move goes on, the full plan its fallback");
    expectStep(globalStep(config, map, 1.01 * full.rate / fraction), FlightMode::kGlobal, full);
  }
  {
    SCOPED_TRACE("a blocked move: its replacement is planned at the full stride at once");
    const PlanOutcome out = globalStep(config, map, 1e12, /*blocked=*/true);
    expectStep(out, FlightMode::kGlobal, full);
    EXPECT_EQ(out.views_scored, full.views_scored);
  }
}

}  // namespace
}  // namespace mmx
