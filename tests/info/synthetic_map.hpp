#pragma once
// Analytic maps for the gain and planner tests: flat channels in the VoxelMap layout, filled
// box by box with known values, viewed through a MapView.
#include <cmath>
#include <cstdint>
#include <vector>

#include "mmx/info/view_gain.hpp"
#include "mmx/map/grid.hpp"

namespace mmx {
namespace testing_maps {

inline float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

struct SyntheticMap {
  GridGeometry geometry;
  std::vector<float> log_odds;
  std::vector<std::uint8_t> flags;
  std::vector<float> thermal_var;
  float occupied_log_odds = logit(0.6);

  SyntheticMap(const Vec3& origin, double resolution, const Vec3i& dims, double prior_var = 1.0)
      : geometry(origin, resolution, dims),
        log_odds(static_cast<std::size_t>(geometry.numCells()), 0.0f),
        flags(static_cast<std::size_t>(geometry.numCells()), 0),
        thermal_var(static_cast<std::size_t>(geometry.numCells()), static_cast<float>(prior_var)) {}

  /// Set every cell whose centre lies in [lo, hi) (world, m). p < 0: unknown (log-odds 0).
  void fill(const Vec3& lo, const Vec3& hi, double p, double var) {
    for (std::int64_t i = 0; i < geometry.numCells(); ++i) {
      const Vec3 c = geometry.center(geometry.coords(i));
      if ((c.array() < lo.array()).any() || (c.array() >= hi.array()).any()) continue;
      const std::size_t u = static_cast<std::size_t>(i);
      if (p < 0.0) {
        log_odds[u] = 0.0f;
        flags[u] = 0;
      } else {
        log_odds[u] = logit(p);
        flags[u] = 1;
      }
      thermal_var[u] = static_cast<float>(var);
    }
  }

  MapView view() const {
    MapView v;
    v.geometry = geometry;
    v.log_odds = log_odds.data();
    v.flags = flags.data();
    v.thermal_var = thermal_var.data();
    v.known_flag = 1;
    v.occupied_log_odds = occupied_log_odds;
    return v;
  }
};

}  // namespace testing_maps
}  // namespace mmx
