// Rigid-body dynamics against closed forms: free fall, constant thrust, first-order motors,
// constant torque about a principal axis, and torque-free rotation (conserved angular
// momentum and energy).
#include <gtest/gtest.h>

#include "mmx/common/random.hpp"
#include "mmx/dynamics/quadrotor.hpp"

namespace mmx {
namespace {

QuadrotorConfig noDrag() {
  QuadrotorConfig c;
  c.linear_drag.setZero();
  return c;
}

TEST(Quadrotor, MixerIsInvertibleAndHoverBalancesGravity) {
  for (RotorLayout layout : {RotorLayout::kPlus, RotorLayout::kX}) {
    QuadrotorConfig c;
    c.layout = layout;
    const MotorMixer mixer(c);
    EXPECT_LT(
        (mixer.thrust_to_wrench * mixer.wrench_to_thrust - Eigen::Matrix4d::Identity()).norm(),
        1e-12);
    const Quadrotor quad(c);
    const Eigen::Vector4d w = quad.wrench(Eigen::Vector4d::Constant(quad.hoverMotorSpeed()));
    EXPECT_NEAR(w[0], c.mass * c.gravity, 1e-12);
    EXPECT_LT(w.tail<3>().norm(), 1e-12);
  }
}

TEST(Quadrotor, FreeFallIsExact) {
  const QuadrotorConfig c = noDrag();
  QuadState s;
  s.p = Vec3(1, 2, 10);
  s.v = Vec3(0.5, 0, 1);
  Quadrotor quad(c, s);
  const double dt = quad.defaultStep();
  for (int i = 0; i < 500; ++i) quad.step(Eigen::Vector4d::Zero(), dt);
  const double t = 500 * dt;
  const Vec3 expected = s.p + s.v * t - 0.5 * c.gravity * t * t * Vec3::UnitZ();
  EXPECT_LT((quad.state().p - expected).norm(), 1e-9);
  EXPECT_NEAR(quad.time(), 1.0, 1e-12);
}

TEST(Quadrotor, ConstantThrustAcceleratesUniformly) {
  const QuadrotorConfig c = noDrag();
  Quadrotor quad(c);
  const double speed = 1.1 * quad.hoverMotorSpeed();
  QuadState s;
  s.motor_speed.setConstant(speed);
  quad.setState(s);
  const double dt = quad.defaultStep();
  for (int i = 0; i < 1000; ++i) quad.step(Eigen::Vector4d::Constant(speed), dt);
  const double a = 4 * c.thrust_coefficient * speed * speed / c.mass - c.gravity;
  const double t = 1000 * dt;
  EXPECT_NEAR(quad.state().p.z(), 0.5 * a * t * t, 1e-9);
  EXPECT_LT(quad.state().omega_body.norm(), 1e-12);
}

TEST(Quadrotor, MotorsAreFirstOrder) {
  const QuadrotorConfig c = noDrag();
  Quadrotor quad(c);
  QuadState s;
  s.motor_speed.setConstant(300.0);
  quad.setState(s);
  const Eigen::Vector4d cmd(600, 600, 100, 100);  // two up, two down
  const double dt = quad.defaultStep();
  for (int i = 0; i < 25; ++i) quad.step(cmd, dt);
  const double t = 25 * dt;
  const double up = 600 + (300 - 600) * std::exp(-t / c.motor_time_constant_up);
  const double down = 100 + (300 - 100) * std::exp(-t / c.motor_time_constant_down);
  EXPECT_NEAR(quad.state().motor_speed[0], up, 1e-6 * up);
  EXPECT_NEAR(quad.state().motor_speed[2], down, 1e-6 * down);
  // Commands are clamped to the motor limits.
  for (int i = 0; i < 2000; ++i) quad.step(Eigen::Vector4d::Constant(5000.0), dt);
  EXPECT_LE(quad.state().motor_speed.maxCoeff(), c.max_motor_speed + 1e-9);
}

// A constant torque about one principal axis from rest: omega = tau / J t, angle tau/(2J) t^2.
class TorqueTest : public ::testing::TestWithParam<int> {};

TEST_P(TorqueTest, ConstantTorqueAboutPrincipalAxis) {
  const int axis = GetParam();
  const QuadrotorConfig c = noDrag();
  Quadrotor quad(c);
  const MotorMixer mixer(c);
  Eigen::Vector4d wrench(c.mass * c.gravity, 0, 0, 0);
  wrench[1 + axis] = axis == 2 ? 0.01 : 0.05;  // N m
  const Eigen::Vector4d thrusts = mixer.wrench_to_thrust * wrench;
  const Eigen::Vector4d speeds = (thrusts / c.thrust_coefficient).cwiseSqrt();
  QuadState s;
  s.motor_speed = speeds;
  quad.setState(s);
  const double dt = quad.defaultStep();
  for (int i = 0; i < 100; ++i) quad.step(speeds, dt);
  const double t = 100 * dt;
  const double alpha = wrench[1 + axis] / c.inertia[axis];
  EXPECT_NEAR(quad.state().omega_body[axis], alpha * t, 1e-9);
  const Eigen::AngleAxisd aa(quad.state().q_world_body);
  EXPECT_NEAR(aa.angle(), 0.5 * alpha * t * t, 1e-9);
  EXPECT_NEAR(std::abs(aa.axis()[axis]), 1.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Axes, TorqueTest, ::testing::Values(0, 1, 2));

TEST(Quadrotor, TorqueFreeRotationConservesMomentumAndEnergy) {
  QuadrotorConfig c = noDrag();
  c.inertia = Vec3(0.01, 0.015, 0.02);  // asymmetric: the motion is not trivial
  Rng rng(streamSeed(7, 1, 0));
  QuadState s;
  s.omega_body = Vec3(rng.normal(), rng.normal(), rng.normal()) * 3.0;
  Quadrotor quad(c, s);
  auto momentum = [&](const QuadState& st) {
    return Vec3(st.R_world_body() * c.inertia.cwiseProduct(st.omega_body));
  };
  auto energy = [&](const QuadState& st) {
    return 0.5 * st.omega_body.dot(c.inertia.cwiseProduct(st.omega_body));
  };
  const Vec3 L0 = momentum(s);
  const double E0 = energy(s);
  for (int i = 0; i < 1000; ++i) quad.step(Eigen::Vector4d::Zero(), quad.defaultStep());
  EXPECT_LT((momentum(quad.state()) - L0).norm(), 1e-8 * L0.norm());
  EXPECT_NEAR(energy(quad.state()), E0, 1e-8 * E0);
}

TEST(Quadrotor, LinearDragDecaysVelocityExponentially) {
  QuadrotorConfig c;
  Quadrotor quad(c);
  QuadState s = quad.hoverState(Vec3::Zero(), 0.3);
  s.v = Vec3(1.0, -0.5, 0);
  quad.setState(s);
  const double hover = quad.hoverMotorSpeed();
  for (int i = 0; i < 500; ++i) quad.step(Eigen::Vector4d::Constant(hover), quad.defaultStep());
  // Level attitude, equal horizontal coefficients: v(t) = v0 exp(-D t / m).
  EXPECT_LT((quad.state().v - s.v * std::exp(-c.linear_drag.x() / c.mass)).norm(), 1e-9);
  EXPECT_NEAR(quad.state().p.z(), 0.0, 1e-12);
}

}  // namespace
}  // namespace mmx
