// Plan-time feasibility: the inflated-mask check against brute force over every sample and
// every blocked cell, a wall that removes exactly the candidates that cross it (or whose
// committed stop would), altitude bounds, unknown and uncertain space blocking, the rest rule
// for turning in place, backing out of contact, and the re-check of a committed motion.
#include <gtest/gtest.h>

#include <omp.h>
#include "common/wall_frame.hpp"
#include "state_map.hpp"

#include "mmx/common/random.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/escape.hpp"
#include "mmx/planning/feasibility.hpp"

namespace mmx {
namespace {

using TestMap = test::StateMap;

const Vec3 kAxes(0.34, 0.34, 0.1);

const Lattice& lattice(int depth) {
  static const Lattice l1 = [] {
    LatticeConfig c;
    c.depth = 1;
    return Lattice(c);
  }();
  static const Lattice l2 = [] {
    LatticeConfig c;
    c.depth = 2;
    return Lattice(c);
  }();
  return depth == 1 ? l1 : l2;
}

FlatState startAt(const Vec3& p, double yaw) {
  FlatState s;
  s.p = p;
  s.yaw = yaw;
  return s;
}

// Reference, straight from the map's queries: the contact depth of a sample is the minimum
// of sum_i (gap_i / a_i)^2 over every blocked cell (not known free; outside the map too)
// whose box meets the sample's bounding box of the ellipsoid, capped at 1. A path is fine iff
// its samples stay in the altitude band and, from the start's depth on, the depth never
// decreases while below 1 and stays 1 once reached; the first edge's stop continues the walk
// and must end clear. At rest, a path that does not leave the start needs only the true
// ellipsoid plus the tracking bound clear of occupied cells.
template <class Map>
struct Reference {
  const Map& map;
  FeasibilityConfig cfg;
  Vec3 axes, rest_axes;

