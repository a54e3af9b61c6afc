#pragma once
// Built-in 6-DOF rigid-body quadrotor (no external simulator): four rotors with first-order
// motor dynamics and speed limits, thrust f = k_f w^2 and drag torque k_m f per rotor, mass
// and diagonal inertia, linear body-frame drag, gravity; integrated with classical RK4 at a
// fixed step with the motor command held over the step.
//
// Frames: world z up; body x forward, y left, z up (FLU). Attitude q_world_body; angular
// velocity in the body frame.
//
// Thread-safety: a Quadrotor is a plain mutable value, one per simulation; distinct
// instances are independent.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"

namespace mmx {

enum class RotorLayout { kPlus, kX };

/// Config section `vehicle`. Defaults: the AscTec Pelican as modelled by RotorS
/// (rotors_description/urdf/pelican.xacro: 1.0 kg body + four 0.01 kg rotors, arm 0.21 m,
/// rotor radius 0.128 m, k_f 9.9865e-6 N/(rad/s)^2, k_m 0.016 m, motor time constants
/// 0.0125 s up / 0.025 s down, 838 rad/s max). The drag coefficients are RotorS's rotor drag
/// (8.06e-5 N s/m per rad/s) at hover speed, four rotors, horizontal only.
struct QuadrotorConfig {
  double mass = 1.04;                        // kg
  Vec3 inertia = Vec3(0.01, 0.01, 0.02);     // principal moments (kg m^2)
  double arm_length = 0.21;                  // rotor distance from the centre (m)
  RotorLayout layout = RotorLayout::kPlus;   // rotor 0 on the +x arm (plus) or at 45 deg
  double thrust_coefficient = 9.9865e-6;     // k_f (N / (rad/s)^2)
  double moment_coefficient = 0.016;         // k_m: drag torque = k_m * thrust (m)
  double motor_time_constant_up = 0.0125;    // s
  double motor_time_constant_down = 0.025;   // s
  double min_motor_speed = 0.0;              // rad/s
  double max_motor_speed = 838.0;            // rad/s
  Vec3 linear_drag = Vec3(0.16, 0.16, 0.0);  // body-frame drag D: F = -R D R^T v (N s/m)
  double gravity = 9.81;                     // m/s^2
  double physics_rate_hz = 500.0;            // fixed integration rate
  double collision_radius = 0.34;            // horizontal half-extent: arm + rotor (m)
  double collision_half_height = 0.1;        // vertical half-extent (m)

  template <class V>
  void visit(V& v) {
    v.field("mass", mass, "vehicle mass (kg)", Range::positive());
    v.field("inertia", inertia, "principal moments of inertia [xx, yy, zz] (kg m^2)");
    v.field("arm_length", arm_length, "rotor distance from the centre of mass (m)",
            Range::positive());
    v.choice("layout", layout, {{"plus", RotorLayout::kPlus}, {"x", RotorLayout::kX}},
             "rotor layout: rotor 0 on the +x arm (plus) or at +45 deg (x); spins alternate, "
             "rotor 0 clockwise");
    v.field("thrust_coefficient", thrust_coefficient, "rotor thrust / speed^2 (N s^2/rad^2)",
            Range::positive());
    v.field("moment_coefficient", moment_coefficient, "rotor drag torque / thrust (m)",
            Range::nonNegative());
    v.field("motor_time_constant_up", motor_time_constant_up,
            "first-order motor time constant when speeding up (s)", Range::positive());
    v.field("motor_time_constant_down", motor_time_constant_down,
            "first-order motor time constant when slowing down (s)", Range::positive());
    v.field("min_motor_speed", min_motor_speed, "lowest commanded rotor speed (rad/s)",
            Range::nonNegative());
    v.field("max_motor_speed", max_motor_speed, "highest commanded rotor speed (rad/s)",
            Range::positive());
    v.field("linear_drag", linear_drag, "body-frame linear drag coefficients (N s/m)");
    v.field("gravity", gravity, "gravitational acceleration (m/s^2)", Range::positive());
    v.field("physics_rate_hz", physics_rate_hz, "integration rate of the dynamics (Hz)",
            Range::atLeast(500.0));
    v.field("collision_radius", collision_radius,
            "horizontal radius of the vehicle's collision ellipsoid (m)", Range::positive());
    v.field("collision_half_height", collision_half_height,
            "vertical half-axis of the vehicle's collision ellipsoid (m)", Range::positive());
    v.check(inertia.minCoeff() > 0.0, "inertia", "moments of inertia must be > 0");
    v.check(linear_drag.minCoeff() >= 0.0, "linear_drag", "drag coefficients must be >= 0");
    v.check(max_motor_speed > min_motor_speed, "max_motor_speed",
            "must be greater than min_motor_speed");
    v.check(4.0 * thrust_coefficient * max_motor_speed * max_motor_speed > mass * gravity,
            "max_motor_speed", "the rotors cannot lift the vehicle");
  }
};

/// Full state of the vehicle.
struct QuadState {
  Vec3 p = Vec3::Zero();  // position, world (m)
  Vec3 v = Vec3::Zero();  // velocity, world (m/s)
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Vec3 omega_body = Vec3::Zero();                         // angular velocity, body (rad/s)
  Eigen::Vector4d motor_speed = Eigen::Vector4d::Zero();  // rad/s

  Mat3 R_world_body() const { return q_world_body.toRotationMatrix(); }
  /// Heading: yaw of the body x axis projected on the world xy plane (rad).
  double yaw() const;
};

/// Rotor geometry: maps the four rotor thrusts to [total thrust, body torques] and back.
struct MotorMixer {
  Eigen::Matrix4d thrust_to_wrench;  // [f; tau_x; tau_y; tau_z] = A * rotor thrusts
  Eigen::Matrix4d wrench_to_thrust;  // A^-1

  explicit MotorMixer(const QuadrotorConfig& c);
};

class Quadrotor {
 public:
  explicit Quadrotor(const QuadrotorConfig& config, const QuadState& initial = QuadState{});

  const QuadrotorConfig& config() const { return config_; }
  const QuadState& state() const { return state_; }
  void setState(const QuadState& s) { state_ = s; }
  double time() const { return t_; }
  /// Integration step of the configured physics rate (s).
  double defaultStep() const { return 1.0 / config_.physics_rate_hz; }

  /// Advance by dt with the motor speed command held (clamped to the motor limits): RK4 on
  /// p, v, q, omega and the motor speeds; the quaternion is renormalised after the step.
  void step(const Eigen::Vector4d& motor_speed_cmd, double dt);

  /// Rotor speed that holds the vehicle in hover (all four equal).
  double hoverMotorSpeed() const;
  /// State hovering at p with heading yaw, motors at hover speed.
  QuadState hoverState(const Vec3& p, double yaw) const;

  /// Total thrust (N) and body torques (N m) of given rotor speeds.
  Eigen::Vector4d wrench(const Eigen::Vector4d& motor_speed) const;

 private:
  struct Derivative {
    Vec3 dp, dv;
    Eigen::Vector4d dq;  // quaternion derivative (w, x, y, z)
    Vec3 domega;
    Eigen::Vector4d dmotor;
  };
  Derivative derivative(const QuadState& s, const Eigen::Vector4d& cmd) const;

  QuadrotorConfig config_;
  MotorMixer mixer_;
  QuadState state_;
  double t_ = 0.0;
};

}  // namespace mmx
