#pragma once
// Grid geometry (the map's index space: dense addressing, sparse storage in CellBlocks) and
// the one voxel traversal every user shares (map update, gains, collision checks): exact
// Amanatides–Woo, calling fn(index, t_enter, t_exit) per cell in order along the segment and
// stopping as soon as fn returns false; traverseCells hands fn the cell coordinates too, and
// traverseCursor the cell in the addressing of the caller's choice (the map's blocks).
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "mmx/common/types.hpp"

namespace mmx {

/// Axis-aligned grid: cell (x, y, z) covers origin + [x, x+1) * resolution, etc.
/// Cells are addressed by one flat index, x fastest (an index space: the map stores only the
/// blocks it has written, see cell_blocks.hpp).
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

/// One cell of a traversal: its flat index and its coordinates.
struct GridCell {
  std::int64_t index;
  int x, y, z;
};

/// The stepping of a traversal over GridCells, fixed for one segment: a step along axis A adds
/// that axis's signed flat-index stride and unit. The addressing of traverseCursor by default;
/// a user that addresses cells otherwise (the map's blocks) brings a stepper of its own with
/// the same members: first(), the cell to start at, and step<A>(cell).
struct GridStepper {
  GridCell start;
  std::int64_t stride[3];
  int unit[3];

  /// From cell c, stepping by step[i] (-1, 0 or 1) along axis i.
  GridStepper(const GridGeometry& g, const Vec3i& c, const int step[3])
      : start{g.index(c), c.x(), c.y(), c.z()} {
    const std::int64_t axis_stride[3] = {1, g.dims.x(),
                                         static_cast<std::int64_t>(g.dims.x()) * g.dims.y()};
    for (int i = 0; i < 3; ++i) {
      stride[i] = step[i] * axis_stride[i];
      unit[i] = step[i];
    }
  }
  GridCell first() const { return start; }
  template <int A>
  void step(GridCell& c) const {
    c.index += stride[A];
    (A == 0 ? c.x : A == 1 ? c.y : c.z) += unit[A];
  }
};

/// Visit the cells that the segment a→b crosses, in order, with the distances (m from a)
/// at which the segment enters and leaves each cell. The segment is clipped to the grid
/// first; cells outside are never visited. make_stepper(const Vec3i& first_cell, const int
/// unit[3]) returns the segment's stepper (see GridStepper); fn(cell, double t0, double t1)
/// returns false to stop. The number of steps per axis is fixed by the
/// end cell, so float drift can never step past it (the guard OctoMap's computeRayKeys also
/// needs).
template <class MakeStepper, class Fn>
void traverseCursor(const GridGeometry& g, const Vec3& a, const Vec3& b, MakeStepper&& make_stepper,
                    Fn&& fn) {
  const Vec3 d = b - a;
  const double length = d.norm();
  if (!(length > 0.0)) {
    const Vec3i c = g.cellOf(a);
    const int none[3] = {0, 0, 0};
    if (g.inside(c)) fn(make_stepper(c, none).first(), 0.0, 0.0);
    return;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Metres along the segment per unit of each coordinate (1 / dir): three divisions serve
  // the clipping, the first crossings and the crossing intervals.
  double m_per_unit[3];
  for (int i = 0; i < 3; ++i) m_per_unit[i] = d[i] == 0.0 ? kInf : length / d[i];

  // Clip [0, length] to the grid box (slab method).
  const Vec3 lo = g.origin;
  const Vec3 hi = g.maxCorner();
  double t_enter = 0.0, t_exit = length;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (a[i] < lo[i] || a[i] >= hi[i]) return;
      continue;
    }
    double u0 = (lo[i] - a[i]) * m_per_unit[i];
    double u1 = (hi[i] - a[i]) * m_per_unit[i];
    if (u0 > u1) std::swap(u0, u1);
    t_enter = std::max(t_enter, u0);
    t_exit = std::min(t_exit, u1);
  }
  if (t_enter > t_exit) return;

