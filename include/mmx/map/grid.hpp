#pragma once
// Dense grid geometry and the one voxel traversal every user shares (map update, gains,
// collision checks): exact Amanatides–Woo, calling fn(index, t_enter, t_exit) per cell in
// order along the segment and stopping as soon as fn returns false.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>

#include "mmx/common/types.hpp"

namespace mmx {

/// Axis-aligned dense grid: cell (x, y, z) covers origin + [x, x+1) * resolution, etc.
/// Cells are addressed by one flat index, x fastest.
struct GridGeometry {
  Vec3 origin = Vec3::Zero();  // min corner of cell (0, 0, 0), world frame (m)
  double resolution = 0.1;     // cell edge (m)
  double inv_resolution = 10.0;
  Vec3i dims = Vec3i::Zero();

  GridGeometry() = default;
  GridGeometry(const Vec3& origin_in, double resolution_in, const Vec3i& dims_in)
      : origin(origin_in),
        resolution(resolution_in),
        inv_resolution(1.0 / resolution_in),
        dims(dims_in) {}

  std::int64_t numCells() const {
    return static_cast<std::int64_t>(dims.x()) * dims.y() * dims.z();
  }
  /// True if cell coordinates c are in the grid.
  bool inside(const Vec3i& c) const {
    return c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < dims.x() && c.y() < dims.y() &&
           c.z() < dims.z();
  }
  std::int64_t index(int x, int y, int z) const {
    assert(inside(Vec3i(x, y, z)));
    return (static_cast<std::int64_t>(z) * dims.y() + y) * dims.x() + x;
  }
  std::int64_t index(const Vec3i& c) const { return index(c.x(), c.y(), c.z()); }
  Vec3i coords(std::int64_t idx) const {
    const std::int64_t plane = static_cast<std::int64_t>(dims.x()) * dims.y();
    const int z = static_cast<int>(idx / plane);
    const std::int64_t r = idx - z * plane;
    return Vec3i(static_cast<int>(r % dims.x()), static_cast<int>(r / dims.x()), z);
  }
  /// Cell containing p (may be outside the grid).
  Vec3i cellOf(const Vec3& p) const {
    const Vec3 q = (p - origin) * inv_resolution;
    return Vec3i(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                 static_cast<int>(std::floor(q.z())));
  }
  Vec3 center(const Vec3i& c) const {
    return origin + (c.cast<double>().array() + 0.5).matrix() * resolution;
  }
  Vec3 maxCorner() const { return origin + dims.cast<double>() * resolution; }
};

/// Visit the cells that the segment a→b crosses, in order, with the distances (m from a)
/// at which the segment enters and leaves each cell. The segment is clipped to the grid
/// first; cells outside are never visited. fn(std::int64_t index, double t0, double t1)
/// returns false to stop. The number of steps per axis is fixed by the end cell, so float
/// drift can never step past it (the guard OctoMap's computeRayKeys also needs).
template <class Fn>
void traverseSegment(const GridGeometry& g, const Vec3& a, const Vec3& b, Fn&& fn) {
  const Vec3 d = b - a;
  const double length = d.norm();
  if (!(length > 0.0)) {
    const Vec3i c = g.cellOf(a);
    if (g.inside(c)) fn(g.index(c), 0.0, 0.0);
    return;
  }
  // Clip the parameter range [0, 1] to the grid box (slab method).
  const Vec3 lo = g.origin;
  const Vec3 hi = g.maxCorner();
  double s0 = 0.0, s1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (a[i] < lo[i] || a[i] >= hi[i]) return;
      continue;
    }
    double u0 = (lo[i] - a[i]) / d[i];
    double u1 = (hi[i] - a[i]) / d[i];
    if (u0 > u1) std::swap(u0, u1);
    s0 = std::max(s0, u0);
    s1 = std::min(s1, u1);
  }
  if (s0 > s1) return;

  // Unclipped ends are used as given, so the last cell is exactly cellOf(b).
  const Vec3 p0 = s0 == 0.0 ? a : Vec3(a + s0 * d);
  const Vec3 p1 = s1 == 1.0 ? b : Vec3(a + s1 * d);
  Vec3i c = g.cellOf(p0);
  Vec3i c_end = g.cellOf(p1);
  // Points on the far faces of the box belong to the last cell inside.
  for (int i = 0; i < 3; ++i) {
    c[i] = std::clamp(c[i], 0, g.dims[i] - 1);
    c_end[i] = std::clamp(c_end[i], 0, g.dims[i] - 1);
  }

  int step[3];
  int remaining[3];
  double t_max[3];    // distance from a at which the segment crosses the next boundary
  double t_delta[3];  // distance between boundaries along the segment
  const Vec3 dir = d / length;
  for (int i = 0; i < 3; ++i) {
    step[i] = dir[i] > 0.0 ? 1 : (dir[i] < 0.0 ? -1 : 0);
    // Rounding is monotone, so c_end lies on the side of c that step points to; the max()
    // keeps a count of zero (never a step backwards) should it not.
    remaining[i] = std::max(0, step[i] * (c_end[i] - c[i]));
    if (step[i] == 0) {
      t_max[i] = std::numeric_limits<double>::infinity();
      t_delta[i] = std::numeric_limits<double>::infinity();
      remaining[i] = 0;
      continue;
    }
    const double boundary = g.origin[i] + (c[i] + (step[i] > 0 ? 1 : 0)) * g.resolution;
    t_max[i] = (boundary - a[i]) / dir[i];
    t_delta[i] = g.resolution / std::abs(dir[i]);
  }

  double t = s0 * length;
  const double t_last = s1 * length;
  while (true) {
    // Next axis to step: smallest crossing among axes that still have steps to make.
    int axis = -1;
    double t_next = t_last;
    for (int i = 0; i < 3; ++i) {
      if (remaining[i] > 0 && (axis < 0 || t_max[i] < t_max[axis])) axis = i;
    }
    if (axis >= 0) t_next = std::clamp(t_max[axis], t, t_last);
    if (!fn(g.index(c), t, t_next)) return;
    if (axis < 0) return;
    c[axis] += step[axis];
    --remaining[axis];
    t = t_next;
    t_max[axis] += t_delta[axis];
  }
}

}  // namespace mmx
