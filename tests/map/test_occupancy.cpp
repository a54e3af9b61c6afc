#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "analytic_world.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// A 1-pixel camera at `origin` looking along +x. With bounds from the origin and no margin,
// cell x = k covers [0.1 k - 0.05, 0.1 k + 0.05) and the beam from (0, 0, 0) runs along the
// centre line of the row y = z = 0.
CameraFrame singleBeam(const Vec3& origin, float range, double max_range = 5.0) {
  CameraFrame f;
  f.model = PinholeModel(1, 1, 0.1, 0.1);
  f.T_world_cam = testing_world::lookAlong(origin, Vec3::UnitX());
  f.min_range = 0.04;
  f.max_range = max_range;
  f.values = {range};
  return f;
}

MapConfig smallConfig() {
  MapConfig c;
  c.resolution = 0.1;
  c.margin = 0.0;
  return c;
}

TEST(Occupancy, GridCoversBoundsPlusMargin) {
  MapConfig c = smallConfig();
  c.margin = 0.25;
  const VoxelMap m(c, Vec3(0, 0, 0), Vec3(1.0, 2.0, 0.5));
  // The margin rounds up to 3 cells, plus half a cell.
  EXPECT_EQ(m.geometry().dims, Vec3i(17, 27, 12));
  EXPECT_TRUE(m.geometry().origin.isApprox(Vec3(-0.35, -0.35, -0.35)));
  EXPECT_EQ(m.numCells(), 17 * 27 * 12);
  // The faces of the bounds lie at cell centres.
  EXPECT_LT(m.geometry().center(Vec3i(3, 3, 3)).norm(), 1e-12);
  for (std::int64_t i = 0; i < m.numCells(); i += 97) {
    EXPECT_FALSE(m.known(i));
    EXPECT_DOUBLE_EQ(m.probability(i), 0.5);
    EXPECT_FALSE(m.occupied(i));
    EXPECT_FALSE(m.free(i));
    EXPECT_FALSE(m.hasTemperature(i));
  }
}

// extent box: no margin, no half-cell shift; the cells with faces at whole multiples of the
// resolution that cover the box.
TEST(Occupancy, BoxGridIsWorldAligned) {
  MapConfig c = smallConfig();
  c.extent = MapExtent::kBox;
  c.margin = 0.5;  // not used by a box
  const VoxelMap m(c, Vec3(0.03, -0.12, 0.0), Vec3(1.0, 0.5, 0.33));
  EXPECT_TRUE(m.geometry().origin.isApprox(Vec3(0.0, -0.2, 0.0)));
  EXPECT_EQ(m.geometry().dims, Vec3i(10, 7, 4));
  // A point on a multiple of the resolution lies on a cell face: the cell above it holds it.
  EXPECT_EQ(m.geometry().cellOf(Vec3(0.3, 0.2, 0.1001)), Vec3i(3, 4, 1));
}

TEST(Occupancy, RefusesGridsOverTheBudget) {
  MapConfig c = smallConfig();
  c.resolution = 0.01;
  c.memory_budget_mb = 1.0;
  try {
    VoxelMap m(c, Vec3(0, 0, 0), Vec3(10, 10, 3));
    FAIL() << "no MapBudgetError";
  } catch (const MapBudgetError& e) {
    EXPECT_EQ(e.budgetBytes(), 1024 * 1024);
    // Sparse storage: at construction only the block table (8 bytes per 8^3 cells) and the
    // prior block are needed; 1001 x 1001 x 301 cells need 126 x 126 x 38 blocks.
    EXPECT_EQ(e.bytesNeeded(),
              126LL * 126 * 38 * CellBlocks::kTableEntryBytes + CellBlocks::kBlockBytes);
    EXPECT_EQ(CellBlocks::tableEntries(Vec3i(1001, 1001, 301)), 126LL * 126 * 38);
    EXPECT_NE(std::string(e.what()).find("memory_budget_mb"), std::string::npos);
  }
  c.memory_budget_mb = 100.0;
  c.resolution = 0.1;
  EXPECT_NO_THROW(VoxelMap(c, Vec3(0, 0, 0), Vec3(10, 10, 3)));
  // A virtual grid of 1001 x 1001 x 301 cells (5.1 GB dense) fits 100 MiB until observed.
  c.resolution = 0.01;
  EXPECT_NO_THROW(VoxelMap(c, Vec3(0, 0, 0), Vec3(10, 10, 3)));
}

