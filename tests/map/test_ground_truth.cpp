#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "analytic_world.hpp"
#include "mmx/map/ground_truth.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace {

using testing_world::Camera;
using testing_world::lookAlong;
using testing_world::render;

// A triangle soup built quad by quad; each quad has its own vertices so that temperature is
// piecewise constant.
struct Soup {
  std::vector<Vec3f> vertices;
  std::vector<std::uint32_t> indices;
  std::vector<float> temperature;
  std::vector<int> source;

  void quad(const Vec3& o, const Vec3& u, const Vec3& v, float t, int src = -1) {
    const std::uint32_t b = static_cast<std::uint32_t>(vertices.size());
    for (const Vec3& p : {o, Vec3(o + u), Vec3(o + u + v), Vec3(o + v)}) {
      vertices.push_back(p.cast<float>());
      temperature.push_back(t);
    }
    indices.insert(indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    source.insert(source.end(), {src, src});
  }
};

// The inside of the box [0, 4] x [0, 4] x [0, 3] at 20 degC, except for the wall x = 4,
// which is at 25 degC and carries a 37 degC person-sized patch (source 0) on
// y in [1.5, 2.5], z in [1, 2]; source 1 is a patch on the wall x = 0.
Soup hotWallSoup() {
  Soup s;
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  s.quad(Vec3(0, 0, 0), 4 * X, 4 * Y, 20);  // floor
  s.quad(Vec3(0, 0, 3), 4 * X, 4 * Y, 20);  // ceiling
  s.quad(Vec3(0, 0, 0), 4 * X, 3 * Z, 20);  // y = 0
  s.quad(Vec3(0, 4, 0), 4 * X, 3 * Z, 20);  // y = 4
  s.quad(Vec3(0, 0, 0), 4 * Y, 3 * Z, 20);  // x = 0
  // Wall x = 4 around the patch, then the patch (both lie in the plane x = 4).
  s.quad(Vec3(4, 0, 0), 1.5 * Y, 3 * Z, 25);
  s.quad(Vec3(4, 2.5, 0), 1.5 * Y, 3 * Z, 25);
  s.quad(Vec3(4, 1.5, 0), 1.0 * Y, 1 * Z, 25);
  s.quad(Vec3(4, 1.5, 2), 1.0 * Y, 1 * Z, 25);
  s.quad(Vec3(4, 1.5, 1), 1.0 * Y, 1 * Z, 37, 0);
  // Source 1, on the far wall, a hair in front of it.
  s.quad(Vec3(0.001, 1.0, 1.0), 0.5 * Y, 0.5 * Z, 36, 1);
  return s;
}

// The room of hotWallSoup as the analytic renderer sees it, `offset` degC warmer everywhere
// (a camera reading too warm by that much).
testing_world::World hotWallWorld(float offset) {
  testing_world::World w;
  w.room = {Vec3(0, 0, 0), Vec3(4, 4, 3)};
  w.temperature = [offset](const Vec3& p) {
    const bool patch =
        p.x() > 3.999 && p.y() >= 1.5 && p.y() <= 2.5 && p.z() >= 1.0 && p.z() <= 2.0;
    return (patch ? 37.0f : (p.x() > 3.999 ? 25.0f : 20.0f)) + offset;
  };
  return w;
}

TEST(Voxelize, TriangleBoxOverlapAgainstSampling) {
  // Random triangles against boxes: every box that contains a sampled triangle point
  // overlaps; boxes reported overlapping but not sampled must be close to the triangle.
  Rng rng(streamSeed(5, 5, 5));
  for (int trial = 0; trial < 400; ++trial) {
    Vec3 v[3];
    for (auto& p : v) p = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 3.0;
    const Vec3 c = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 3.0;
    const Vec3 h = Vec3::Constant(0.1 + 0.4 * rng.uniform());
    bool sampled_inside = false;
    double min_excess = 1e9;
    const int n = 200;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const double a = double(i) / n, b = double(j) / n;
        const Vec3 p = v[0] + a * (v[1] - v[0]) + b * (v[2] - v[0]);
        const double excess = ((p - c).cwiseAbs() - h).maxCoeff();
        min_excess = std::min(min_excess, excess);
        sampled_inside |= excess <= 0;
      }
    }
    const bool overlap = triangleOverlapsBox(c, h, v[0], v[1], v[2]);
    if (sampled_inside) {
      EXPECT_TRUE(overlap) << trial;
    }
    if (overlap && !sampled_inside) {
      EXPECT_LT(min_excess, 0.03) << trial;
    }
  }
}

