// Frontiers and thermal targets kept incrementally (planning/frontiers.hpp) equal a full scan
// of the map after every update, and their clusters partition them.
#include <gtest/gtest.h>

#include <set>

#include "map/analytic_world.hpp"
#include "mmx/planning/frontiers.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {
namespace {

using namespace testing_world;

std::set<std::int64_t> sorted(const std::unordered_set<std::int64_t>& s) {
  return std::set<std::int64_t>(s.begin(), s.end());
}

TEST(Frontiers, IncrementalEqualsAFullScanAfterEveryUpdate) {
  const World w = officeLikeRoom();
  const Camera tof(CameraConfig::tofDefaults());
  const Camera th(CameraConfig::thermalDefaults());
  const CameraConfig ct = CameraConfig::tofDefaults(), cth = CameraConfig::thermalDefaults();
  MapConfig c;
  VoxelMap m(c, w.room.lo, w.room.hi);
  FrontierTracker incremental(0.5);
  m.markFree(Vec3(1.0, 3.0, 1.5), Vec3(0.5, 0.5, 0.3), VoxelMap::FreeCells::kOverlapping);
  incremental.update(m);
  Rng rng(7);
  std::size_t most_frontiers = 0, most_targets = 0;
  for (int f = 0; f < 12; ++f) {
    const Vec3 p(1.0 + 0.4 * f, 3.0 + 0.8 * std::sin(f), 1.5);
    const Isometry3 T_world_body = poseFromXyzYaw(p, 0.7 * f);
    const CameraFrame depth = render(w, tof, T_world_body * bodyToCamera(ct), false, &rng, 0.01);
    const CameraFrame heat = render(w, th, T_world_body * bodyToCamera(cth), true);
    m.integrate(depth, f % 3 == 2 ? nullptr : &heat);  // some frames without thermal
    incremental.update(m);
    m.markFree(p, Vec3(0.3, 0.3, 0.1));
    incremental.update(m);
    FrontierTracker full(0.5);
    full.rebuild(m);
    ASSERT_EQ(sorted(incremental.frontiers()), sorted(full.frontiers())) << "frame " << f;
    ASSERT_EQ(sorted(incremental.thermalTargets()), sorted(full.thermalTargets())) << "frame " << f;
    most_frontiers = std::max(most_frontiers, full.frontiers().size());
    most_targets = std::max(most_targets, full.thermalTargets().size());
  }
  // The scan saw some of each: the test compared something.
  EXPECT_GT(most_frontiers, 100u);
  EXPECT_GT(most_targets, 100u);

  // Clusters: each cell of each kind in exactly one cluster (min_cells 1), centroids inside
  // their bins, sorted by (kind, bin); with min_cells larger, a subset.
  const GridGeometry& g = m.geometry();
  const std::vector<TargetCluster> all = incremental.clusters(g, 1.0, 1);
  std::size_t cells[2] = {0, 0};
  for (std::size_t k = 0; k < all.size(); ++k) {
    cells[all[k].kind] += static_cast<std::size_t>(all[k].cells);
    if (k > 0) {
      EXPECT_LT(std::make_pair(int(all[k - 1].kind), all[k - 1].bin),
                std::make_pair(int(all[k].kind), all[k].bin));
    }
    EXPECT_TRUE(g.inside(g.cellOf(all[k].centroid)));
  }
  EXPECT_EQ(cells[0], incremental.frontiers().size());
  EXPECT_EQ(cells[1], incremental.thermalTargets().size());
  const std::vector<TargetCluster> big = incremental.clusters(g, 1.0, 20);
  EXPECT_LT(big.size(), all.size());
  for (const TargetCluster& t : big) EXPECT_GE(t.cells, 20);
}

TEST(Frontiers, DefinitionOnAHandMadeMap) {
  // One free box in an unknown map: its boundary cells are frontiers, its interior not.
  MapConfig c;
  c.resolution = 0.1;
  c.margin = 0.0;
  VoxelMap m(c, Vec3::Zero(), Vec3(2, 2, 2));
  m.markFree(Vec3(1, 1, 1), Vec3(0.5, 0.5, 0.5), VoxelMap::FreeCells::kOverlapping);
  FrontierTracker t(0.5);
  t.update(m);
  const GridGeometry& g = m.geometry();
  ASSERT_FALSE(t.frontiers().empty());
  EXPECT_TRUE(t.thermalTargets().empty());  // nothing occupied
  for (std::int64_t i = 0; i < m.numCells(); ++i) {
    bool unknown_neighbour = false;
    const Vec3i cc = g.coords(i);
    for (int a = 0; a < 3; ++a)
      for (int s : {-1, 1}) {
        Vec3i n = cc;
        n[a] += s;
        if (g.inside(n) && !m.known(g.index(n))) unknown_neighbour = true;
      }
    EXPECT_EQ(t.frontiers().count(i) == 1, m.free(i) && unknown_neighbour) << i;
  }
}

}  // namespace
}  // namespace mmx