TEST(Occupancy, LogOddsByHand) {
  // One beam along the row y = z = 0 from x = 0, return at 0.6 m: cells x = 0..5 are crossed
  // (misses), cell 6 holds the return.
  MapConfig c = smallConfig();
  c.log_odds_hit = 0.85;
  c.log_odds_miss = -0.4;
  c.log_odds_min = -1.0;
  c.log_odds_max = 2.0;
  VoxelMap m(c, Vec3(0, 0, 0), Vec3(1.0, 0.1, 0.1));
  const Vec3 o = Vec3::Zero();
  const GridGeometry& g = m.geometry();
  auto l = [&](int x) { return m.logOdds(g.index(x, 0, 0)); };

  IntegrateStats s = m.integrate(singleBeam(o, 0.6f), nullptr);
  EXPECT_EQ(s.hit_cells, 1);
  EXPECT_EQ(s.miss_cells, 6);
  for (int x = 0; x <= 5; ++x) EXPECT_FLOAT_EQ(l(x), -0.4f) << x;
  EXPECT_FLOAT_EQ(l(6), 0.85f);
  for (int x = 7; x < 10; ++x) {
    EXPECT_FALSE(m.known(g.index(x, 0, 0)));
    EXPECT_FLOAT_EQ(l(x), 0.0f);
  }
  EXPECT_NEAR(m.probability(g.index(6, 0, 0)), 1.0 - 1.0 / (1.0 + std::exp(0.85)), 1e-6);
  EXPECT_TRUE(m.occupied(g.index(6, 0, 0)));
  EXPECT_TRUE(m.free(g.index(0, 0, 0)));

  // Repeated frames: sums, then clamping at the bounds, eq. (3).
  m.integrate(singleBeam(o, 0.6f), nullptr);
  EXPECT_FLOAT_EQ(l(0), -0.8f);
  EXPECT_FLOAT_EQ(l(6), 1.7f);
  m.integrate(singleBeam(o, 0.6f), nullptr);
  EXPECT_FLOAT_EQ(l(0), -1.0f);
  EXPECT_FLOAT_EQ(l(6), 2.0f);
  // The wall moves back: cell 6 is now crossed, cell 8 holds the return.
  m.integrate(singleBeam(o, 0.8f), nullptr);
  EXPECT_FLOAT_EQ(l(6), 1.6f);
  EXPECT_FLOAT_EQ(l(8), 0.85f);
}

TEST(Occupancy, PriorEntersAsInEquation3) {
  MapConfig c = smallConfig();
  c.log_odds_prior = 0.2;
  VoxelMap m(c, Vec3(0, 0, 0), Vec3(1.0, 0.1, 0.1));
  const GridGeometry& g = m.geometry();
  EXPECT_FLOAT_EQ(m.logOdds(g.index(3, 0, 0)), 0.2f);
  m.integrate(singleBeam(Vec3(0, 0, 0), 0.6f), nullptr);
  // l = l0 + ism - l0
  EXPECT_FLOAT_EQ(m.logOdds(g.index(6, 0, 0)), 0.85f);
  EXPECT_FLOAT_EQ(m.logOdds(g.index(2, 0, 0)), -0.4f);
}

TEST(Occupancy, NoReturnClearsOrIsIgnored) {
  for (const NoReturn mode : {NoReturn::kClear, NoReturn::kIgnore}) {
    MapConfig c = smallConfig();
    c.no_return = mode;
    VoxelMap m(c, Vec3(0, 0, 0), Vec3(1.0, 0.1, 0.1));
    const IntegrateStats s = m.integrate(singleBeam(Vec3(0, 0, 0), kNaN, 0.5), nullptr);
    EXPECT_EQ(s.hit_cells, 0);
    const GridGeometry& g = m.geometry();
    if (mode == NoReturn::kClear) {
      EXPECT_EQ(s.miss_cells, 6);  // up to 0.55 m: cells 0..5
      for (int x = 0; x <= 5; ++x) EXPECT_TRUE(m.free(g.index(x, 0, 0)));
      EXPECT_FALSE(m.known(g.index(6, 0, 0)));
    } else {
      EXPECT_EQ(s.miss_cells, 0);
      for (std::int64_t i = 0; i < m.numCells(); ++i) EXPECT_FALSE(m.known(i));
    }
  }
}