class VoxelizeRoom : public ::testing::TestWithParam<double> {};

TEST_P(VoxelizeRoom, SurfaceCellsAndTemperatures) {
  const double res = GetParam();
  MapConfig c;
  c.resolution = res;
  const VoxelMap m(c, Vec3::Zero(), Vec3(4, 4, 3));
  const GridGeometry& g = m.geometry();
  const Soup s = hotWallSoup();
  const GroundTruth gt = voxelizeSurface(g, s.vertices, s.indices, s.temperature, s.source);
  ASSERT_EQ(gt.cells.size(), gt.temperature.size());
  EXPECT_TRUE(std::is_sorted(gt.cells.begin(), gt.cells.end()));

  // The faces of the box lie at cell centres: the surface cells are the shell of the block of
  // (4/res + 1)^2 x (3/res + 1) cells whose centres are in the box. Source 1 is within the
  // shell's cells on x = 0.
  const int nx = static_cast<int>(std::lround(4 / res)) + 1,
            nz = static_cast<int>(std::lround(3 / res)) + 1;
  const std::int64_t shell =
      std::int64_t(nx) * nx * nz - std::int64_t(nx - 2) * (nx - 2) * (nz - 2);
  EXPECT_EQ(static_cast<std::int64_t>(gt.cells.size()), shell);

  for (std::size_t k = 0; k < gt.cells.size(); ++k) {
    const Vec3 p = g.center(g.coords(gt.cells[k]));
    const double h = 0.5 * res + 1e-9;
    const bool on_x4 = std::abs(p.x() - 4) < 1e-9;
    const bool on_other = std::abs(p.x()) < 1e-9 || std::abs(p.y()) < 1e-9 ||
                          std::abs(p.y() - 4) < 1e-9 || std::abs(p.z()) < 1e-9 ||
                          std::abs(p.z() - 3) < 1e-9;
    ASSERT_TRUE(on_x4 || on_other) << p.transpose();
    const bool in_patch = p.y() - h >= 1.5 && p.y() + h <= 2.5 && p.z() - h >= 1 && p.z() + h <= 2;
    if (on_x4 && !on_other && in_patch) {
      EXPECT_FLOAT_EQ(gt.temperature[k], 37.0f);
    }
    const bool near_patch =
        p.y() + h >= 1.5 && p.y() - h <= 2.5 && p.z() + h >= 1 && p.z() - h <= 2;
    if (on_x4 && !on_other && !near_patch) {
      EXPECT_FLOAT_EQ(gt.temperature[k], 25.0f);
    }
    const bool near_source1 =
        std::abs(p.x()) < 1e-9 && p.y() > 0.9 && p.y() < 1.6 && p.z() > 0.9 && p.z() < 1.6;
    if (!on_x4 && !near_source1) {
      EXPECT_FLOAT_EQ(gt.temperature[k], 20.0f) << p.transpose();
    }
  }

  ASSERT_EQ(gt.source_cells.size(), 2u);
  // Source 0: the cells of the layer x = 4 whose (closed) box meets the patch rectangle.
  const int patch_y = static_cast<int>(std::lround(1.0 / res)) + 1;
  EXPECT_EQ(static_cast<int>(gt.source_cells[0].size()), patch_y * patch_y);
  for (const std::int64_t i : gt.source_cells[0])
    EXPECT_TRUE(std::binary_search(gt.cells.begin(), gt.cells.end(), i));
  EXPECT_FALSE(gt.source_cells[1].empty());
}

