#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "analytic_world.hpp"
#include "map_channels.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace {

using testing_world::Camera;
using testing_world::render;
using testing_world::World;

TEST(Entropy, FormulasByHand) {
  EXPECT_NEAR(binaryEntropyBitsFromLogOdds(0.0), 1.0, 1e-15);
  for (double p : {0.01, 0.2, 0.5, 0.7, 0.97, 0.999999}) {
    const double l = std::log(p / (1 - p));
    const double h = -(p * std::log2(p) + (1 - p) * std::log2(1 - p));
    EXPECT_NEAR(binaryEntropyBitsFromLogOdds(l), h, 1e-12) << p;
    EXPECT_NEAR(binaryEntropyBitsFromLogOdds(-l), h, 1e-12) << p;
    EXPECT_NEAR(probabilityFromLogOdds(l), p, 1e-12);
  }
  EXPECT_NEAR(binaryEntropyBitsFromLogOdds(800.0), 0.0, 1e-300);  // no overflow
  EXPECT_NEAR(gaussianEntropyBits(1.0), 0.5 * std::log2(2 * kPi * std::exp(1.0)), 1e-12);
  EXPECT_NEAR(gaussianEntropyBits(4.0) - gaussianEntropyBits(1.0), 1.0, 1e-12);
}

TEST(Entropy, UnknownMapIsOneBitPerCellAndThePriorPerCell) {
  MapConfig c;
  c.thermal_prior_variance = 2.5;
  const VoxelMap m(c, Vec3::Zero(), Vec3(2, 1, 1));
  const double n = static_cast<double>(m.numCells());
  EXPECT_NEAR(m.spatialEntropy(), n, 1e-6);
  EXPECT_NEAR(m.thermalEntropy(), n * gaussianEntropyBits(2.5), 1e-5);
  EXPECT_EQ(m.spatialEntropy(), m.spatialEntropyFull());
  EXPECT_EQ(m.thermalEntropy(), m.thermalEntropyFull());
}

// A random flight through the analytic room with noisy frames of both cameras.
struct Flight {
  std::vector<CameraFrame> tof, thermal;
};

Flight randomFlight(const World& w, int frames, std::uint64_t seed) {
  const CameraConfig ct = CameraConfig::tofDefaults(), cth = CameraConfig::thermalDefaults();
  const Camera tof(ct), th(cth);
  Rng rng(seed);
  Flight f;
  for (int k = 0; k < frames; ++k) {
    const Vec3 p(0.5 + 7.0 * rng.uniform(), 0.5 + 5.0 * rng.uniform(), 0.4 + 2.2 * rng.uniform());
    bool blocked = false;
    for (const auto& b : w.obstacles)
      blocked |= (p.array() > b.lo.array() - 0.3).all() && (p.array() < b.hi.array() + 0.3).all();
    if (blocked) {
      --k;
      continue;
    }
    const Isometry3 T_world_body = poseFromXyzYaw(p, 2 * kPi * rng.uniform());
    Rng noise(streamSeed(seed, 9, static_cast<std::uint64_t>(k)));
    f.tof.push_back(render(w, tof, T_world_body * bodyToCamera(ct), false, &noise, 0.02));
    f.thermal.push_back(render(w, th, T_world_body * bodyToCamera(cth), true, &noise, 0.5));
  }
  return f;
}

World warmRoom() {
  World w = testing_world::officeLikeRoom();
  w.temperature = [](const Vec3& p) {
    return static_cast<float>(20.0 + 15.0 * std::exp(-(p - Vec3(5, 3, 1)).squaredNorm()));
  };
  return w;
}

class EntropyIncremental : public ::testing::TestWithParam<int> {};

