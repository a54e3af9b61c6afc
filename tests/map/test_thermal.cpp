#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "analytic_world.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace {

using testing_world::Camera;
using testing_world::lookAlong;
using testing_world::render;
using testing_world::World;

// One-pixel ToF and thermal cameras at the same pose looking along +x from the origin; the
// ToF return is at `range`, the thermal pixel reads `temperature`.
struct BeamPair {
  CameraFrame tof, thermal;
};
BeamPair beamPair(float range, float temperature) {
  BeamPair b;
  b.tof.model = PinholeModel(1, 1, 0.1, 0.1);
  b.tof.T_world_cam = lookAlong(Vec3::Zero(), Vec3::UnitX());
  b.tof.min_range = 0.04;
  b.tof.max_range = 5.0;
  b.tof.values = {range};
  b.thermal = b.tof;
  b.thermal.max_range = 2.5;
  b.thermal.values = {temperature};
  return b;
}

// Kalman layer against the closed form: n observations of variance sigma_r^2 from the prior
// sigma_0^2 give sigma_0^2 sigma_r^2 / (sigma_r^2 + n sigma_0^2), eqs. (4)-(6) with sigma_q = 0.
class KalmanClosedForm : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(KalmanClosedForm, VarianceAndMean) {
  const double var0 = std::get<0>(GetParam());
  const double sigma_r = std::get<1>(GetParam());
  MapConfig c;
  c.margin = 0.0;
  c.thermal_prior_variance = var0;
  c.thermal_noise = ThermalNoise::kSensor;
  c.thermal_noise_sigma0 = sigma_r;
  c.thermal_noise_sigma_per_m = 0.0;
  VoxelMap m(c, Vec3::Zero(), Vec3(1.0, 0.1, 0.1));
  const std::int64_t cell = m.geometry().index(6, 0, 0);
  EXPECT_FLOAT_EQ(m.thermalVariance(cell), static_cast<float>(var0));
  EXPECT_TRUE(std::isnan(m.thermalMean(cell)));