TEST(Occupancy, RangesOutsideTheSensorLimits) {
  MapConfig c = smallConfig();
  VoxelMap m(c, Vec3(0, 0, 0), Vec3(1.0, 0.1, 0.1));
  const GridGeometry& g = m.geometry();
  // Below min_range: dropped entirely.
  IntegrateStats s = m.integrate(singleBeam(Vec3::Zero(), 0.01f), nullptr);
  EXPECT_EQ(s.hit_cells + s.miss_cells, 0);
  // Beyond max_range: no return, cleared up to max_range (0.5 m: cells 0..5), no hit.
  s = m.integrate(singleBeam(Vec3::Zero(), 0.8f, 0.5), nullptr);
  EXPECT_EQ(s.hit_cells, 0);
  EXPECT_EQ(s.miss_cells, 6);
  EXPECT_FALSE(m.known(g.index(8, 0, 0)));
}

TEST(Occupancy, OneUpdatePerCellPerFrameAndReturnsWin) {
  // Two pixels: one beam ends in cell 5 while the other passes through it to cell 9.
  MapConfig c = smallConfig();
  VoxelMap m(c, Vec3(0, 0, 0), Vec3(1.0, 0.1, 0.1));
  CameraFrame f = singleBeam(Vec3(0, 0, 0), 0.5f);
  f.model = PinholeModel(2, 1, 1e-6, 1e-6);  // both rays are (numerically) the optical axis
  f.values = {0.5f, 0.9f};
  const IntegrateStats s = m.integrate(f, nullptr);
  const GridGeometry& g = m.geometry();
  EXPECT_EQ(s.hit_cells, 2);
  EXPECT_EQ(s.miss_cells, 8);  // cells 0..8 except 5
  EXPECT_FLOAT_EQ(m.logOdds(g.index(5, 0, 0)), 0.85f);
  EXPECT_FLOAT_EQ(m.logOdds(g.index(9, 0, 0)), 0.85f);
  for (int x : {0, 1, 4, 6, 8}) EXPECT_FLOAT_EQ(m.logOdds(g.index(x, 0, 0)), -0.4f) << x;
}

