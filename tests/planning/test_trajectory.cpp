// Polynomial pieces and trajectories: derivatives against finite differences, the frame
// transform against transforming samples, clamping and piece lookup.
#include <gtest/gtest.h>

#include "mmx/common/random.hpp"
#include "mmx/planning/primitive.hpp"
#include "mmx/planning/trajectory.hpp"

namespace mmx {
namespace {

PolyPiece randomPiece(Rng& rng, double duration) {
  PolyPiece p;
  p.duration = duration;
  for (auto& axis : p.coeffs)
    for (auto& c : axis) c = 2.0 * rng.uniform() - 1.0;
  return p;
}

class PieceTest : public ::testing::TestWithParam<double> {};

TEST_P(PieceTest, DerivativesMatchFiniteDifferences) {
  Rng rng(streamSeed(1, 2, 3));
  const PolyPiece p = randomPiece(rng, GetParam());
  const double h = 1e-5;
  for (int k = 1; k < 10; ++k) {
    const double t = GetParam() * k / 10.0;
    double o[4], om[4], op[4];
    for (int axis = 0; axis < 4; ++axis) {
      p.evalAxis(axis, t, o);
      p.evalAxis(axis, t - h, om);
      p.evalAxis(axis, t + h, op);
      // Central differences of each derivative give the next one.
      for (int d = 0; d < 3; ++d) {
        const double scale = 1.0 + std::abs(o[d + 1]);
        EXPECT_NEAR((op[d] - om[d]) / (2 * h), o[d + 1], 1e-5 * scale) << axis << " " << d;
      }
    }
  }
}

TEST_P(PieceTest, TransformCommutesWithSampling) {
  Rng rng(streamSeed(1, 2, 4));
  const PolyPiece p = randomPiece(rng, GetParam());
  const Vec3 offset(1.5, -2.0, 0.3);
  const double dyaw = 0.7;
  const PolyPiece q = p.transformed(offset, dyaw);
  const Mat3 R = rotationFromRpy(0, 0, dyaw);
  for (int k = 0; k <= 10; ++k) {
    const double t = GetParam() * k / 10.0;
    const FlatState a = p.sample(t), b = q.sample(t);
    EXPECT_LT((R * a.p + offset - b.p).norm(), 1e-9);
    EXPECT_LT((R * a.v - b.v).norm(), 1e-9);
    EXPECT_LT((R * a.a - b.a).norm(), 1e-9);
    EXPECT_LT((R * a.j - b.j).norm(), 1e-9);
    EXPECT_NEAR(a.yaw + dyaw, b.yaw, 1e-12);
    EXPECT_NEAR(a.yaw_rate, b.yaw_rate, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Durations, PieceTest, ::testing::Values(0.3, 1.0, 2.5));

TEST(Trajectory, PiecesChainAndClamp) {
  const PolyPiece a = PolyPiece::constant(Vec3(1, 2, 3), 0.5, 1.0);
  const PolyPiece b = PolyPiece::constant(Vec3(4, 5, 6), 1.5, 2.0);
  Trajectory t({a, b});
  EXPECT_DOUBLE_EQ(t.duration(), 3.0);
  EXPECT_EQ(t.sample(-1.0).p, Vec3(1, 2, 3));
  EXPECT_EQ(t.sample(0.5).p, Vec3(1, 2, 3));
  EXPECT_EQ(t.sample(1.5).p, Vec3(4, 5, 6));
  EXPECT_EQ(t.sample(10.0).p, Vec3(4, 5, 6));
  EXPECT_DOUBLE_EQ(t.sample(10.0).yaw, 1.5);
  EXPECT_DOUBLE_EQ(t.pieceStart(1), 1.0);
}

TEST(Trajectory, SolvedPiecesJoinContinuously) {
  BoundaryConditions bc1, bc2;
  bc1.end.p = Vec3(0.75, 0.0, 0.0);
  bc1.end.v = Vec3(0.25, 0.0, 0.0);
  bc1.end.yaw = 0.0;
  bc2.start = bc1.end;
  bc2.end.p = Vec3(1.5, 0.75, 0.0);
  bc2.end.yaw = kPi / 4;
  Trajectory t({solvePiece(bc1, 2.0), solvePiece(bc2, 3.0)});
  const FlatState l = t.sample(2.0 - 1e-9), r = t.sample(2.0 + 1e-9);
  EXPECT_LT((l.p - r.p).norm(), 1e-8);
  EXPECT_LT((l.v - r.v).norm(), 1e-7);
  EXPECT_LT((l.a - r.a).norm(), 1e-6);
}

}  // namespace
}  // namespace mmx