TEST_P(EntropyIncremental, EqualsTheFullSumsAfterRandomFrames) {
  const World w = warmRoom();
  MapConfig c;
  c.resolution = GetParam() == 0 ? 0.1 : 0.2;
  c.thermal_noise = GetParam() == 2 ? ThermalNoise::kOccupancyPlusSensor : ThermalNoise::kOccupancy;
  c.thermal_process_noise = GetParam() == 2 ? 0.01 : 0.0;
  c.no_return = GetParam() == 1 ? NoReturn::kIgnore : NoReturn::kClear;
  VoxelMap m(c, w.room.lo, w.room.hi);
  const Flight f = randomFlight(w, 12, streamSeed(11, 3, static_cast<std::uint64_t>(GetParam())));
  double previous_spatial = m.spatialEntropy();
  for (std::size_t k = 0; k < f.tof.size(); ++k) {
    m.integrate(f.tof[k], &f.thermal[k]);
    // Exactly equal: both sum the same rounded per-cell terms as integers.
    EXPECT_EQ(m.spatialEntropy(), m.spatialEntropyFull());
    EXPECT_EQ(m.thermalEntropy(), m.thermalEntropyFull());
    EXPECT_LT(m.spatialEntropy(), previous_spatial);
    previous_spatial = m.spatialEntropy();
  }
  // And close to the sums in double precision, straight from the definitions.
  double hs = 0.0, ht = 0.0;
  int with_temperature = 0;
  for (std::int64_t i = 0; i < m.numCells(); ++i) {
    const double p = m.probability(i);
    hs += (p <= 0 || p >= 1) ? 0.0 : -(p * std::log2(p) + (1 - p) * std::log2(1 - p));
    ht += 0.5 * std::log2(2 * kPi * std::exp(1.0) * m.thermalVariance(i));
    with_temperature += m.hasTemperature(i);
  }
  EXPECT_NEAR(m.spatialEntropy(), hs, 1e-6 * static_cast<double>(m.numCells()));
  EXPECT_NEAR(m.thermalEntropy(), ht, 1e-6 * static_cast<double>(m.numCells()));
  EXPECT_GT(with_temperature, 100);
  EXPECT_LT(m.thermalEntropy(),
            static_cast<double>(m.numCells()) * gaussianEntropyBits(c.thermal_prior_variance));
}

INSTANTIATE_TEST_SUITE_P(Configs, EntropyIncremental, ::testing::Values(0, 1, 2));

TEST(Determinism, SameMapForAnyNumberOfThreads) {
  // threads = 1, 2, 3, and 0 (the OpenMP default, set here to 2).
  const World w = warmRoom();
  const Flight f = randomFlight(w, 8, 77);
  std::vector<VoxelMap> maps;
  for (int threads : {1, 2, 3, 0}) {
    MapConfig c;
    c.threads = threads;
    const int saved = omp_get_max_threads();
    omp_set_num_threads(2);
    maps.emplace_back(c, w.room.lo, w.room.hi);
    for (std::size_t k = 0; k < f.tof.size(); ++k) maps.back().integrate(f.tof[k], &f.thermal[k]);
    omp_set_num_threads(saved);
  }
  const std::size_t n = static_cast<std::size_t>(maps[0].numCells());
  using namespace testing_maps;
  for (std::size_t k = 1; k < maps.size(); ++k) {
    EXPECT_EQ(
        std::memcmp(denseLogOdds(maps[0]).data(), denseLogOdds(maps[k]).data(), n * sizeof(float)),
        0);
    EXPECT_EQ(std::memcmp(denseFlags(maps[0]).data(), denseFlags(maps[k]).data(), n), 0);
    EXPECT_EQ(std::memcmp(denseThermalVariance(maps[0]).data(),
                          denseThermalVariance(maps[k]).data(), n * sizeof(float)),
              0);
    EXPECT_EQ(maps[0].blocks().allocatedBlocks(), maps[k].blocks().allocatedBlocks());
    EXPECT_EQ(maps[0].spatialEntropy(), maps[k].spatialEntropy());
    EXPECT_EQ(maps[0].thermalEntropy(), maps[k].thermalEntropy());
  }
}

// A visitor that records the keys and evaluates the checks, as the YAML reader will.
struct KeyCollector {
  std::set<std::string> keys;
  std::vector<std::string> failed_checks;
  template <class T>
  void field(const char* name, T&, const char*, Range = Range::any()) {
    EXPECT_TRUE(keys.insert(name).second) << "duplicate key " << name;
  }
  template <class E>
  void choice(const char* name, E&, std::initializer_list<Choice<E>> choices, const char*) {
    EXPECT_TRUE(keys.insert(name).second) << "duplicate key " << name;
    EXPECT_GE(choices.size(), 2u);
  }
  void check(bool ok, const char* key, const char*) {
    if (!ok) failed_checks.push_back(key);
  }
};

TEST(MapConfig, VisitListsEveryKeyAndDefaultsPassTheChecks) {
  MapConfig c;
  KeyCollector v;
  c.visit(v);
  EXPECT_EQ(v.keys.size(), 27u);
  EXPECT_TRUE(v.failed_checks.empty());
  for (const char* k :
       {"resolution", "margin", "log_odds_hit", "log_odds_miss", "no_return", "memory_budget_mb",
        "thermal_prior_variance", "thermal_noise", "extent", "bounds_min", "bounds_max", "size",
        "surface_margin0", "surface_margin_per_m", "hit_keep_distance", "hit_keep_grazing_deg"})
    EXPECT_TRUE(v.keys.count(k)) << k;
  c.log_odds_hit = -1.0;
  KeyCollector bad;
  c.visit(bad);
  ASSERT_EQ(bad.failed_checks.size(), 1u);
  EXPECT_EQ(bad.failed_checks[0], "log_odds_hit");
  EXPECT_THROW(VoxelMap(c, Vec3::Zero(), Vec3::Ones()), std::invalid_argument);
}

