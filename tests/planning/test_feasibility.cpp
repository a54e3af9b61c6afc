// Plan-time feasibility: the inflated-mask check against brute force over every sample and
// every blocked cell, a wall that removes exactly the candidates that cross it, altitude
// bounds, unknown space, and the stop-and-hover candidate that always remains.
#include <gtest/gtest.h>
#include <omp.h>

#include "mmx/common/random.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/feasibility.hpp"

namespace mmx {
namespace {

// A map with a cell-state array we control: 0 unknown, 1 free, 2 occupied.
struct TestMap {
  GridGeometry g;
  std::vector<std::uint8_t> state;
  TestMap(const Vec3& origin, double res, const Vec3i& dims, std::uint8_t fill)
      : g(origin, res, dims), state(static_cast<size_t>(g.numCells()), fill) {}
  const GridGeometry& geometry() const { return g; }
  bool known(std::int64_t i) const { return state[static_cast<size_t>(i)] != 0; }
  bool occupied(std::int64_t i) const { return state[static_cast<size_t>(i)] == 2; }
};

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

// Reference: every sample against every cell whose box meets the sample's bounding box of
// the ellipsoid (no cell farther away can be within reach), straight from the map's
// queries; cells outside the map count as unknown. Unknown cells that overlap the
// vehicle's ellipsoid at the start are free (the vehicle is there).
template <class Map>
std::vector<std::uint8_t> referenceEdges(const Map& map, const FeasibilityConfig& cfg,
                                         const Vec3& axes, const CandidateSet& set) {
  const GridGeometry& g = map.geometry();
  auto gapSum = [&](const Vec3i& c, const Vec3& p) {
    const Vec3 lo = g.origin + c.cast<double>() * g.resolution;
    double sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double gap = std::max({0.0, lo[k] - p[k], p[k] - (lo[k] + g.resolution)});
      sum += (gap / axes[k]) * (gap / axes[k]);
    }
    return sum;
  };
  auto collides = [&](const Vec3& p) {
    const Vec3i lo = g.cellOf(p - axes), hi = g.cellOf(p + axes);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Vec3i c(x, y, z);
          bool blocked;
          if (g.inside(c)) {
            const std::int64_t i = g.index(c);
            blocked = map.occupied(i) ||
                      (cfg.unknown_is_blocked && !map.known(i) && gapSum(c, set.origin) >= 1.0);
          } else {
            blocked = cfg.unknown_is_blocked && gapSum(c, set.origin) >= 1.0;
          }
          if (blocked && gapSum(c, p) < 1.0) return true;
        }
    return false;
  };
  // Own samples of each edge, inherited from the parent.
  std::vector<std::uint8_t> ok(set.edges.size());
  for (size_t e = 0; e < set.edges.size(); ++e) {
    const LatticeEdge& edge = set.edges[e];
    bool own = true;
    for (int s = edge.sample_begin; s < edge.sample_end && own; ++s) {
      const Vec3& p = set.samples[static_cast<size_t>(s)];
      own = p.z() >= cfg.z_min && p.z() <= cfg.z_max && !collides(p);
    }
    ok[e] = own && (edge.parent < 0 || ok[static_cast<size_t>(edge.parent)]);
  }
  return ok;
}

struct RandomCase {
  double resolution;
  Vec3 axes;
  bool unknown_blocked;
};

class RandomMapTest : public ::testing::TestWithParam<RandomCase> {};