INSTANTIATE_TEST_SUITE_P(Resolutions, VoxelizeRoom, ::testing::Values(0.1, 0.2, 0.25));

TEST(Voxelize, TriangleOnACellFaceBelongsToTheUpperCellOnly) {
  const GridGeometry g(Vec3::Zero(), 1.0, Vec3i(4, 4, 4));
  Soup s;
  s.quad(Vec3(0.2, 0.2, 2.0), Vec3(0.5, 0, 0), Vec3(0, 0.5, 0), 30);  // in the plane z = 2
  const GroundTruth gt = voxelizeSurface(g, s.vertices, s.indices, s.temperature, {});
  ASSERT_EQ(gt.cells.size(), 1u);
  EXPECT_EQ(gt.cells[0], g.index(0, 0, 2));
  EXPECT_TRUE(gt.source_cells.empty());
}

TEST(Metrics, KnownAnswersOnTheHotWall) {
  MapConfig c;
  const VoxelMap empty(c, Vec3::Zero(), Vec3(4, 4, 3));
  const Soup s = hotWallSoup();
  GroundTruth gt =
      voxelizeSurface(empty.geometry(), s.vertices, s.indices, s.temperature, s.source);
  MetricsConfig mc;
  mc.thermal_variance_threshold = 0.1;
  mc.source_confidence_fraction = 0.8;
  GroundTruthTracker tracker(gt, mc);

  // Nothing observed: no coverage, no RMSE, no source found.
  const MapMetrics& m0 = tracker.update(empty, 0.0);
  EXPECT_EQ(m0.surface_coverage, 0.0);
  EXPECT_EQ(m0.thermal_coverage, 0.0);
  EXPECT_TRUE(std::isnan(m0.thermal_rmse));
  EXPECT_TRUE(std::isnan(m0.source_first_observed[0]));

  // Stare at the patch from 2 m with a thermal camera reading 1 degC too warm: the RMSE on
  // the cells fully inside a uniform area is exactly 1.
  const testing_world::World w = hotWallWorld(1.0f);
  const Camera tof(CameraConfig::tofDefaults()), th(CameraConfig::thermalDefaults());
  VoxelMap map(c, w.room.lo, w.room.hi);
  const Isometry3 T = lookAlong(Vec3(2.0, 2.0, 1.5), Vec3::UnitX());
  double first = std::numeric_limits<double>::quiet_NaN();
  for (int k = 1; k <= 12; ++k) {
    const double t = 0.2 * k;
    const CameraFrame f_th = render(w, th, T, true);
    map.integrate(render(w, tof, T, false), &f_th);
    const MapMetrics& mk = tracker.update(map, t);

    // Brute-force counts from the definitions.
    std::int64_t occ = 0, known = 0, est = 0, src_known = 0, src_seen = 0;
    double se = 0;
    for (std::size_t q = 0; q < gt.cells.size(); ++q) {
      const std::int64_t i = gt.cells[q];
      occ += map.occupied(i);
      const bool kt = map.hasTemperature(i) && map.thermalVariance(i) < 0.1f;
      known += kt;
      if (map.hasTemperature(i)) {
        ++est;
        se += std::pow(static_cast<double>(map.thermalMean(i)) - gt.temperature[q], 2);
      }
    }
    for (const std::int64_t i : gt.source_cells[0]) {
      src_known += map.hasTemperature(i) && map.thermalVariance(i) < 0.1f;
      src_seen += map.hasTemperature(i);
    }
    const double n = static_cast<double>(gt.cells.size());
    EXPECT_DOUBLE_EQ(mk.surface_coverage, occ / n);
    EXPECT_DOUBLE_EQ(mk.thermal_coverage, known / n);
    EXPECT_EQ(mk.estimated_cells, est);
    EXPECT_NEAR(mk.thermal_rmse, std::sqrt(se / est), 1e-9);
    const double fraction = static_cast<double>(src_known) / gt.source_cells[0].size();
    EXPECT_DOUBLE_EQ(mk.source_fraction[0], fraction);
    EXPECT_DOUBLE_EQ(mk.source_seen_fraction[0],
                     static_cast<double>(src_seen) / gt.source_cells[0].size());
    EXPECT_GE(mk.source_seen_fraction[0], mk.source_fraction[0]);
    EXPECT_EQ(mk.source_seen_fraction[1], 0.0);  // never in view
    if (std::isnan(first) && fraction >= 0.8) first = t;
    EXPECT_TRUE(std::isnan(mk.source_first_observed[1]));  // never in view
  }
  // The whole patch is in view: observed with confidence, at the first frame the share
  // crossed the threshold, and recorded once.
  ASSERT_FALSE(std::isnan(first));
  EXPECT_DOUBLE_EQ(tracker.metrics().source_first_observed[0], first);
  EXPECT_GT(first, 0.2);  // a single observation is not enough at the default prior

  // Cells strictly inside uniform areas carry exactly the 1 degC bias.
  const GridGeometry& g = map.geometry();
  int interior = 0;
  for (std::size_t q = 0; q < gt.cells.size(); ++q) {
    const std::int64_t i = gt.cells[q];
    if (!map.hasTemperature(i)) continue;
    const Vec3 p = g.center(g.coords(i));
    const bool in_patch = p.y() > 1.6 && p.y() < 2.4 && p.z() > 1.1 && p.z() < 1.9;
    const bool off_patch = p.y() < 1.4 || p.y() > 2.6 || p.z() < 0.9 || p.z() > 2.1;
    if (!(in_patch || off_patch)) continue;
    EXPECT_NEAR(map.thermalMean(i) - gt.temperature[q], 1.0, 1e-5);
    ++interior;
  }
  EXPECT_GT(interior, 100);
}

