#pragma once
// The map's channels as dense vectors over the whole grid (through the per-cell accessors),
// for tests that compare whole maps.
#include <cstdint>
#include <vector>

#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace testing_maps {

inline std::vector<float> denseLogOdds(const VoxelMap& m) {
  std::vector<float> v(static_cast<std::size_t>(m.numCells()));
  for (std::int64_t i = 0; i < m.numCells(); ++i) v[static_cast<std::size_t>(i)] = m.logOdds(i);
  return v;
}
inline std::vector<std::uint8_t> denseFlags(const VoxelMap& m) {
  std::vector<std::uint8_t> v(static_cast<std::size_t>(m.numCells()));
  for (std::int64_t i = 0; i < m.numCells(); ++i)
    v[static_cast<std::size_t>(i)] =
        (m.known(i) ? VoxelMap::kKnown : 0) | (m.hasTemperature(i) ? VoxelMap::kTemperature : 0) |
        (m.everHit(i) ? VoxelMap::kHit : 0) | (m.surface(i) ? VoxelMap::kSurface : 0);
  return v;
}
inline std::vector<float> denseThermalMean(const VoxelMap& m) {
  std::vector<float> v(static_cast<std::size_t>(m.numCells()));
  for (std::int64_t i = 0; i < m.numCells(); ++i) v[static_cast<std::size_t>(i)] = m.thermalMean(i);
  return v;
}
inline std::vector<float> denseThermalVariance(const VoxelMap& m) {
  std::vector<float> v(static_cast<std::size_t>(m.numCells()));
  for (std::int64_t i = 0; i < m.numCells(); ++i)
    v[static_cast<std::size_t>(i)] = m.thermalVariance(i);
  return v;
}

}  // namespace testing_maps
}  // namespace mmx