  // Unclipped ends are used as given, so the last cell is exactly cellOf(b).
  const Vec3 p0 = t_enter == 0.0 ? a : Vec3(a + (t_enter / length) * d);
  const Vec3 p1 = t_exit == length ? b : Vec3(a + (t_exit / length) * d);
  Vec3i c = g.cellOf(p0);
  Vec3i c_end = g.cellOf(p1);
  // Points on the far faces of the box belong to the last cell inside.
  for (int i = 0; i < 3; ++i) {
    c[i] = std::clamp(c[i], 0, g.dims[i] - 1);
    c_end[i] = std::clamp(c_end[i], 0, g.dims[i] - 1);
  }

  // Per axis: direction of one step, steps left, distance (from a) of the next boundary
  // crossing, distance between crossings. An axis with no steps left has its next crossing
  // at +inf, so the smallest crossing is always a step still to make.
  int unit[3];
  int remaining[3];
  double t_max[3];
  double t_delta[3];
  int steps = 0;
  for (int i = 0; i < 3; ++i) {
    const int step = d[i] > 0.0 ? 1 : (d[i] < 0.0 ? -1 : 0);
    // Rounding is monotone, so c_end lies on the side of c that step points to; the max()
    // keeps a count of zero (never a step backwards) should it not.
    remaining[i] = step == 0 ? 0 : std::max(0, step * (c_end[i] - c[i]));
    unit[i] = step;
    t_delta[i] = step == 0 ? kInf : g.resolution * std::abs(m_per_unit[i]);
    if (remaining[i] == 0) {
      t_max[i] = kInf;
    } else {
      const double boundary = g.origin[i] + (c[i] + (step > 0 ? 1 : 0)) * g.resolution;
      t_max[i] = (boundary - a[i]) * m_per_unit[i];
    }
    steps += remaining[i];
  }

  // The loop keeps its per-axis state in scalars (registers), not arrays.
  const auto stepper = make_stepper(c, unit);
  auto cell = stepper.first();
  double t = t_enter;
  const double t_last = t_exit;
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  int rx = remaining[0], ry = remaining[1], rz = remaining[2];
  // Exactly `steps` steps: the total is fixed by the end cell, not by the float crossings.
  for (; steps > 0; --steps) {
    // Smallest crossing; ties go to the lowest axis. Unused coordinates fold away inlined.
    double t_cross;
    auto next = cell;
    if (tx <= ty && tx <= tz) {
      t_cross = tx;
      stepper.template step<0>(next);
      tx = --rx == 0 ? kInf : tx + t_delta[0];
    } else if (ty <= tz) {
      t_cross = ty;
      stepper.template step<1>(next);
      ty = --ry == 0 ? kInf : ty + t_delta[1];
    } else {
      t_cross = tz;
      stepper.template step<2>(next);
      tz = --rz == 0 ? kInf : tz + t_delta[2];
    }
    const double t_next = std::min(std::max(t_cross, t), t_last);
    if (!fn(static_cast<const decltype(cell)&>(cell), t, t_next)) return;
    cell = next;
    t = t_next;
  }
  fn(static_cast<const decltype(cell)&>(cell), t, t_last);
}

/// traverseCursor with GridStepper: fn(const GridCell& cell, double t0, double t1).
template <class Fn>
void traverseCells(const GridGeometry& g, const Vec3& a, const Vec3& b, Fn&& fn) {
  traverseCursor(
      g, a, b, [&g](const Vec3i& c, const int unit[3]) { return GridStepper(g, c, unit); },
      std::forward<Fn>(fn));
}

/// traverseCells with fn(std::int64_t index, double t0, double t1).
template <class Fn>
void traverseSegment(const GridGeometry& g, const Vec3& a, const Vec3& b, Fn&& fn) {
  traverseCells(g, a, b,
                [&fn](const GridCell& c, double t0, double t1) { return fn(c.index, t0, t1); });
}

/// Line of sight from `eye` to `target`: no cell on the segment (traverseSegment) that is
/// occupied(index) unless exempt(centre of the cell - target), the target's own cells.
template <class Occupied, class Exempt>
bool lineOfSight(const GridGeometry& g, const Vec3& eye, const Vec3& target, Occupied&& occupied,
                 Exempt&& exempt) {
  bool sight = true;
  traverseSegment(g, eye, target, [&](std::int64_t k, double, double) {
    if (occupied(k) && !exempt(Vec3(g.center(g.coords(k)) - target))) {
      sight = false;
      return false;
    }
    return true;
  });
  return sight;
}

}  // namespace mmx