// Calibration of the thermal filter, from its definition: over the surface cells with an
// estimate, the share with |s_hat - true| <= 2 sigma and the mean of error^2 / sigma^2.
struct Calibration {
  double within_2sigma = std::numeric_limits<double>::quiet_NaN();
  double nees = std::numeric_limits<double>::quiet_NaN();
  std::int64_t estimated = 0;
};

Calibration bruteForceCalibration(const VoxelMap& map, const GroundTruth& gt) {
  Calibration c;
  std::int64_t within = 0;
  double nees = 0.0;
  for (std::size_t q = 0; q < gt.cells.size(); ++q) {
    const std::int64_t i = gt.cells[q];
    if (!map.hasTemperature(i)) continue;
    const double error = static_cast<double>(map.thermalMean(i)) - gt.temperature[q];
    const double sigma = std::sqrt(static_cast<double>(map.thermalVariance(i)));
    within += std::abs(error) <= 2.0 * sigma;
    nees += (error / sigma) * (error / sigma);
    ++c.estimated;
  }
  if (c.estimated > 0) {
    c.within_2sigma = static_cast<double>(within) / static_cast<double>(c.estimated);
    c.nees = nees / static_cast<double>(c.estimated);
  }
  return c;
}

TEST(Metrics, ThermalCalibrationAgainstBruteForce) {
  // The hot wall seen with noisy thermal readings (0.5 degC) from two poses: the errors
  // spread on both sides of 2 sigma.
  MapConfig c;
  VoxelMap map(c, Vec3::Zero(), Vec3(4, 4, 3));
  const Soup s = hotWallSoup();
  const GroundTruth gt =
      voxelizeSurface(map.geometry(), s.vertices, s.indices, s.temperature, s.source);
  GroundTruthTracker tracker(gt, MetricsConfig());
  EXPECT_TRUE(std::isnan(tracker.update(map, 0.0).thermal_within_2sigma));
  EXPECT_TRUE(std::isnan(tracker.metrics().thermal_nees));

  const testing_world::World w = hotWallWorld(0.0f);
  const Camera tof(CameraConfig::tofDefaults()), th(CameraConfig::thermalDefaults());
  Rng rng(streamSeed(11, 2, 3));
  const Isometry3 poses[] = {lookAlong(Vec3(2.0, 2.0, 1.5), Vec3::UnitX()),
                             lookAlong(Vec3(2.5, 1.5, 1.2), Vec3(1.0, 0.4, 0.0))};
  for (int k = 1; k <= 8; ++k) {
    const Isometry3& T = poses[k % 2];
    const CameraFrame f_th = render(w, th, T, true, &rng, 0.5);
    map.integrate(render(w, tof, T, false), &f_th);
    const MapMetrics& m = tracker.update(map, 0.2 * k);
    const Calibration want = bruteForceCalibration(map, gt);
    ASSERT_GT(want.estimated, 0);
    EXPECT_EQ(m.estimated_cells, want.estimated);
    EXPECT_DOUBLE_EQ(m.thermal_within_2sigma, want.within_2sigma);
    EXPECT_NEAR(m.thermal_nees, want.nees, 1e-9 * want.nees);
  }
  EXPECT_GT(tracker.metrics().thermal_within_2sigma, 0.0);
  EXPECT_LT(tracker.metrics().thermal_within_2sigma, 1.0);
}

