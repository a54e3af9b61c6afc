#pragma once
// Geometric tracking controller on SE(3) (T. Lee, M. Leok, N. H. McClamroch, "Geometric
// tracking control of a quadrotor UAV on SE(3)", CDC 2010), written for a z-up world and
// FLU body frame. It follows the flat reference (position, velocity, acceleration, jerk,
// yaw, yaw rate) of the current trajectory:
//
//   e_x = x - x_d,  e_v = v - v_d
//   F_d = -k_x e_x - k_v e_v + m g e_3 + m a_d + D v_d          (desired force, world)
//   f = F_d . R e_3                                              (collective thrust)
//   b_3d = F_d / |F_d|, b_2d = b_3d x b_1c / |.|, b_1d = b_2d x b_3d,  b_1c = (cos psi, sin psi, 0)
//   e_R = 1/2 (R_d^T R - R^T R_d)^vee,  e_W = W - R^T R_d W_d
//   M = -k_R e_R - k_W e_W + W x J W - J (W^ R^T R_d W_d - R^T R_d Wdot_d)
//
// The desired body rate W_d follows from the jerk and the yaw rate by differential
// flatness (Mellinger & Kumar 2011): h = m / |F_d| (j_d - (b_3d . j_d) b_3d),
// W_d = (-h . b_2d, h . b_1d, yaw_rate (e_3 . b_3d)); of Wdot_d only the yaw part
// (0, 0, yaw_acc (e_3 . b_3d)) is used (the reference carries no snap). The gains are normalised:
// k_x, k_v are multiplied by the mass, k_R, k_W by the inertia, so they are natural frequencies
// squared and damping rates (1/s^2, 1/s). The thrust and torques are mapped to rotor speeds through
// the rotor geometry and clamped to the motor limits.
//
// Thread-safety: compute() is const and keeps no state; one controller can serve several
// threads.
#include "mmx/common/fields.hpp"
#include "mmx/dynamics/flat_state.hpp"
#include "mmx/dynamics/quadrotor.hpp"

namespace mmx {

/// Config section `controller`. Defaults tuned for the default vehicle (Pelican): position
/// loop ~2.5 rad/s, attitude loop ~15 rad/s (well below the 80 rad/s motor bandwidth).
struct ControllerConfig {
  Vec3 k_position = Vec3(6.25, 6.25, 9.0);      // 1/s^2
  Vec3 k_velocity = Vec3(4.5, 4.5, 5.4);        // 1/s
  Vec3 k_attitude = Vec3(225.0, 225.0, 100.0);  // 1/s^2
  Vec3 k_rate = Vec3(27.0, 27.0, 18.0);         // 1/s
  bool drag_feedforward = true;  // add the model's drag at the reference velocity to F_d
  double max_tilt_deg = 35.0;    // limit on the angle between F_d and the vertical

  template <class V>
  void visit(V& v) {
    v.field("k_position", k_position, "position gains, mass-normalised (1/s^2)");
    v.field("k_velocity", k_velocity, "velocity gains, mass-normalised (1/s)");
    v.field("k_attitude", k_attitude, "attitude gains, inertia-normalised (1/s^2)");
    v.field("k_rate", k_rate, "body-rate gains, inertia-normalised (1/s)");
    v.field("drag_feedforward", drag_feedforward,
            "compensate the model's linear drag at the reference velocity");
    v.field("max_tilt_deg", max_tilt_deg, "largest commanded tilt (deg)", Range::open(0, 90));
    v.check(k_position.minCoeff() > 0 && k_velocity.minCoeff() > 0 && k_attitude.minCoeff() > 0 &&
                k_rate.minCoeff() > 0,
            "k_position", "every gain must be > 0");
  }
};

/// Diagnostics of one control computation.
struct ControlOutput {
  Eigen::Vector4d motor_speed_cmd = Eigen::Vector4d::Zero();  // rad/s
  double thrust = 0.0;                                        // N
  Vec3 torque = Vec3::Zero();                                 // N m, body
  Mat3 R_desired = Mat3::Identity();
  Vec3 e_R = Vec3::Zero();
};

class SE3Controller {
 public:
  /// `model` is the controller's knowledge of the vehicle (normally the simulated one).
  SE3Controller(const QuadrotorConfig& model, const ControllerConfig& config);

  /// Rotor speed command tracking `ref` from state `s`.
  Eigen::Vector4d compute(const QuadState& s, const FlatState& ref) const {
    return computeFull(s, ref).motor_speed_cmd;
  }
  ControlOutput computeFull(const QuadState& s, const FlatState& ref) const;

  const ControllerConfig& config() const { return config_; }

 private:
  QuadrotorConfig model_;
  ControllerConfig config_;
  MotorMixer mixer_;
};

}  // namespace mmx
