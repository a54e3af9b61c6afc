// SE(3) tracking controller closed around the simulated vehicle: hover, reference steps,
// and the lattice's primitives.
#include <gtest/gtest.h>

#include <cstdio>

#include "mmx/dynamics/controller.hpp"
#include "mmx/dynamics/quadrotor.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"

namespace mmx {
namespace {

// Wrapped yaw difference (rad).
double yawError(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

TEST(Controller, HoverHoldsPositionWithinAMillimetreFor10s) {
  const QuadrotorConfig vehicle;
  Quadrotor quad(vehicle);
  quad.setState(quad.hoverState(Vec3(1.0, 2.0, 1.5), 0.7));
  const SE3Controller controller(vehicle, ControllerConfig{});
  FlatState ref;
  ref.p = Vec3(1.0, 2.0, 1.5);
  ref.yaw = 0.7;
  double worst = 0.0, worst_yaw = 0.0;
  const int steps = static_cast<int>(10.0 * vehicle.physics_rate_hz);
  for (int i = 0; i < steps; ++i) {
    quad.step(controller.compute(quad.state(), ref), quad.defaultStep());
    worst = std::max(worst, (quad.state().p - ref.p).norm());
    worst_yaw = std::max(worst_yaw, std::abs(yawError(quad.state().yaw(), ref.yaw)));
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst_yaw, 1e-3);
}

// A 1 m step of the position reference (or a 1 rad step of yaw) is tracked with bounded
// overshoot and settles within 2 % and stays there.
struct StepCase {
  const char* name;
  Vec3 dp;
  double dyaw;
};

class StepTest : public ::testing::TestWithParam<StepCase> {};

TEST_P(StepTest, StepIsTrackedWithBoundedOvershootAndSettles) {
  const StepCase& sc = GetParam();
  const QuadrotorConfig vehicle;
  Quadrotor quad(vehicle);
  const Vec3 p0(0.0, 0.0, 1.5);
  quad.setState(quad.hoverState(p0, 0.0));
  const SE3Controller controller(vehicle, ControllerConfig{});
  FlatState ref;
  ref.p = p0 + sc.dp;
  ref.yaw = sc.dyaw;
  const double size = sc.dp.norm() + std::abs(sc.dyaw);
  const Vec3 dir = sc.dp.norm() > 0 ? Vec3(sc.dp.normalized()) : Vec3::Zero();
  double overshoot = 0.0, settle_time = 0.0, max_tilt = 0.0;
  const double dt = quad.defaultStep();
  for (int i = 0; i < static_cast<int>(8.0 / dt); ++i) {
    quad.step(controller.compute(quad.state(), ref), dt);
    const double t = (i + 1) * dt;
    // Progress along the step (1 = done), for position or yaw.
    const double progress = sc.dp.norm() > 0 ? (quad.state().p - p0).dot(dir) / sc.dp.norm()
                                             : quad.state().yaw() / sc.dyaw;
    overshoot = std::max(overshoot, progress - 1.0);
    const double err =
        (quad.state().p - ref.p).norm() + std::abs(yawError(quad.state().yaw(), ref.yaw));
    if (err > 0.02 * size) settle_time = t;
    const Vec3 z_body = quad.state().R_world_body().col(2);
    max_tilt = std::max(max_tilt, std::acos(std::clamp(z_body.z(), -1.0, 1.0)));
  }
  std::printf("step %s: overshoot %.1f %%, 2%% settling %.2f s, max tilt %.1f deg\n", sc.name,
              100 * overshoot, settle_time, max_tilt / kDegToRad);
  EXPECT_LT(overshoot, 0.10);
  EXPECT_LT(settle_time, 4.0);
  EXPECT_LT(max_tilt, ControllerConfig{}.max_tilt_deg * kDegToRad + 0.05);
}

INSTANTIATE_TEST_SUITE_P(Axes, StepTest,
                         ::testing::Values(StepCase{"x", Vec3(1, 0, 0), 0.0},
                                           StepCase{"y", Vec3(0, 1, 0), 0.0},
                                           StepCase{"z", Vec3(0, 0, 1), 0.0},
                                           StepCase{"diag", Vec3(1, -1, 0.5), 0.0},
                                           StepCase{"yaw", Vec3(0, 0, 0), 1.0}),
                         [](const auto& info) { return std::string(info.param.name); });

// Following whole candidates of a depth-2 lattice from rest and from the moving start.
class TrackingTest : public ::testing::TestWithParam<int> {};

TEST_P(TrackingTest, FollowsLatticeCandidates) {
  LatticeConfig lc;
  lc.depth = 2;
  const Lattice lattice(lc);
  const QuadrotorConfig vehicle;
  const SE3Controller controller(vehicle, ControllerConfig{});
  FlatState start;
  start.p = Vec3(0.0, 0.0, 1.5);
  start.yaw = 0.4;
  const double speed = lc.speed_values[static_cast<size_t>(GetParam())];
  start.v = speed * Vec3(std::cos(start.yaw), std::sin(start.yaw), 0.0);
  const CandidateSet set = lattice.expand(start);
  double worst = 0.0, worst_yaw = 0.0, sum_sq = 0.0;
  long samples = 0;
  // Every 25th candidate (a spread of directions and depths) and the hover candidate.
  for (size_t c = 0; c < set.candidates.size(); c += (c + 25 < set.candidates.size() ? 25 : 1)) {
    const Trajectory traj = set.trajectory(static_cast<int>(c));
    Quadrotor quad(vehicle);
    QuadState s = quad.hoverState(start.p, start.yaw);
    s.v = start.v;
    quad.setState(s);
    const double dt = quad.defaultStep();
    const int steps = static_cast<int>(std::ceil(traj.duration() / dt));
    for (int i = 0; i < steps; ++i) {
      quad.step(controller.compute(quad.state(), traj.sample(i * dt)), dt);
      const FlatState ref = traj.sample((i + 1) * dt);
      const double e = (quad.state().p - ref.p).norm();
      worst = std::max(worst, e);
      sum_sq += e * e;
      ++samples;
      worst_yaw = std::max(worst_yaw, std::abs(yawError(quad.state().yaw(), ref.yaw)));
    }
  }
  std::printf(
      "tracking from %.2f m/s: max position error %.1f mm, rms %.1f mm, max yaw error "
      "%.2f deg\n",
      speed, 1e3 * worst, 1e3 * std::sqrt(sum_sq / samples), worst_yaw / kDegToRad);
  // Measured: 8.9 mm max, 2.5 mm rms, 0.7 deg (default vehicle and gains, 500 Hz).
  EXPECT_LT(worst, 0.015);
  EXPECT_LT(worst_yaw, 1.5 * kDegToRad);
}

INSTANTIATE_TEST_SUITE_P(StartSpeeds, TrackingTest, ::testing::Values(0, 1));

// Receding horizon with a replan in the middle of an edge: the new candidates start in the
// current reference state (Lattice::expand refits the root edges), so the reference is
// continuous at the switch and the tracking error stays at the level of a single candidate.
TEST(Controller, TracksAcrossAReplanInTheMiddleOfAnEdge) {
  const Lattice lattice(LatticeConfig{});
  const QuadrotorConfig vehicle;
  const SE3Controller controller(vehicle, ControllerConfig{});
  Quadrotor quad(vehicle);
  FlatState start;
  start.p = Vec3(0.0, 0.0, 1.5);
  quad.setState(quad.hoverState(start.p, 0.0));
  const double dt = quad.defaultStep();
  double worst = 0.0, worst_jump = 0.0;
  FlatState ref_start = start;
  Trajectory traj;
  int switches = 0;
  for (int pick : {100, 37, 150, 60}) {
    const CandidateSet set = lattice.expand(ref_start);
    const int c = std::min(pick, static_cast<int>(set.candidates.size()) - 1);
    const Trajectory next = set.trajectory(c);
    if (!traj.empty()) {
      const FlatState a = ref_start, b = next.sample(0.0);
      worst_jump =
          std::max({worst_jump, (a.p - b.p).norm(), (a.v - b.v).norm(), (a.a - b.a).norm()});
      ++switches;
    }
    traj = next;
    // Fly 60 % of the candidate, then replan from the reference state there.
    const int steps = static_cast<int>(0.6 * traj.duration() / dt);
    for (int i = 0; i < steps; ++i) {
      quad.step(controller.compute(quad.state(), traj.sample(i * dt)), dt);
      worst = std::max(worst, (quad.state().p - traj.sample((i + 1) * dt).p).norm());
    }
    ref_start = traj.sample(steps * dt);
  }
  std::printf("replanning mid-edge: max position error %.1f mm, reference jump %.2g\n", 1e3 * worst,
              worst_jump);
  EXPECT_EQ(switches, 3);
  EXPECT_LT(worst_jump, 1e-9);
  EXPECT_LT(worst, 0.015);
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

// Emergency stops cut out of real candidates: the vehicle follows a candidate, and at some
// time the reference is replaced by the emergency stop from the reference state there (as
// the runner does when nothing is feasible and the committed motion is blocked); one frame
// later a candidate is feasible again and is flown from the stop's reference state (the
// runner replans every frame while braking). The stop must stay within the speed and
// acceleration limits and, like every other reference, be tracked within the feasibility
// check's tracking_bound, and so must the plan after it.
TEST(Controller, EmergencyStopsCutFromCandidatesAreTrackedWithinTheBound) {
  const LatticeConfig lc;
  const Lattice lattice(lc);
  const QuadrotorConfig vehicle;
  const SE3Controller controller(vehicle, ControllerConfig{});
  const FeasibilityConfig feasibility;
  const MotionLimits& limits = lc.limits;
  double worst_stop = 0.0, worst_after = 0.0, worst_ratio = 0.0, worst_dist = 0.0, worst_T = 0.0;
  int stops = 0;
  // At rest, at the lattice's cruise speed, and at a global move's full speed.
  for (const double speed : {0.0, 0.25, 1.0}) {
    FlatState start;
    start.p = Vec3(0.0, 0.0, 1.5);
    start.yaw = 0.4 + speed;
    start.v = speed * Vec3(std::cos(start.yaw), std::sin(start.yaw), 0.0);
    const CandidateSet set = lattice.expand(start);
    for (size_t c = 0; c < set.candidates.size(); c += 37) {
      const Trajectory traj = set.trajectory(static_cast<int>(c));
      for (int cut = 1; cut <= 5; ++cut) {
        Quadrotor q(vehicle);
        QuadState s = q.hoverState(start.p, start.yaw);
        s.v = start.v;
        q.setState(s);
        const double dt = q.defaultStep();
        const int n_cut = static_cast<int>((0.05 + 0.03 * cut * traj.duration()) / dt);
        for (int i = 0; i < n_cut; ++i)
          q.step(controller.compute(q.state(), traj.sample(i * dt)), dt);
        const FlatState from = traj.sample(n_cut * dt);
        if (from.v.norm() > limits.max_speed || from.a.norm() > limits.max_accel) continue;
        const PolyPiece stop = emergencyStopPiece(from, limits);
        const Trajectory ref({stop});
        const int n_stop = static_cast<int>(0.2 / dt);  // one frame of braking
        double e_stop = 0.0;
        for (int i = 0; i < n_stop; ++i) {
          q.step(controller.compute(q.state(), ref.sample(i * dt)), dt);
          e_stop = std::max(e_stop, (q.state().p - ref.sample((i + 1) * dt).p).norm());
        }
        const CandidateSet after = lattice.expand(ref.sample(n_stop * dt));
        const Trajectory next =
            after.trajectory(static_cast<int>((c * 7 + cut) % after.candidates.size()));
        double e_after = 0.0;
        for (int i = 0; i < static_cast<int>(1.5 / dt); ++i) {
          q.step(controller.compute(q.state(), next.sample(i * dt)), dt);
          e_after = std::max(e_after, (q.state().p - next.sample((i + 1) * dt).p).norm());
        }
        worst_stop = std::max(worst_stop, e_stop);
        worst_after = std::max(worst_after, e_after);
        worst_ratio = std::max(worst_ratio, limitRatio(stop, limits, 256));
        worst_dist = std::max(worst_dist, (ref.sample(stop.duration).p - from.p).norm());
        worst_T = std::max(worst_T, stop.duration);
        const FlatState end = ref.sample(stop.duration);
        EXPECT_LT(end.v.norm(), 1e-9);
        EXPECT_LT(end.a.norm(), 1e-9);
        ++stops;
      }
    }
  }
  // Global moves: from rest to a cruise at up to the speed limit, climbing, descending or
  // level, turning at the yaw-rate limit or not, cut while still accelerating and at
  // cruise. (An emergency at 0.27 m/s turning at 0.99 rad/s was tracked with 106 mm of
  // error by the stop that turned back to the start yaw; here such stops gave 112-118 mm.)
  for (const Vec3& dir : {Vec3(1, -1, 1.1), Vec3(1, 1, -1), Vec3(0, 1, 0), Vec3(0.2, 0, 1)}) {
    for (const double speed : {0.2, 0.5, 0.87, 1.0}) {
      for (const double yaw_rate : {0.0, 0.95}) {
        BoundaryConditions bc;
        bc.start.p = Vec3(0.0, 0.0, 1.5);
        const double T = 3.0;
        bc.end.v = speed * dir.normalized();
        bc.end.p = bc.start.p + 0.5 * T * bc.end.v;
        bc.end.yaw_rate = yaw_rate;
        bc.end.yaw = 0.5 * T * yaw_rate;
        FlatState cruise = bc.end;
        cruise.p += 2.0 * bc.end.v;
        cruise.yaw += 2.0 * yaw_rate;
        const Trajectory traj({solvePiece(bc, T), solvePiece({bc.end, cruise}, 2.0)});
        for (const double t_cut : {2.0, 2.6, 3.5}) {
          Quadrotor q(vehicle);
          q.setState(q.hoverState(bc.start.p, 0.0));
          const double dt = q.defaultStep();
          const int n_cut = static_cast<int>(t_cut / dt);
          for (int i = 0; i < n_cut; ++i)
            q.step(controller.compute(q.state(), traj.sample(i * dt)), dt);
          const FlatState from = traj.sample(n_cut * dt);
          const PolyPiece stop = emergencyStopPiece(from, limits);
          const Trajectory ref({stop});
          double e_stop = 0.0;
          for (int i = 0; i < static_cast<int>((stop.duration + 1.0) / dt); ++i) {
            q.step(controller.compute(q.state(), ref.sample(i * dt)), dt);
            e_stop = std::max(e_stop, (q.state().p - ref.sample((i + 1) * dt).p).norm());
          }
          worst_stop = std::max(worst_stop, e_stop);
          worst_ratio = std::max(worst_ratio, limitRatio(stop, limits, 256));
          worst_dist = std::max(worst_dist, (ref.sample(stop.duration).p - from.p).norm());
          worst_T = std::max(worst_T, stop.duration);
          ++stops;
        }
      }
    }
  }
  std::printf(
      "%d emergency stops: max tracking error %.1f mm in the stop, %.1f mm in the plan after it; "
      "limit ratio %.3f, longest stop %.2f m in %.2f s\n",
      stops, 1e3 * worst_stop, 1e3 * worst_after, worst_ratio, worst_dist, worst_T);
  EXPECT_GT(stops, 50);
  EXPECT_LE(worst_ratio, 1.0 + 1e-6);
  EXPECT_LT(worst_stop, feasibility.tracking_bound);
  EXPECT_LT(worst_after, feasibility.tracking_bound);
}

}  // namespace
}  // namespace mmx