TEST_P(RandomMapTest, EqualsBruteForceOnEverySample) {
  const RandomCase& rc = GetParam();
  // 3.6 x 3.6 x 3 m around the start.
  const Vec3 origin(-0.3, -0.3, 0.0);
  const Vec3i dims = (Vec3(3.6, 3.6, 3.0) / rc.resolution).array().round().cast<int>();
  TestMap map(origin, rc.resolution, dims, 1);
  // Random boxes (metric sizes, so the scene is the same at every resolution): 14
  // occupied, 10 unknown, 0.1-0.5 m on a side, fixed seed.
  Rng rng(streamSeed(42, 7, 0));
  auto paintBox = [&](std::uint8_t value) {
    const Vec3 lo(origin.x() + 3.6 * rng.uniform(), origin.y() + 3.6 * rng.uniform(),
                  3.0 * rng.uniform());
    const Vec3 hi =
        lo + Vec3(0.1 + 0.4 * rng.uniform(), 0.1 + 0.4 * rng.uniform(), 0.1 + 0.4 * rng.uniform());
    for (std::int64_t i = 0; i < map.g.numCells(); ++i) {
      const Vec3 c = map.g.center(map.g.coords(i));
      if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all())
        map.state[static_cast<size_t>(i)] = value;
    }
  };
  for (int k = 0; k < 14; ++k) paintBox(2);
  for (int k = 0; k < 10; ++k) paintBox(0);
  FeasibilityConfig cfg;
  cfg.unknown_is_blocked = rc.unknown_blocked;
  cfg.z_min = 0.0;
  const FeasibilityChecker checker(cfg, rc.axes);
  std::int64_t exact = 0, feasible_edges = 0, edges = 0;
  for (double yaw : {0.0, 0.9}) {
    const CandidateSet set = lattice(1).expand(startAt(Vec3(1.5, 1.5, 1.5), yaw));
    const FeasibilityResult r = checker.check(map, set);
    const std::vector<std::uint8_t> ref = referenceEdges(map, cfg, checker.semiAxes(), set);
    ASSERT_EQ(r.edge_ok.size(), ref.size());
    for (size_t e = 0; e < ref.size(); ++e) EXPECT_EQ(r.edge_ok[e], ref[e]) << "edge " << e;
    exact += r.exact_tests;
    edges += static_cast<std::int64_t>(ref.size());
    for (auto ok : ref) feasible_edges += ok;
  }
  // Non-trivial: both outcomes occur and the exact path was exercised.
  EXPECT_GT(exact, 0);
  EXPECT_GT(feasible_edges, 0);
  EXPECT_LT(feasible_edges, edges);
}

INSTANTIATE_TEST_SUITE_P(Sizes, RandomMapTest,
                         ::testing::Values(RandomCase{0.1, kAxes, false},
                                           RandomCase{0.1, kAxes, true},
                                           RandomCase{0.05, kAxes, false},
                                           RandomCase{0.2, Vec3(0.25, 0.25, 0.25), false},
                                           RandomCase{0.15, Vec3(0.3, 0.3, 0.15), true}));

// A wall of occupied cells across the whole map at x in [x_w, x_w + res): exactly the
// candidates whose path comes within the vehicle's radius of it disappear.
class WallTest : public ::testing::TestWithParam<double> {};

TEST_P(WallTest, WallRemovesExactlyTheCandidatesThatCrossIt) {
  const double res = GetParam();
  const Vec3 origin(-2.0, -3.0, 0.0);
  const Vec3i dims = (Vec3(6.0, 6.0, 3.5) / res).array().round().cast<int>();
  TestMap map(origin, res, dims, 1);
  const int wall_x = static_cast<int>(std::lround((1.2 - origin.x()) / res));
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      map.state[static_cast<size_t>(map.g.index(wall_x, y, z))] = 2;
  const double x_lo = origin.x() + wall_x * res, x_hi = x_lo + res;

  FeasibilityConfig cfg;      // altitude bounds out of the way
  cfg.braking_check = false;  // the sweep alone here (the braking check has its own test)
  cfg.z_min = -10.0;
  cfg.z_max = 10.0;
  const FeasibilityChecker checker(cfg, kAxes);
  const CandidateSet set = lattice(2).expand(startAt(Vec3(0.0, 0.0, 1.5), 0.0));
  const FeasibilityResult r = checker.check(map, set);

  // Expected, from the wall's geometry alone: a path is removed iff one of its samples is
  // within r (in x) of the slab [x_lo, x_hi].
  int removed = 0, beyond = 0;
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    bool crosses = false, ends_beyond = false;
    for (int e : set.chain(static_cast<int>(c))) {
      const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
      for (int s = edge.sample_begin; s < edge.sample_end; ++s) {
        const double x = set.samples[static_cast<size_t>(s)].x();
        const double gap = std::max({0.0, x_lo - x, x - x_hi});
        crosses = crosses || gap < kAxes.x();
        ends_beyond = ends_beyond || x > x_hi;
      }
    }
    if (set.candidates[c].hover) {
      EXPECT_FALSE(crosses);
      EXPECT_EQ(r.candidate_ok[c], 1);
      continue;
    }
    EXPECT_EQ(r.candidate_ok[c], crosses ? 0 : 1) << "candidate " << c;
    if (ends_beyond) {
      EXPECT_TRUE(crosses);
    }
    removed += crosses;
    beyond += ends_beyond;
  }
  EXPECT_GT(removed, 0);
  EXPECT_GT(beyond, 0);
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

