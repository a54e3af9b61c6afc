// The planner on an analytic room: explored, except a small unknown pocket in front of the
// +y wall, while the -y wall, mapped by the ToF but never seen by the thermal camera, sits
// behind a known free corridor. mi must look at the pocket; mi_mi and cmi_mi at the wall.
#include <gtest/gtest.h>
#include <omp.h>

#include <vector>

#include "../info/synthetic_map.hpp"
#include "mmx/planning/planner.hpp"

namespace mmx {
namespace {

using testing_maps::logit;
using testing_maps::SyntheticMap;

// Room of 4.4 x 4.4 x 2.6 m inside a solid block. Free interior saturated at the map's lower
// clamp (p = 0.12, log-odds -2), walls at its upper clamp (0.97). Walls seen thermally
// (variance 0.01 degC^2) except the -y wall (prior, 1 degC^2).
SyntheticMap room() {
  SyntheticMap m(Vec3(-2.5, -2.5, 0), 0.1, Vec3i(50, 50, 30));
  m.fill(Vec3(-9, -9, -9), Vec3(9, 9, 9), 0.97, 0.01);
  m.fill(Vec3(-2.2, -2.2, 0.2), Vec3(2.2, 2.2, 2.8), 0.1192, 1.0);
  m.fill(Vec3(-2.2, -2.5, 0.2), Vec3(2.2, -2.2, 2.8), 0.97, 1.0);  // the wall to heat-map
  m.fill(Vec3(-0.3, 1.4, 1.2), Vec3(0.3, 2.5, 1.8), -1.0, 1.0);    // the unexplored pocket
  return m;
}

MapView roomView(const SyntheticMap& m) {
  MapView v = m.view();
  v.saturated_free_log_odds = -2.0f + 1e-3f;
  return v;
}

// Candidates: hover facing +y (the pocket), facing -y (the wall), facing +x (seen wall), and
// a two-edge path turning from +x to -y, so that chains and sharing are exercised.
CandidateViews candidates() {
  CandidateViews c;
  const Vec3 p(0, 0, 1.5);
  auto edge = [&](int parent, double yaw, int n_views) {
    c.edge_parent.push_back(parent);
    if (c.view_begin.empty()) c.view_begin.push_back(0);
    for (int i = 0; i < n_views; ++i) c.views.push_back(poseFromXyzYaw(p, yaw));
    c.view_begin.push_back(static_cast<int>(c.views.size()));
    return c.numEdges() - 1;
  };
  const int e_pocket = edge(-1, kPi / 2, 5);
  const int e_wall = edge(-1, -kPi / 2, 5);
  const int e_seen = edge(-1, 0.0, 5);
  const int e_turn = edge(e_seen, -kPi / 2, 5);
  for (int e : {e_pocket, e_wall, e_seen, e_turn}) {
    c.candidate_end_edge.push_back(e);
    c.candidate_duration.push_back(e == e_turn ? 2.0 : 1.0);
    c.feasible.push_back(1);
  }
  return c;
}

// Every thermal pixel credited in full (planner.thermal_pixels: per_pixel), so that the room's
// thermal terms are large enough to decide; the per-cell credit is checked against the map's
// update in test_prediction_update.cpp.
Planner makePlanner(Strategy s, OverlapPolicy overlap = OverlapPolicy::kSum) {
  PlannerConfig pc;
  pc.strategy = s;
  pc.overlap = overlap;
  pc.thermal_pixels = ThermalPixels::kPerPixel;
  ThermalModel noise;  // the map's defaults: sigma_r^2 = 1 - p(o)
  return Planner(pc, CameraConfig::tofDefaults(), CameraConfig::thermalDefaults(), noise);
}

class PlannerRoom : public ::testing::TestWithParam<OverlapPolicy> {};

TEST_P(PlannerRoom, MiLooksAtTheUnknownThermalStrategiesAtTheWall) {
  const SyntheticMap m = room();
  const CandidateViews c = candidates();
  const Selection mi = makePlanner(Strategy::kMi, GetParam()).select(roomView(m), c);
  const Selection mimi = makePlanner(Strategy::kMiMi, GetParam()).select(roomView(m), c);
  const Selection cmi = makePlanner(Strategy::kCmiMi, GetParam()).select(roomView(m), c);
  EXPECT_EQ(mi.chosen, 0);
  EXPECT_EQ(mimi.chosen, 1);
  EXPECT_EQ(cmi.chosen, 1);
  // Not by a hair: the winner's rate beats the other view by a clear margin.
  EXPECT_GT(mi.candidates[0].rate, 2.0 * mi.candidates[1].rate);
  EXPECT_GT(mimi.candidates[1].rate, 1.5 * mimi.candidates[0].rate);
  EXPECT_GT(cmi.candidates[1].rate, 1.2 * cmi.candidates[0].rate);
  EXPECT_EQ(mi.num_candidates, 4);
  EXPECT_EQ(mi.num_feasible, 4);
}

TEST_P(PlannerRoom, SameGainsAndChoiceOnOneAndTwoThreads) {
  const SyntheticMap m = room();
  const CandidateViews c = candidates();
  for (auto s : {Strategy::kMi, Strategy::kMiMi, Strategy::kCmiMi}) {
    const Planner planner = makePlanner(s, GetParam());
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const Selection one = planner.select(roomView(m), c);
    omp_set_num_threads(2);
    const Selection two = planner.select(roomView(m), c);
    omp_set_num_threads(saved);
    EXPECT_EQ(one.chosen, two.chosen);
    for (int k = 0; k < c.numCandidates(); ++k) {
      const auto& a = one.candidates[static_cast<std::size_t>(k)];
      const auto& b = two.candidates[static_cast<std::size_t>(k)];
      EXPECT_EQ(a.gain.occupancy, b.gain.occupancy);
      EXPECT_EQ(a.gain.thermal_mi, b.gain.thermal_mi);
      EXPECT_EQ(a.gain.m_z_given_o, b.gain.m_z_given_o);
      EXPECT_EQ(a.gain.m_o_given_z, b.gain.m_o_given_z);
      EXPECT_EQ(a.rate, b.rate);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Overlap, PlannerRoom,
                         ::testing::Values(OverlapPolicy::kSum, OverlapPolicy::kCountOnce));

TEST(Planner, ChainsSumTheirEdgesAndCountOnceCreditsRepeatedViewsOnce) {
  const SyntheticMap m = room();
  const CandidateViews c = candidates();
  const Selection sum = makePlanner(Strategy::kCmiMi).select(roomView(m), c);
  const Selection once =
      makePlanner(Strategy::kCmiMi, OverlapPolicy::kCountOnce).select(roomView(m), c);
  const auto total = [](const Selection& s, int k) {
    return s.candidates[static_cast<std::size_t>(k)].gain.total(Strategy::kCmiMi);
  };
  // Sum: the turn path = its first edge (candidate 2) + the wall edge's views (candidate 1).
  EXPECT_NEAR(total(sum, 3), total(sum, 2) + total(sum, 1), 1e-9 * total(sum, 3));
  // Five identical views of a hover: count-once keeps one fifth of the sum, exactly.
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(total(once, k), total(sum, k) / 5.0, 1e-9 * total(sum, k));
  // Views of the turn share the cells near the camera, so count-once is below the sum.
  EXPECT_LT(total(once, 3), total(sum, 3));
  // Sharing: with sum every view is scored once (20); count-once rescores the shared edge.
  EXPECT_EQ(sum.views_scored, 20);
  EXPECT_EQ(once.views_scored, 25);
}

TEST(Planner, InfeasibleCandidatesAreNeverChosenAndTheirViewsSkipped) {
  const SyntheticMap m = room();
  CandidateViews c = candidates();
  c.feasible[1] = 0;  // the wall view is blocked
  const Selection s = makePlanner(Strategy::kCmiMi).select(roomView(m), c);
  EXPECT_NE(s.chosen, 1);
  EXPECT_FALSE(s.candidates[1].feasible);
  EXPECT_EQ(s.num_feasible, 3);
  // The turn path still uses its own -y edge; only the blocked hover's edge is skipped.
  EXPECT_EQ(s.views_scored, 15);
  c.feasible.assign(4, 0);
  const Selection none = makePlanner(Strategy::kCmiMi).select(roomView(m), c);
  EXPECT_EQ(none.chosen, -1);
  EXPECT_EQ(none.num_feasible, 0);
}

TEST(Planner, RateDividesByDurationAndTiesGoToTheLowestIndex) {
  const SyntheticMap m = room();
  CandidateViews c = candidates();
  // Make candidate 2 a copy of candidate 1 (same edge, same duration): a tie.
  c.candidate_end_edge[2] = c.candidate_end_edge[1];
  const Selection s = makePlanner(Strategy::kMiMi).select(roomView(m), c);
  EXPECT_EQ(s.chosen, 1);
  EXPECT_EQ(s.candidates[1].rate, s.candidates[2].rate);
  c.candidate_duration[1] = 2.0;  // twice as long for the same gain: half the rate
  const Selection t = makePlanner(Strategy::kMiMi).select(roomView(m), c);
  EXPECT_EQ(t.chosen, 2);
  EXPECT_NEAR(t.candidates[1].rate, 0.5 * t.candidates[2].rate, 1e-12 * t.candidates[2].rate);
}

}  // namespace
}  // namespace mmx
