#pragma once
// Analytic maps for the gain and planner tests: cells in the VoxelMap storage (CellBlocks),
// filled box by box with known values, viewed through a MapView.
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "mmx/info/view_gain.hpp"
#include "mmx/map/cell_blocks.hpp"
#include "mmx/map/grid.hpp"

namespace mmx {
namespace testing_maps {

inline float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

struct SyntheticMap {
  GridGeometry geometry;
  std::shared_ptr<CellBlocks> cells;  // shared: copies of the map see one storage
  float occupied_log_odds = logit(0.6);

  SyntheticMap(const Vec3& origin, double resolution, const Vec3i& dims, double prior_var = 1.0)
      : geometry(origin, resolution, dims),
        cells(std::make_shared<CellBlocks>(geometry, 0.0f, static_cast<float>(prior_var))) {}

  /// Set every cell whose centre lies in [lo, hi) (world, m). p < 0: unknown (log-odds 0).
  void fill(const Vec3& lo, const Vec3& hi, double p, double var) {
    for (std::int64_t i = 0; i < geometry.numCells(); ++i) {
      const Vec3i c = geometry.coords(i);
      const Vec3 x = geometry.center(c);
      if ((x.array() < lo.array()).any() || (x.array() >= hi.array()).any()) continue;
      CellBlock* b = cells->touch(cells->blockOf(c.x(), c.y(), c.z()));
      const int o = CellBlock::offset(c.x(), c.y(), c.z());
      if (p < 0.0) {
        b->log_odds[o] = 0.0f;
        b->flags[o] = 0;
      } else {
        b->log_odds[o] = logit(p);
        b->flags[o] = 1;
      }
      b->thermal_var[o] = static_cast<float>(var);
    }
  }

  MapView view() const {
    MapView v;
    v.geometry = geometry;
    v.cells = cells.get();
    v.known_flag = 1;
    v.occupied_log_odds = occupied_log_odds;
    return v;
  }
};

}  // namespace testing_maps
}  // namespace mmx