TEST(Metrics, IncrementalEqualsAFullPassWhateverTheCalls) {
  // A flight past the hot wall with noisy readings, the vehicle's volume marked free after
  // each frame (a second change set per frame). Three trackers: one that absorbs every change
  // set, one that only calls update() (it misses the frame's set, which the free marking
  // replaces, and falls back to a full pass), and a fresh one per frame (a full pass each
  // time). All three must agree exactly, error sums included (integer totals, order-free),
  // and match the definitions from a brute-force pass.
  MapConfig c;
  VoxelMap map(c, Vec3::Zero(), Vec3(4, 4, 3));
  const Soup s = hotWallSoup();
  const GroundTruth gt =
      voxelizeSurface(map.geometry(), s.vertices, s.indices, s.temperature, s.source);
  MetricsConfig mc;
  mc.source_confidence_fraction = 0.3;
  GroundTruthTracker absorbing(gt, mc), updating(gt, mc);
  const testing_world::World w = hotWallWorld(0.0f);
  const Camera tof(CameraConfig::tofDefaults()), th(CameraConfig::thermalDefaults());
  Rng rng(streamSeed(5, 2, 3));
  for (int k = 0; k < 12; ++k) {
    const double a = 0.5 * k;
    const Vec3 p(2.0 + 0.4 * std::cos(a), 2.0 + 0.6 * std::sin(a), 1.2 + 0.05 * k);
    const Isometry3 T = lookAlong(p, Vec3(std::cos(0.3 * a), std::sin(0.3 * a), 0.0));
    const CameraFrame f_th = render(w, th, T, true, &rng, 0.5);
    map.integrate(render(w, tof, T, false), &f_th);
    absorbing.absorb(map);
    map.markFree(p, Vec3(0.3, 0.3, 0.1));
    const double t = 0.2 * (k + 1);
    const MapMetrics& m = absorbing.update(map, t);
    const MapMetrics& u = updating.update(map, t);
    GroundTruthTracker fresh(gt, mc);
    const MapMetrics& f = fresh.update(map, t);
    for (const MapMetrics* o : {&u, &f}) {
      EXPECT_EQ(m.surface_coverage, o->surface_coverage);
      EXPECT_EQ(m.thermal_coverage, o->thermal_coverage);
      EXPECT_EQ(m.estimated_cells, o->estimated_cells);
      EXPECT_EQ(m.thermal_within_2sigma, o->thermal_within_2sigma);
      // NaN before any estimate: compare as bit patterns.
      EXPECT_EQ(std::isnan(m.thermal_rmse), std::isnan(o->thermal_rmse));
      if (!std::isnan(m.thermal_rmse)) {
        EXPECT_EQ(m.thermal_rmse, o->thermal_rmse);
        EXPECT_EQ(m.thermal_nees, o->thermal_nees);
      }
      EXPECT_EQ(m.source_fraction, o->source_fraction);
      EXPECT_EQ(m.source_seen_fraction, o->source_seen_fraction);
    }
    // The definitions.
    std::int64_t occ = 0, known = 0;
    double se = 0.0;
    for (std::size_t q = 0; q < gt.cells.size(); ++q) {
      const std::int64_t i = gt.cells[q];
      occ += map.occupied(i);
      known += map.hasTemperature(i) && map.thermalVariance(i) < 0.1f;
      if (map.hasTemperature(i))
        se += std::pow(static_cast<double>(map.thermalMean(i)) - gt.temperature[q], 2);
    }
    const Calibration want = bruteForceCalibration(map, gt);
    const double n = static_cast<double>(gt.cells.size());
    EXPECT_DOUBLE_EQ(m.surface_coverage, occ / n);
    EXPECT_DOUBLE_EQ(m.thermal_coverage, known / n);
    EXPECT_EQ(m.estimated_cells, want.estimated);
    if (want.estimated > 0) {
      EXPECT_NEAR(m.thermal_rmse, std::sqrt(se / want.estimated), 1e-9);
      EXPECT_DOUBLE_EQ(m.thermal_within_2sigma, want.within_2sigma);
      EXPECT_NEAR(m.thermal_nees, want.nees, 1e-9 * want.nees);
    }
  }
  EXPECT_GT(absorbing.metrics().estimated_cells, 500);
  EXPECT_FALSE(std::isnan(absorbing.metrics().source_first_observed[0]));
}

