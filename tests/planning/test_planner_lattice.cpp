// The planner on the real pipeline: lattice candidates, views sampled along them, a VoxelMap
// built from simulated frames of the office.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "../info/explored_office.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/planner.hpp"

namespace mmx {
namespace {

using testing_maps::ExploredOffice;

const ExploredOffice& office() {
  static const ExploredOffice o = testing_maps::exploredOffice();
  return o;
}

const Lattice& lattice() {
  static const Lattice l{LatticeConfig{}};
  return l;
}

// Coarse strides keep the test fast; the defaults are measured in bench_planner.
Planner makePlanner(Strategy s, int view_stride = 5, int beam_stride = 8) {
  PlannerConfig pc;
  pc.strategy = s;
  pc.view_stride = view_stride;
  pc.beam_stride = beam_stride;
  const ExploredOffice& o = office();
  return Planner(pc, o.sensors.tof, o.sensors.thermal, o.map->config());
}

class ViewSampling : public ::testing::TestWithParam<int> {};

TEST_P(ViewSampling, ViewsLieOnTheirEdgesAtTheFrameTimes) {
  const int stride = GetParam();
  const CandidateSet set = lattice().expand(office().start);
  const Planner planner = makePlanner(Strategy::kMi, stride);
  const std::vector<std::uint8_t> ok(set.candidates.size(), 1);
  const CandidateViews c = planner.candidateViews(set, ok);
  ASSERT_EQ(c.numEdges(), static_cast<int>(set.edges.size()));
  ASSERT_EQ(c.numCandidates(), static_cast<int>(set.candidates.size()));
  ASSERT_EQ(c.view_weight.size(), c.views.size());
  const double rate = office().sensors.tof.rate_hz;
  for (int e = 0; e < c.numEdges(); ++e) {
    const LatticeEdge& edge = set.edges[static_cast<std::size_t>(e)];
    // The edge's frames k / rate in (t_start, t_start + duration]: n of them, of which
    // ceil(n / stride) are scored, each standing for the same share of the n.
    const long first = static_cast<long>(std::floor(edge.t_start * rate + 1e-9)) + 1;
    const long last = static_cast<long>(std::floor((edge.t_start + edge.duration) * rate + 1e-9));
    const long n = std::max(0L, last - first + 1);
    const int m = c.view_begin[e + 1] - c.view_begin[e];
    ASSERT_EQ(m, (n + stride - 1) / stride) << e;
    double weight = 0.0;
    for (int v = c.view_begin[e]; v < c.view_begin[e + 1]; ++v) {
      weight += c.view_weight[static_cast<std::size_t>(v)];
      // The pose is the edge's state at one of its frame times.
      bool on_frame = false;
      for (long k = first; k <= last && !on_frame; ++k) {
        const FlatState s = edge.piece.sample(k / rate - edge.t_start);
        on_frame = (c.views[v].translation() - s.p).norm() < 1e-12 &&
                   std::fabs(std::remainder(
                       std::atan2(c.views[v].linear()(1, 0), c.views[v].linear()(0, 0)) - s.yaw,
                       2 * kPi)) < 1e-9;
      }
      EXPECT_TRUE(on_frame) << "edge " << e << " view " << v;
    }
    EXPECT_NEAR(weight, static_cast<double>(n), 1e-9) << e;
  }
  // Every candidate's views stand for exactly the frames of its whole duration.
  for (int k = 0; k < c.numCandidates(); ++k) {
    double w = 0.0;
    for (int e : set.chain(k))
      for (int v = c.view_begin[e]; v < c.view_begin[e + 1]; ++v)
        w += c.view_weight[static_cast<std::size_t>(v)];
    EXPECT_NEAR(w, std::floor(c.candidate_duration[k] * rate + 1e-9), 1e-9) << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Strides, ViewSampling, ::testing::Values(1, 2, 3, 5));

TEST(PlannerOffice, PlansAFeasibleCandidateIdenticallyOnOneAndTwoThreads) {
  const ExploredOffice& o = office();
  const CandidateSet set = lattice().expand(o.start);
  // Feasibility is the lattice module's (FeasibilityChecker); here: everything but one
  // candidate allowed, to see that the mask is honoured.
  std::vector<std::uint8_t> ok(set.candidates.size(), 1);
  for (auto s : {Strategy::kMi, Strategy::kMiMi, Strategy::kCmiMi}) {
    const Planner planner = makePlanner(s);
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const PlanResult one = planner.plan(*o.map, set, ok);
    omp_set_num_threads(2);
    const PlanResult two = planner.plan(*o.map, set, ok);
    omp_set_num_threads(saved);
    ASSERT_GE(one.selection.chosen, 0);
    EXPECT_EQ(one.selection.chosen, two.selection.chosen);
    EXPECT_EQ(one.selection.rate, two.selection.rate);
    for (std::size_t k = 0; k < set.candidates.size(); ++k) {
      EXPECT_EQ(one.selection.candidates[k].gain.occupancy,
                two.selection.candidates[k].gain.occupancy);
      EXPECT_EQ(one.selection.candidates[k].gain.total(s),
                two.selection.candidates[k].gain.total(s));
    }
    EXPECT_GT(one.selection.gain.total(s), 0.0);
    EXPECT_TRUE(std::isfinite(one.selection.rate));
    EXPECT_NEAR(one.trajectory.duration(),
                set.candidates[static_cast<std::size_t>(one.selection.chosen)].duration, 1e-9);
    EXPECT_EQ(one.selection.num_candidates, static_cast<int>(set.candidates.size()));
    // Blocking the chosen candidate makes the planner choose another one.
    std::vector<std::uint8_t> blocked = ok;
    blocked[static_cast<std::size_t>(one.selection.chosen)] = 0;
    const PlanResult other = planner.plan(*o.map, set, blocked);
    EXPECT_NE(other.selection.chosen, one.selection.chosen);
    EXPECT_EQ(other.selection.num_feasible, one.selection.num_feasible - 1);
    EXPECT_LE(other.selection.rate, one.selection.rate);
  }
}

TEST(PlannerOffice, ThermalStrategiesGainThermalTermsMiDoesNot) {
  const ExploredOffice& o = office();
  const CandidateSet set = lattice().expand(o.start);
  const std::vector<std::uint8_t> ok(set.candidates.size(), 1);
  const PlanResult mi = makePlanner(Strategy::kMi).plan(*o.map, set, ok);
  const PlanResult mimi = makePlanner(Strategy::kMiMi).plan(*o.map, set, ok);
  const PlanResult cmi = makePlanner(Strategy::kCmiMi).plan(*o.map, set, ok);
  EXPECT_EQ(mi.selection.gain.thermal_mi + mi.selection.gain.m_o_given_z, 0.0);
  // Thermal terms on candidates that see walls (the chosen one may look into the unknown:
  // counted once per cell, a view's thermal bits are small against its ToF bits).
  double mimi_th = 0.0, cmi_th = 0.0;
  for (const CandidateScore& c : mimi.selection.candidates)
    mimi_th = std::max(mimi_th, c.gain.thermal_mi);
  for (const CandidateScore& c : cmi.selection.candidates)
    cmi_th = std::max(cmi_th, c.gain.m_o_given_z + c.gain.m_z_given_o);
  EXPECT_GT(mimi_th, 0.0);
  EXPECT_GT(cmi_th, 0.0);
  for (const CandidateScore& c : mi.selection.candidates)
    EXPECT_EQ(c.gain.thermal_mi + c.gain.m_o_given_z + c.gain.m_z_given_o, 0.0);
}

// The per-view credits of a candidate's score (what plans.csv's predicted_*_flown sum over):
// in time order at the frame times, adding up to the candidate's gain, and without any
// effect on the gains or the choice.
void expectNear(const GainTerms& a, const GainTerms& b, const std::string& what) {
  const double tol = 1e-9 * (1.0 + std::abs(b.occupancy) + std::abs(b.thermal_mi) +
                             std::abs(b.m_z_given_o) + std::abs(b.m_o_given_z));
  EXPECT_NEAR(a.occupancy, b.occupancy, tol) << what;
  EXPECT_NEAR(a.thermal_mi, b.thermal_mi, tol) << what;
  EXPECT_NEAR(a.m_z_given_o, b.m_z_given_o, tol) << what;
  EXPECT_NEAR(a.m_o_given_z, b.m_o_given_z, tol) << what;
}

class ViewCredits : public ::testing::TestWithParam<std::tuple<Strategy, OverlapPolicy>> {};

TEST_P(ViewCredits, AddUpToTheCandidateGainInTimeOrder) {
  const ExploredOffice& o = office();
  PlannerConfig pc;
  pc.strategy = std::get<0>(GetParam());
  pc.overlap = std::get<1>(GetParam());
  pc.view_stride = 3;
  pc.beam_stride = 8;  // coarse: the test is about the bookkeeping, not the gains
  const Planner planner(pc, o.sensors.tof, o.sensors.thermal, o.map->config());
  const CandidateSet set = lattice().expand(o.start);
  const std::vector<std::uint8_t> ok(set.candidates.size(), 1);
  const CandidateViews views = planner.candidateViews(set, ok);
  const Selection s = planner.select(planner.mapView(*o.map), views);
  ASSERT_GE(s.chosen, 0);

  const double rate = o.sensors.tof.rate_hz;
  for (int k = 0; k < s.num_candidates; ++k) {
    const CandidateScore& score = s.candidates[static_cast<std::size_t>(k)];
    ASSERT_TRUE(score.feasible);
    const double duration = views.candidate_duration[static_cast<std::size_t>(k)];
    if (duration * rate >= 1.0) {
      EXPECT_FALSE(score.views.empty()) << k;
    }
    GainTerms sum;
    double previous = 0.0;
    for (const ViewCredit& v : score.views) {
      // A frame time of the candidate, after the previous view, within its duration.
      EXPECT_GT(v.t, previous + 1e-9) << k;
      EXPECT_NEAR(v.t * rate, std::round(v.t * rate), 1e-9) << k;
      EXPECT_LE(v.t, duration + 1e-9) << k;
      previous = v.t;
      sum += v.gain;
    }
    expectNear(sum, score.gain, "candidate " + std::to_string(k));
  }

  // Without view times the same gains and the same choice, and no credits.
  CandidateViews untimed = views;
  untimed.view_time.clear();
  const Selection u = planner.select(planner.mapView(*o.map), untimed);
  EXPECT_EQ(u.chosen, s.chosen);
  EXPECT_EQ(u.rate, s.rate);
  for (int k = 0; k < u.num_candidates; ++k) {
    const CandidateScore& a = u.candidates[static_cast<std::size_t>(k)];
    const CandidateScore& b = s.candidates[static_cast<std::size_t>(k)];
    EXPECT_TRUE(a.views.empty());
    EXPECT_EQ(a.gain.occupancy, b.gain.occupancy);
    EXPECT_EQ(a.gain.thermal_mi, b.gain.thermal_mi);
    EXPECT_EQ(a.gain.m_z_given_o, b.gain.m_z_given_o);
    EXPECT_EQ(a.gain.m_o_given_z, b.gain.m_o_given_z);
  }
}

INSTANTIATE_TEST_SUITE_P(
    StrategiesAndOverlap, ViewCredits,
    ::testing::Combine(::testing::Values(Strategy::kMi, Strategy::kMiMi, Strategy::kCmiMi),
                       ::testing::Values(OverlapPolicy::kSum, OverlapPolicy::kCountOnce)));

}  // namespace
}  // namespace mmx
