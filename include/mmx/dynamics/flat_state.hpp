#pragma once
// The flat output of a quadrotor and its derivatives: the SE(3) controller's reference.
// A quadrotor is differentially flat in (position, yaw) (Mellinger & Kumar 2011): these,
// with derivatives up to jerk and yaw acceleration, fix the desired attitude and body rate.
#include "mmx/common/types.hpp"

namespace mmx {

/// Flat state (world frame unless stated otherwise).
struct FlatState {
  Vec3 p = Vec3::Zero();  // position (m)
  Vec3 v = Vec3::Zero();  // velocity (m/s)
  Vec3 a = Vec3::Zero();  // acceleration (m/s^2)
  Vec3 j = Vec3::Zero();  // jerk (m/s^3)
  double yaw = 0.0;       // rad, continuous (not wrapped)
  double yaw_rate = 0.0;  // rad/s
  double yaw_acc = 0.0;   // rad/s^2
};

}  // namespace mmx
