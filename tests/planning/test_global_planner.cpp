// Global moves (planning/global_planner.hpp) on a hand-made map: two free rooms joined by a
// free corridor, everything else unknown. The path must go through the corridor, every
// point of the flown trajectory must be clear by the brute-force test of the inflated
// vehicle, the limits must hold, and no path may exist when the corridor is not known free.
#include <gtest/gtest.h>

#include <cmath>

#include "mmx/planning/global_planner.hpp"
#include "mmx/planning/lattice.hpp"
#include "paint_free.hpp"

namespace mmx {
namespace {

using test::paintFree;

struct Fixture {
  MapConfig map_config;
  LatticeConfig lattice;
  FeasibilityChecker checker{FeasibilityConfig{}, Vec3(0.34, 0.34, 0.1)};
  PlannerConfig planner_config;
  Planner planner{planner_config, CameraConfig::tofDefaults(), CameraConfig::thermalDefaults(),
                  map_config};
  GlobalConfig config;
  GlobalPlanner global{config, checker, lattice, planner};

  // Room A x [0.2, 3.8], a corridor x [3.8, 6.2] y [1.4, 2.6], room B x [6.2, 9.8].
  VoxelMap map(bool corridor) const {
    MapConfig c = map_config;
    c.margin = 0.0;
    VoxelMap m(c, Vec3::Zero(), Vec3(10, 4, 2.6));
    paintFree(m, Vec3(0.2, 0.2, 0.2), Vec3(3.8, 3.8, 2.4));
    if (corridor) paintFree(m, Vec3(3.8, 1.4, 0.2), Vec3(6.2, 2.6, 2.4));
    paintFree(m, Vec3(6.2, 0.2, 0.2), Vec3(9.8, 3.8, 2.4));
    return m;
  }
  static std::vector<TargetCluster> farTarget() {
    TargetCluster t;
    t.kind = TargetCluster::kFrontier;
    t.bin = 42;
    t.centroid = Vec3(9.4, 2.0, 1.2);
    t.cells = 50;
    return {t};
  }
};

FlatState restAt(const Vec3& p, double yaw) {
  FlatState s;
  s.p = p;
  s.yaw = yaw;
  return s;
}

TEST(GlobalPlanner, ThroughTheCorridorClearByBruteForceWithinLimits) {
  const Fixture f;
  const VoxelMap m = f.map(true);
  const FlatState start = restAt(Vec3(2.0, 2.0, 1.2), 0.3);
  const GlobalPlan plan = f.global.plan(m, Fixture::farTarget(), {}, start);
  ASSERT_TRUE(plan.found);
  const Trajectory& t = plan.trajectory;
  EXPECT_NEAR((t.sample(0.0).p - start.p).norm(), 0.0, 1e-9);
  const FlatState end = t.sample(t.duration());
  EXPECT_NEAR((end.p - plan.viewpoint).norm(), 0.0, 1e-9);
  EXPECT_LT(end.v.norm(), 1e-6);
  const double r = (plan.viewpoint - Fixture::farTarget()[0].centroid).norm();
  EXPECT_GE(r, f.config.view_distance_min - 1e-9);
  EXPECT_LE(r, f.config.view_distance_max + 1e-9);
  const Vec3 to = Fixture::farTarget()[0].centroid - end.p;
  EXPECT_NEAR(std::remainder(end.yaw - std::atan2(to.y(), to.x()), 2 * kPi), 0.0, 1e-6);
  EXPECT_GE(plan.path_length, 4.0);
  // The frontier's camera (ToF) has the target in its image from the viewpoint.
  EXPECT_TRUE(f.planner.viewGain().inView(poseFromXyzYaw(end.p, end.yaw),
                                          Fixture::farTarget()[0].centroid, false));

  // The whole map as a local grid: the brute-force reference of the clearance.
  LocalBlockedGrid all;
  all.geometry = m.geometry();
  all.blocked.assign(static_cast<size_t>(m.numCells()), kCellClear);
  FeasibilityChecker::fill(m, all);
  bool corridor = false;
  double top_speed = 0.0;
  const MotionLimits& lim = f.lattice.limits;
  for (double tau = 0.0; tau <= t.duration(); tau += 0.02) {  // 1.2 cm apart at most
    const FlatState s = t.sample(tau);
    ASSERT_GE(FeasibilityChecker::depthBruteForce(all, s.p, f.checker.semiAxes()), 1.0)
        << "t " << tau << " at " << s.p.transpose();
    EXPECT_GE(s.p.z(), f.checker.config().z_min);
    EXPECT_LE(s.v.norm(), f.config.max_speed * 1.01) << tau;
    EXPECT_LE(s.a.norm(), lim.max_accel * 1.01) << tau;
    EXPECT_LE(std::abs(s.yaw_rate), lim.max_yaw_rate * 1.01) << tau;
    corridor |= s.p.x() > 4.2 && s.p.x() < 5.8;
    top_speed = std::max(top_speed, s.v.norm());
  }
  EXPECT_TRUE(corridor);
  // The long straight run through the corridor cruises near the speed limit instead of one
  // rest-to-rest piece per segment, which would peak at the limit and average 16/35 of it:
  // at most the cruise time at 0.9 of the limit plus speeding up, slowing down and the hover.
  EXPECT_GE(top_speed, 0.85 * f.config.max_speed);
  EXPECT_LE(t.duration(),
            plan.path_length / (0.9 * f.config.max_speed) + 2.0 + f.lattice.hover_duration);
  EXPECT_LT(t.duration(), 35.0 / 16.0 * plan.path_length / f.config.max_speed);

  // Deterministic.
  const GlobalPlan again = f.global.plan(m, Fixture::farTarget(), {}, start);
  ASSERT_TRUE(again.found);
  EXPECT_EQ(again.trajectory.duration(), t.duration());
  EXPECT_EQ(again.viewpoint, plan.viewpoint);
}

TEST(GlobalPlanner, NoPathWhenTheCorridorIsNotKnownFree) {
  const Fixture f;
  const VoxelMap m = f.map(false);
  const GlobalPlan plan = f.global.plan(m, Fixture::farTarget(), {}, restAt(Vec3(2, 2, 1.2), 0));
  EXPECT_FALSE(plan.found);
  EXPECT_EQ(plan.targets, 1);
  EXPECT_EQ(plan.reachable, 0);
}

TEST(GlobalPlanner, GivenUpAndNearbyTargetsAreSkipped) {
  const Fixture f;
  const VoxelMap m = f.map(true);
  const FlatState start = restAt(Vec3(2, 2, 1.2), 0);
  const std::vector<TargetCluster> far = Fixture::farTarget();
  EXPECT_FALSE(f.global.plan(m, far, {far[0].key()}, start).found);
  // A target within the local planner's reach (every viewpoint nearer than min_travel).
  TargetCluster near = far[0];
  near.centroid = Vec3(2.5, 2.0, 1.2);
  GlobalConfig c = f.config;
  c.view_distance_max = 0.8;
  const GlobalPlanner g(c, f.checker, f.lattice, f.planner);
  EXPECT_FALSE(g.plan(m, {near}, {}, start).found);
}

TEST(GlobalPlanner, FromAMovingStateItStopsFirst) {
  const Fixture f;
  const VoxelMap m = f.map(true);
  FlatState start = restAt(Vec3(2.0, 2.0, 1.2), 0.0);
  start.v = Vec3(0.25, 0.0, 0.0);
  const GlobalPlan plan = f.global.plan(m, Fixture::farTarget(), {}, start);
  ASSERT_TRUE(plan.found);
  const FlatState s0 = plan.trajectory.sample(0.0);
  EXPECT_NEAR((s0.p - start.p).norm(), 0.0, 1e-9);
  EXPECT_NEAR((s0.v - start.v).norm(), 0.0, 1e-9);
  // The first piece brings the vehicle to rest.
  const PolyPiece& stop = plan.trajectory.pieces().front();
  EXPECT_LT(stop.sample(stop.duration).v.norm(), 1e-6);
}

// Where the vehicle moves, the ToF camera sees where it goes: the horizontal direction of
// travel within heading_tolerance_deg of the heading, and faster than blind_speed only in a
// direction inside the camera's image.
void expectLooksWhereItGoes(const Fixture& f, const Trajectory& t) {
  const double tolerance = f.config.heading_tolerance_deg * kPi / 180.0;
  for (double tau = 0.0; tau <= t.duration(); tau += 0.01) {
    const FlatState s = t.sample(tau);
    // Within the lattice's yaw acceleration and jerk (2 rad/s^2, 10 m/s^3): a turn or a
    // short segment as fast as the speed, acceleration and yaw-rate limits allow lifts the
    // vehicle off its reference.
    EXPECT_LE(std::abs(s.yaw_acc), 2.0 + 1e-9) << "t " << tau;
    EXPECT_LE(s.j.norm(), 10.0 + 1e-9) << "t " << tau;
    const MotionLimits& lim = f.lattice.limits;
    EXPECT_LE(s.v.norm(), f.config.max_speed * 1.01) << "t " << tau;
    EXPECT_LE(s.a.norm(), lim.max_accel * 1.01) << "t " << tau;
    EXPECT_LE(std::abs(s.yaw_rate), lim.max_yaw_rate * 1.01) << "t " << tau;
    if (std::hypot(s.v.x(), s.v.y()) > 0.02) {
      const double off = std::abs(std::remainder(std::atan2(s.v.y(), s.v.x()) - s.yaw, 2 * kPi));
      EXPECT_LE(off, tolerance + 1e-3) << "t " << tau << " v " << s.v.transpose();
    }
    if (s.v.norm() > f.config.blind_speed * 1.001) {
      EXPECT_TRUE(
          f.planner.viewGain().inView(poseFromXyzYaw(s.p, s.yaw), s.p + s.v.normalized(), false))
          << "t " << tau << " v " << s.v.transpose();
    }
  }
}

// The emergency stops of the reference sweeps came from global moves flown sideways or
// backwards (the yaw turned at a constant rate per metre from the start heading to the
// view's) and from a fast descent: the camera did not see where the vehicle went. From any
// start heading, around a corner, and up a steep climb, it now does.
TEST(GlobalPlanner, LooksWhereItGoes) {
  const Fixture f;
  const VoxelMap m = f.map(true);
  const Vec3 starts[] = {Vec3(2.0, 2.0, 1.2), Vec3(1.0, 0.7, 1.2), Vec3(1.0, 3.3, 1.6)};
  for (const Vec3& p : starts)
    for (const double yaw0 : {0.0, 0.3, 1.6, kPi, -2.5}) {
      SCOPED_TRACE(::testing::Message() << "start " << p.transpose() << " yaw " << yaw0);
      const GlobalPlan plan = f.global.plan(m, Fixture::farTarget(), {}, restAt(p, yaw0));
      ASSERT_TRUE(plan.found);
      expectLooksWhereItGoes(f, plan.trajectory);
      const FlatState end = plan.trajectory.sample(plan.trajectory.duration());
      EXPECT_NEAR(std::remainder(end.yaw - plan.view_yaw, 2 * kPi), 0.0, 1e-9);
      // It stops facing the target, up to 0.5 rad short of it towards where it came from,
      // with the target in the camera's image.
      const Vec3 to = Fixture::farTarget()[0].centroid - end.p;
      EXPECT_LE(std::abs(std::remainder(end.yaw - std::atan2(to.y(), to.x()), 2 * kPi)),
                0.5 + 1e-9);
      EXPECT_TRUE(f.planner.viewGain().inView(poseFromXyzYaw(end.p, end.yaw),
                                              Fixture::farTarget()[0].centroid, false));
    }

  // A corridor known free only near the ceiling, entered from the floor of room A right
  // below its mouth: the climb is steeper than the camera's half field of view, so it is
  // flown at blind_speed at most (and the test above checks the direction wherever faster).
  MapConfig c = f.map_config;
  c.margin = 0.0;
  VoxelMap high(c, Vec3::Zero(), Vec3(10, 4, 2.6));
  paintFree(high, Vec3(2.8, 1.4, 0.2), Vec3(3.8, 2.6, 2.4));
  paintFree(high, Vec3(3.8, 1.4, 1.7), Vec3(6.2, 2.6, 2.4));
  paintFree(high, Vec3(6.2, 0.2, 0.2), Vec3(9.8, 3.8, 2.4));
  const GlobalPlan climb =
      f.global.plan(high, Fixture::farTarget(), {}, restAt(Vec3(3.2, 2.0, 0.5), 0.0));
  ASSERT_TRUE(climb.found);
  expectLooksWhereItGoes(f, climb.trajectory);
  double steep_speed = 0.0;
  for (double tau = 0.0; tau <= climb.trajectory.duration(); tau += 0.01) {
    const FlatState s = climb.trajectory.sample(tau);
    if (std::abs(s.v.z()) > 0.9 * s.v.norm()) steep_speed = std::max(steep_speed, s.v.norm());
  }
  EXPECT_GT(steep_speed, 0.05);                          // it does climb steeply ...
  EXPECT_LE(steep_speed, f.config.blind_speed * 1.001);  // ... slowly
}

// A vehicle at rest a few millimetres from where its inflated hull would touch (as under a
// door's lintel): its own cell's centre, a few centimetres nearer the wall, is not clear. The
// search starts from the clear cells around it instead; before, it found no path at all and
// the vehicle waited there (54 s in a door of the building, most of its pinned time).
TEST(GlobalPlanner, FromAStartWhoseCellCentreIsNotClear) {
  const Fixture f;
  const VoxelMap m = f.map(true);
  LocalBlockedGrid all;
  all.geometry = m.geometry();
  all.blocked.assign(static_cast<size_t>(m.numCells()), kCellClear);
  FeasibilityChecker::fill(m, all);
  const Vec3& axes = f.checker.semiAxes();
  auto clear = [&](const Vec3& p) {
    return FeasibilityChecker::depthBruteForce(all, p, axes) >= 1.0;
  };
  // Below room A's ceiling (unknown space above z = 2.4): the first start, rising in 1 mm
  // steps, that is clear while its cell's centre is not.
  const GridGeometry& g = m.geometry();
  Vec3 start(2.0, 2.0, 1.9);
  bool found_start = false;
  for (; start.z() < 2.4 && !found_start; start.z() += 0.001)
    found_start = clear(start) && !clear(g.center(g.cellOf(start)));
  start.z() -= 0.001;
  ASSERT_TRUE(found_start) << "no such start below the ceiling";
  const GlobalPlan plan = f.global.plan(m, Fixture::farTarget(), {}, restAt(start, 0.0));
  ASSERT_TRUE(plan.found);
  const Trajectory& t = plan.trajectory;
  EXPECT_NEAR((t.sample(0.0).p - start).norm(), 0.0, 1e-9);
  EXPECT_GE(plan.path_length, 4.0);  // through the corridor into room B
  for (double tau = 0.0; tau <= t.duration(); tau += 0.02)
    ASSERT_TRUE(clear(t.sample(tau).p)) << "t " << tau << " at " << t.sample(tau).p.transpose();
  expectLooksWhereItGoes(f, t);
}

// Every search says where it ended (global.csv `outcome`), so that a run's failed searches
// can be told apart: a start that reaches no clear cell is not "nothing worth a move".
TEST(GlobalPlanner, OutcomeSaysWhereTheSearchEnded) {
  const Fixture f;
  const VoxelMap with = f.map(true), without = f.map(false);
  const std::vector<TargetCluster> far = Fixture::farTarget();
  const FlatState in_a = restAt(Vec3(2.0, 2.0, 1.2), 0.0);
  auto outcome = [&](const GlobalPlanner& g, const VoxelMap& m, const FlatState& s,
                     const std::set<std::int64_t>& given_up = {}) {
    return GlobalPlan::outcomeName(g.plan(m, far, given_up, s).outcome);
  };
  EXPECT_STREQ(outcome(f.global, with, in_a), "found");
  EXPECT_STREQ(outcome(f.global, with, in_a, {far[0].key()}), "no_targets");
  // In the unknown corridor: no clear cell around the start.
  EXPECT_STREQ(outcome(f.global, without, restAt(Vec3(5.0, 2.0, 1.2), 0.0)), "start_blocked");
  // Room B is not reached without the corridor.
  EXPECT_STREQ(outcome(f.global, without, in_a), "no_viewpoint");
  GlobalConfig c = f.config;
  c.min_gain = 1e12;
  const GlobalPlanner greedy(c, f.checker, f.lattice, f.planner);
  EXPECT_STREQ(outcome(greedy, with, in_a), "below_min_gain");
}

// A room full of thermal targets nearer than the frontiers beyond it: with room for four
// targets, the nearest four alone would all be thermal ones; half the places are kept for
// each kind, the spare ones go to the kind that has more, and the order stays nearest first.
TEST(GlobalPlanner, NearThermalTargetsDoNotHideFarFrontiers) {
  GlobalConfig c;
  c.max_targets = 4;
  std::vector<TargetCluster> clusters;
  auto add = [&](TargetCluster::Kind kind, int bin, double x) {
    TargetCluster t;
    t.kind = kind;
    t.bin = bin;
    t.centroid = Vec3(x, 0.0, 1.0);
    t.cells = 50;
    clusters.push_back(t);
  };
  for (int k = 0; k < 10; ++k) add(TargetCluster::kThermal, 100 + k, 1.0 + 0.1 * k);
  add(TargetCluster::kFrontier, 1, 9.0);
  add(TargetCluster::kFrontier, 2, 8.0);
  add(TargetCluster::kFrontier, 3, 7.0);
  auto bins = [](const std::vector<const TargetCluster*>& t) {
    std::vector<std::int64_t> b;
    for (const TargetCluster* c : t) b.push_back(c->bin);
    return b;
  };
  const Vec3 from = Vec3::Zero();
  EXPECT_EQ(bins(consideredTargets(clusters, {}, from, c)),
            (std::vector<std::int64_t>{100, 101, 3, 2}));
  // One frontier left (two given up): it and three thermal targets.
  const std::set<std::int64_t> given_up = {clusters[11].key(), clusters[12].key()};
  EXPECT_EQ(bins(consideredTargets(clusters, given_up, from, c)),
            (std::vector<std::int64_t>{100, 101, 102, 1}));
  // Room for all: all, nearest first.
  c.max_targets = 64;
  EXPECT_EQ(consideredTargets(clusters, {}, from, c).size(), clusters.size());
  EXPECT_EQ(consideredTargets(clusters, {}, from, c).back()->bin, 1);
}

}  // namespace
}  // namespace mmx
