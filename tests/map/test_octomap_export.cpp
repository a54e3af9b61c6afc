// map.bt read back with OctoMap itself: every known cell is a leaf at the map's resolution
// with the map's occupied/free reading; unknown cells are unknown.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <sstream>
#include <tuple>

#include "analytic_world.hpp"
#include "mmx/map/octomap_export.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace {

// (resolution, offset of the room): the offset 0 puts the cell centres on OctoMap's voxel
// faces, the other inside its voxels.
class OctomapExport : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(OctomapExport, ReadBackByOctoMapMatchesEveryCell) {
  testing_world::World w = testing_world::officeLikeRoom();
  const Vec3 shift = Vec3::Constant(std::get<1>(GetParam()));
  w.room = {w.room.lo + shift, w.room.hi + shift};
  for (auto& o : w.obstacles) o = {o.lo + shift, o.hi + shift};
  const testing_world::Camera tof(CameraConfig::tofDefaults());
  MapConfig c;
  c.resolution = std::get<0>(GetParam());
  VoxelMap m(c, w.room.lo, w.room.hi);
  for (const Vec3& dir : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0)}) {
    const Isometry3 T = testing_world::lookAlong(Vec3(2.0, 2.0, 1.2) + shift, dir);
    m.integrate(testing_world::render(w, tof, T, false), nullptr);
  }
  std::stringstream bt;
  const std::int64_t written = writeOctomapBinary(m, bt);

  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(bt));
  EXPECT_DOUBLE_EQ(tree.getResolution(), c.resolution);
  const GridGeometry& g = m.geometry();
  std::int64_t known = 0, occupied = 0, agree = 0;
  for (std::int64_t i = 0; i < m.numCells(); ++i) {
    // The voxel holding the cell's centre (the upper one when it lies on a face).
    const Vec3 p = g.center(g.coords(i)) + Vec3::Constant(1e-3 * c.resolution);
    const octomap::OcTreeNode* node = tree.search(p.x(), p.y(), p.z());
    if (!m.known(i)) {
      EXPECT_EQ(node, nullptr) << "an unknown cell is in the tree at " << p.transpose();
      continue;
    }
    ++known;
    ASSERT_NE(node, nullptr) << "a known cell is missing at " << p.transpose();
    occupied += m.occupied(i);
    agree += tree.isNodeOccupied(node) == m.occupied(i);
  }
  EXPECT_EQ(written, known);
  EXPECT_GT(occupied, 500);
  EXPECT_GT(known - occupied, 5000);
  // Only a cell exactly at the threshold may read differently (float rounding).
  EXPECT_GE(agree, known - known / 10000);
  // The leaves cover the known volume and nothing else (pruning merges, never invents).
  double leaf_volume = 0.0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    leaf_volume += std::pow(it.getSize(), 3);
  EXPECT_NEAR(leaf_volume, known * std::pow(c.resolution, 3), 1e-6 * leaf_volume);
}

INSTANTIATE_TEST_SUITE_P(ResolutionsAndOffsets, OctomapExport,
                         ::testing::Combine(::testing::Values(0.1, 0.2),
                                            ::testing::Values(0.0, 0.033)));

}  // namespace
}  // namespace mmx
