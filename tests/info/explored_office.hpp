#pragma once
// A partly explored office for the planner's integration test and benchmark: the bundled
// procedural office (scene/office.hpp), a VoxelMap with the default config, and frames of
// both simulated cameras integrated from a few poses turning on the spot in one part of the
// room, so that the map has known free space, walls seen thermally or not, and unknown
// space beyond.
#include <cmath>
#include <memory>
#include <vector>

#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/trajectory.hpp"
#include "mmx/scene/office.hpp"
#include "mmx/scene/scene.hpp"
#include "mmx/sensors/simulator.hpp"

namespace mmx {
namespace testing_maps {

struct ExploredOffice {
  std::unique_ptr<Scene> scene;
  std::unique_ptr<VoxelMap> map;
  SensorsConfig sensors;
  FlatState start;          // where the planner starts: clear of furniture, at rest
  std::vector<Vec3> stops;  // positions the frames were taken from
};

/// frames_per_stop frames turning through `turn` rad at each of the stops.
inline ExploredOffice exploredOffice(int frames_per_stop = 6, double turn = kPi,
                                     double max_edge = 0.1) {
  ExploredOffice o;
  o.scene = std::make_unique<Scene>(makeOffice(max_edge).mesh);
  const Vec3 lo = o.scene->boundsMin(), hi = o.scene->boundsMax();
  o.map = std::make_unique<VoxelMap>(MapConfig{}, lo, hi);
  const CameraSimulator tof(o.sensors.tof, SensorKind::kDepth);
  const CameraSimulator th(o.sensors.thermal, SensorKind::kThermal);
  const Vec3 c = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  // Two stops in the -x half of the room, at 1.4 m, clear of furniture by 0.6 m.
  for (double fx : {-0.45, -0.2}) {
    Vec3 p(c.x() + fx * half.x(), c.y(), 1.4);
    for (int tries = 0; tries < 20 && o.scene->distanceToSurface(p, 1.0) < 0.6; ++tries)
      p.y() += 0.1;
    o.stops.push_back(p);
  }
  std::int64_t idx = 0;
  for (const Vec3& p : o.stops) {
    for (int k = 0; k < frames_per_stop; ++k, ++idx) {
      const double yaw = -0.5 * turn + turn * k / std::max(1, frames_per_stop - 1);
      const Isometry3 T = poseFromXyzYaw(p, yaw);
      const CameraFrame ft = tof.render(*o.scene, T, idx, 0.2 * idx, 7);
      const CameraFrame fh = th.render(*o.scene, T, idx, 0.2 * idx, 7);
      o.map->integrate(ft, &fh);
    }
  }
  o.start.p = o.stops.back();
  o.start.yaw = 0.0;
  return o;
}

}  // namespace testing_maps
}  // namespace mmx
