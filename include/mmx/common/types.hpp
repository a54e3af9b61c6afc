#pragma once
// Geometry types shared by every module. Frames in names: T_world_body maps body-frame
// points into the world frame; p_cam is a point in camera coordinates.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace mmx {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Vec3i = Eigen::Vector3i;
using Mat3 = Eigen::Matrix3d;
using Isometry3 = Eigen::Isometry3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

/// Rotation from roll/pitch/yaw (rad), applied as R = Rz(yaw) * Ry(pitch) * Rx(roll).
inline Mat3 rotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

/// Pose from a translation and roll/pitch/yaw (rad).
inline Isometry3 poseFromXyzRpy(const Vec3& xyz, const Vec3& rpy) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = rotationFromRpy(rpy.x(), rpy.y(), rpy.z());
  T.translation() = xyz;
  return T;
}

/// Pose of a yawed, level body at position p (the planner's and `render`'s poses).
inline Isometry3 poseFromXyzYaw(const Vec3& p, double yaw) {
  return poseFromXyzRpy(p, Vec3(0.0, 0.0, yaw));
}

}  // namespace mmx