  double depth(const Vec3& p, const Vec3& a, bool occupied_only) const {
    const GridGeometry& g = map.geometry();
    double best = 1.0;
    const Vec3i lo = g.cellOf(p - a), hi = g.cellOf(p + a);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Vec3i c(x, y, z);
          const bool inside = g.inside(c);
          const bool blocked = occupied_only ? inside && map.occupied(g.index(c))
                                             : !(inside && map.free(g.index(c)));
          if (!blocked) continue;
          const Vec3 clo = g.origin + c.cast<double>() * g.resolution;
          double sum = 0.0;
          for (int k = 0; k < 3; ++k) {
            const double gap = std::max({0.0, clo[k] - p[k], p[k] - (clo[k] + g.resolution)});
            sum += (gap / a[k]) * (gap / a[k]);
          }
          best = std::min(best, sum);
        }
    return best;
  }
  bool walk(const std::vector<Vec3>& path, double& cur, double z_lo, double z_hi) const {
    for (const Vec3& p : path) {
      if (p.z() < z_lo || p.z() > z_hi) return false;
      const double d = depth(p, axes, false);
      if (d >= 1.0) {
        cur = 1.0;
      } else if (cur < 1.0 && d >= cur - 1e-12) {
        cur = d;
      } else {
        return false;
      }
    }
    return true;
  }
  // Per candidate of `set`.
  std::vector<std::uint8_t> candidates(const CandidateSet& set) const {
    const double z_lo = std::min(cfg.z_min, set.origin.z());
    const double z_hi = std::max(cfg.z_max, set.origin.z());
    std::vector<std::uint8_t> ok(set.candidates.size());
    for (size_t c = 0; c < set.candidates.size(); ++c) {
      std::vector<Vec3> path, stop;
      const std::vector<int> chain = set.chain(static_cast<int>(c));
      for (int e : chain) {
        const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
        path.insert(path.end(), set.samples.begin() + edge.sample_begin,
                    set.samples.begin() + edge.sample_end);
      }
      const LatticeEdge& first = set.edges[static_cast<size_t>(chain.front())];
      stop.assign(set.stop_samples.begin() + first.stop_begin,
                  set.stop_samples.begin() + first.stop_end);
      // The chain's first edge, its stop, then the rest of the chain from the first edge's
      // end depth (the stop and the rest are alternatives after the first edge).
      const int n_first = first.sample_end - first.sample_begin;
      std::vector<Vec3> head(path.begin(), path.begin() + n_first);
      std::vector<Vec3> tail(path.begin() + n_first, path.end());
      const bool stays = std::all_of(head.begin(), head.end(), [&](const Vec3& p) {
        return (p - set.origin).squaredNorm() < 1e-12;
      });
      double cur = depth(set.origin, axes, false);
      bool good = stays && set.start_at_rest ? depth(set.origin, rest_axes, true) >= 1.0
                                             : walk(head, cur, z_lo, z_hi);
      double after_first = cur;
      good = good && walk(stop, cur, z_lo, z_hi) && (cur >= 1.0 || (stays && set.start_at_rest));
      good = good && walk(tail, after_first, z_lo, z_hi);
      ok[c] = good;
    }
    return ok;
  }
};

template <class Map>
Reference<Map> referenceFor(const Map& map, const FeasibilityConfig& cfg,
                            const FeasibilityChecker& checker) {
  return {map, cfg, checker.semiAxes(), checker.restAxes()};
}

struct RandomCase {
  double resolution;
  Vec3 axes;
  bool contact;  // an occupied box overlaps the inflated vehicle at the start
};

class RandomMapTest : public ::testing::TestWithParam<RandomCase> {};

TEST_P(RandomMapTest, EqualsBruteForceOnEveryCandidate) {
  const RandomCase& rc = GetParam();
  // 3.6 x 3.6 x 3 m around the start.
  const Vec3 origin(-0.3, -0.3, 0.0);
  const Vec3i dims = (Vec3(3.6, 3.6, 3.0) / rc.resolution).array().round().cast<int>();
  TestMap map(origin, rc.resolution, dims, 1);
  // Random boxes (metric sizes, so the scene is the same at every resolution): 14
  // occupied, 6 unknown, 6 uncertain, 0.1-0.5 m on a side, fixed seed.
  Rng rng(streamSeed(42, 7, 0));
  auto paint = [&](const Vec3& lo, const Vec3& hi, std::uint8_t v) { map.paint(lo, hi, v); };
  auto paintBox = [&](std::uint8_t value) {
    const Vec3 lo(origin.x() + 3.6 * rng.uniform(), origin.y() + 3.6 * rng.uniform(),
                  3.0 * rng.uniform());
    const Vec3 hi =
        lo + Vec3(0.1 + 0.4 * rng.uniform(), 0.1 + 0.4 * rng.uniform(), 0.1 + 0.4 * rng.uniform());
    paint(lo, hi, value);
  };
  for (int k = 0; k < 14; ++k) paintBox(2);
  for (int k = 0; k < 6; ++k) paintBox(0);
  for (int k = 0; k < 6; ++k) paintBox(3);
  const Vec3 start(1.5, 1.5, 1.5);
  // The start's own surroundings clear, except the contact box beside it.
  paint(start - Vec3(0.7, 0.7, 0.45), start + Vec3(0.7, 0.7, 0.45), 1);
  if (rc.contact) paint(start + Vec3(-0.25, 0.2, -0.1), start + Vec3(0.25, 0.6, 0.1), 2);
  FeasibilityConfig cfg;
  cfg.z_min = 0.0;
  const FeasibilityChecker checker(cfg, rc.axes);
  const auto ref = referenceFor(map, cfg, checker);
  std::int64_t exact = 0, feasible = 0, total = 0;
  for (double yaw : {0.0, 0.9, 2.5}) {
    for (double speed : {0.0, 0.25}) {
      FlatState s = startAt(start, yaw);
      s.v = speed * Vec3(std::cos(yaw), std::sin(yaw), 0.0);
      // Depth 2 for one heading (children of static and backing-out edges), 1 for the rest.
      const CandidateSet set = lattice(yaw == 0.0 ? 2 : 1).expand(s);
      const FeasibilityResult r = checker.check(map, set);
      const std::vector<std::uint8_t> expected = ref.candidates(set);
      ASSERT_EQ(r.candidate_ok.size(), expected.size());
      for (size_t c = 0; c < expected.size(); ++c)
        EXPECT_EQ(r.candidate_ok[c], expected[c]) << "candidate " << c << " yaw " << yaw;
      EXPECT_EQ(r.start_depth < 1.0, rc.contact);
      exact += r.exact_tests;
      total += static_cast<std::int64_t>(expected.size());
      for (auto ok : expected) feasible += ok;
    }
  }
  // Non-trivial: both outcomes occur and the exact path was exercised.
  EXPECT_GT(exact, 0);
  EXPECT_GT(feasible, 0);
  EXPECT_LT(feasible, total);
}

INSTANTIATE_TEST_SUITE_P(Sizes, RandomMapTest,
                         ::testing::Values(RandomCase{0.1, kAxes, false},
                                           RandomCase{0.1, kAxes, true},
                                           RandomCase{0.05, kAxes, false},
                                           RandomCase{0.2, Vec3(0.25, 0.25, 0.25), false},
                                           RandomCase{0.15, Vec3(0.3, 0.3, 0.15), true}));

// A wall of occupied cells across the whole map at x in [x_w, x_w + res): exactly the
// candidates whose path, or the stop after their first edge, comes within the inflated
// vehicle's radius of it disappear.
class WallTest : public ::testing::TestWithParam<double> {};

TEST_P(WallTest, WallRemovesExactlyTheCandidatesThatCrossIt) {
  const double res = GetParam();
  // Large enough that no path's inflated volume leaves the map (outside blocks).
  const Vec3 origin(-2.0, -3.0, -1.5);
  const Vec3i dims = (Vec3(6.0, 6.0, 6.0) / res).array().round().cast<int>();
  TestMap map(origin, res, dims, 1);
  const int wall_x = static_cast<int>(std::lround((1.2 - origin.x()) / res));
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      map.state[static_cast<size_t>(map.g.index(wall_x, y, z))] = 2;
  const double x_lo = origin.x() + wall_x * res, x_hi = x_lo + res;

  FeasibilityConfig cfg;  // altitude bounds out of the way
  cfg.z_min = -10.0;
  cfg.z_max = 10.0;
  const FeasibilityChecker checker(cfg, kAxes);
  const double a = checker.semiAxes().x();
  const CandidateSet set = lattice(2).expand(startAt(Vec3(0.0, 0.0, 1.5), 0.0));
  const FeasibilityResult r = checker.check(map, set);

  // Expected, from the wall's geometry alone: a path is removed iff one of its samples, or
  // of its first edge's stop, is within the inflated radius (in x) of the slab.
  int removed = 0, beyond = 0, by_stop = 0;
  auto near = [&](const Vec3& p) { return std::max({0.0, x_lo - p.x(), p.x() - x_hi}) < a; };
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    bool crosses = false, ends_beyond = false, stop_crosses = false;
    const std::vector<int> chain = set.chain(static_cast<int>(c));
    for (int e : chain) {
      const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
      for (int s = edge.sample_begin; s < edge.sample_end; ++s) {
        crosses = crosses || near(set.samples[static_cast<size_t>(s)]);
        ends_beyond = ends_beyond || set.samples[static_cast<size_t>(s)].x() > x_hi;
      }
    }
    const LatticeEdge& first = set.edges[static_cast<size_t>(chain.front())];
    for (int s = first.stop_begin; s < first.stop_end; ++s)
      stop_crosses = stop_crosses || near(set.stop_samples[static_cast<size_t>(s)]);
    const bool out = crosses || stop_crosses;
    EXPECT_EQ(r.candidate_ok[c], out ? 0 : 1) << "candidate " << c;
    if (ends_beyond) {
      EXPECT_TRUE(crosses);
    }
    removed += out;
    beyond += ends_beyond;
    by_stop += stop_crosses && !crosses;
  }
  EXPECT_GT(removed, 0);
  EXPECT_GT(beyond, 0);
  EXPECT_GT(by_stop, 0);  // some candidates are clear themselves but could not stop
  EXPECT_LT(removed, static_cast<int>(set.candidates.size()) - 1);
  EXPECT_EQ(r.num_feasible, static_cast<int>(set.candidates.size()) - removed);

