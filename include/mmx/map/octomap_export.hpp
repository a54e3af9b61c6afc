#pragma once
// Export of the occupancy layer as an OctoMap octree, the format of the field's mapping tools
// (octovis, the OctoMap libraries, RViz's octomap plugin). Writes to a stream: opening files
// is the caller's (experiment/).
#include <cstdint>
#include <ostream>

namespace mmx {

class VoxelMap;

/// Writes the map as an OctoMap binary tree (`.bt`, OcTree::writeBinary) at the map's
/// resolution: every known cell becomes the leaf holding its centre, its log-odds set as the
/// node value; unknown cells are left out, so they stay unknown in OctoMap too. The tree's
/// occupancy threshold is the map's occupied threshold (map.occupied_probability), so a cell
/// reads as occupied in OctoMap when it is occupied here (up to the float rounding of the
/// threshold); the `.bt` format keeps one
/// bit per leaf (occupied or free: known cells between the two thresholds read as free).
/// OctoMap's voxels sit on multiples of the resolution, this grid's on its origin: each leaf
/// is the OctoMap voxel that holds the cell's centre (within half a cell of it).
/// Returns the number of cells written.
std::int64_t writeOctomapBinary(const VoxelMap& map, std::ostream& out);

}  // namespace mmx