TEST(Feasibility, UnknownSpaceBlocksOnlyWhenConfigured) {
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 0);  // all unknown
  const CandidateSet set = lattice(1).expand(startAt(Vec3(0.0, 0.0, 1.5), 0.0));
  FeasibilityConfig cfg;
  const FeasibilityResult open = FeasibilityChecker(cfg, kAxes).check(map, set);
  EXPECT_EQ(open.num_feasible, static_cast<int>(set.candidates.size()));
  cfg.unknown_is_blocked = true;
  const FeasibilityResult closed = FeasibilityChecker(cfg, kAxes).check(map, set);
  // Only the space the vehicle is in counts as free: what remains are the turns on the spot
  // that end at rest (yaw -pi/2, -pi/4, pi/4, pi/2) and the stop-and-hover candidate.
  EXPECT_EQ(closed.num_feasible, 5);
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    if (!closed.candidate_ok[c]) continue;
    for (int e : set.chain(static_cast<int>(c))) {
      const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
      for (int s = edge.sample_begin; s < edge.sample_end; ++s)
        EXPECT_LT((set.samples[static_cast<size_t>(s)] - set.origin).norm(), 1e-9);
    }
  }
  EXPECT_EQ(closed.candidate_ok[static_cast<size_t>(set.hover_candidate)], 1);
  EXPECT_TRUE(closed.hover_clear);
  // Moved a little, the vehicle's volume leaves the free start space: only hover remains
  // (it is then reported as not clear, but always kept).
  FlatState moved = startAt(Vec3(0.05, 0.0, 1.5), 0.0);
  moved.v = Vec3(0.25, 0.0, 0.0);
  const CandidateSet set2 = lattice(1).expand(moved);
  const FeasibilityResult r2 = FeasibilityChecker(cfg, kAxes).check(map, set2);
  EXPECT_EQ(r2.num_feasible, 1);
  EXPECT_FALSE(r2.hover_clear);
}

TEST(Feasibility, StopAndHoverAlwaysRemains) {
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 2);  // solid
  for (int speed = 0; speed < 2; ++speed) {
    FlatState s = startAt(Vec3(0.0, 0.0, 1.5), 1.0);
    s.v = 0.25 * speed * Vec3(std::cos(1.0), std::sin(1.0), 0.0);
    const CandidateSet set = lattice(2).expand(s);
    const FeasibilityResult r = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, set);
    EXPECT_GE(r.num_feasible, 1);
    EXPECT_EQ(r.candidate_ok.back(), 1);
    EXPECT_TRUE(set.candidates.back().hover);
    // In solid rock the cells the vehicle overlaps at the start may be crossed but must be
    // left, which no candidate can: only hover remains.
    EXPECT_EQ(r.num_feasible, 1);
  }
}

TEST(Feasibility, AnOccupiedCellTheVehicleOverlapsDoesNotPinItDown) {
  // A wall in the cells x in [0.3, 0.4): the vehicle (radius 0.34) at the origin overlaps
  // them by 4 cm, as after a tracking error next to a wall. Moving away from the wall or along it
  // at a distance stays possible; moving into the wall does not.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);  // free
  for (int z = 0; z < 35; ++z)
    for (int y = 0; y < 60; ++y)
      map.state[static_cast<size_t>(map.g.index(33, y, z))] = 2;  // cells x in [0.3, 0.4)
  // Facing away from the wall (the lattice only moves forward and sideways), and facing it.
  const CandidateSet set = lattice(1).expand(startAt(Vec3(0.0, 0.0, 1.5), kPi));
  const FeasibilityResult r = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, set);
  const CandidateSet facing = lattice(1).expand(startAt(Vec3(0.0, 0.0, 1.5), 0.0));
  const FeasibilityResult rf = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, facing);
  for (std::size_t k = 0; k + 1 < facing.candidates.size(); ++k) {
    const Vec3 end = facing.edges[static_cast<size_t>(facing.candidates[k].end_edge)].end_p;
    if (end.x() > 0.1) {
      EXPECT_FALSE(rf.candidate_ok[k]) << "candidate " << k << " into the wall";
    }
  }
  int away = 0, into = 0;
  for (std::size_t k = 0; k + 1 < set.candidates.size(); ++k) {
    const Vec3 end = set.edges[static_cast<size_t>(set.candidates[k].end_edge)].end_p;
    if (r.candidate_ok[k] && end.x() < -0.1) ++away;
    if (r.candidate_ok[k] && end.x() > 0.1) ++into;
  }
  EXPECT_GT(away, 0);
  EXPECT_EQ(into, 0);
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
    const Isometry3 T_world_body = poseFromXyzYaw(Vec3(0.0, 0.0, 1.5), k * kPi / 4);
    CameraFrame frame;
    frame.index = k;
    frame.T_world_cam = T_world_body * bodyToCamera(cam);
    frame.model = pinholeFromConfig(cam);
    frame.min_range = cam.min_range;
    frame.max_range = cam.max_range;
    for (const Vec3& ray : pixelRays(frame.model)) {
      const Vec3 dir = frame.T_world_cam.linear() * ray;
      const double r = (wall_x - frame.T_world_cam.translation().x()) / dir.x();
      frame.values.push_back(dir.x() > 0 && r <= cam.max_range ? static_cast<float>(r) : NAN);
    }
    map.integrate(frame, nullptr);
  }

  const FlatState start = startAt(Vec3(0.0, 0.0, 1.5), 0.0);
  const CandidateSet set = lattice(2).expand(start);
  int previous = -1;
  for (bool unknown_blocked : {false, true}) {
    FeasibilityConfig cfg;
    cfg.unknown_is_blocked = unknown_blocked;
    const FeasibilityChecker checker(cfg, kAxes);
    const FeasibilityResult r = checker.check(map, set);
    const std::vector<std::uint8_t> ref = referenceEdges(map, cfg, checker.semiAxes(), set);
    for (size_t e = 0; e < ref.size(); ++e) ASSERT_EQ(r.edge_ok[e], ref[e]) << "edge " << e;
    // The wall removes candidates; unknown space, when blocked, removes more.
    EXPECT_LT(r.num_feasible, static_cast<int>(set.candidates.size()));
    EXPECT_GT(r.num_feasible, 1);
    if (previous >= 0) {
      EXPECT_LT(r.num_feasible, previous);
    }
    previous = r.num_feasible;
  }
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

