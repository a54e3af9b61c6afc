// The lattice graph and its pruning: the pruned tree against a brute-force enumeration of
// every path, the tree's invariants, and its placement in the world at a planning step.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <tuple>
#include <unordered_map>

#include "mmx/planning/lattice.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {
namespace {

using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t, std::int64_t, int>;
Key tupleOf(const Lattice::StateKey& k) { return {k.x, k.y, k.z, k.yaw, k.speed}; }

// Cheapest cost per end state over every path of 1..depth primitives, by enumeration.
void enumerate(const Lattice& lattice, const Vec3& p, double yaw, int speed, double cost,
               int depth_left, const Key& root, std::map<Key, double>& best) {
  if (depth_left == 0) return;
  for (const Primitive& prim : lattice.primitives()) {
    if (prim.start_speed != speed) continue;
    const Vec3 q = p + rotationFromRpy(0, 0, yaw) * prim.end_p;
    const double y = yaw + prim.end_yaw;
    const double c = cost + prim.cost;
    const Key key = tupleOf(Lattice::keyOf(q, y, prim.end_speed));
    if (key == root) continue;  // the lattice drops paths through the start state
    auto it = best.find(key);
    if (it == best.end() || c < it->second) best[key] = c;
    enumerate(lattice, q, y, prim.end_speed, c, depth_left - 1, root, best);
  }
}

class PruningTest : public ::testing::TestWithParam<std::tuple<int, LatticeCost>> {};

TEST_P(PruningTest, KeepsExactlyTheCheapestPathPerEndState) {
  LatticeConfig cfg;
  cfg.depth = std::get<0>(GetParam());
  cfg.cost = std::get<1>(GetParam());
  const Lattice lattice(cfg);
  for (int s0 = 0; s0 < lattice.numStartSpeeds(); ++s0) {
    const LatticeTree& tree = lattice.tree(s0);
    std::map<Key, double> best;
    const Key root = tupleOf(Lattice::keyOf(Vec3::Zero(), 0.0, s0));
    enumerate(lattice, Vec3::Zero(), 0.0, s0, 0.0, cfg.depth, root, best);
    ASSERT_EQ(tree.candidates.size(), best.size());
    std::map<Key, int> seen;
    for (int end : tree.candidates) {
      const LatticeEdge& e = tree.edges[static_cast<size_t>(end)];
      // Recompose the path from its primitives, independently of the stored end state.
      std::vector<int> chain;
      for (int i = end; i >= 0; i = tree.edges[static_cast<size_t>(i)].parent) chain.push_back(i);
      Vec3 p = Vec3::Zero();
      double yaw = 0.0, cost = 0.0;
      int speed = s0;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        const Primitive& prim =
            lattice
                .primitives()[static_cast<size_t>(tree.edges[static_cast<size_t>(*it)].primitive)];
        ASSERT_EQ(prim.start_speed, speed);
        p += rotationFromRpy(0, 0, yaw) * prim.end_p;
        yaw += prim.end_yaw;
        cost += prim.cost;
        speed = prim.end_speed;
      }
      ASSERT_LE(static_cast<int>(chain.size()), cfg.depth);
      const Key key = tupleOf(Lattice::keyOf(p, yaw, speed));
      EXPECT_EQ(key, tupleOf(Lattice::keyOf(e.end_p, e.end_yaw, e.end_speed)));
      ASSERT_TRUE(best.count(key)) << "candidate ends in a state no path reaches";
      EXPECT_EQ(++seen[key], 1) << "two candidates for one end state";
      EXPECT_NEAR(cost, best[key], 1e-12);
      EXPECT_NEAR(e.path_cost, best[key], 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Depths, PruningTest,
                         ::testing::Combine(::testing::Values(1, 2),
                                            ::testing::Values(LatticeCost::kTime,
                                                              LatticeCost::kEnergy)));

TEST(Lattice, TreeInvariantsAndContinuity) {
  LatticeConfig cfg;
  cfg.depth = 2;
  const Lattice lattice(cfg);
  for (int s0 = 0; s0 < lattice.numStartSpeeds(); ++s0) {
    const LatticeTree& tree = lattice.tree(s0);
    for (size_t i = 0; i < tree.edges.size(); ++i) {
      const LatticeEdge& e = tree.edges[i];
      ASSERT_LT(e.parent, static_cast<int>(i));
      const FlatState start = e.piece.sample(0.0);
      if (e.parent < 0) {
        EXPECT_EQ(e.depth, 1);
        EXPECT_EQ(e.t_start, 0.0);
        EXPECT_LT(start.p.norm(), 1e-12);
        EXPECT_NEAR(start.v.x(), cfg.speed_values[static_cast<size_t>(s0)], 1e-12);
        continue;
      }
      const LatticeEdge& parent = tree.edges[static_cast<size_t>(e.parent)];
      EXPECT_EQ(e.depth, parent.depth + 1);
      EXPECT_DOUBLE_EQ(e.t_start, parent.t_start + parent.duration);
      EXPECT_NEAR(e.path_cost, parent.path_cost + e.cost, 1e-12);
      // C3 at the junction: the child starts in the parent's end state.
      const FlatState end = parent.piece.sample(parent.duration);
      EXPECT_LT((start.p - end.p).norm(), 1e-9);
      EXPECT_LT((start.v - end.v).norm(), 1e-9);
      EXPECT_LT((start.a - end.a).norm(), 1e-9);
      EXPECT_LT((start.j - end.j).norm(), 1e-9);
      EXPECT_NEAR(start.yaw, end.yaw, 1e-9);
      EXPECT_LT((end.p - parent.end_p).norm(), 1e-9);
    }
  }
}

TEST(Lattice, ExpandPlacesTheTreeAtTheStartAndAddsHover) {
  LatticeConfig cfg;
  cfg.depth = 2;
  const Lattice lattice(cfg);
  FlatState start;
  start.p = Vec3(2.0, -1.0, 1.5);
  start.yaw = 2.2;
  start.v = 0.25 * Vec3(std::cos(start.yaw), std::sin(start.yaw), 0.0);
  const CandidateSet set = lattice.expand(start);
  ASSERT_EQ(set.start_speed, 1);
  const LatticeTree& tree = lattice.tree(1);
  ASSERT_EQ(set.edges.size(), tree.edges.size() + 1);
  ASSERT_EQ(set.candidates.size(), tree.candidates.size() + 1);
  const Mat3 R = rotationFromRpy(0, 0, start.yaw);
  for (size_t i = 0; i < tree.edges.size(); ++i) {
    for (double f : {0.0, 0.3, 1.0}) {
      const FlatState b = tree.edges[i].piece.sample(f * tree.edges[i].duration);
      const FlatState w = set.edges[i].piece.sample(f * tree.edges[i].duration);
      EXPECT_LT((R * b.p + start.p - w.p).norm(), 1e-9);
      EXPECT_LT((R * b.v - w.v).norm(), 1e-9);
      EXPECT_NEAR(b.yaw + start.yaw, w.yaw, 1e-12);
    }
  }
  // Every candidate's trajectory starts at the start state and ends at rest or at a
  // lattice speed along its heading.
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    const Trajectory traj = set.trajectory(static_cast<int>(c));
    EXPECT_NEAR(traj.duration(), set.candidates[c].duration, 1e-9);
    const FlatState s = traj.sample(0.0);
    EXPECT_LT((s.p - start.p).norm(), 1e-9);
    EXPECT_LT((s.v - start.v).norm(), 1e-9);
    EXPECT_NEAR(s.yaw, start.yaw, 1e-9);
  }
  // The stop-and-hover candidate: last, one edge, ends at rest with the start's yaw.
  const Candidate& hover = set.candidates.back();
  EXPECT_TRUE(hover.hover);
  EXPECT_EQ(set.hover_candidate, static_cast<int>(set.candidates.size()) - 1);
  EXPECT_EQ(set.edges[static_cast<size_t>(hover.end_edge)].parent, -1);
  const FlatState end = set.trajectory(set.hover_candidate).sample(hover.duration);
  EXPECT_LT(end.v.norm(), 1e-9);
  EXPECT_LT(end.a.norm(), 1e-9);
  EXPECT_NEAR(end.yaw, start.yaw, 1e-9);
  EXPECT_GE(hover.duration, cfg.hover_duration);
  EXPECT_LE(limitRatio(set.edges[static_cast<size_t>(hover.end_edge)].piece, cfg.limits, 5001),
            1.0);
}

// lattice.blind_speed: with the ToF camera's image as `seen`, no primitive moves faster than
// blind_speed in a direction the camera does not see (except the few with no piece that
// slow, which keep the lowest limit that has one); primitives that look where they go keep
// their pieces; without blind_speed some Table I primitives descend or step sideways at
// several times it.
TEST(Lattice, BlindPrimitivesAreSlow) {
  const CameraConfig tof = CameraConfig::tofDefaults();
  const PinholeModel model = pinholeFromConfig(tof);
  const Isometry3 camera_from_body = bodyToCamera(tof).inverse();
  const auto seen = [&](const Vec3& d) {
    int u, v;
    return model.project(camera_from_body * d, u, v);
  };
  // The fastest speed of a piece in a direction `seen` rejects.
  auto blindSpeed = [&](const PolyPiece& piece) {
    double fastest = 0.0;
    for (int k = 0; k <= 200; ++k) {
      const FlatState s = piece.sample(piece.duration * k / 200);
      const double v = s.v.norm();
      if (v < 1e-9) continue;
      const Vec3 d = rotationFromRpy(0, 0, s.yaw).transpose() * s.v / v;
      if (!seen(d)) fastest = std::max(fastest, v);
    }
    return fastest;
  };
  LatticeConfig plain;
  LatticeConfig slow = plain;
  slow.blind_speed = 0.3;
  const Lattice fast(plain, seen), careful(slow, seen), unseen(slow);
  ASSERT_EQ(fast.primitives().size(), careful.primitives().size());
  int slowed = 0, kept = 0, above = 0;
  double worst_before = 0.0;
  for (size_t i = 0; i < careful.primitives().size(); ++i) {
    const Primitive& a = fast.primitives()[i];
    const Primitive& b = careful.primitives()[i];
    worst_before = std::max(worst_before, blindSpeed(a.piece));
    // Without a camera model the rule does nothing.
    EXPECT_EQ(unseen.primitives()[i].duration, a.duration);
    if (b.speed_limit < plain.limits.max_speed) {
      ++slowed;
      EXPECT_LE(blindSpeed(b.piece), b.speed_limit * 1.01) << i;
      EXPECT_GT(b.duration, a.duration) << i;
      above += b.speed_limit > slow.blind_speed + 1e-9;
    } else {
      ++kept;
      EXPECT_EQ(b.duration, a.duration) << i;
      EXPECT_LE(blindSpeed(b.piece), slow.blind_speed * 1.02 + 1e-9) << i;  // sampled at 64
    }
  }
  EXPECT_GT(worst_before, 2.0 * slow.blind_speed);
  EXPECT_GT(slowed, 20);
  EXPECT_GT(kept, 20);
  EXPECT_LT(above, slowed / 4);
  std::printf(
      "blind primitives: %d slowed (%d above blind_speed), %d kept, fastest blind %.2f m/s "
      "before\n",
      slowed, above, kept, worst_before);
}

TEST(Lattice, StartSpeedIsTheNearestLatticeSpeed) {
  const Lattice lattice(LatticeConfig{});
  FlatState s;
  s.yaw = -0.5;
  s.v = 0.2 * Vec3(std::cos(s.yaw), std::sin(s.yaw), 0.0);
  EXPECT_EQ(lattice.startSpeedIndex(s), 1);
  s.v *= 0.1;
  EXPECT_EQ(lattice.startSpeedIndex(s), 0);
}

TEST(Lattice, KeysWrapYaw) {
  EXPECT_TRUE(Lattice::keyOf(Vec3(1, 2, 3), kPi, 0) == Lattice::keyOf(Vec3(1, 2, 3), -kPi, 0));
  EXPECT_TRUE(Lattice::keyOf(Vec3(1, 2, 3), kPi / 4, 0) ==
              Lattice::keyOf(Vec3(1, 2, 3), kPi / 4 + 4 * kPi, 0));
  EXPECT_FALSE(Lattice::keyOf(Vec3(1, 2, 3), kPi / 4, 0) ==
               Lattice::keyOf(Vec3(1, 2, 3), kPi / 4, 1));
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

TEST(Lattice, ExpandFromTheMiddleOfAnEdgeStartsInThatState) {
  LatticeConfig cfg;
  cfg.depth = 2;
  const Lattice lattice(cfg);
  FlatState s0;
  s0.p = Vec3(0.5, 0.5, 1.5);
  const CandidateSet first = lattice.expand(s0);
  EXPECT_TRUE(first.start_on_lattice);
  for (int pick : {7, 60, 150}) {
    // A replan 60 % into a root edge: moving, accelerating, yawing.
    const LatticeEdge& root = first.edges[static_cast<size_t>(first.chain(pick)[0])];
    const FlatState mid = root.piece.sample(0.6 * root.duration);
    const CandidateSet set = lattice.expand(mid);
    EXPECT_FALSE(set.start_on_lattice);
    for (size_t c = 0; c < set.candidates.size(); ++c) {
      const FlatState s = set.trajectory(static_cast<int>(c)).sample(0.0);
      EXPECT_LT((s.p - mid.p).norm(), 1e-9);
      EXPECT_LT((s.v - mid.v).norm(), 1e-9);
      EXPECT_LT((s.a - mid.a).norm(), 1e-9);
      EXPECT_LT((s.j - mid.j).norm(), 1e-9);
      EXPECT_NEAR(s.yaw, mid.yaw, 1e-9);
      EXPECT_NEAR(s.yaw_rate, mid.yaw_rate, 1e-9);
      EXPECT_NEAR(s.yaw_acc, mid.yaw_acc, 1e-9);
      EXPECT_NEAR(set.candidates[c].duration, set.trajectory(static_cast<int>(c)).duration(), 1e-9);
    }
    int within = 0, roots = 0;
    for (size_t i = 0; i < set.edges.size(); ++i) {
      const LatticeEdge& e = set.edges[i];
      // Refitted root edges keep the limits (checked on 64 samples: allow 1 % between them)
      // or say they cannot; deeper edges are the precomputed ones.
      if (e.parent < 0) {
        if (e.within_limits) {
          EXPECT_LE(limitRatio(e.piece, cfg.limits, 2001), 1.01);
        }
        within += e.within_limits;
        ++roots;
        continue;
      }
      const LatticeEdge& parent = set.edges[static_cast<size_t>(e.parent)];
      EXPECT_DOUBLE_EQ(e.t_start, parent.t_start + parent.duration);
      EXPECT_NEAR(e.path_cost, parent.path_cost + e.cost, 1e-12);
      const FlatState a = parent.piece.sample(parent.duration), b = e.piece.sample(0.0);
      EXPECT_LT((a.p - b.p).norm(), 1e-9);
      EXPECT_LT((a.v - b.v).norm(), 1e-9);
      EXPECT_LT((a.a - b.a).norm(), 1e-9);
    }
    std::printf("replan at a moving state: %d of %d root edges within the limits\n", within, roots);
    EXPECT_GT(within, roots / 2);
  }
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

// A mid-edge start at the speed limit (minimum-duration primitives run at their limits):
// the stop must stay short and end at rest, not run away (it once took 650,000 s).
TEST(StopAndHover, FromAStartOnTheLimitsIsShortAndEndsAtRest) {
  const MotionLimits limits;
  FlatState s;
  s.p = Vec3(1, 2, 1.2);
  s.v = Vec3(0.27, -0.64, -0.64).normalized() * limits.max_speed;
  s.a = Vec3(0.1, -0.45, -0.47);
  s.yaw = 12.4;
  const PolyPiece piece = stopAndHoverPiece(s, limits, 1.0);
  EXPECT_LE(piece.duration, 25.0);
  const FlatState end = piece.sample(piece.duration);
  EXPECT_LT(end.v.norm(), 1e-9);
  EXPECT_LT((end.p - s.p).norm(), 0.5 * piece.duration * limits.max_speed + 1e-9);
  // Speeding up at the speed limit, the start itself leaves the limits for a moment: the
  // stop is the gentlest found, only a little over them.
  EXPECT_LE(limitRatio(piece, limits, 256), 1.1);
  FlatState calm = s;
  calm.a = Vec3::Zero();
  EXPECT_LE(limitRatio(stopAndHoverPiece(calm, limits, 1.0), limits, 256), 1.0 + 1e-6);
}

// The emergency stop from the state of the worst-tracked stop of the reference runs (slow,
// turning at the yaw-rate limit): within the limits, with jerk and yaw acceleration the
// vehicle tracks, the turn slowed down rather than reversed, at rest at its end. And from
// the speed limit it brakes within twice the distance of a constant deceleration at the
// acceleration limit (one smooth piece cannot brake at the limit all along: 0.64 m).
TEST(EmergencyStop, SlowsATurnInsteadOfReversingIt) {
  const MotionLimits limits;
  FlatState s;
  s.p = Vec3(1.18, 0.92, 1.35);
  s.v = Vec3(0.1916, -0.1916, 0.0479);
  s.a = Vec3(0.0199, -0.0199, 0.0050);
  s.j = Vec3(-0.221, 0.221, -0.055);
  s.yaw = 0.16;
  s.yaw_rate = 0.993;
  const PolyPiece stop = emergencyStopPiece(s, limits);
  EXPECT_LE(limitRatio(stop, limits, 512), 1.0);
  double jerk = 0.0, yaw_acc = 0.0, min_yaw_rate = 1.0;
  for (int k = 0; k <= 512; ++k) {
    const FlatState x = stop.sample(stop.duration * k / 512);
    jerk = std::max(jerk, x.j.norm());
    yaw_acc = std::max(yaw_acc, std::abs(x.yaw_acc));
    min_yaw_rate = std::min(min_yaw_rate, x.yaw_rate);
  }
  EXPECT_LE(jerk, 40.0 + 1e-9);
  EXPECT_LE(yaw_acc, 4.0 + 1e-9);
  EXPECT_GE(min_yaw_rate, -1e-9);
  const FlatState end = stop.sample(stop.duration);
  EXPECT_LT(end.v.norm(), 1e-9);
  EXPECT_LT(std::abs(end.yaw_rate), 1e-9);
  // The old stop (back to the start yaw) reversed the turn within 0.37 s.
  EXPECT_LT(stopAndHoverPiece(s, limits, 0.05).sample(0.3).yaw_rate, 0.0);

  FlatState fast;
  fast.v = Vec3(limits.max_speed, 0.0, 0.0);
  const PolyPiece brake = emergencyStopPiece(fast, limits);
  EXPECT_LE(limitRatio(brake, limits, 512), 1.0 + 1e-6);
  // At constant deceleration a_max from v_max: v^2 / (2 a_max).
  const double distance = brake.sample(brake.duration).p.x();
  const double bound = limits.max_speed * limits.max_speed / (2.0 * limits.max_accel);
  EXPECT_GT(distance, bound);
  EXPECT_LT(distance, 2.0 * bound);
}

// From a start on a limit no stop gets strictly inside the limits (the stop starts at the
// start's own ratio); such a stop is accepted when it never exceeds that ratio, and the jerk
// and yaw-acceleration bounds the vehicle tracks still choose among them (before, any stop
// from there counted as past the limits and the bounds were not applied). Starts: cruising
// at max_speed while turning at max_yaw_rate; accelerating at max_accel with the yaw
// accelerating.
TEST(EmergencyStop, FromAStartOnTheLimitsKeepsTheTrackingBounds) {
  const MotionLimits limits;
  FlatState cruise;
  cruise.p = Vec3(2.0, 1.0, 1.2);
  cruise.v = Vec3(0.0, limits.max_speed, 0.0);
  cruise.yaw = 1.0;
  cruise.yaw_rate = limits.max_yaw_rate;
  FlatState speeding_up = cruise;
  speeding_up.v = Vec3(0.3, 0.3, 0.0);
  speeding_up.a = Vec3(limits.max_accel, 0.0, 0.0);
  speeding_up.yaw_rate = 0.5;
  speeding_up.yaw_acc = 1.5;
  for (const FlatState& s : {cruise, speeding_up}) {
    const PolyPiece stop = emergencyStopPiece(s, limits);
    EXPECT_LE(limitRatio(stop, limits, 512), 1.0 + 1e-6);
    double jerk = 0.0, yaw_acc = 0.0;
    for (int k = 0; k <= 512; ++k) {
      const FlatState x = stop.sample(stop.duration * k / 512);
      jerk = std::max(jerk, x.j.norm());
      yaw_acc = std::max(yaw_acc, std::abs(x.yaw_acc));
    }
    EXPECT_LE(jerk, 40.0 + 1e-9);
    EXPECT_LE(yaw_acc, 4.0 + 1e-9);
    const FlatState end = stop.sample(stop.duration);
    EXPECT_LT(end.v.norm(), 1e-9);
    EXPECT_LT(std::abs(end.yaw_rate), 1e-9);
  }
}

}  // namespace
}  // namespace mmx
