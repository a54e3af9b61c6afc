// The view scorer gathers the right cells: a one-pixel camera along a row of cells gives
// exactly the beam functions evaluated on the hand-listed cells; limits on known maps.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mmx/common/random.hpp"
#include "mmx/info/view_gain.hpp"
#include "synthetic_map.hpp"

namespace mmx {
namespace {

using testing_maps::logit;
using testing_maps::SyntheticMap;

// A one-pixel camera at the body origin looking exactly along body +x.
CameraConfig pencil(double max_range, double sigma0, double sigma_per_m) {
  CameraConfig c;
  c.width = 1;
  c.height = 1;
  c.fov_x_deg = 1.0;
  c.fov_y_deg = 1.0;
  c.min_range = 0.04;
  c.max_range = max_range;
  c.offset = Vec3::Zero();
  c.rpy = Vec3(-kPi / 2, 0.0, -kPi / 2);
  c.noise_sigma0 = sigma0;
  c.noise_sigma_per_m = sigma_per_m;
  return c;
}

class PencilBeam : public ::testing::TestWithParam<int> {};

TEST_P(PencilBeam, GathersTheCellsOfTheRowInOrder) {
  const int n_cells = GetParam();
  const double res = 0.1;
  SyntheticMap map(Vec3::Zero(), res, Vec3i(n_cells + 5, 3, 3));
  Rng rng(streamSeed(9, 1, static_cast<std::uint64_t>(n_cells)));
  // Row y = z = 1 with random occupancies.
  std::vector<double> p_row(static_cast<std::size_t>(n_cells + 5));
  for (int x = 0; x < n_cells + 5; ++x) {
    const double p = 0.05 + 0.8 * rng.uniform();
    p_row[static_cast<std::size_t>(x)] = p;
    map.fill(Vec3(x * res, res, res), Vec3((x + 1) * res, 2 * res, 2 * res), p, 1.0);
  }
  // The segment [a, b] along x starts and ends inside cells (no face ambiguity).
  const double a = 0.15, b = a + n_cells * res - 0.02;
  const CameraConfig tof = pencil(0.04 + (b - a), 0.01, 0.01);
  ViewGainConfig cfg;
  cfg.strategy = Strategy::kMi;
  cfg.beam_stride = 1;
  cfg.stop_probability = 0.999;  // no stop: the beam runs to max range
  cfg.truncation_sigmas = 0.0;
  const ViewGain gain(cfg, tof, CameraConfig::thermalDefaults());
  const Vec3 body(a - 0.04, 1.5 * res, 1.5 * res);
  ViewScratch scratch;
  const GainTerms g = gain.score(map.view(), poseFromXyzYaw(body, 0.0), scratch);

  // Expected: every cell x whose [x res, (x + 1) res) meets [a, b], at the mid-point of the
  // overlap, distance from the camera.
  std::vector<double> p, mu, sigma;
  for (int x = 0; x < n_cells + 5; ++x) {
    const double lo = std::max(a, x * res), hi = std::min(b, (x + 1) * res);
    if (!(hi > lo)) continue;
    const double l = logit(p_row[static_cast<std::size_t>(x)]);
    p.push_back(1.0 - 1.0 / (1.0 + std::exp(l)));
    mu.push_back(0.04 + 0.5 * (lo + hi) - a);
    sigma.push_back(0.01 + 0.01 * mu.back());
  }
  const int n = static_cast<int>(p.size());
  ASSERT_EQ(n, n_cells + 1);
  CsqmiBeam beam{p.data(), mu.data(), sigma.data(), n, tof.max_range, 0.01 + 0.01 * tof.max_range};
  CsqmiScratch cs;
  EXPECT_NEAR(g.occupancy, csqmiBeam(beam, 0.0, cs), 1e-9);
  EXPECT_GT(g.occupancy, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Lengths, PencilBeam, ::testing::Values(1, 4, 12, 30));

TEST(PencilBeam, ThermalTermsUseTheSameCellsAndToFCoverage) {
  const double res = 0.1;
  SyntheticMap map(Vec3::Zero(), res, Vec3i(20, 3, 3));
  // Free row, an unknown cell, then a known-occupied cell never observed thermally.
  map.fill(Vec3(0, res, res), Vec3(2.0, 2 * res, 2 * res), 0.2, 1.0);
  map.fill(Vec3(0.5, res, res), Vec3(0.6, 2 * res, 2 * res), -1.0, 1.0);
  map.fill(Vec3(0.8, res, res), Vec3(0.9, 2 * res, 2 * res), 0.9, 0.5);
  const CameraConfig tof = pencil(0.6, 0.01, 0.0);  // sees cells up to 0.6 m only
  const CameraConfig th = pencil(1.0, 0.1, 0.0);
  const double a = 0.15;  // start of both segments, inside cell 1
  const Vec3 body(a - 0.04, 1.5 * res, 1.5 * res);
  ThermalModel model;
  model.noise = ThermalNoiseKind::kOccupancyPlusSensor;
  // Expected cells: x = 1.. up to the wall (cell 8, which stops the beam), ranges at the
  // mid-points of the crossed parts.
  std::vector<double> p, var, range;
  std::vector<std::uint8_t> flags;
  for (int x = 1; x <= 8; ++x) {
    const double lo = std::max(a, x * res), hi = (x + 1) * res;
    const bool unknown = x == 5, wall = x == 8;
    const double pk = unknown ? 0.5 : (wall ? 0.9 : 0.2);
    p.push_back(1.0 - 1.0 / (1.0 + std::exp(double(unknown ? 0.0f : logit(pk)))));
    var.push_back(wall ? 0.5 : 1.0);
    range.push_back(0.04 + 0.5 * (lo + hi) - a);
    std::uint8_t f = wall ? kCellKnownOccupied : 0;
    if (range.back() <= 0.6) f |= kCellTofCovered;
    flags.push_back(f);
  }
  const ThermalBeam beam{p.data(), var.data(), range.data(), flags.data(), 8};
  ViewScratch scratch;
  for (auto strategy : {Strategy::kMiMi, Strategy::kCmiMi}) {
    ViewGainConfig cfg;
    cfg.strategy = strategy;
    cfg.beam_stride = 1;
    cfg.stop_probability = 0.85;  // the wall stops the beam
    cfg.thermal = model;
    cfg.thermal_pixels = ThermalPixels::kPerPixel;  // the beam's terms as they are
    const ViewGain gain(cfg, tof, th);
    const GainTerms g = gain.score(map.view(), poseFromXyzYaw(body, 0.0), scratch);
    if (strategy == Strategy::kMiMi) {
      EXPECT_NEAR(g.thermal_mi, thermalMiBeam(beam, model), 1e-9);
      EXPECT_GT(g.thermal_mi, 0.0);
    } else {
      const CmiTerms t = cmiBeam(beam, model);
      EXPECT_NEAR(g.m_o_given_z, t.m_o_given_z, 1e-9);
      EXPECT_NEAR(g.m_z_given_o, t.m_z_given_o, 1e-9);
      EXPECT_GT(t.m_o_given_z, 0.0);
      EXPECT_GT(t.m_z_given_o, 0.0);
    }
  }
}

TEST(ViewGain, NoInformationInAKnownWorldAndSomeInAnUnknownOne) {
  SyntheticMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 30));
  ViewGainConfig cfg;
  cfg.strategy = Strategy::kCmiMi;
  const ViewGain gain(cfg, CameraConfig::tofDefaults(), CameraConfig::thermalDefaults());
  ViewScratch scratch;
  const Isometry3 pose = poseFromXyzYaw(Vec3(0, 0, 1.5), 0.3);
  const GainTerms unknown = gain.score(map.view(), pose, scratch);
  EXPECT_GT(unknown.occupancy, 1000.0);
  EXPECT_GT(unknown.m_o_given_z, 0.0);
  EXPECT_EQ(unknown.m_z_given_o, 0.0);  // no cell known occupied
  // Everything known free, saturated at the clamp and predicted certain: nothing to learn.
  map.fill(Vec3(-9, -9, -9), Vec3(9, 9, 9), 0.12, 1.0);
  MapView v = map.view();
  v.saturated_free_log_odds = logit(0.12) + 1e-3f;
  const GainTerms known = gain.score(v, pose, scratch);
  EXPECT_EQ(known.occupancy, 0.0);
  EXPECT_EQ(known.m_o_given_z, 0.0);
  EXPECT_EQ(known.m_z_given_o, 0.0);
}

// inView against the cameras' geometry (level mounts, Table II): straight ahead within range
// is seen by both, beyond 2.5 m only by the ToF camera, beyond 5 m by neither; behind, never;
// 20 degrees below the axis only by the ToF camera (half fields of view 26.5 and 17.3 deg).
TEST(ViewGain, InViewFollowsEachCamerasFieldOfViewAndRange) {
  const ViewGain gain(ViewGainConfig{}, CameraConfig::tofDefaults(),
                      CameraConfig::thermalDefaults());
  const Isometry3 pose = poseFromXyzYaw(Vec3(1, 2, 1.2), 0.5);
  const Vec3 ahead(std::cos(0.5), std::sin(0.5), 0.0);
  for (const bool thermal : {false, true}) {
    EXPECT_TRUE(gain.inView(pose, Vec3(1, 2, 1.2) + 2.0 * ahead, thermal));
    EXPECT_FALSE(gain.inView(pose, Vec3(1, 2, 1.2) - 2.0 * ahead, thermal));
    EXPECT_FALSE(gain.inView(pose, Vec3(1, 2, 1.2) + 5.5 * ahead, thermal));
  }
  EXPECT_TRUE(gain.inView(pose, Vec3(1, 2, 1.2) + 4.0 * ahead, false));
  EXPECT_FALSE(gain.inView(pose, Vec3(1, 2, 1.2) + 4.0 * ahead, true));
  const double down = 20.0 * kPi / 180.0;
  const Vec3 low =
      Vec3(1, 2, 1.2) + 2.0 * (std::cos(down) * ahead - std::sin(down) * Vec3::UnitZ());
  EXPECT_TRUE(gain.inView(pose, low, false));
  EXPECT_FALSE(gain.inView(pose, low, true));
}

TEST(ViewGain, CountOnceCreditsARepeatedViewNothing) {
  SyntheticMap map(Vec3(-3, -3, 0), 0.1, Vec3i(60, 60, 30));
  map.fill(Vec3(2.0, -9, -9), Vec3(9, 9, 9), 0.97, 1.0);  // a wall at x = 2 never seen warm
  for (auto strategy : {Strategy::kMi, Strategy::kMiMi, Strategy::kCmiMi}) {
    ViewGainConfig cfg;
    cfg.strategy = strategy;
    const ViewGain gain(cfg, CameraConfig::tofDefaults(), CameraConfig::thermalDefaults());
    ViewScratch scratch;
    ViewMarks marks;
    marks.reset();
    const Isometry3 pose = poseFromXyzYaw(Vec3(0, 0, 1.5), 0.0);
    const GainTerms plain = gain.score(map.view(), pose, scratch);
    const GainTerms first = gain.score(map.view(), pose, scratch, &marks);
    const GainTerms second = gain.score(map.view(), pose, scratch, &marks);
    EXPECT_EQ(first.total(strategy), plain.total(strategy));
    EXPECT_GT(first.total(strategy), 0.0);
    EXPECT_EQ(second.total(strategy), 0.0);
    marks.reset();  // a new candidate starts clean
    EXPECT_EQ(gain.score(map.view(), pose, scratch, &marks).total(strategy), plain.total(strategy));
  }
}

}  // namespace
}  // namespace mmx