  // Without the wall nothing is removed.
  TestMap empty(origin, res, dims, 1);
  const FeasibilityResult r0 = checker.check(empty, set);
  EXPECT_EQ(r0.num_feasible, static_cast<int>(set.candidates.size()));
}

INSTANTIATE_TEST_SUITE_P(Resolutions, WallTest, ::testing::Values(0.05, 0.1, 0.2));

TEST(Feasibility, AltitudeBoundsRemoveExactlyThePathsThatLeaveThem) {
  TestMap map(Vec3(-3, -3, -1), 0.1, Vec3i(60, 60, 50), 1);
  FeasibilityConfig cfg;  // z in [0.33, 3.0]
  const FeasibilityChecker checker(cfg, kAxes);
  const CandidateSet set = lattice(2).expand(startAt(Vec3(0.0, 0.0, 0.9), 0.3));
  const FeasibilityResult r = checker.check(map, set);
  int removed = 0;
  for (size_t c = 0; c + 1 < set.candidates.size(); ++c) {
    bool leaves = false;
    for (int e : set.chain(static_cast<int>(c))) {
      const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
      for (int s = edge.sample_begin; s < edge.sample_end; ++s) {
        const double z = set.samples[static_cast<size_t>(s)].z();
        leaves = leaves || z < cfg.z_min || z > cfg.z_max;
      }
    }
    EXPECT_EQ(r.candidate_ok[c], leaves ? 0 : 1);
    // Ending at 0.9 - 0.75 = 0.15 m or lower is out; ending at the start height or above
    // (and never below it by the smooth profiles of Table I) is in.
    if (set.edges[static_cast<size_t>(set.candidates[c].end_edge)].end_p.z() < cfg.z_min) {
      EXPECT_TRUE(leaves);
    }
    removed += leaves;
  }
  EXPECT_GT(removed, 0);
}

TEST(Feasibility, UnknownAndUncertainSpaceBlock) {
  for (std::uint8_t fill : {0, 3}) {  // all unknown; all observed but uncertain
    TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), fill);
    const CandidateSet set = lattice(1).expand(startAt(Vec3(0.0, 0.0, 1.5), 0.0));
    const FeasibilityResult r = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, set);
    // At rest only what keeps the vehicle where it is remains: the turns on the spot (yaw
    // -pi/2, -pi/4, pi/4, pi/2) and hover; nothing translates.
    EXPECT_EQ(r.num_feasible, 5);
    EXPECT_EQ(r.num_moves, 0);
    EXPECT_EQ(r.candidate_ok[static_cast<size_t>(set.hover_candidate)], 1);
    for (size_t c = 0; c < set.candidates.size(); ++c)
      if (r.candidate_ok[c]) {
        EXPECT_FALSE(set.translates(static_cast<int>(c), 1e-9));
      }
    // Moving, even the stop is a translation into unknown space: nothing is feasible, and
    // the runner falls back on its committed motion.
    FlatState moving = startAt(Vec3(0.05, 0.0, 1.5), 0.0);
    moving.v = Vec3(0.25, 0.0, 0.0);
    const CandidateSet set2 = lattice(1).expand(moving);
    const FeasibilityResult r2 = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, set2);
    EXPECT_EQ(r2.num_feasible, 0);
  }
}

