#include "mmx/map/ply.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "mmx/map/voxel_map.hpp"

namespace mmx {

std::array<std::uint8_t, 3> temperatureColor(double temperature_c, const PlyOptions& options) {
  if (std::isnan(temperature_c)) return options.no_temperature_rgb;
  // Piecewise-linear ramp over six stops.
  static const double stops[6][3] = {{48, 18, 59},   {70, 134, 251}, {26, 228, 182},
                                     {164, 252, 60}, {251, 185, 56}, {122, 4, 3}};
  const double span = options.color_max_c - options.color_min_c;
  double u = span > 0 ? (temperature_c - options.color_min_c) / span : 0.5;
  u = std::clamp(u, 0.0, 1.0) * 5.0;
  const int k = std::min(static_cast<int>(u), 4);
  const double f = u - k;
  std::array<std::uint8_t, 3> rgb{};
  for (int c = 0; c < 3; ++c)
    rgb[static_cast<std::size_t>(c)] =
        static_cast<std::uint8_t>(std::lround(stops[k][c] + f * (stops[k + 1][c] - stops[k][c])));
  return rgb;
}

namespace {

template <class T>
void putLittleEndian(std::ostream& out, T value) {
  static_assert(sizeof(T) == 4 || sizeof(T) == 1, "4-byte or 1-byte values only");
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  // Bytes in little-endian order whatever the host's order.
  const std::uint32_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  if (first == 0) std::reverse(bytes, bytes + sizeof(T));
  out.write(reinterpret_cast<const char*>(bytes), sizeof(T));
}

}  // namespace

std::int64_t writePly(const VoxelMap& map, std::ostream& out, const PlyOptions& options) {
  const GridGeometry& g = map.geometry();
  // Occupied cells are known, so they lie in allocated blocks; in flat-index order.
  std::vector<std::int64_t> cells;
  map.blocks().forEachAllocatedCell([&](std::int64_t i, const CellBlock& b, int o) {
    if ((b.flags[o] & VoxelMap::kKnown) && b.log_odds[o] > map.occupiedLogOdds())
      cells.push_back(i);
  });
  std::sort(cells.begin(), cells.end());

  out << "ply\n"
      << "format " << (options.binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment mmexplore voxel map: occupied cells, resolution " << g.resolution << " m\n"
      << "element vertex " << cells.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property float occupancy\nproperty float temperature\n"
      << "property float thermal_variance\n"
      << "end_header\n";
  for (const std::int64_t i : cells) {
    const Vec3 p = g.center(g.coords(i));
    const float temperature = map.thermalMean(i);  // NaN without an estimate
    const std::array<std::uint8_t, 3> rgb = temperatureColor(temperature, options);
    const float occupancy = static_cast<float>(map.probability(i));
    const float variance = map.thermalVariance(i);
    if (options.binary) {
      for (int k = 0; k < 3; ++k) putLittleEndian(out, static_cast<float>(p[k]));
      for (const std::uint8_t c : rgb) putLittleEndian(out, c);
      putLittleEndian(out, occupancy);
      putLittleEndian(out, temperature);
      putLittleEndian(out, variance);
    } else {
      out << static_cast<float>(p.x()) << ' ' << static_cast<float>(p.y()) << ' '
          << static_cast<float>(p.z()) << ' ' << int(rgb[0]) << ' ' << int(rgb[1]) << ' '
          << int(rgb[2]) << ' ' << occupancy << ' ' << temperature << ' ' << variance << '\n';
    }
  }
  return static_cast<std::int64_t>(cells.size());
}

}  // namespace mmx
