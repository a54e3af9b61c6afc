// Motion primitives: endpoint constraints to 1e-9, limits along the whole trajectory by
// dense sampling, minimality of the duration, and the analytic rest-to-rest case.
#include <gtest/gtest.h>

#include <cmath>

#include "mmx/planning/lattice.hpp"
#include "mmx/planning/primitive.hpp"

namespace mmx {
namespace {

TEST(Primitive, RestToRestYawMatchesClosedForm) {
  // Rest-to-rest degree-7 profile: q(s) = 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7, peak q'(1/2) =
  // 35/16, so the shortest duration is T = 35/16 dpsi / max_yaw_rate (position fixed).
  MotionLimits limits;
  limits.max_yaw_rate = 0.8;
  BoundaryConditions bc;
  bc.end.yaw = kPi / 2;
  PolyPiece piece;
  DurationSearch search;
  ASSERT_TRUE(solveMinimumDuration(bc, limits, piece, search));
  // The true minimum, and the search's answer: above it (the limit holds everywhere, also
  // between the checked samples) by at most the design margin.
  const double exact = 35.0 / 16.0 * (kPi / 2) / limits.max_yaw_rate;
  EXPECT_GT(piece.duration, exact);
  EXPECT_LT(piece.duration, exact / (1.0 - search.margin) + search.time_tolerance);
}

TEST(Primitive, RestToRestYawUnderAYawAccelerationLimit) {
  // The same profile's yaw acceleration peaks at q''(s*) dpsi / T^2 with s* = (5 - sqrt 5) / 10
  // (where q''' = 0), so with limits.max_yaw_acc = a the shortest duration is
  // T = sqrt(q''(s*) dpsi / a); 0 (the default) leaves the yaw-rate bound alone.
  MotionLimits limits;
  limits.max_yaw_rate = 10.0;  // not the binding limit here
  BoundaryConditions bc;
  bc.end.yaw = kPi / 2;
  DurationSearch search;
  PolyPiece free_piece, bounded;
  ASSERT_TRUE(solveMinimumDuration(bc, limits, free_piece, search));
  limits.max_yaw_acc = 2.0;
  ASSERT_TRUE(solveMinimumDuration(bc, limits, bounded, search));
  const double s = (5.0 - std::sqrt(5.0)) / 10.0;
  const double q2 = 420 * s * s - 1680 * s * s * s + 2100 * std::pow(s, 4) - 840 * std::pow(s, 5);
  const double exact = std::sqrt(q2 * (kPi / 2) / limits.max_yaw_acc);
  EXPECT_GT(bounded.duration, exact);
  EXPECT_LT(bounded.duration, exact / std::sqrt(1.0 - search.margin) + search.time_tolerance);
  EXPECT_LT(free_piece.duration, 0.5 * exact);  // the rate bound alone: 0.34 s
  for (int k = 0; k <= 20000; ++k) {
    double o[4];
    bounded.evalAxis(3, bounded.duration * k / 20000, o);
    EXPECT_LE(std::abs(o[2]), limits.max_yaw_acc * (1 + 1e-9));
  }
}

TEST(Primitive, SolvedPieceMeetsArbitraryBoundaryConditions) {
  BoundaryConditions bc;
  bc.start.p = Vec3(1, 2, 3);
  bc.start.v = Vec3(0.1, -0.2, 0.3);
  bc.start.a = Vec3(0.5, 0.0, -0.5);
  bc.start.j = Vec3(1.0, 2.0, -1.0);
  bc.start.yaw = 0.3;
  bc.start.yaw_rate = 0.2;
  bc.start.yaw_acc = -0.1;
  bc.end.p = Vec3(-1, 0.5, 2);
  bc.end.v = Vec3(0.2, 0.2, 0.0);
  bc.end.a = Vec3(0.0, 0.1, 0.0);
  bc.end.j = Vec3(0.0, 0.0, 0.3);
  bc.end.yaw = -1.0;
  bc.end.yaw_rate = 0.05;
  bc.end.yaw_acc = 0.02;
  for (double T : {0.5, 1.7, 4.0}) {
    const PolyPiece p = solvePiece(bc, T);
    for (const auto& [tau, ref] : {std::pair{0.0, bc.start}, std::pair{T, bc.end}}) {
      const FlatState s = p.sample(tau);
      EXPECT_LT((s.p - ref.p).norm(), 1e-9);
      EXPECT_LT((s.v - ref.v).norm(), 1e-9);
      EXPECT_LT((s.a - ref.a).norm(), 1e-9);
      EXPECT_LT((s.j - ref.j).norm(), 1e-9);
      EXPECT_NEAR(s.yaw, ref.yaw, 1e-9);
      EXPECT_NEAR(s.yaw_rate, ref.yaw_rate, 1e-9);
      EXPECT_NEAR(s.yaw_acc, ref.yaw_acc, 1e-9);
    }
  }
}

// The free-end stop: the start state met, at rest at T (v = a = j = 0, yaw rate and yaw
// acceleration 0), and of least snap among the stops of the same duration: brute force over
// the fixed-end pieces (solvePiece) ending near it, whose snap integral is never lower and
// which reproduce it when they end where it does.
TEST(Primitive, FreeEndStopIsTheLeastSnapStop) {
  FlatState start;
  start.p = Vec3(1, 2, 3);
  start.v = Vec3(0.6, -0.3, 0.2);
  start.a = Vec3(0.8, 0.4, -0.2);
  start.j = Vec3(2.0, -1.0, 0.5);
  start.yaw = 0.3;
  start.yaw_rate = 0.9;
  start.yaw_acc = -0.4;
  auto snap_integral = [](const PolyPiece& p, int axis) {
    // Snap of sum c_k t^k is sum k(k-1)(k-2)(k-3) c_k t^(k-4); midpoint rule, 4000 steps.
    const auto& c = p.coeffs[static_cast<size_t>(axis)];
    double sum = 0.0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const double t = p.duration * (i + 0.5) / n;
      double snap = 0.0;
      for (int k = 4; k < 8; ++k)
        snap += k * (k - 1) * (k - 2) * (k - 3) * c[k] * std::pow(t, k - 4);
      sum += snap * snap * p.duration / n;
    }
    return sum;
  };
  for (double T : {0.3, 1.0, 2.5}) {
    const PolyPiece stop = solveFreeEndStop(start, T);
    const FlatState s0 = stop.sample(0.0), s1 = stop.sample(T);
    EXPECT_LT((s0.p - start.p).norm(), 1e-12);
    EXPECT_LT((s0.v - start.v).norm(), 1e-12);
    EXPECT_LT((s0.a - start.a).norm(), 1e-12);
    EXPECT_LT((s0.j - start.j).norm(), 1e-12);
    EXPECT_NEAR(s0.yaw_rate, start.yaw_rate, 1e-12);
    EXPECT_NEAR(s0.yaw_acc, start.yaw_acc, 1e-12);
    EXPECT_LT(s1.v.norm(), 1e-9);
    EXPECT_LT(s1.a.norm(), 1e-9);
    EXPECT_LT(s1.j.norm(), 1e-9);
    EXPECT_NEAR(s1.yaw_rate, 0.0, 1e-9);
    EXPECT_NEAR(s1.yaw_acc, 0.0, 1e-9);
    BoundaryConditions bc;
    bc.start = start;
    for (double d : {0.0, 0.01, -0.01, 0.1, -0.1}) {
      bc.end.p = s1.p + Vec3(d, -d, 0.5 * d);
      bc.end.yaw = s1.yaw + d;
      const PolyPiece fixed = solvePiece(bc, T);
      for (int axis = 0; axis < 4; ++axis) {
        const double free_snap = snap_integral(stop, axis), fixed_snap = snap_integral(fixed, axis);
        if (d == 0.0)
          EXPECT_NEAR(fixed_snap, free_snap, 1e-9 * (1.0 + free_snap)) << T << " " << axis;
        else
          EXPECT_GT(fixed_snap, free_snap) << T << " " << d << " " << axis;
      }
    }
  }
}

// Every primitive of the Table I dictionary, for each cost and a second set of limits.
class DictionaryTest : public ::testing::TestWithParam<std::tuple<LatticeCost, double>> {};

TEST_P(DictionaryTest, EveryPrimitiveMeetsEndpointsAndLimits) {
  LatticeConfig cfg;
  cfg.cost = std::get<0>(GetParam());
  cfg.limits.max_speed = std::get<1>(GetParam());
  cfg.limits.max_accel = 1.5 * std::get<1>(GetParam());
  const Lattice lattice(cfg);
  const auto& prims = lattice.primitives();
  // 2 x 3 x 3 x 5 end states x 2 end speeds per start speed, minus the start state itself.
  ASSERT_EQ(prims.size(), 2u * (2 * 3 * 3 * 5 * 2 - 1));
  for (const Primitive& prim : prims) {
    const double v0 = cfg.speed_values[static_cast<size_t>(prim.start_speed)];
    const double v1 = cfg.speed_values[static_cast<size_t>(prim.end_speed)];
    const FlatState s = prim.piece.sample(0.0), e = prim.piece.sample(prim.duration);
    // Start: origin, heading 0, speed v0 along x, everything else zero.
    EXPECT_LT(s.p.norm(), 1e-9);
    EXPECT_LT((s.v - Vec3(v0, 0, 0)).norm(), 1e-9);
    EXPECT_LT(s.a.norm(), 1e-9);
    EXPECT_LT(s.j.norm(), 1e-9);
    EXPECT_NEAR(s.yaw, 0.0, 1e-9);
    EXPECT_NEAR(s.yaw_rate, 0.0, 1e-9);
    EXPECT_NEAR(s.yaw_acc, 0.0, 1e-9);
    // End: Table I state, velocity v1 along the end heading, |a| = zdot = zddot = 0,
    // yaw rate = yaw acceleration = 0.
    EXPECT_LT((e.p - prim.end_p).norm(), 1e-9);
    EXPECT_LT((e.v - v1 * Vec3(std::cos(prim.end_yaw), std::sin(prim.end_yaw), 0)).norm(), 1e-9);
    EXPECT_NEAR(e.v.z(), 0.0, 1e-9);
    EXPECT_LT(e.a.norm(), 1e-9);
    EXPECT_LT(e.j.norm(), 1e-9);
    EXPECT_NEAR(e.yaw, prim.end_yaw, 1e-9);
    EXPECT_NEAR(e.yaw_rate, 0.0, 1e-9);
    EXPECT_NEAR(e.yaw_acc, 0.0, 1e-9);
    // Limits along the whole trajectory: 20001 samples, 40x denser than the search.
    EXPECT_LE(limitRatio(prim.piece, cfg.limits, 20001), 1.0);
    // Minimal: a duration shorter by two bisection tolerances breaks a limit.
    DurationSearch search;
    BoundaryConditions bc{s, e};
    const PolyPiece shorter = solvePiece(bc, prim.duration - 2 * search.time_tolerance);
    EXPECT_GT(limitRatio(shorter, cfg.limits, search.check_samples), 1.0 - search.margin);
    // Cost.
    if (cfg.cost == LatticeCost::kTime) {
      EXPECT_DOUBLE_EQ(prim.cost, prim.duration);
    } else {
      // At least the hover energy of the same duration: P_hover = (m g)^{3/2}/sqrt(2 rho A).
      const EnergyModel& m = cfg.energy;
      const double p_hover =
          std::pow(m.mass * m.gravity, 1.5) / std::sqrt(2 * m.air_density * m.disk_area);
      EXPECT_GE(prim.cost, p_hover * prim.duration * (1 - 1e-6));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Costs, DictionaryTest,
                         ::testing::Combine(::testing::Values(LatticeCost::kTime,
                                                              LatticeCost::kEnergy),
                                            ::testing::Values(1.0, 0.5)));

TEST(Primitive, EnergyOfHoverIsHoverPowerTimesDuration) {
  const EnergyModel m;
  const PolyPiece p = PolyPiece::constant(Vec3(0, 0, 1), 0.0, 2.0);
  const double p_hover =
      std::pow(m.mass * m.gravity, 1.5) / std::sqrt(2 * m.air_density * m.disk_area);
  EXPECT_NEAR(pieceEnergy(p, m), 2.0 * p_hover, 1e-9);
  EXPECT_NEAR(pieceLength(p), 0.0, 1e-12);
}

TEST(Primitive, LengthOfStraightRestToRest) {
  BoundaryConditions bc;
  bc.end.p = Vec3(0.6, 0.8, 0.0);
  EXPECT_NEAR(pieceLength(solvePiece(bc, 2.0), 256), 1.0, 1e-7);
}

}  // namespace
}  // namespace mmx