TEST(Feasibility, StopAndHoverIsCheckedLikeAnyOther) {
  // In solid rock nothing is feasible, hover included, at rest or moving.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 2);
  for (int speed = 0; speed < 2; ++speed) {
    FlatState s = startAt(Vec3(0.0, 0.0, 1.5), 1.0);
    s.v = 0.25 * speed * Vec3(std::cos(1.0), std::sin(1.0), 0.0);
    const CandidateSet set = lattice(2).expand(s);
    const FeasibilityResult r = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, set);
    EXPECT_TRUE(set.candidates.back().hover);
    EXPECT_EQ(r.num_feasible, 0);
  }
  // Moving at 0.8 m/s towards a wall whose inflated face is 0.3 m ahead: the stop from here
  // coasts farther than that, so hover is not a candidate; at rest it is.
  TestMap open(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  for (int z = 0; z < 35; ++z)
    for (int y = 0; y < 60; ++y) open.state[static_cast<size_t>(open.g.index(37, y, z))] = 2;
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  const double face = 0.7 - checker.semiAxes().x();  // cells x in [0.7, 0.8)
  FlatState fast = startAt(Vec3(face - 0.3, 0.0, 1.5), 0.0);
  fast.v = Vec3(0.8, 0.0, 0.0);
  const CandidateSet set = lattice(1).expand(fast);
  const FeasibilityResult r = checker.check(open, set);
  const LatticeEdge& stop = set.edges[static_cast<size_t>(set.candidates.back().end_edge)];
  EXPECT_GT(stop.end_p.x(), face);  // the stop itself would end in the wall
  EXPECT_EQ(r.candidate_ok.back(), 0);
  const CandidateSet rest = lattice(1).expand(startAt(Vec3(face - 0.3, 0.0, 1.5), 0.0));
  EXPECT_EQ(checker.check(open, rest).candidate_ok.back(), 1);
}

