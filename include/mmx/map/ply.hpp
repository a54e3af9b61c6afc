#pragma once
// Export of the voxel map as a PLY point cloud that MeshLab and CloudCompare open: one vertex
// per occupied cell at its centre, coloured by temperature, with p(o), s_hat and sigma_m^2 as
// extra scalar properties. Writes to a stream: opening files is the caller's (experiment/).
#include <array>
#include <cstdint>
#include <ostream>

namespace mmx {

class VoxelMap;

struct PlyOptions {
  bool binary = true;         // binary_little_endian, else ascii
  double color_min_c = 15.0;  // temperature at the cold end of the colour ramp (degC)
  double color_max_c = 40.0;  // temperature at the hot end (degC)
  std::array<std::uint8_t, 3> no_temperature_rgb = {160, 160, 160};  // cells without estimate
};

/// Colour of a temperature on the ramp (dark blue - cyan - green - yellow - red).
std::array<std::uint8_t, 3> temperatureColor(double temperature_c, const PlyOptions& options);

/// Write the occupied cells of the map. Properties per vertex, in order:
///   float x, y, z (cell centre, m); uchar red, green, blue; float occupancy (p(o));
///   float temperature (s_hat, degC, NaN if none); float thermal_variance (sigma_m^2, degC^2).
/// Returns the number of vertices written.
std::int64_t writePly(const VoxelMap& map, std::ostream& out, const PlyOptions& options = {});

}  // namespace mmx
