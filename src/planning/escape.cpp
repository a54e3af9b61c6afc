#include "mmx/planning/escape.hpp"

#include <algorithm>
#include <cmath>

namespace mmx {

Trajectory restToRestPath(const std::vector<Vec3>& waypoints, double yaw,
                          const MotionLimits& limits, double hold) {
  Trajectory path;
  for (std::size_t k = 0; k + 1 < waypoints.size(); ++k) {
    BoundaryConditions bc;
    bc.start.p = waypoints[k];
    bc.start.yaw = yaw;
    bc.end.p = waypoints[k + 1];
    bc.end.yaw = yaw;
    PolyPiece piece;
    if (!solveMinimumDuration(bc, limits, piece)) {
      // Within the limits by construction (rest to rest); a generous duration otherwise.
      piece = solvePiece(bc, 2.0 + 4.0 * (bc.end.p - bc.start.p).norm() / limits.max_speed);
    }
    path.append(piece);
  }
  const Vec3& end = waypoints.empty() ? Vec3::Zero() : waypoints.back();
  path.append(PolyPiece::constant(end, yaw, hold));
  return path;
}

std::vector<Vec3> pathSamples(const Trajectory& path, double from, double spacing,
                              double max_speed) {
  const double dt = spacing / std::max(max_speed, 1e-6);
  const double end = path.duration();
  std::vector<Vec3> samples;
  for (double t = std::min(from, end);; t += dt) {
    samples.push_back(path.sample(std::min(t, end)).p);
    if (t >= end) break;
  }
  return samples;
}

}  // namespace mmx