TEST(Feasibility, AtRestTurningInPlaceNeedsOnlyTheTrueVolumeClear) {
  // Unknown cells 0.4 m beside the vehicle: inside the inflated radius (0.42), outside the true
  // one plus the tracking bound (0.37). Turning in place is allowed (the ellipsoid is
  // symmetric about z: the volume does not change); an occupied cell there still does not
  // block it, one inside the true volume does.
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  for (std::uint8_t beside : {0, 2}) {
    TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
    for (int z = 0; z < 35; ++z) map.state[static_cast<size_t>(map.g.index(34, 30, z))] = beside;
    const CandidateSet set = lattice(1).expand(startAt(Vec3(0.0, 0.05, 1.55), 0.0));
    const FeasibilityResult r = checker.check(map, set);
    int turns = 0;
    for (size_t c = 0; c < set.candidates.size(); ++c)
      if (r.candidate_ok[c] && !set.translates(static_cast<int>(c), 1e-9)) ++turns;
    EXPECT_EQ(turns, 5) << "state " << int(beside);  // 4 turns + hover
    EXPECT_LT(r.start_depth, 1.0);
  }
  TestMap inside(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  for (int z = 0; z < 35; ++z) inside.state[static_cast<size_t>(inside.g.index(33, 30, z))] = 2;
  const CandidateSet set = lattice(1).expand(startAt(Vec3(0.0, 0.05, 1.55), 0.0));
  const FeasibilityResult r = checker.check(inside, set);
  for (size_t c = 0; c < set.candidates.size(); ++c)
    if (!set.translates(static_cast<int>(c), 1e-9)) {
      EXPECT_EQ(r.candidate_ok[c], 0);
    }
}

TEST(Feasibility, BackingOutOfContactIsPossibleAndOnlyThat) {
  // A wall in the cells x in [0.3, 0.4): the inflated vehicle (radius 0.42) at the origin
  // overlaps them by 12 cm, as after a new observation next to a wall. Moving away from the
  // wall stays possible; moving into it or along it (never getting clear) does not.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);  // free
  for (int z = 0; z < 35; ++z)
    for (int y = 0; y < 60; ++y)
      map.state[static_cast<size_t>(map.g.index(33, y, z))] = 2;  // cells x in [0.3, 0.4)
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  // Facing away from the wall (the lattice only moves forward and sideways), and facing it.
  const CandidateSet away_set = lattice(1).expand(startAt(Vec3(0.0, 0.0, 1.5), kPi));
  const FeasibilityResult r = checker.check(map, away_set);
  EXPECT_LT(r.start_depth, 1.0);
  const CandidateSet facing = lattice(1).expand(startAt(Vec3(0.0, 0.0, 1.5), 0.0));
  const FeasibilityResult rf = checker.check(map, facing);
  for (std::size_t k = 0; k + 1 < facing.candidates.size(); ++k) {
    const Vec3 end = facing.edges[static_cast<size_t>(facing.candidates[k].end_edge)].end_p;
    if (end.x() > 0.1 || (std::abs(end.x()) < 1e-9 && end.norm() > 0.1)) {
      EXPECT_FALSE(rf.candidate_ok[k]) << "candidate " << k << " into or along the wall";
    }
  }
  int away = 0, into = 0;
  for (std::size_t k = 0; k + 1 < away_set.candidates.size(); ++k) {
    const Vec3 end = away_set.edges[static_cast<size_t>(away_set.candidates[k].end_edge)].end_p;
    if (away_set.translates(static_cast<int>(k)) && r.candidate_ok[k]) {
      EXPECT_LT(end.x(), -0.1) << "candidate " << k;
      ++away;
    }
    if (r.candidate_ok[k] && end.x() > 0.1) ++into;
  }
  EXPECT_GT(away, 0);
  EXPECT_EQ(into, 0);
  EXPECT_GT(r.num_moves, 0);
}

TEST(Feasibility, ACommittedMotionIsReCheckedAgainstTheNewMap) {
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  std::vector<Vec3> path;
  for (int k = 0; k <= 30; ++k) path.push_back(Vec3(0.05 * k, 0.05, 1.55));
  EXPECT_TRUE(checker.pathClear(map, path, false));
  // A cell turns uncertain 1 m ahead, beside the path: blocked.
  map.state[static_cast<size_t>(map.g.index(40, 33, 15))] = 3;
  EXPECT_FALSE(checker.pathClear(map, path, false));
  // Hovering at rest in the same place (all samples equal) only needs the true volume clear
  // of occupied cells: the uncertain cell 0.35 m beside it does not end the hover.
  map.state[static_cast<size_t>(map.g.index(30, 33, 15))] = 3;  // x in [0, 0.1), y [0.3, 0.4)
  const std::vector<Vec3> hover(5, Vec3(0.05, 0.05, 1.55));
  EXPECT_FALSE(checker.pathClear(map, hover, false));
  EXPECT_TRUE(checker.pathClear(map, hover, true));
  map.state[static_cast<size_t>(map.g.index(30, 33, 15))] = 2;
  EXPECT_FALSE(checker.pathClear(map, hover, true));
}

TEST(Feasibility, AStopFromWithinKeepMarginMayNotComeNearer) {
  // A return 0.30 m beside the vehicle (y in [0.3, 0.4)) puts it within the kept ellipsoid
  // (0.34 + 0.03 = 0.37 m at keep_margin 0): no stop from here can end clear (kKeep), but one
  // that keeps its distance or backs off is checked by kNoNearer; one towards the cell is not.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  FeasibilityConfig config;
  config.keep_margin = 0.0;
  const FeasibilityChecker checker(config, kAxes);
  map.state[static_cast<size_t>(map.g.index(30, 33, 15))] = 2;
  const Vec3 p(0.05, 0.0, 1.55);
  const std::vector<Vec3> stay(5, p);
  auto line = [&](const Vec3& step) {
    std::vector<Vec3> s;
    for (int k = 0; k <= 5; ++k) s.push_back(p + k * step);
    return s;
  };
  const std::vector<Vec3> back = line(Vec3(0.0, -0.01, 0.0));   // 5 cm away, still within
  const std::vector<Vec3> toward = line(Vec3(0.0, 0.01, 0.0));  // 5 cm nearer
  const std::vector<Vec3> along = line(Vec3(0.01, 0.0, 0.0));   // beside the cell, level
  EXPECT_FALSE(checker.pathClear(map, stay, false, Margin::kKeep));
  EXPECT_FALSE(checker.pathClear(map, back, false, Margin::kKeep));
  EXPECT_TRUE(checker.pathClear(map, stay, false, Margin::kNoNearer));
  EXPECT_TRUE(checker.pathClear(map, back, false, Margin::kNoNearer));
  EXPECT_FALSE(checker.pathClear(map, toward, false, Margin::kNoNearer));
  // Along the cell's face the distance stays 0.30 m while over it, then grows: not nearer.
  EXPECT_TRUE(checker.pathClear(map, along, false, Margin::kNoNearer));
  // Away from the cell but into another one: nearer to that one.
  map.state[static_cast<size_t>(map.g.index(30, 26, 15))] = 3;  // y in [-0.4, -0.3)
  EXPECT_FALSE(checker.pathClear(map, back, false, Margin::kNoNearer));
  EXPECT_TRUE(checker.pathClear(map, stay, false, Margin::kNoNearer));
  // Clear at the start: the kKeep rule (clear all the way).
  map.state[static_cast<size_t>(map.g.index(30, 33, 15))] = 1;
  map.state[static_cast<size_t>(map.g.index(30, 26, 15))] = 1;
  EXPECT_TRUE(checker.pathClear(map, toward, false, Margin::kNoNearer));
  map.state[static_cast<size_t>(map.g.index(30, 37, 15))] = 2;  // y in [0.7, 0.8): 0.65 m
  EXPECT_TRUE(checker.pathClear(map, toward, false, Margin::kNoNearer));
  map.state[static_cast<size_t>(map.g.index(30, 34, 15))] = 2;  // y in [0.4, 0.5): reached
  EXPECT_FALSE(checker.pathClear(map, toward, false, Margin::kNoNearer));
}

TEST(Feasibility, ACommittedMotionIsKeptWhileItKeepsKeepMarginToBlockedCells) {
  // A cell turning blocked 0.40 m beside the path lies inside the ellipsoid new plans are
  // checked with (0.34 + 0.05 + 0.03 = 0.42 m) but outside the one a committed motion is kept
  // with at keep_margin 0.02 (0.39 m); at keep_margin 0.04 (0.41 m) it ends the motion too.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  FeasibilityConfig config;
  config.keep_margin = 0.02;
  const FeasibilityChecker checker(config, kAxes);
  EXPECT_NEAR(checker.keepAxes().x(), 0.39, 1e-12);
  EXPECT_NEAR(checker.keepAxes().z(), 0.15, 1e-12);
  std::vector<Vec3> path;
  for (int k = 0; k <= 30; ++k) path.push_back(Vec3(0.05 * k, 0.0, 1.55));
  EXPECT_TRUE(checker.pathClear(map, path, false, Margin::kPlan));
  EXPECT_TRUE(checker.pathClear(map, path, false, Margin::kKeep));
  map.state[static_cast<size_t>(map.g.index(40, 34, 15))] = 3;  // x [1, 1.1), y [0.4, 0.5)
  EXPECT_FALSE(checker.pathClear(map, path, false, Margin::kPlan));
  EXPECT_TRUE(checker.pathClear(map, path, false, Margin::kKeep));
  config.keep_margin = 0.04;
  EXPECT_FALSE(FeasibilityChecker(config, kAxes).pathClear(map, path, false, Margin::kKeep));
  // Nearer than the kept ellipsoid (0.30 m beside the path, and on it): neither margin flies
  // through, whatever the cell's state.
  config.keep_margin = 0.0;
  const FeasibilityChecker no_keep(config, kAxes);
  EXPECT_TRUE(no_keep.pathClear(map, path, false, Margin::kKeep));
  map.state[static_cast<size_t>(map.g.index(43, 33, 15))] = 3;  // x [1.3, 1.4), y [0.3, 0.4)
  EXPECT_FALSE(no_keep.pathClear(map, path, false, Margin::kKeep));
  EXPECT_FALSE(no_keep.pathClear(map, path, false, Margin::kPlan));
  map.state[static_cast<size_t>(map.g.index(43, 33, 15))] = 1;
  map.state[static_cast<size_t>(map.g.index(35, 30, 15))] = 2;  // on the path, occupied
  EXPECT_FALSE(no_keep.pathClear(map, path, false, Margin::kKeep));
  EXPECT_FALSE(no_keep.pathClear(map, path, false, Margin::kPlan));
}

// FeasibilityConfig::hit_keep: free cells that have held a return keep the keep ellipsoid
// out of the blind root edges (and their stops) of new plans, as blocked cells at
// keep_margin would, and so each such committed motion stays flyable (Margin::kKeep) when
// they turn blocked; without the rule some do not. Root edges not marked blind, and every
// deeper edge, keep the map's rule.
TEST(Feasibility, CellsThatHeldAReturnKeepTheKeepEllipsoidOutOfBlindMotions) {
  const Vec3 origin(-2.0, -3.0, -1.5);
  const Vec3i dims(60, 60, 60);
  TestMap hit_wall(origin, 0.1, dims, 1), blocked_wall(origin, 0.1, dims, 1);
  hit_wall.hit.assign(hit_wall.state.size(), 0);
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y) {
      const auto i = static_cast<size_t>(hit_wall.g.index(26, y, z));  // x in [0.6, 0.7)
      hit_wall.hit[i] = 1;
      blocked_wall.state[i] = 3;
    }
  FeasibilityConfig cfg;
  cfg.z_min = -10.0;
  cfg.z_max = 10.0;
  cfg.hit_keep = false;
  const CandidateSet set = lattice(2).expand(startAt(Vec3(0.0, 0.0, 1.5), 0.0));
  const size_t n_edges = set.edges.size();
  std::vector<std::uint8_t> all_blind(n_edges, 0), none_blind(n_edges, 0);
  for (size_t e = 0; e < n_edges; ++e) all_blind[e] = set.edges[e].parent < 0;
  const FeasibilityChecker plain(cfg, kAxes);
  const FeasibilityResult off = plain.check(hit_wall, set, all_blind);
  EXPECT_EQ(off.num_feasible, static_cast<int>(set.candidates.size()));
  FeasibilityConfig keep_only = cfg;
  keep_only.safety_margin = keep_only.keep_margin;
  const FeasibilityResult at_keep = FeasibilityChecker(keep_only, kAxes).check(blocked_wall, set);
  cfg.hit_keep = true;
  const FeasibilityChecker checker(cfg, kAxes);
  const FeasibilityResult on = checker.check(hit_wall, set, all_blind);
  EXPECT_EQ(checker.check(hit_wall, set, none_blind).candidate_ok, off.candidate_ok);
  EXPECT_EQ(checker.check(hit_wall, set).candidate_ok, off.candidate_ok);
  auto rootOf = [&](size_t c) {
    int root = set.candidates[c].end_edge;
    while (set.edges[static_cast<size_t>(root)].parent >= 0)
      root = set.edges[static_cast<size_t>(root)].parent;
    return static_cast<size_t>(root);
  };
  // The committed motion (a root edge and its stop) of a candidate, re-checked once the
  // wall's cells are blocked.
  auto committed = [&](size_t e) {
    const LatticeEdge& edge = set.edges[e];
    std::vector<Vec3> path(set.samples.begin() + edge.sample_begin,
                           set.samples.begin() + edge.sample_end);
    path.insert(path.end(), set.stop_samples.begin() + edge.stop_begin,
                set.stop_samples.begin() + edge.stop_end);
    return path;
  };
  int lost_off = 0, lost_on = 0;
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    const size_t root = rootOf(c);
    EXPECT_EQ(on.candidate_ok[c], at_keep.edge_ok[root] && at_keep.stop_ok[root]) << c;
    const bool kept = checker.pathClear(blocked_wall, committed(root), false, Margin::kKeep);
    lost_off += off.candidate_ok[c] && !kept;
    lost_on += on.candidate_ok[c] && !kept;
  }
  EXPECT_LT(on.num_feasible, off.num_feasible);
  EXPECT_GT(on.num_feasible, 0);
  EXPECT_GT(lost_off, 0);
  EXPECT_EQ(lost_on, 0);

  // A path towards the wall, ending 0.30 m from it (within the keep ellipsoid): refused where
  // it moves blind, flown where it does not; backing out from there is allowed.
  std::vector<Vec3> toward, away;
  for (int k = 0; k <= 20; ++k) toward.push_back(Vec3(-0.7 + 0.05 * k, 0.0, 1.5));
  away.assign(toward.rbegin(), toward.rend());
  LocalBlockedGrid local = checker.localBox(hit_wall.geometry(), toward.front(), toward, {});
  FeasibilityChecker::fill(hit_wall, local);
  const LocalBlockedGrid hits = FeasibilityChecker::hitCells(hit_wall, local);
  const std::vector<std::uint8_t> blind(toward.size(), 1), seen(toward.size(), 0);
  EXPECT_FALSE(checker.blindClearLocal(hits, toward, blind));
  EXPECT_TRUE(checker.blindClearLocal(hits, toward, seen));
  EXPECT_TRUE(checker.blindClearLocal(hits, away, blind));
  // Re-checks of committed motions keep the map's rule: the hit cells do not block them.
  EXPECT_TRUE(checker.pathClear(hit_wall, toward, false, Margin::kKeep));
}

