#pragma once
// Hand-made maps for the global planner's tests: known-free boxes in an unknown map.
#include "mmx/map/voxel_map.hpp"

namespace mmx::test {

/// Marks every cell whose centre lies in [lo, hi] free (one miss each).
inline void paintFree(VoxelMap& m, const Vec3& lo, const Vec3& hi) {
  const GridGeometry& g = m.geometry();
  const Vec3i a = g.cellOf(lo), b = g.cellOf(hi);
  for (int z = a.z(); z <= b.z(); ++z)
    for (int y = a.y(); y <= b.y(); ++y)
      for (int x = a.x(); x <= b.x(); ++x) {
        const Vec3 c = g.center(Vec3i(x, y, z));
        if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all())
          m.markFree(c, Vec3::Constant(0.01), VoxelMap::FreeCells::kOverlapping);
      }
}

}  // namespace mmx::test
