#include "mmx/dynamics/controller.hpp"

#include <algorithm>
#include <cmath>

namespace mmx {
namespace {

Vec3 vee(const Mat3& m) { return Vec3(m(2, 1), m(0, 2), m(1, 0)); }

Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

}  // namespace

SE3Controller::SE3Controller(const QuadrotorConfig& model, const ControllerConfig& config)
    : model_(model), config_(config), mixer_(model) {}

ControlOutput SE3Controller::computeFull(const QuadState& s, const FlatState& ref) const {
  ControlOutput out;
  const double m = model_.mass;
  const Mat3 R = s.R_world_body();
  const Vec3 e3 = Vec3::UnitZ();

  // Desired force (world): PD on position and velocity plus feed-forward.
  const Vec3 e_x = s.p - ref.p;
  const Vec3 e_v = s.v - ref.v;
  Vec3 F_d = -m * config_.k_position.cwiseProduct(e_x) - m * config_.k_velocity.cwiseProduct(e_v) +
             m * model_.gravity * e3 + m * ref.a;
  if (config_.drag_feedforward) F_d += R * model_.linear_drag.cwiseProduct(R.transpose() * ref.v);
  // Tilt limit: keep the vertical component, shrink the horizontal one.
  F_d.z() = std::max(F_d.z(), 0.1 * m * model_.gravity);
  const double max_horizontal = F_d.z() * std::tan(config_.max_tilt_deg * kDegToRad);
  const double horizontal = F_d.head<2>().norm();
  if (horizontal > max_horizontal) F_d.head<2>() *= max_horizontal / horizontal;

  const double f = F_d.dot(R * e3);

  // Desired attitude from the force direction and the reference heading.
  const Vec3 b3d = F_d.normalized();
  const Vec3 b1c(std::cos(ref.yaw), std::sin(ref.yaw), 0.0);
  const Vec3 b2d = b3d.cross(b1c).normalized();
  const Vec3 b1d = b2d.cross(b3d);
  Mat3 R_d;
  R_d.col(0) = b1d;
  R_d.col(1) = b2d;
  R_d.col(2) = b3d;

  // Desired body rate from the jerk and the yaw rate (differential flatness).
  const Vec3 h = (m / F_d.norm()) * (ref.j - b3d.dot(ref.j) * b3d);
  const Vec3 W_d(-h.dot(b2d), h.dot(b1d), ref.yaw_rate * e3.dot(b3d));
  // Its derivative: only the yaw part is known without snap.
  const Vec3 Wdot_d(0.0, 0.0, ref.yaw_acc * e3.dot(b3d));

  // Attitude errors and moment (Lee et al. 2010, eqs. for e_R, e_Omega and M).
  const Vec3 e_R = 0.5 * vee(R_d.transpose() * R - R.transpose() * R_d);
  const Mat3 R_body_desired = R.transpose() * R_d;
  const Vec3 W_d_body = R_body_desired * W_d;
  const Vec3 e_W = s.omega_body - W_d_body;
  const Vec3& J = model_.inertia;
  const Vec3 W = s.omega_body;
  const Vec3 M = -J.cwiseProduct(config_.k_attitude.cwiseProduct(e_R)) -
                 J.cwiseProduct(config_.k_rate.cwiseProduct(e_W)) + W.cross(J.cwiseProduct(W)) -
                 J.cwiseProduct(hat(W) * W_d_body - R_body_desired * Wdot_d);

  // Rotor thrusts, clamped to what the motors can give, then rotor speeds.
  const Eigen::Vector4d wrench(f, M.x(), M.y(), M.z());
  Eigen::Vector4d thrusts = mixer_.wrench_to_thrust * wrench;
  const double k_f = model_.thrust_coefficient;
  const double f_min = k_f * model_.min_motor_speed * model_.min_motor_speed;
  const double f_max = k_f * model_.max_motor_speed * model_.max_motor_speed;
  for (int i = 0; i < 4; ++i) {
    thrusts[i] = std::clamp(thrusts[i], f_min, f_max);
    out.motor_speed_cmd[i] = std::sqrt(thrusts[i] / k_f);
  }
  out.thrust = f;
  out.torque = M;
  out.R_desired = R_d;
  out.e_R = e_R;
  return out;
}

}  // namespace mmx