// Blind motion (FeasibilityConfig::hit_keep): a piece is blind where it moves faster than
// the threshold in a body direction the camera does not see; blindSamples marks the samples
// of pathSamples, one for one.
TEST(Feasibility, BlindMotionIsWhereTheCameraDoesNotLook) {
  const SeenDirection ahead = [](const Vec3& d) { return d.x() > 0.8; };
  MotionLimits limits;
  // Forward along x, then sideways along y, at yaw 0, from rest to rest.
  const Trajectory path = restToRestPath(
      {Vec3(0.0, 0.0, 1.0), Vec3(1.0, 0.0, 1.0), Vec3(1.0, 1.0, 1.0)}, 0.0, limits, 0.5);
  ASSERT_GE(path.pieces().size(), 2u);
  EXPECT_FALSE(movesBlind(path.pieces()[0], 0.05, ahead));
  EXPECT_TRUE(movesBlind(path.pieces()[1], 0.05, ahead));
  EXPECT_FALSE(movesBlind(path.pieces()[1], 10.0, ahead));  // never that fast
  const std::vector<Vec3> samples = pathSamples(path, 0.0, 0.05, 1.0);
  const std::vector<std::uint8_t> blind = blindSamples(path, 0.0, 0.05, 1.0, 0.05, ahead);
  ASSERT_EQ(blind.size(), samples.size());
  int n_blind = 0;
  for (size_t k = 0; k < samples.size(); ++k) {
    n_blind += blind[k];
    // Only the sideways leg, away from its ends at rest.
    if (blind[k]) {
      EXPECT_TRUE(samples[k].y() > 1e-3 && samples[k].y() < 1.0 - 1e-3) << k;
    }
    if (samples[k].x() < 1.0 - 1e-3) {
      EXPECT_FALSE(blind[k]) << k;
    }
  }
  EXPECT_GT(n_blind, 5);
}