TEST(Feasibility, TouchingACellFaceBlocksUnlessConfiguredClear) {
  // Unknown cells (blocked) in the layer z in [0.9, 1.0); the vehicle with half height 0.1 at
  // z = 1.1 (less a rounding error, as in a run) touches its top face. Known free above.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) map.state[static_cast<size_t>(map.g.index(x, y, 9))] = 0;
  FeasibilityConfig touching;
  touching.unknown_is_blocked = true;
  touching.touching_blocks = true;
  FeasibilityConfig clear = touching;
  clear.touching_blocks = false;
  const CandidateSet set = lattice(1).expand(startAt(Vec3(0.05, 0.05, 1.1 - 1e-12), 0.0));
  const FeasibilityResult a = FeasibilityChecker(touching, kAxes).check(map, set);
  const FeasibilityResult b = FeasibilityChecker(clear, kAxes).check(map, set);
  // Level moves forward: blocked by the touched layer, clear when touching is clear.
  int level_a = 0, level_b = 0;
  for (std::size_t k = 0; k + 1 < set.candidates.size(); ++k) {
    const Vec3 end = set.edges[static_cast<size_t>(set.candidates[k].end_edge)].end_p;
    if (std::abs(end.z() - 1.1) > 1e-6 || end.x() < 0.5) continue;
    level_a += a.candidate_ok[k];
    level_b += b.candidate_ok[k];
  }
  EXPECT_EQ(level_a, 0);
  EXPECT_GT(level_b, 0);
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

TEST(Feasibility, ACandidateEndingAtSpeedMustBeAbleToStop) {
  // A wall 0.75 + 0.39 + 0.06 m ahead: the straight forward primitive to x = 0.75 clears it
  // at rest, but ending at 0.25 m/s it would coast 0.125 m into it.
  TestMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 35), 1);
  for (int z = 0; z < 35; ++z)
    for (int y = 0; y < 60; ++y) map.state[static_cast<size_t>(map.g.index(42, y, z))] = 2;
  const CandidateSet set = lattice(1).expand(startAt(Vec3(0.0, 0.05, 1.55), 0.0));
  FeasibilityConfig no_braking;
  no_braking.braking_check = false;
  const FeasibilityResult with = FeasibilityChecker(FeasibilityConfig{}, kAxes).check(map, set);
  const FeasibilityResult without = FeasibilityChecker(no_braking, kAxes).check(map, set);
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
      EXPECT_TRUE(without.candidate_ok[k]);
      EXPECT_FALSE(with.candidate_ok[k]);
      ++moving;
    }
  }
  EXPECT_EQ(rest, 1);
  EXPECT_EQ(moving, 1);
}

}  // namespace
}  // namespace mmx
