// Person inspection (planning/inspection.hpp): the bearing sectors against their analytic
// boundaries, candidates from warm cells, a sector marked only when the thermal camera had
// the candidate in its image with nothing in between, and global moves to a candidate only to
// viewpoints in the sectors not yet seen.
#include <gtest/gtest.h>

#include <cmath>

#include "mmx/planning/global_planner.hpp"
#include "mmx/planning/inspection.hpp"
#include "mmx/planning/lattice.hpp"
#include "paint_free.hpp"
#include "state_map.hpp"

namespace mmx {
namespace {

using test::paintFree;

Vec3 atDeg(double deg) { return Vec3(std::cos(deg * kPi / 180), std::sin(deg * kPi / 180), 0.3); }

TEST(Inspection, BearingSectorsAre45DegreesCounterClockwiseFromX) {
  EXPECT_EQ(bearingSector(atDeg(0)), 0);
  EXPECT_EQ(bearingSector(atDeg(22.4)), 0);
  EXPECT_EQ(bearingSector(atDeg(22.6)), 1);
  EXPECT_EQ(bearingSector(atDeg(90)), 2);
  EXPECT_EQ(bearingSector(atDeg(180)), 4);
  EXPECT_EQ(bearingSector(atDeg(-179.9)), 4);
  EXPECT_EQ(bearingSector(atDeg(-90)), 6);
  EXPECT_EQ(bearingSector(atDeg(-22.4)), 0);
  EXPECT_EQ(bearingSector(atDeg(-22.6)), 7);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(bearingSector(atDeg(45.0 * k)), k);
}

struct Room {
  // 10 x 4 x 2.6 m at 0.1 m, all free; a "person" of warm cells in [4.8, 5.2] x [1.8, 2.2] x
  // [0.6, 1.4] (the warm set; the test map need not hold temperatures).
  test::StateMap map{Vec3::Zero(), 0.1, Vec3i(100, 50, 26), 1};
  std::unordered_set<std::int64_t> warm;
  MapConfig map_config;
  PlannerConfig planner_config;
  Planner planner{planner_config, CameraConfig::tofDefaults(), CameraConfig::thermalDefaults(),
                  map_config};
  Room() {
    for (std::int64_t i = 0; i < map.g.numCells(); ++i) {
      const Vec3 c = map.g.center(map.g.coords(i));
      if (c.x() > 4.8 && c.x() < 5.2 && c.y() > 1.8 && c.y() < 2.2 && c.z() > 0.6 && c.z() < 1.4)
        warm.insert(i);
    }
  }
};

TEST(Inspection, ASectorIsSeenOnlyWithTheCandidateInTheThermalImageAndInSight) {
  Room r;
  ASSERT_EQ(r.warm.size(), 4u * 4u * 8u);
  const ViewGain& view = r.planner.viewGain();
  InspectionTracker tracker(1.0, 4);
  // From 2 m west, looking east at it: sector 4 (the bearing from it to the camera is -x).
  tracker.update(r.map, r.warm, {}, poseFromXyzYaw(Vec3(3.0, 2.0, 1.1), 0.0), view);
  ASSERT_EQ(tracker.candidates().size(), 1u);
  const InspectionCandidate& c = tracker.candidates()[0];
  EXPECT_NEAR((c.centroid - Vec3(5.0, 2.0, 1.0)).norm(), 0.0, 1e-9);
  EXPECT_EQ(c.cells, 128);
  EXPECT_EQ(c.seen, 1u << 4);
  EXPECT_EQ(c.sectorsSeen(), 1);
  // Looking away from it, or from beyond the thermal camera's range: nothing new.
  tracker.update(r.map, r.warm, {}, poseFromXyzYaw(Vec3(7.0, 2.0, 1.1), 0.0), view);
  tracker.update(r.map, r.warm, {}, poseFromXyzYaw(Vec3(8.0, 2.0, 1.1), kPi), view);
  EXPECT_EQ(tracker.candidates()[0].seen, 1u << 4);
  // From the north-east, looking at it: sector 1.
  tracker.update(r.map, r.warm, {}, poseFromXyzYaw(Vec3(6.2, 3.2, 1.1), -0.75 * kPi), view);
  EXPECT_EQ(tracker.candidates()[0].seen, (1u << 4) | (1u << 1));
  // From the east with a wall (occupied cells) between: not seen; its own column does not
  // hide it (the far side of a person is what a view from behind shows).
  r.map.paint(Vec3(6.0, 0.0, 0.0), Vec3(6.1, 4.0, 2.6), 2);
  tracker.update(r.map, r.warm, {}, poseFromXyzYaw(Vec3(7.0, 2.0, 1.1), kPi), view);
  EXPECT_EQ(tracker.candidates()[0].seen, (1u << 4) | (1u << 1));
  r.map.paint(Vec3(6.0, 0.0, 0.0), Vec3(6.1, 4.0, 2.6), 1);
  r.map.paint(Vec3(4.8, 1.8, 0.6), Vec3(5.2, 2.2, 1.4), 2);
  tracker.update(r.map, r.warm, {}, poseFromXyzYaw(Vec3(7.0, 2.0, 1.1), kPi), view);
  EXPECT_EQ(tracker.candidates()[0].seen, (1u << 4) | (1u << 1) | (1u << 0));
}

TEST(Inspection, ColumnsWithFewWarmCellsAreNoCandidates) {
  Room r;
  InspectionTracker tracker(1.0, 129);  // one more than the person's 128 warm cells
  tracker.update(r.map, r.warm, {}, poseFromXyzYaw(Vec3(3.0, 2.0, 1.1), 0.0), r.planner.viewGain());
  EXPECT_TRUE(tracker.candidates().empty());
  // The person spans four columns of 1 m bins (x and y = 5.0 and 2.0 are bin edges) and
  // four of 0.2 m: neighbouring columns are one candidate. Two people 0.6 m apart are two at
  // 0.2 m, one at 1 m.
  const Vec3 from(3.0, 2.0, 1.1);
  std::unordered_set<std::int64_t> two = r.warm;
  for (const std::int64_t i : r.warm) two.insert(i + 6 * r.map.g.dims.x());  // 0.6 m north
  for (const double bin : {0.2, 1.0}) {
    InspectionTracker t(bin, 4);
    t.update(r.map, r.warm, {}, poseFromXyzYaw(from, 0.0), r.planner.viewGain());
    ASSERT_EQ(t.candidates().size(), 1u) << bin;
    EXPECT_EQ(t.candidates()[0].cells, 128);
    EXPECT_GE(t.candidates()[0].radius, std::hypot(0.2, 0.2) - 1e-9);
    t.update(r.map, two, {}, poseFromXyzYaw(from, 0.0), r.planner.viewGain());
    ASSERT_EQ(t.candidates().size(), bin < 0.5 ? 2u : 1u) << bin;
    for (std::size_t k = 1; k < t.candidates().size(); ++k)
      EXPECT_LT(t.candidates()[k - 1].column, t.candidates()[k].column);
  }
}

TEST(Inspection, WarmCellsBesideHotOnesAreAHotObjectsFringe) {
  // Hot cells (estimated above the warm band) in one of the person's columns, as a rack's face
  // beside the warm fringe of its edge: with inspect_hot_cells the group is no candidate; hot
  // cells in the next column (a person a metre from a radiator), or fewer than asked for,
  // leave it one.
  Room r;
  const Vec3 from(3.0, 2.0, 1.1);
  auto hotBox = [&](double x0, double x1, double y0, double y1) {
    std::unordered_set<std::int64_t> hot;
    for (std::int64_t i = 0; i < r.map.g.numCells(); ++i) {
      const Vec3 c = r.map.g.center(r.map.g.coords(i));
      if (c.x() > x0 && c.x() < x1 && c.y() > y0 && c.y() < y1 && c.z() > 0.6 && c.z() < 1.0)
        hot.insert(i);
    }
    return hot;
  };
  const auto inside = hotBox(5.4, 5.6, 2.0, 2.2);  // 2 x 2 x 4 = 16 cells in column x = 5
  const auto beside = hotBox(6.0, 6.2, 2.0, 2.2);  // column x = 6, next to the person's 4-5
  ASSERT_EQ(inside.size(), 16u);
  InspectionTracker off(1.0, 4), on(1.0, 4, 16), more(1.0, 4, 17);
  off.update(r.map, r.warm, inside, poseFromXyzYaw(from, 0.0), r.planner.viewGain());
  on.update(r.map, r.warm, inside, poseFromXyzYaw(from, 0.0), r.planner.viewGain());
  more.update(r.map, r.warm, inside, poseFromXyzYaw(from, 0.0), r.planner.viewGain());
  EXPECT_EQ(off.candidates().size(), 1u);
  EXPECT_TRUE(on.candidates().empty());
  EXPECT_EQ(more.candidates().size(), 1u);
  on.update(r.map, r.warm, beside, poseFromXyzYaw(from, 0.0), r.planner.viewGain());
  EXPECT_EQ(on.candidates().size(), 1u);
}

TEST(Inspection, GlobalMovesGoToTheSectorsNotYetSeen) {
  MapConfig mc;
  mc.margin = 0.0;
  VoxelMap m(mc, Vec3::Zero(), Vec3(10, 4, 2.6));
  paintFree(m, Vec3(0.2, 0.2, 0.2), Vec3(9.8, 3.8, 2.4));
  LatticeConfig lattice;
  FeasibilityChecker checker{FeasibilityConfig{}, Vec3(0.34, 0.34, 0.1)};
  PlannerConfig pc;
  pc.strategy = Strategy::kCmiMi;
  Planner planner{pc, CameraConfig::tofDefaults(), CameraConfig::thermalDefaults(), mc};
  GlobalConfig config;
  config.min_gain = 0.0;
  const GlobalPlanner global{config, checker, lattice, planner};
  FlatState start;
  start.p = Vec3(2.0, 2.0, 1.2);
  TargetCluster person;
  person.kind = TargetCluster::kThermal;
  person.inspect = true;
  person.bin = 7;
  person.centroid = Vec3(5.0, 2.0, 1.0);
  person.cells = 100;
  for (const int sector : {0, 2, 4, 5}) {
    person.allowed_sectors = static_cast<std::uint8_t>(1u << sector);
    const GlobalPlan plan = global.plan(m, {person}, {}, start);
    ASSERT_TRUE(plan.found) << sector;
    EXPECT_EQ(bearingSector(plan.viewpoint - person.centroid), sector);
    EXPECT_TRUE(plan.target.inspect);
    // The thermal camera has it in its image at the end.
    const FlatState end = plan.trajectory.sample(plan.trajectory.duration());
    EXPECT_TRUE(planner.viewGain().inView(poseFromXyzYaw(end.p, end.yaw), person.centroid, true))
        << sector;
  }
  // Its key is its own, apart from the clusters of the frontier tracker.
  TargetCluster thermal = person;
  thermal.inspect = false;
  EXPECT_LT(person.key(), 0);
  EXPECT_NE(person.key(), thermal.key());
  // A close viewpoint is allowed (its unseen side is what counts; min_travel is for the
  // clusters): from 1.2 m west of it, sector 4 is right there.
  start.p = Vec3(3.8, 2.0, 1.2);
  person.allowed_sectors = 1u << 4;
  const GlobalPlan near = global.plan(m, {person}, {}, start);
  ASSERT_TRUE(near.found);
  EXPECT_LT(near.path_length, config.min_travel);
}

}  // namespace
}  // namespace mmx