TEST(Feasibility, SamplesAreDenseEnough) {
  const Lattice& l = lattice(2);
  const CandidateSet set = l.expand(startAt(Vec3(1, 2, 1.5), -0.4));
  for (const LatticeEdge& e : set.edges) {
    // Consecutive samples (including the parent's last point) at most sample_spacing apart.
    Vec3 prev = e.parent < 0 ? set.samples[static_cast<size_t>(e.sample_begin)]
                             : set.samples[static_cast<size_t>(
                                   set.edges[static_cast<size_t>(e.parent)].sample_end - 1)];
    EXPECT_LT((prev - e.piece.sample(0.0).p).norm(), 1e-9);
    for (int s = e.sample_begin; s < e.sample_end; ++s) {
      const Vec3& p = set.samples[static_cast<size_t>(s)];
      EXPECT_LE((p - prev).norm(), l.config().sample_spacing * 1.001);
      prev = p;
    }
    EXPECT_LT((prev - e.piece.sample(e.duration).p).norm(), 1e-9);
  }
}

TEST(Feasibility, SameResultWithOneOrTwoThreads) {
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  Rng rng(streamSeed(5, 5, 5));
  for (auto& s : map.state) s = rng.uniform() < 2e-4 ? 2 : 1;
  FeasibilityConfig cfg;
  const FeasibilityChecker checker(cfg, kAxes);
  const CandidateSet set = lattice(2).expand(startAt(Vec3(0.2, -0.1, 1.5), 0.5));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const FeasibilityResult one = checker.check(map, set);
  omp_set_num_threads(2);
  const FeasibilityResult two = checker.check(map, set);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.edge_ok, two.edge_ok);
  EXPECT_EQ(one.candidate_ok, two.candidate_ok);
  EXPECT_EQ(one.exact_tests, two.exact_tests);
  EXPECT_GT(one.num_feasible, 1);
}