// Sparse storage: a map whose grid is 80 m wider on each side (block-aligned, so the same cells
// and blocks) holds the same cells after the same flight, allocates the same blocks (the
// observed volume), and its entropies differ by exactly the extra cells at the prior.
TEST(SparseStorage, FollowsTheObservedVolumeNotTheGrid) {
  const World w = warmRoom();
  const Flight f = randomFlight(w, 6, 5);
  const MapConfig c;
  VoxelMap small(c, w.room.lo, w.room.hi);
  const Vec3 grow(40.0, 40.0, 4.0);  // 400 x 400 x 40 cells = 50 x 50 x 5 blocks
  VoxelMap big(c, w.room.lo - grow, w.room.hi + grow);
  EXPECT_GT(big.numCells(), 100 * small.numCells());
  for (std::size_t k = 0; k < f.tof.size(); ++k) {
    small.integrate(f.tof[k], &f.thermal[k]);
    big.integrate(f.tof[k], &f.thermal[k]);
  }
  EXPECT_EQ(small.blocks().allocatedBlocks(), big.blocks().allocatedBlocks());
  EXPECT_LT(big.memoryBytes(), big.numCells() * VoxelMap::kBytesPerCell / 50);
  const Vec3i shift(400, 400, 40);
  std::int64_t differ = 0;
  for (std::int64_t i = 0; i < small.numCells(); ++i) {
    const std::int64_t j = big.geometry().index(small.geometry().coords(i) + shift);
    differ += small.logOdds(i) != big.logOdds(j) || small.known(i) != big.known(j) ||
              small.thermalVariance(i) != big.thermalVariance(j) ||
              small.hasTemperature(i) != big.hasTemperature(j);
  }
  EXPECT_EQ(differ, 0);
  const double extra = static_cast<double>(big.numCells() - small.numCells());
  EXPECT_NEAR(big.spatialEntropy() - small.spatialEntropy(), extra, 1e-3);
  EXPECT_EQ(big.spatialEntropy(), big.spatialEntropyFull());
  EXPECT_EQ(big.thermalEntropy(), big.thermalEntropyFull());
}

TEST(SparseStorage, StopsWithTheKeyWhenTheObservedVolumeOutgrowsTheBudget) {
  const World w = warmRoom();
  const Flight f = randomFlight(w, 6, 5);
  MapConfig c;
  c.memory_budget_mb = 0.5;  // the table fits, the blocks of a few frames do not
  VoxelMap m(c, w.room.lo, w.room.hi);
  try {
    for (std::size_t k = 0; k < f.tof.size(); ++k) m.integrate(f.tof[k], &f.thermal[k]);
    FAIL() << "no MapBudgetError";
  } catch (const MapBudgetError& e) {
    EXPECT_NE(std::string(e.what()).find("memory_budget_mb"), std::string::npos) << e.what();
    EXPECT_GT(e.bytesNeeded(), e.budgetBytes());
  }
}

// The 16-bit frame stamps fold every 32760 frames: a map that has integrated 32767 frames
// without returns between two flights equals one that has not.
TEST(SparseStorage, StampsFoldWithoutLosingUpdates) {
  const World w = warmRoom();
  const Flight f = randomFlight(w, 4, 11);
  MapConfig c;
  c.no_return = NoReturn::kIgnore;
  VoxelMap a(c, w.room.lo, w.room.hi), b(c, w.room.lo, w.room.hi);
  CameraFrame empty = f.tof[0];
  std::fill(empty.values.begin(), empty.values.end(), std::numeric_limits<float>::quiet_NaN());
  a.integrate(f.tof[0], &f.thermal[0]);
  b.integrate(f.tof[0], &f.thermal[0]);
  for (int k = 0; k < 32767; ++k) b.integrate(empty, nullptr);
  for (std::size_t k = 0; k < f.tof.size(); ++k) {
    a.integrate(f.tof[k], &f.thermal[k]);
    b.integrate(f.tof[k], &f.thermal[k]);
  }
  using namespace testing_maps;
  EXPECT_EQ(denseLogOdds(a), denseLogOdds(b));
  EXPECT_EQ(denseFlags(a), denseFlags(b));
  EXPECT_EQ(denseThermalVariance(a), denseThermalVariance(b));
  EXPECT_EQ(a.spatialEntropy(), b.spatialEntropy());
}

}  // namespace
}  // namespace mmx
