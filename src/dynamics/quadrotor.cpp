#include "mmx/dynamics/quadrotor.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace mmx {

double QuadState::yaw() const {
  const Vec3 x_world = q_world_body * Vec3::UnitX();
  return std::atan2(x_world.y(), x_world.x());
}

MotorMixer::MotorMixer(const QuadrotorConfig& c) {
  // Rotor i sits at angle theta_i on its arm; spins alternate, rotor 0 clockwise seen from
  // above. A clockwise rotor's drag torque on the body is +z (it opposes the rotor's spin).
  const double offset = c.layout == RotorLayout::kPlus ? 0.0 : kPi / 4;
  for (int i = 0; i < 4; ++i) {
    const double theta = offset + i * kPi / 2;
    const double spin_ccw = (i % 2 == 0) ? -1.0 : 1.0;
    thrust_to_wrench(0, i) = 1.0;
    thrust_to_wrench(1, i) = c.arm_length * std::sin(theta);
    thrust_to_wrench(2, i) = -c.arm_length * std::cos(theta);
    thrust_to_wrench(3, i) = -spin_ccw * c.moment_coefficient;
  }
  wrench_to_thrust = thrust_to_wrench.inverse();
}

Quadrotor::Quadrotor(const QuadrotorConfig& config, const QuadState& initial)
    : config_(config), mixer_(config), state_(initial) {}

double Quadrotor::hoverMotorSpeed() const {
  return std::sqrt(config_.mass * config_.gravity / (4.0 * config_.thrust_coefficient));
}

QuadState Quadrotor::hoverState(const Vec3& p, double yaw) const {
  QuadState s;
  s.p = p;
  s.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
  s.motor_speed.setConstant(hoverMotorSpeed());
  return s;
}

Eigen::Vector4d Quadrotor::wrench(const Eigen::Vector4d& motor_speed) const {
  const Eigen::Vector4d thrusts =
      config_.thrust_coefficient * motor_speed.array().square().matrix();
  return mixer_.thrust_to_wrench * thrusts;
}

Quadrotor::Derivative Quadrotor::derivative(const QuadState& s, const Eigen::Vector4d& cmd) const {
  Derivative d;
  const Eigen::Quaterniond q = s.q_world_body.normalized();
  const Mat3 R = q.toRotationMatrix();
  const Eigen::Vector4d w = wrench(s.motor_speed);
  // Translation: thrust along body z, linear drag in the body frame, gravity.
  const Vec3 drag_body = -config_.linear_drag.cwiseProduct(R.transpose() * s.v);
  d.dp = s.v;
  d.dv = (R * (Vec3(0, 0, w[0]) + drag_body)) / config_.mass - Vec3(0, 0, config_.gravity);
  // Attitude: q_dot = 1/2 q (x) (0, omega).
  const Eigen::Quaterniond omega_q(0.0, s.omega_body.x(), s.omega_body.y(), s.omega_body.z());
  const Eigen::Quaterniond dq = q * omega_q;
  d.dq = 0.5 * Eigen::Vector4d(dq.w(), dq.x(), dq.y(), dq.z());
  // Euler's equations with a diagonal inertia: J omega_dot = tau - omega x J omega.
  const Vec3 J_omega = config_.inertia.cwiseProduct(s.omega_body);
  d.domega = (w.tail<3>() - s.omega_body.cross(J_omega)).cwiseQuotient(config_.inertia);
  // First-order motors, faster when spinning up than down.
  for (int i = 0; i < 4; ++i) {
    const double tau = cmd[i] > s.motor_speed[i] ? config_.motor_time_constant_up
                                                 : config_.motor_time_constant_down;
    d.dmotor[i] = (cmd[i] - s.motor_speed[i]) / tau;
  }
  return d;
}

void Quadrotor::step(const Eigen::Vector4d& motor_speed_cmd, double dt) {
  const Eigen::Vector4d cmd =
      motor_speed_cmd.cwiseMax(config_.min_motor_speed).cwiseMin(config_.max_motor_speed);
  auto advance = [](const QuadState& s, const Derivative& d, double h) {
    QuadState o;
    o.p = s.p + h * d.dp;
    o.v = s.v + h * d.dv;
    o.q_world_body =
        Eigen::Quaterniond(s.q_world_body.w() + h * d.dq[0], s.q_world_body.x() + h * d.dq[1],
                           s.q_world_body.y() + h * d.dq[2], s.q_world_body.z() + h * d.dq[3]);
    o.omega_body = s.omega_body + h * d.domega;
    o.motor_speed = s.motor_speed + h * d.dmotor;
    return o;
  };
  // Classical RK4.
  const QuadState& s0 = state_;
  const Derivative k1 = derivative(s0, cmd);
  const Derivative k2 = derivative(advance(s0, k1, 0.5 * dt), cmd);
  const Derivative k3 = derivative(advance(s0, k2, 0.5 * dt), cmd);
  const Derivative k4 = derivative(advance(s0, k3, dt), cmd);
  Derivative sum;
  sum.dp = k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp;
  sum.dv = k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv;
  sum.dq = k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq;
  sum.domega = k1.domega + 2 * k2.domega + 2 * k3.domega + k4.domega;
  sum.dmotor = k1.dmotor + 2 * k2.dmotor + 2 * k3.dmotor + k4.dmotor;
  QuadState next = advance(s0, sum, dt / 6.0);
  next.q_world_body.normalize();
  state_ = next;
  t_ += dt;
}

}  // namespace mmx