// The real map: ToF frames of a wall 2 m ahead integrated into a VoxelMap; the check on it
// equals brute force over its occupied (and unknown) cells.
TEST(Feasibility, VoxelMapWallSeenByTheToFCamera) {
  MapConfig mc;
  VoxelMap map(mc, Vec3(-1.0, -2.5, 0.0), Vec3(4.0, 2.5, 3.0));
  const CameraConfig cam = CameraConfig::tofDefaults();
  const double wall_x = 2.0;
  // A turn on the spot: eight frames 45 deg apart; beams that miss the wall clear free space
  // up to the maximum range (NoReturn::kClear).
  for (int k = 0; k < 8; ++k) {
    const CameraFrame frame =
        test::wallFrame(cam, poseFromXyzYaw(Vec3(0.0, 0.0, 1.5), k * kPi / 4), wall_x, k);
    map.integrate(frame, nullptr);
  }

  // The take-off volume known free, as the runner marks it.
  map.markFree(Vec3(0.0, 0.0, 1.5), Vec3(0.6, 0.6, 0.35), VoxelMap::FreeCells::kOverlapping);
  const FlatState start = startAt(Vec3(0.0, 0.0, 1.5), 0.0);
  const CandidateSet set = lattice(2).expand(start);
  const FeasibilityConfig cfg;
  const FeasibilityChecker checker(cfg, kAxes);
  const FeasibilityResult r = checker.check(map, set);
  const std::vector<std::uint8_t> ref = referenceFor(map, cfg, checker).candidates(set);
  for (size_t c = 0; c < ref.size(); ++c) ASSERT_EQ(r.candidate_ok[c], ref[c]) << "candidate " << c;
  // The wall and the unseen space remove candidates, and some moves remain.
  EXPECT_LT(r.num_feasible, static_cast<int>(set.candidates.size()));
  EXPECT_GT(r.num_moves, 0);
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

TEST(Feasibility, BelowTheAltitudeBandTheVehicleCanClimbBack) {
  // The vehicle at z = 0.27, below z_min = 0.33 (a stop from a descent overshot): candidates
  // that do not go lower stay feasible; the band is not widened when it starts inside.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  const CandidateSet low = lattice(1).expand(startAt(Vec3(0.0, 0.0, 0.27), 0.0));
  const FeasibilityResult r = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, low);
  int up = 0;
  for (std::size_t k = 0; k + 1 < low.candidates.size(); ++k) {
    const Vec3 end = low.edges[static_cast<size_t>(low.candidates[k].end_edge)].end_p;
    if (end.z() < 0.27 - 1e-6) {
      EXPECT_FALSE(r.candidate_ok[k]) << "candidate " << k;
    }
    if (end.z() > 0.5 && r.candidate_ok[k]) ++up;
  }
  EXPECT_GT(up, 0);
  const CandidateSet mid = lattice(1).expand(startAt(Vec3(0.0, 0.0, 0.5), 0.0));
  const FeasibilityResult rm = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, mid);
  for (std::size_t k = 0; k + 1 < mid.candidates.size(); ++k) {
    const Vec3 end = mid.edges[static_cast<size_t>(mid.candidates[k].end_edge)].end_p;
    if (end.z() < 0.33) {
      EXPECT_FALSE(rm.candidate_ok[k]) << "candidate " << k;
    }
  }
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

TEST(Feasibility, TouchingAFaceIsTheExactBoundary) {
  // Unknown cells (blocked) in the layer z in [0.9, 1.0), known free above: level moves are
  // feasible exactly when the inflated ellipsoid stays above the layer's top face, with no
  // tolerance either way (touching the face is not overlapping the cell).
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) map.state[static_cast<size_t>(map.g.index(x, y, 9))] = 0;
  const FeasibilityChecker checker(FeasibilityConfig{}, kAxes);
  auto level = [&](double z) {
    const CandidateSet set = lattice(1).expand(startAt(Vec3(0.05, 0.05, z), 0.0));
    const FeasibilityResult r = checker.check(map, set);
    int n = 0;
    for (std::size_t k = 0; k + 1 < set.candidates.size(); ++k) {
      const Vec3 end = set.edges[static_cast<size_t>(set.candidates[k].end_edge)].end_p;
      if (std::abs(end.z() - z) < 1e-6 && end.x() > 0.5) n += r.candidate_ok[k];
    }
    return n;
  };
  const double h = checker.semiAxes().z();
  EXPECT_GT(level(1.0 + h + 1e-6), 0);
  EXPECT_EQ(level(1.0 + h - 1e-6), 0);
}

TEST(Feasibility, ACandidateEndingAtSpeedMustBeAbleToStop) {
  // A wall 0.75 + 0.39 + 0.06 m ahead: the straight forward primitive to x = 0.75 clears it
  // at rest, but ending at 0.25 m/s it would coast 0.125 m into it.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  for (int z = 0; z < 35; ++z)
    for (int y = 0; y < 60; ++y) map.state[static_cast<size_t>(map.g.index(42, y, z))] = 2;
  const CandidateSet set = lattice(1).expand(startAt(Vec3(0.0, 0.05, 1.55), 0.0));
  FeasibilityConfig bare;  // the true ellipsoid alone, for the geometry above
  bare.safety_margin = 0.0;
  bare.tracking_bound = 0.0;
  const FeasibilityChecker checker(bare, kAxes);
  const FeasibilityResult with = checker.check(map, set);
  int rest = 0, moving = 0;
  for (std::size_t k = 0; k + 1 < set.candidates.size(); ++k) {
    const LatticeEdge& e = set.edges[static_cast<size_t>(set.candidates[k].end_edge)];
    const FlatState end = e.piece.sample(e.duration);
    if (std::abs(end.p.x() - 0.75) > 1e-6 || std::abs(end.p.y() - 0.05) > 1e-6 ||
        std::abs(end.p.z() - 1.55) > 1e-6 || std::abs(end.yaw) > 1e-6)
      continue;
    if (end.v.norm() < 1e-9) {
      EXPECT_TRUE(with.candidate_ok[k]);
      ++rest;
    } else {
      // The edge itself is clear; its stop is not.
      EXPECT_TRUE(with.edge_ok[static_cast<size_t>(set.candidates[k].end_edge)]);
      EXPECT_FALSE(with.stop_ok[static_cast<size_t>(set.candidates[k].end_edge)]);
      EXPECT_FALSE(with.candidate_ok[k]);
      ++moving;
    }
  }
  EXPECT_EQ(rest, 1);
  EXPECT_EQ(moving, 1);
}

}  // namespace
}  // namespace mmx
