#pragma once
// A ToF frame of a plane wall x = wall_x (world) seen from T_world_body: the exact range of
// every pixel whose beam meets the wall within max_range, no return (NaN) otherwise (such
// beams clear free space up to the maximum range, NoReturn::kClear).
#include <cmath>

#include "mmx/sensors/camera.hpp"

namespace mmx::test {

inline CameraFrame wallFrame(const CameraConfig& cam, const Isometry3& T_world_body, double wall_x,
                             std::int64_t index) {
  CameraFrame frame;
  frame.index = index;
  frame.T_world_cam = T_world_body * bodyToCamera(cam);
  frame.model = pinholeFromConfig(cam);
  frame.min_range = cam.min_range;
  frame.max_range = cam.max_range;
  for (const Vec3& ray : pixelRays(frame.model)) {
    const Vec3 dir = frame.T_world_cam.linear() * ray;
    const double r = (wall_x - frame.T_world_cam.translation().x()) / dir.x();
    frame.values.push_back(dir.x() > 0 && r <= cam.max_range ? static_cast<float>(r) : NAN);
  }
  return frame;
}

}  // namespace mmx::test