  // Noisy readings; the mean follows the same recursion computed here in double.
  Rng rng(streamSeed(3, 2, 1));
  double mean = 0.0, var = var0;
  const double r2 = sigma_r * sigma_r;
  for (int n = 1; n <= 30; ++n) {
    const double s = 30.0 + 2.0 * rng.normal();
    const BeamPair b = beamPair(0.6f, static_cast<float>(s));
    const IntegrateStats st = m.integrate(b.tof, &b.thermal);
    EXPECT_EQ(st.thermal_case1, 1);
    EXPECT_EQ(st.thermal_cells, 1);
    const double g = var / (var + r2);
    mean = n == 1 ? static_cast<double>(static_cast<float>(s))
                  : mean + g * (static_cast<float>(s) - mean);
    var = (1.0 - g) * var;
    const double closed = var0 * r2 / (r2 + n * var0);
    EXPECT_NEAR(m.thermalVariance(cell), closed, 1e-5 * closed) << n;
    EXPECT_NEAR(m.thermalMean(cell), mean, 1e-4) << n;
    EXPECT_TRUE(m.hasTemperature(cell));
  }
  // Only the hit cell has a temperature.
  for (std::int64_t i = 0; i < m.numCells(); ++i) {
    EXPECT_FALSE(i != cell && m.hasTemperature(i)) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(PriorsAndNoise, KalmanClosedForm,
                         ::testing::Combine(::testing::Values(0.5, 1.0, 100.0),
                                            ::testing::Values(0.1, 0.7, 3.0)));

TEST(Thermal, SigmaRFromTheUpdatedOccupancy) {
  // Case 1 reads p(o|z) after this frame's hit: sigma_r^2 = 1 - p (eq. 9 reading).
  MapConfig c;
  c.margin = 0.0;
  c.thermal_prior_variance = 2.0;
  VoxelMap m(c, Vec3::Zero(), Vec3(1.0, 0.1, 0.1));
  const std::int64_t cell = m.geometry().index(6, 0, 0);
  const BeamPair b = beamPair(0.6f, 25.0f);
  m.integrate(b.tof, &b.thermal);
  const double p1 = probabilityFromLogOdds(0.85);
  double var = 2.0 * (1 - p1) / (2.0 + (1 - p1));
  EXPECT_NEAR(m.thermalVariance(cell), var, 1e-6);
  m.integrate(b.tof, &b.thermal);
  const double p2 = probabilityFromLogOdds(1.7);
  var = var * (1 - p2) / (var + (1 - p2));
  EXPECT_NEAR(m.thermalVariance(cell), var, 1e-6);
  EXPECT_FLOAT_EQ(m.thermalMean(cell), 25.0f);

  // The distance term: (sigma0 + k r)^2 added.
  c.thermal_noise = ThermalNoise::kOccupancyPlusSensor;
  const VoxelMap m2(c, Vec3::Zero(), Vec3(1.0, 0.1, 0.1));
  EXPECT_NEAR(m2.thermalMeasurementVariance(0.9, 2.0), 0.1 + 0.6 * 0.6, 1e-12);
  c.thermal_noise = ThermalNoise::kOccupancy;
  const VoxelMap m3(c, Vec3::Zero(), Vec3(1.0, 0.1, 0.1));
  EXPECT_NEAR(m3.thermalMeasurementVariance(1.0, 2.0), c.thermal_min_variance, 1e-15);
}

TEST(Thermal, ProcessNoiseEntersThePrediction) {
  MapConfig c;
  c.margin = 0.0;
  c.thermal_noise = ThermalNoise::kSensor;
  c.thermal_noise_sigma0 = 1.0;
  c.thermal_noise_sigma_per_m = 0.0;
  c.thermal_process_noise = 0.25;
  VoxelMap m(c, Vec3::Zero(), Vec3(1.0, 0.1, 0.1));
  const std::int64_t cell = m.geometry().index(6, 0, 0);
  double var = c.thermal_prior_variance;
  for (int n = 0; n < 5; ++n) {
    const BeamPair b = beamPair(0.6f, 20.0f);
    m.integrate(b.tof, &b.thermal);
    const double pred = var + 0.25;
    var = (1.0 - pred / (pred + 1.0)) * pred;  // eqs. (4), (6)
    EXPECT_NEAR(m.thermalVariance(cell), var, 1e-6);
  }
}

// The analytic wall with a hot patch: a room whose wall x = 4 carries a 37 degC patch on
// y in [1.5, 2.5], z in [1.0, 2.0]; everything else is at 20 degC.
World hotWallRoom() {
  World w;
  w.room = {Vec3(0, 0, 0), Vec3(4, 4, 3)};
  w.temperature = [](const Vec3& p) {
    const bool patch =
        p.x() > 3.999 && p.y() >= 1.5 && p.y() <= 2.5 && p.z() >= 1.0 && p.z() <= 2.0;
    return patch ? 37.0f : 20.0f;
  };
  return w;
}

// The cells that can hold a return on the wall x = 4: the layer whose centre is on the wall.
bool isWallCell(const GridGeometry& g, std::int64_t i) {
  return std::abs(g.center(g.coords(i)).x() - 4.0) < 1e-9;
}

void expectWallTemperatures(const VoxelMap& m) {
  const GridGeometry& g = m.geometry();
  int hot = 0, cold = 0;
  for (std::int64_t i = 0; i < m.numCells(); ++i) {
    if (!m.hasTemperature(i)) continue;
    // Temperatures only on occupied cells of the wall, never on free ones.
    EXPECT_TRUE(m.occupied(i)) << i;
    EXPECT_FALSE(m.free(i)) << i;
    EXPECT_TRUE(isWallCell(g, i)) << g.coords(i).transpose();
    const Vec3 c = g.center(g.coords(i));
    const double h = 0.5 * g.resolution + 1e-9;
    const bool inside =
        c.y() - h >= 1.5 && c.y() + h <= 2.5 && c.z() - h >= 1.0 && c.z() + h <= 2.0;
    const bool outside = c.y() + h < 1.5 || c.y() - h > 2.5 || c.z() + h < 1.0 || c.z() - h > 2.0;
    if (inside) {
      EXPECT_FLOAT_EQ(m.thermalMean(i), 37.0f);
      ++hot;
    } else if (outside) {
      EXPECT_FLOAT_EQ(m.thermalMean(i), 20.0f);
      ++cold;
    } else {
      EXPECT_GE(m.thermalMean(i), 20.0f);
      EXPECT_LE(m.thermalMean(i), 37.0f);
    }
  }
  EXPECT_GT(hot, 30);
  EXPECT_GT(cold, 30);
}

TEST(Thermal, Case1AssociatesSameFrameDepth) {
  const World w = hotWallRoom();
  const Camera tof(CameraConfig::tofDefaults());
  const Camera th(CameraConfig::thermalDefaults());
  MapConfig c;
  VoxelMap m(c, w.room.lo, w.room.hi);
  // The sensor head of Table II: the cameras 0.2 m apart, looking at the wall from 2 m.
  const Isometry3 T_world_body = poseFromXyzYaw(Vec3(2.0, 2.0, 1.5), 0.0);
  const CameraConfig ct = CameraConfig::tofDefaults(), cth = CameraConfig::thermalDefaults();
  const CameraFrame f_tof = render(w, tof, T_world_body * bodyToCamera(ct), false);
  const CameraFrame f_th = render(w, th, T_world_body * bodyToCamera(cth), true);
  const IntegrateStats s = m.integrate(f_tof, &f_th);
  EXPECT_GT(s.thermal_case1, 1000);
  // The ToF field of view covers the thermal one, so nearly every thermal pixel is case 1;
  // the few left (where no ToF point projects) find no occupied cell yet.
  EXPECT_EQ(s.thermal_case2, 0);
  EXPECT_GT(s.thermal_cells, 100);
  expectWallTemperatures(m);
}

TEST(Thermal, Case2UsesCellsKnownOccupiedBefore) {
  const World w = hotWallRoom();
  const Camera tof(CameraConfig::tofDefaults());
  const Camera th(CameraConfig::thermalDefaults());
  MapConfig c;
  c.no_return = NoReturn::kIgnore;
  VoxelMap m(c, w.room.lo, w.room.hi);
  // Map the wall with depth only.
  for (double y : {1.5, 2.0, 2.5}) {
    const Isometry3 T = lookAlong(Vec3(2.0, y, 1.5), Vec3::UnitX());
    m.integrate(render(w, tof, T, false), nullptr);
  }
  for (std::int64_t i = 0; i < m.numCells(); ++i) EXPECT_FALSE(m.hasTemperature(i));
  // Then a thermal frame with a ToF frame that has no returns: every update is case 2 and
  // lands on the first cell known occupied along the thermal ray, the wall.
  CameraFrame empty_tof = render(w, tof, lookAlong(Vec3(2.0, 2.0, 1.5), -Vec3::UnitX()), false);
  for (float& v : empty_tof.values) v = std::numeric_limits<float>::quiet_NaN();
  const CameraFrame f_th = render(w, th, lookAlong(Vec3(2.0, 2.0, 1.5), Vec3::UnitX()), true);
  const IntegrateStats s = m.integrate(empty_tof, &f_th);
  EXPECT_EQ(s.thermal_case1, 0);
  EXPECT_GT(s.thermal_case2, 1000);
  expectWallTemperatures(m);

  // Case 2 sigma_r^2 is 1 - p(o) of the frames before.
  const std::int64_t centre = m.geometry().index(m.geometry().cellOf(Vec3(4.0, 2.0, 1.5)));
  ASSERT_TRUE(m.hasTemperature(centre));
  const double p = m.probability(centre);  // unchanged by this frame
  const double var0 = c.thermal_prior_variance;
  EXPECT_NEAR(m.thermalVariance(centre), var0 * (1 - p) / (var0 + 1 - p), 1e-6);
}

// The naive association of the MI+MI baseline (map.thermal_association: first_occupied)
// against the paper's dependent one, where they differ: a cell seen occupied before that this
// frame's depth beam passes (one miss leaves it occupied) in front of this frame's return.
TEST(Thermal, FirstOccupiedTakesTheFirstOccupiedCellNotTheSameFrameReturn) {
  for (const ThermalAssociation a :
       {ThermalAssociation::kDependent, ThermalAssociation::kFirstOccupied}) {
    MapConfig c;
    c.margin = 0.0;
    c.thermal_association = a;
    VoxelMap m(c, Vec3::Zero(), Vec3(1.5, 0.1, 0.1));
    const std::int64_t near = m.geometry().index(m.geometry().cellOf(Vec3(0.5, 0.0, 0.0)));
    const std::int64_t far = m.geometry().index(m.geometry().cellOf(Vec3(1.0, 0.0, 0.0)));
    m.integrate(beamPair(0.5f, 0.0f).tof, nullptr);  // near: one hit, l = 0.85
    const BeamPair b = beamPair(1.0f, 30.0f);
    const IntegrateStats s = m.integrate(b.tof, &b.thermal);
    ASSERT_GT(m.logOdds(near), m.occupiedLogOdds());  // 0.85 - 0.4 = 0.45: still occupied
    if (a == ThermalAssociation::kDependent) {
      // Case 1: the pixel sees this frame's return.
      EXPECT_EQ(s.thermal_case1, 1);
      EXPECT_TRUE(m.hasTemperature(far));
      EXPECT_FALSE(m.hasTemperature(near));
    } else {
      // Naive: the first cell occupied after this frame's depth update, with its p(o) then.
      EXPECT_EQ(s.thermal_case1, 0);
      EXPECT_EQ(s.thermal_case2, 1);
      EXPECT_TRUE(m.hasTemperature(near));
      EXPECT_FALSE(m.hasTemperature(far));
      const double p = m.probability(near), var0 = c.thermal_prior_variance;
      EXPECT_NEAR(m.thermalVariance(near), var0 * (1 - p) / (var0 + 1 - p), 1e-6);
    }
  }
}

// The strategy-tied default is resolved by the experiment; the map alone reads it as the
// dependent association.
TEST(Thermal, StrategyDefaultReadsAsDependentInTheMap) {
  MapConfig c;
  c.margin = 0.0;
  ASSERT_EQ(c.thermal_association, ThermalAssociation::kStrategy);
  VoxelMap m(c, Vec3::Zero(), Vec3(1.0, 0.1, 0.1));
  const BeamPair b = beamPair(0.6f, 25.0f);
  EXPECT_EQ(m.integrate(b.tof, &b.thermal).thermal_case1, 1);
}

TEST(Thermal, ThermalBeamsNeverCreateOccupancy) {
  const World w = hotWallRoom();
  const Camera th(CameraConfig::thermalDefaults());
  MapConfig c;
  VoxelMap m(c, w.room.lo, w.room.hi);
  CameraFrame no_tof;  // a ToF frame of no pixels
  const CameraFrame f_th = render(w, th, lookAlong(Vec3(2.0, 2.0, 1.5), Vec3::UnitX()), true);
  const IntegrateStats s = m.integrate(no_tof, &f_th);
  EXPECT_EQ(s.thermal_case1 + s.thermal_case2, 0);
  for (std::int64_t i = 0; i < m.numCells(); ++i) {
    EXPECT_FALSE(m.known(i));
    EXPECT_FALSE(m.hasTemperature(i));
  }
  EXPECT_EQ(m.thermalEntropy(), m.thermalEntropyFull());
}

TEST(Thermal, BeyondThermalRangeNothingIsUpdated) {
  // From 3 m the wall is beyond the thermal camera's 2.5 m: case 1 needs the ToF point within
  // thermal range, and the thermal pixels read no return.
  const World w = hotWallRoom();
  const Camera tof(CameraConfig::tofDefaults());
  const Camera th(CameraConfig::thermalDefaults());
  MapConfig c;
  VoxelMap m(c, w.room.lo, w.room.hi);
  const Isometry3 T = lookAlong(Vec3(1.0, 2.0, 1.5), Vec3::UnitX());
  CameraFrame f_th = render(w, th, T, true);
  for (float v : f_th.values) EXPECT_TRUE(std::isnan(v));
  // Even a (wrong) reading on every pixel does not reach cells beyond the thermal range.
  for (float& v : f_th.values) v = 30.0f;
  const IntegrateStats s = m.integrate(render(w, tof, T, false), &f_th);
  EXPECT_EQ(s.thermal_case1, 0);
  EXPECT_EQ(s.thermal_case2, 0);
  const IntegrateStats s2 = m.integrate(render(w, tof, T, false), &f_th);
  EXPECT_EQ(s2.thermal_case1 + s2.thermal_case2, 0);
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

// changedCells() against a brute-force diff of every cell's class (known, free, occupied)
// and thermal state between two snapshots, frame after frame, for 1 and 2 map threads, and
// for markFree.
TEST(ChangedCells, EqualTheBruteForceDiffOfClassesAndTemperatures) {
  using namespace testing_world;
  const World w = hotWallRoom();
  const Camera tof(CameraConfig::tofDefaults());
  const Camera th(CameraConfig::thermalDefaults());
  const CameraConfig ct = CameraConfig::tofDefaults(), cth = CameraConfig::thermalDefaults();
  struct State {
    bool known, free, occupied;
    float var;
  };
  auto snapshot = [](const VoxelMap& m) {
    std::vector<State> s(static_cast<size_t>(m.numCells()));
    for (std::int64_t i = 0; i < m.numCells(); ++i)
      s[static_cast<size_t>(i)] = {m.known(i), m.free(i), m.occupied(i), m.thermalVariance(i)};
    return s;
  };
  auto diff = [](const std::vector<State>& a, const std::vector<State>& b) {
    std::vector<std::int64_t> d;
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i].known != b[i].known || a[i].free != b[i].free || a[i].occupied != b[i].occupied ||
          a[i].var != b[i].var)
        d.push_back(static_cast<std::int64_t>(i));
    return d;
  };
  std::vector<std::vector<std::int64_t>> by_threads[2];
  for (int threads : {1, 2}) {
    MapConfig c;
    c.threads = threads;
    VoxelMap m(c, w.room.lo, w.room.hi);
    std::vector<State> before = snapshot(m);
    m.markFree(Vec3(2.0, 2.0, 1.5), Vec3(0.4, 0.4, 0.2));
    std::vector<State> after = snapshot(m);
    EXPECT_EQ(m.changedCells(), diff(before, after));
    EXPECT_FALSE(m.changedCells().empty());
    for (int f = 0; f < 8; ++f) {
      // Views from around the room, some repeated, so that cells cross thresholds late.
      const Isometry3 T_world_body =
          poseFromXyzYaw(Vec3(2.0 + 0.3 * (f % 3), 2.0 - 0.2 * (f % 2), 1.5), 0.4 * (f % 4) - 0.6);
      const CameraFrame f_tof = render(w, tof, T_world_body * bodyToCamera(ct), false);
      const CameraFrame f_th = render(w, th, T_world_body * bodyToCamera(cth), true);
      before = snapshot(m);
      m.integrate(f_tof, &f_th);
      after = snapshot(m);
      const std::vector<std::int64_t> expected = diff(before, after);
      EXPECT_EQ(m.changedCells(), expected) << "frame " << f << ", threads " << threads;
      by_threads[threads - 1].push_back(m.changedCells());
    }
  }
  EXPECT_EQ(by_threads[0], by_threads[1]);
}

}  // namespace
}  // namespace mmx
