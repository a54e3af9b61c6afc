#include "mmx/map/octomap_export.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "mmx/map/voxel_map.hpp"

namespace mmx {

std::int64_t writeOctomapBinary(const VoxelMap& map, std::ostream& out) {
  const GridGeometry& g = map.geometry();
  octomap::OcTree tree(g.resolution);
  // The map's own thresholds and clamping, so that OctoMap reads the cells as this map does.
  tree.setOccupancyThres(probabilityFromLogOdds(map.occupiedLogOdds()));
  tree.setClampingThresMin(probabilityFromLogOdds(map.config().log_odds_min));
  tree.setClampingThresMax(probabilityFromLogOdds(map.config().log_odds_max));
  // Cell c goes to OctoMap key c + offset: the voxel whose lower corner is nearest to the
  // cell's, i.e. the one holding the cell's centre (the upper one when the centre lies on a
  // voxel face, as it does for bounds on whole cells). Computed once per axis, so that float
  // rounding can never put two cells into one voxel.
  Eigen::Vector3i offset;
  const int kMid = 32768;  // OctoMap's key of coordinate 0 (tree_max_val)
  for (int a = 0; a < 3; ++a) {
    offset[a] = static_cast<int>(std::floor(g.origin[a] * g.inv_resolution + 0.5 + 1e-9)) + kMid;
    if (offset[a] < 0 || offset[a] + g.dims[a] > 2 * kMid)
      throw std::runtime_error("map.bt: the map lies outside OctoMap's key range");
  }
  std::int64_t written = 0;
  // Known cells lie in allocated blocks; inserted in flat-index order.
  std::vector<std::int64_t> known;
  map.blocks().forEachAllocatedCell([&](std::int64_t i, const CellBlock& b, int o) {
    if (b.flags[o] & VoxelMap::kKnown) known.push_back(i);
  });
  std::sort(known.begin(), known.end());
  for (const std::int64_t i : known) {
    const Vec3i c = g.coords(i);
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(c.x() + offset.x()),
                                 static_cast<octomap::key_type>(c.y() + offset.y()),
                                 static_cast<octomap::key_type>(c.z() + offset.z()));
    tree.setNodeValue(key, map.logOdds(i), /*lazy_eval=*/true);
    ++written;
  }
  tree.updateInnerOccupancy();
  // OcTree::writeBinary's steps, without the debug lines Debian's liboctomap prints on stderr:
  // one bit per leaf (maximum likelihood), pruned, the header, the tree.
  tree.toMaxLikelihood();
  tree.prune();
  out << "# Octomap OcTree binary file\n# written by mmexplore (run.write_octomap)\n#\n"
      << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\nres " << tree.getResolution()
      << "\ndata\n";
  if (tree.getRoot()) tree.writeBinaryNode(out, tree.getRoot());
  if (!out) throw std::runtime_error("map.bt: cannot write the tree");
  return written;
}

}  // namespace mmx
