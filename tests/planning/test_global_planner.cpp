// Global moves (planning/global_planner.hpp) on a hand-made map: two free rooms joined by a
// free corridor, everything else unknown. The path must go through the corridor, every
// point of the flown trajectory must be clear by the brute-force test of the inflated
// vehicle, the limits must hold, and no path may exist when the corridor is not known free.
#include <gtest/gtest.h>

#include <cmath>

#include "mmx/planning/global_planner.hpp"
#include "mmx/planning/lattice.hpp"

namespace mmx {
namespace {

// Marks every cell whose centre lies in [lo, hi] free (one miss each).
void paintFree(VoxelMap& m, const Vec3& lo, const Vec3& hi) {
  const GridGeometry& g = m.geometry();
  const Vec3i a = g.cellOf(lo), b = g.cellOf(hi);
  for (int z = a.z(); z <= b.z(); ++z)
    for (int y = a.y(); y <= b.y(); ++y)
      for (int x = a.x(); x <= b.x(); ++x) {
        const Vec3 c = g.center(Vec3i(x, y, z));
        if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all())
          m.markFree(c, Vec3::Constant(0.01), VoxelMap::FreeCells::kOverlapping);
      }
}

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
