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
  // A warm patch (a person's 33 degC) on the far half of the pillar and beyond, hot above
  // 1.6 m (45 degC, above the band): warm and hot cells are tracked too.
  World w = officeLikeRoom();
  w.temperature = [](const Vec3& p) {
    if (p.x() > 5.0 && p.z() > 1.6) return 45.0f;
    return p.x() > 5.0 ? 33.0f : 20.0f;
  };
  const double warm_lo = 28.0, warm_hi = 38.0;
  const Camera tof(CameraConfig::tofDefaults());
  const Camera th(CameraConfig::thermalDefaults());
  const CameraConfig ct = CameraConfig::tofDefaults(), cth = CameraConfig::thermalDefaults();
  MapConfig c;
  VoxelMap m(c, w.room.lo, w.room.hi);
  FrontierTracker incremental(0.5, warm_lo, warm_hi);
  m.markFree(Vec3(1.0, 3.0, 1.5), Vec3(0.5, 0.5, 0.3), VoxelMap::FreeCells::kOverlapping);
  incremental.update(m);
  Rng rng(7);
  std::size_t most_frontiers = 0, most_targets = 0, most_warm = 0, most_hot = 0;
  for (int f = 0; f < 12; ++f) {
    const Vec3 p(1.0 + 0.4 * f, 3.0 + 0.8 * std::sin(f), 1.5);
    const Isometry3 T_world_body = poseFromXyzYaw(p, 0.7 * f);
    const CameraFrame depth = render(w, tof, T_world_body * bodyToCamera(ct), false, &rng, 0.01);
    const CameraFrame heat = render(w, th, T_world_body * bodyToCamera(cth), true);
    m.integrate(depth, f % 3 == 2 ? nullptr : &heat);  // some frames without thermal
    incremental.update(m);
    m.markFree(p, Vec3(0.3, 0.3, 0.1));
    incremental.update(m);
    FrontierTracker full(0.5, warm_lo, warm_hi);
    full.rebuild(m);
    ASSERT_EQ(sorted(incremental.frontiers()), sorted(full.frontiers())) << "frame " << f;
    ASSERT_EQ(sorted(incremental.thermalTargets()), sorted(full.thermalTargets())) << "frame " << f;
    ASSERT_EQ(sorted(incremental.warmCells()), sorted(full.warmCells())) << "frame " << f;
    ASSERT_EQ(sorted(incremental.hotCells()), sorted(full.hotCells())) << "frame " << f;
    most_warm = std::max(most_warm, full.warmCells().size());
    most_hot = std::max(most_hot, full.hotCells().size());
    most_frontiers = std::max(most_frontiers, full.frontiers().size());
    most_targets = std::max(most_targets, full.thermalTargets().size());
  }
  // The scan saw some of each: the test compared something.
  EXPECT_GT(most_frontiers, 100u);
  EXPECT_GT(most_targets, 100u);
  EXPECT_GT(most_warm, 20u);
  EXPECT_GT(most_hot, 10u);
  // Every warm cell is occupied with an estimate in the band, and some occupied cells with an
  // estimate are not (the 20 degC walls).
  std::size_t estimated = 0;
  for (std::int64_t i = 0; i < m.numCells(); ++i) {
    const bool in_band = m.occupied(i) && m.hasTemperature(i) && m.thermalMean(i) >= warm_lo &&
                         m.thermalMean(i) <= warm_hi;
    EXPECT_EQ(incremental.warmCells().count(i) == 1, in_band) << i;
    EXPECT_EQ(incremental.hotCells().count(i) == 1,
              m.occupied(i) && m.hasTemperature(i) && m.thermalMean(i) > warm_hi)
        << i;
    estimated += m.occupied(i) && m.hasTemperature(i);
  }
  EXPECT_GT(estimated, incremental.warmCells().size());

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
  // A thermal cluster is warm exactly when a warm cell lies in its bin or a neighbouring one
  // (brute force over the warm cells); frontier clusters never are.
  const Vec3i bins = (g.dims + Vec3i::Constant(9)) / 10;
  int warm_clusters = 0;
  for (const TargetCluster& t : all) {
    const std::int64_t plane = static_cast<std::int64_t>(bins.x()) * bins.y();
    const Vec3i b(static_cast<int>(t.bin % bins.x()), static_cast<int>((t.bin % plane) / bins.x()),
                  static_cast<int>(t.bin / plane));
    bool near = false;
    for (const std::int64_t i : incremental.warmCells())
      near = near || ((g.coords(i) / 10) - b).cwiseAbs().maxCoeff() <= 1;
    EXPECT_EQ(t.warm, t.kind == TargetCluster::kThermal && near) << t.bin;
    warm_clusters += t.warm;
  }
  EXPECT_GT(warm_clusters, 0);
  EXPECT_LT(warm_clusters, static_cast<int>(all.size()));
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