TEST(Occupancy, RoomWallsBecomeOccupiedAndTheInsideFree) {
  // A real camera in the analytic room: every return's cell is occupied, the camera's own
  // cell is free, and the result does not depend on the number of OpenMP threads (the
  // update is deterministic by construction; this checks it on a frame with shared cells).
  const testing_world::World w = testing_world::officeLikeRoom();
  const testing_world::Camera tof(CameraConfig::tofDefaults());
  MapConfig c;
  VoxelMap m(c, w.room.lo, w.room.hi);
  const Isometry3 T = testing_world::lookAlong(Vec3(1.0, 3.0, 1.5), Vec3(1.0, 0.2, -0.1));
  const CameraFrame f = testing_world::render(w, tof, T, false);
  m.integrate(f, nullptr);
  const GridGeometry& g = m.geometry();
  EXPECT_TRUE(m.free(g.index(g.cellOf(T.translation()))));
  int returns = 0;
  for (int v = 0; v < f.model.height; ++v) {
    for (int u = 0; u < f.model.width; ++u) {
      const float r = f.values[static_cast<size_t>(v * f.model.width + u)];
      if (std::isnan(r)) continue;
      ++returns;
      // The same arithmetic as the map's, so that a return on a cell face picks the same cell.
      const Vec3 p = T.translation() + static_cast<double>(r) * (T.linear() * f.model.ray(u, v));
      EXPECT_TRUE(m.occupied(g.index(g.cellOf(p))));
    }
  }
  EXPECT_GT(returns, 1000);
  EXPECT_NEAR(m.spatialEntropy(), m.spatialEntropyFull(), 0.0);
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

TEST(MarkFree, UnknownCellsOverlappingTheVolumeBecomeFreeObservedOnesStay) {
  MapConfig c;
  c.resolution = 0.1;
  c.margin = 0.0;
  VoxelMap map(c, Vec3(0, 0, 0), Vec3(2, 2, 2));
  const Vec3 center(1.0, 1.0, 1.0), axes(0.34, 0.34, 0.1);
  const std::int64_t n = map.markFree(center, axes, VoxelMap::FreeCells::kOverlapping);
  EXPECT_GT(n, 0);
  EXPECT_EQ(map.spatialEntropy(), map.spatialEntropyFull());
  const GridGeometry& g = map.geometry();
  EXPECT_TRUE(map.free(g.index(g.cellOf(center))));
  EXPECT_TRUE(map.free(g.index(g.cellOf(center + Vec3(0.3, 0, 0)))));
  EXPECT_FALSE(map.known(g.index(g.cellOf(center + Vec3(0, 0, 0.25)))));  // above the volume
  EXPECT_FALSE(map.known(g.index(g.cellOf(center + Vec3(0.45, 0, 0)))));  // beside it
  // A second call marks nothing: every cell is known now.
  EXPECT_EQ(map.markFree(center, axes, VoxelMap::FreeCells::kOverlapping), 0);
  EXPECT_EQ(map.spatialEntropy(), map.spatialEntropyFull());
}

TEST(MarkFree, ContainedMarksExactlyTheCellsWhollyInsideTheEllipsoid) {
  MapConfig c;
  c.resolution = 0.1;
  c.margin = 0.0;
  VoxelMap map(c, Vec3(0, 0, 0), Vec3(2, 2, 2));
  // The map's cell centres sit at bounds + (k + 1/2) res - half a cell of margin: compute the
  // expectation by brute force over the corners of every cell.
  const Vec3 center(1.03, 0.98, 1.01), axes(0.34, 0.34, 0.2);
  const GridGeometry& g = map.geometry();
  std::int64_t expected = 0;
  for (std::int64_t i = 0; i < g.numCells(); ++i) {
    const Vec3 lo = g.origin + g.coords(i).cast<double>() * g.resolution;
    bool inside = true;
    for (int corner = 0; corner < 8 && inside; ++corner) {
      const Vec3 q = lo + g.resolution * Vec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
      inside = (q - center).cwiseQuotient(axes).squaredNorm() <= 1.0;
    }
    expected += inside;
  }
  EXPECT_GT(expected, 0);
  EXPECT_EQ(map.markFree(center, axes), expected);
  // No cell that the ellipsoid only partly covers is marked: the one beside the centre at
  // 0.3 m (its far face at 0.35 > 0.34) stays unknown.
  EXPECT_FALSE(map.known(g.index(g.cellOf(center + Vec3(0.3, 0, 0)))));
  EXPECT_EQ(map.spatialEntropy(), map.spatialEntropyFull());
}

// clearForFlight: a cell that held a return must be firmly free (log-odds below twice the
// miss step) to be flown through; one never hit only free. By hand with single beams along x.
TEST(Occupancy, ClearForFlightNeedsFirmlyFreeCellsWhereAReturnWasSeen) {
  const MapConfig c = smallConfig();
  VoxelMap m(c, Vec3::Zero(), Vec3(2, 1, 1));
  const GridGeometry& g = m.geometry();
  const Vec3 o(0.05, 0.5, 0.5);
  const std::int64_t target = g.index(g.cellOf(Vec3(1.0, 0.5, 0.5)));
  const std::int64_t passed = g.index(g.cellOf(Vec3(0.5, 0.5, 0.5)));
  // A return at x = 0.96, 1 cm inside the target cell [0.95, 1.05): within the surface margin
  // (0.01 + 0.01 * 0.91 m) of its face, so range noise may have carried it in.
  m.integrate(singleBeam(o, 0.91f), nullptr);
  EXPECT_TRUE(m.occupied(target));
  EXPECT_TRUE(m.free(passed) && m.clearForFlight(passed));  // one miss, never hit: clear
  // Misses through the target cell: free after 3 (0.85 - 3 * 0.4 = -0.35 < -0.2) but only
  // clear for flight below 2 * -0.4 = -0.8, i.e. after 5 (-1.15).
  for (int k = 1; k <= 5; ++k) {
    m.integrate(singleBeam(o, 1.9f), nullptr);
    const double l = 0.85 - 0.4 * k;
    EXPECT_EQ(m.free(target), l < std::log(0.45 / 0.55)) << k;
    EXPECT_EQ(m.clearForFlight(target), l < -0.8) << k;
  }
  EXPECT_TRUE(m.clearForFlight(target));
  EXPECT_FALSE(m.surface(target));
}

// A cell hit again while occupied is a surface: never clear for flight, however many misses
// cross it since (the chair-backrest crash: a 5 cm panel in a 10 cm cell, hit from the front,
// then erased to the lower clamp by beams through its empty half). Two returns in one frame
// are one hit update and do not make a surface; stray returns in a cell that misses keep
// clearing (range noise beside a surface) do not either.
TEST(Occupancy, CellsHitAgainWhileOccupiedAreNeverClearForFlight) {
  const MapConfig c = smallConfig();
  VoxelMap m(c, Vec3::Zero(), Vec3(2, 1, 1));
  const GridGeometry& g = m.geometry();
  const Vec3 o(0.05, 0.5, 0.5);
  const std::int64_t target = g.index(g.cellOf(Vec3(1.0, 0.5, 0.5)));
  CameraFrame two = singleBeam(o, 0.95f);
  two.model = PinholeModel(2, 1, 1e-4, 1e-4);  // two nearly parallel beams, one frame
  two.values = {0.905f, 0.906f};               // near the face x = 0.95: not deep (see below)
  m.integrate(two, nullptr);
  EXPECT_TRUE(m.everHit(target));
  EXPECT_FALSE(m.surface(target));
  m.integrate(singleBeam(o, 0.907f), nullptr);  // the second frame with a return
  EXPECT_TRUE(m.surface(target));
  for (int k = 0; k < 20; ++k) m.integrate(singleBeam(o, 1.9f), nullptr);
  EXPECT_FLOAT_EQ(m.logOdds(target), static_cast<float>(c.log_odds_min));
  EXPECT_TRUE(m.free(target));
  EXPECT_FALSE(m.clearForFlight(target));
  // The cells the beams only crossed stay clear.
  EXPECT_TRUE(m.clearForFlight(g.index(g.cellOf(Vec3(0.5, 0.5, 0.5)))));

  // A stray return at x = 0.655, near the face of a cell the beams to x = 1.9 cleared, then
  // misses, then a second stray return: each finds the cell free, so it is no surface, and
  // once misses crossed it again it is firmly free.
  const std::int64_t stray = g.index(g.cellOf(Vec3(0.7, 0.5, 0.5)));
  ASSERT_TRUE(m.free(stray));
  m.integrate(singleBeam(o, 0.605f), nullptr);
  m.integrate(singleBeam(o, 1.9f), nullptr);
  m.integrate(singleBeam(o, 0.606f), nullptr);
  EXPECT_TRUE(m.everHit(stray));
  EXPECT_FALSE(m.surface(stray));
  for (int k = 0; k < 3; ++k) m.integrate(singleBeam(o, 1.9f), nullptr);
  EXPECT_TRUE(m.clearForFlight(stray));
}

// The sequence of the hit_keep tests on a fresh 2 x 1 x 1 m map with config c: frame(0.605)
// hits the cell x in [0.65, 0.75) near its entry face (returns at x = 0.655), then five frames
// frame(0.75) pass through it and end 5 cm beyond its exit (x = 0.8); more(map, cell) goes on
// from there. Returns the cell's log-odds after the hit and after the five frames.
template <class Frame, class More>
std::pair<float, float> hitThenEndingBeyond(const MapConfig& c, const Frame& frame,
                                            const More& more) {
  VoxelMap m(c, Vec3::Zero(), Vec3(2, 1, 1));
  const GridGeometry& g = m.geometry();
  const std::int64_t cell = g.index(g.cellOf(Vec3(0.7, 0.5, 0.5)));
  m.integrate(frame(0.605f), nullptr);
  EXPECT_TRUE(m.everHit(cell));
  const float hit = m.logOdds(cell);
  for (int k = 0; k < 5; ++k) m.integrate(frame(0.75f), nullptr);
  const float after = m.logOdds(cell);
  more(m, cell);
  return {hit, after};
}

// map.hit_keep_distance: a miss leaves a cell that has held a return as it is when its beam's
// return lies less than the distance beyond the cell (beams grazing the slanted surface that
// cuts the cell end on it close by), and clears it when the return lies farther (a doorway).
// 512 nearly parallel beams, so that two threads take the parallel path; the same for one.
TEST(Occupancy, HitKeepDistanceLeavesOnceHitCellsToBeamsEndingFarBeyond) {
  const Vec3 o(0.05, 0.5, 0.5);
  auto frame = [&](float range) {
    CameraFrame f = singleBeam(o, range);
    f.model = PinholeModel(32, 16, 1e-4, 1e-4);
    f.values.assign(512, range);
    return f;
  };
  for (int threads : {1, 2}) {
    for (double keep : {0.0, 0.2}) {
      MapConfig c = smallConfig();
      c.threads = threads;
      c.hit_keep_distance = keep;
      c.hit_keep_grazing_deg = 0.0;  // every beam (these meet their surface face-on)
      const auto [hit, after] = hitThenEndingBeyond(c, frame, [&](VoxelMap& m, std::int64_t cell) {
        // Returns at x = 1.9, far beyond: they clear it either way.
        const float before = m.logOdds(cell);
        for (int k = 0; k < 10; ++k) m.integrate(frame(1.85f), nullptr);
        EXPECT_LT(m.logOdds(cell), before);
        EXPECT_TRUE(m.clearForFlight(cell)) << threads << " threads, keep " << keep;
      });
      if (keep > 0.0)
        EXPECT_FLOAT_EQ(after, hit) << threads << " threads";
      else
        EXPECT_LT(after, hit) << threads << " threads";
    }
  }
}

// map.hit_keep_grazing_deg: only beams that meet their surface at a slant keep the once-hit
// cell; the same returns on a surface seen face-on clear it. The 512 beams' returns lie on a
// plane whose slope along the image's u axis sets the angle between beam and normal: a pixel
// step moves the return sideways by s (the pixels' angular step times the range) and along the
// beam by s tan(angle). 50 and 70 degrees against a 60 degree threshold, one and two threads.
TEST(Occupancy, HitKeepGrazingKeepsOnlyForBeamsMeetingTheirSurfaceAtASlant) {
  const Vec3 o(0.05, 0.5, 0.5);
  const PinholeModel model(32, 16, 1e-4, 1e-4);
  for (int threads : {1, 2}) {
    for (double angle : {0.0, 50.0, 70.0}) {
      auto frame = [&](float range) {
        CameraFrame f = singleBeam(o, range);
        f.model = model;
        f.values.resize(512);
        const double sideways = range / model.fx;  // per pixel along u
        for (int k = 0; k < 512; ++k)
          f.values[static_cast<std::size_t>(k)] =
              range + static_cast<float>((k % 32 - 16) * sideways * std::tan(angle * kDegToRad));
        return f;
      };
      MapConfig c = smallConfig();
      c.threads = threads;
      c.hit_keep_distance = 0.2;
      c.hit_keep_grazing_deg = 60.0;
      const auto [hit, after] = hitThenEndingBeyond(c, frame, [](VoxelMap&, std::int64_t) {});
      if (angle > 60.0)
        EXPECT_FLOAT_EQ(after, hit) << threads << " threads, " << angle << " deg";
      else
        EXPECT_LT(after, hit) << threads << " threads, " << angle << " deg";
    }
  }
}

// A return deeper inside its cell, along its beam, than the surface margin (surface_margin0 +
// surface_margin_per_m * range: what range noise can move a return) cannot come from a
// neighbouring cell: the cell holds a surface at once, and misses never make it clear for
// flight (the building crash: a 4 cm table top in the middle of a cell row, hit from above
// and then erased by beams grazing over it). The boundary by hand on both faces, along x and
// along a diagonal (the margin projects onto each axis: m |d_i|).
TEST(Occupancy, AReturnDeepInsideItsCellIsASurfaceAtOnce) {
  const MapConfig c = smallConfig();
  const Vec3 o(0.05, 0.5, 0.5);
  auto deepAfter = [&](float range, const Vec3& dir) {
    VoxelMap m(c, Vec3::Zero(), Vec3(2, 2, 1));
    CameraFrame f = singleBeam(o, range);
    f.T_world_cam = testing_world::lookAlong(o, dir.normalized());
    m.integrate(f, nullptr);
    const GridGeometry& g = m.geometry();
    const std::int64_t i = g.index(g.cellOf(o + range * dir.normalized()));
    EXPECT_TRUE(m.everHit(i));
    return m.surface(i);
  };
  // Along x: the target cell [0.95, 1.05); a return at x = 0.95 + d has range r = 0.9 + d.
  const double eps = 1e-4;
  for (double d : {0.03, 0.05}) EXPECT_TRUE(deepAfter(static_cast<float>(0.9 + d), Vec3::UnitX()));
  // Near face: d = margin(r) exactly solves d = 0.01 + 0.01 (0.9 + d): d = 0.019 / 0.99.
  const double d_near = 0.019 / 0.99;
  EXPECT_TRUE(deepAfter(static_cast<float>(0.9 + d_near + eps), Vec3::UnitX()));
  EXPECT_FALSE(deepAfter(static_cast<float>(0.9 + d_near - eps), Vec3::UnitX()));
  // Far face x = 1.05: 1.05 - x = 0.01 + 0.01 (x - 0.05) at x = 1.0405 / 1.01.
  const double x_far = 1.0405 / 1.01;
  EXPECT_TRUE(deepAfter(static_cast<float>(x_far - 0.05 - eps), Vec3::UnitX()));
  EXPECT_FALSE(deepAfter(static_cast<float>(x_far - 0.05 + eps), Vec3::UnitX()));
  // Along (1, 1, 0) / sqrt 2 from (0.05, 0.5): x and y both advance s = r / sqrt 2; the return
  // is in cell x [0.95, 1.05), y [1.35, 1.45) when s in [0.9, 0.95) ∩ [0.85, 0.95); its margin on
  // each axis is m / sqrt 2 = 1.63 cm, m = 0.01 + 0.01 r = 2.3 cm. Deep at s = 0.92 (2 cm from
  // x's near face: more than the projected margin, less than m itself), not at s = 0.906.
  const Vec3 diag(1, 1, 0);
  EXPECT_TRUE(deepAfter(static_cast<float>(0.92 * std::sqrt(2.0)), diag));
  EXPECT_FALSE(deepAfter(static_cast<float>(0.906 * std::sqrt(2.0)), diag));

  // Once a surface, misses to the lower clamp leave it blocked for flight.
  VoxelMap m(c, Vec3::Zero(), Vec3(2, 1, 1));
  const GridGeometry& g = m.geometry();
  const std::int64_t target = g.index(g.cellOf(Vec3(1.0, 0.5, 0.5)));
  m.integrate(singleBeam(o, 0.95f), nullptr);  // x = 1.0, the cell's centre
  EXPECT_TRUE(m.surface(target));
  for (int k = 0; k < 20; ++k) m.integrate(singleBeam(o, 1.9f), nullptr);
  EXPECT_FLOAT_EQ(m.logOdds(target), static_cast<float>(c.log_odds_min));
  EXPECT_FALSE(m.clearForFlight(target));
  // A margin larger than any cell turns the rule off: the same return is no surface.
  MapConfig off = c;
  off.surface_margin0 = 1.0;
  VoxelMap m_off(off, Vec3::Zero(), Vec3(2, 1, 1));
  m_off.integrate(singleBeam(o, 0.95f), nullptr);
  EXPECT_FALSE(m_off.surface(target));
}

}  // namespace
}  // namespace mmx