TEST(Metrics, ThermalCalibrationKnownAnswers) {
  // A room at one temperature, read with a constant bias b and no noise: every estimate is
  // off by exactly b. One look leaves sigma^2 < 1 (prior 1, sigma_r^2 <= 1), so b = 5 is
  // outside 2 sigma everywhere; no bias is within it everywhere with a NEES of 0; and the
  // NEES is b^2 times the mean inverse variance.
  Soup s;
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  s.quad(Vec3(0, 0, 0), 4 * X, 4 * Y, 20);
  s.quad(Vec3(0, 0, 3), 4 * X, 4 * Y, 20);
  s.quad(Vec3(0, 0, 0), 4 * X, 3 * Z, 20);
  s.quad(Vec3(0, 4, 0), 4 * X, 3 * Z, 20);
  s.quad(Vec3(0, 0, 0), 4 * Y, 3 * Z, 20);
  s.quad(Vec3(4, 0, 0), 4 * Y, 3 * Z, 20);
  MapConfig c;
  const Camera tof(CameraConfig::tofDefaults()), th(CameraConfig::thermalDefaults());
  const Isometry3 T = lookAlong(Vec3(2.0, 2.0, 1.5), Vec3::UnitX());
  for (const float bias : {0.0f, 5.0f}) {
    VoxelMap map(c, Vec3::Zero(), Vec3(4, 4, 3));
    const GroundTruth gt =
        voxelizeSurface(map.geometry(), s.vertices, s.indices, s.temperature, {});
    GroundTruthTracker tracker(gt, MetricsConfig());
    testing_world::World w;
    w.room = {Vec3(0, 0, 0), Vec3(4, 4, 3)};
    w.temperature = [bias](const Vec3&) { return 20.0f + bias; };
    const CameraFrame f_th = render(w, th, T, true);
    map.integrate(render(w, tof, T, false), &f_th);
    const MapMetrics& m = tracker.update(map, 0.2);
    ASSERT_GT(m.estimated_cells, 100);
    double inverse_variance = 0.0;
    for (const std::int64_t i : gt.cells)
      if (map.hasTemperature(i)) inverse_variance += 1.0 / map.thermalVariance(i);
    inverse_variance /= static_cast<double>(m.estimated_cells);
    EXPECT_EQ(m.thermal_within_2sigma, bias == 0.0f ? 1.0 : 0.0);
    EXPECT_NEAR(m.thermal_nees, bias * bias * inverse_variance, 1e-5 * (1.0 + m.thermal_nees));
  }
}

}  // namespace
}  // namespace mmx
