#pragma once
// An analytic world for the map's tests and benchmark: a closed box room with box obstacles,
// rendered exactly by ray-box intersection (no Embree), and a temperature field over it.
// Frames follow the CameraFrame conventions of include/mmx/sensors/camera.hpp.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "mmx/common/random.hpp"
#include "mmx/common/types.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {
namespace testing_world {

struct Box {
  Vec3 lo, hi;
};

/// Distances (m) at which ray o + t d (d unit) enters and leaves the box; false if it misses.
inline bool rayBox(const Box& b, const Vec3& o, const Vec3& d, double& t_in, double& t_out) {
  t_in = -std::numeric_limits<double>::infinity();
  t_out = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
      continue;
    }
    double t0 = (b.lo[a] - o[a]) / d[a];
    double t1 = (b.hi[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
  }
  return t_in <= t_out;
}

/// A room seen from inside (its walls are the faces of `room`) with solid obstacles.
struct World {
  Box room;
  std::vector<Box> obstacles;
  // Temperature (degC) of a surface point.
  std::function<float(const Vec3&)> temperature = [](const Vec3&) { return 20.0f; };

  /// Distance to the first surface along the unit ray, +inf if none.
  double cast(const Vec3& o, const Vec3& d) const {
    double best = std::numeric_limits<double>::infinity();
    double t_in, t_out;
    if (rayBox(room, o, d, t_in, t_out) && t_out > 0.0) best = t_out;
    for (const Box& b : obstacles)
      if (rayBox(b, o, d, t_in, t_out) && t_in > 0.0) best = std::min(best, t_in);
    return best;
  }
};

struct Camera {
  CameraConfig config;
  PinholeModel model;
  explicit Camera(const CameraConfig& c) : config(c), model(pinholeFromConfig(c)) {}
};

/// ToF (thermal = false: range) or thermal (temperature) frame of a camera at T_world_cam,
/// Gaussian noise of sigma `noise` on the value when rng is given.
inline CameraFrame render(const World& w, const Camera& cam, const Isometry3& T_world_cam,
                          bool thermal, Rng* rng = nullptr, double noise = 0.0) {
  CameraFrame f;
  f.T_world_cam = T_world_cam;
  f.model = cam.model;
  f.min_range = cam.config.min_range;
  f.max_range = cam.config.max_range;
  f.values.assign(static_cast<size_t>(cam.model.numPixels()),
                  std::numeric_limits<float>::quiet_NaN());
  const Vec3 o = T_world_cam.translation();
  for (int v = 0; v < cam.model.height; ++v) {
    for (int u = 0; u < cam.model.width; ++u) {
      const Vec3 d = T_world_cam.linear() * cam.model.ray(u, v);
      const double t = w.cast(o, d);
      if (!(t >= f.min_range && t <= f.max_range)) continue;
      double value = thermal ? static_cast<double>(w.temperature(o + t * d)) : t;
      if (rng != nullptr) value += noise * rng->normal();
      f.values[static_cast<size_t>(v * cam.model.width + u)] = static_cast<float>(value);
    }
  }
  return f;
}

/// Camera pose looking along direction `forward` (world frame) from `position`, with the
/// image y axis as close to world -z as possible (optical frame: z forward, x right, y down).
inline Isometry3 lookAlong(const Vec3& position, const Vec3& forward) {
  const Vec3 z = forward.normalized();
  Vec3 x = z.cross(Vec3::UnitZ());
  if (x.norm() < 1e-9) x = Vec3::UnitX();
  x.normalize();
  const Vec3 y = z.cross(x);
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = position;
  return T;
}

/// The default benchmark world: an 8 x 6 x 3 m room with a table, a cabinet and a pillar.
inline World officeLikeRoom() {
  World w;
  w.room = {Vec3(0, 0, 0), Vec3(8, 6, 3)};
  w.obstacles = {{Vec3(2.0, 1.0, 0.0), Vec3(3.5, 2.0, 0.75)},
                 {Vec3(6.5, 4.0, 0.0), Vec3(7.5, 5.8, 2.0)},
                 {Vec3(4.8, 2.8, 0.0), Vec3(5.2, 3.2, 3.0)}};
  return w;
}

}  // namespace testing_world
}  // namespace mmx
