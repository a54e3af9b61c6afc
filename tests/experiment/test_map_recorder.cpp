// map_changes.bin: replaying the records onto an unknown map gives the map at each record,
// and each record holds only the cells that changed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "../map/analytic_world.hpp"
#include "../map/map_channels.hpp"
#include "common/read_bytes.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/map_recorder.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

template <class T>
T get(const std::string& s, std::size_t& pos) {
  T v;
  EXPECT_LE(pos + sizeof(T), s.size());
  std::memcpy(&v, s.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}

struct Replay {
  std::vector<float> log_odds, temperature;
  std::vector<std::uint8_t> flags;
};

TEST(MapRecorder, ReplayingTheRecordsGivesTheMapAtEachRecord) {
  const testing_world::World w = testing_world::officeLikeRoom();
  const testing_world::Camera tof(CameraConfig::tofDefaults()), th(CameraConfig::thermalDefaults());
  MapConfig c;
  c.resolution = 0.2;
  VoxelMap m(c, w.room.lo, w.room.hi);
  const fs::path path = test::tempDir("map_recorder") / "map_changes.bin";
  fs::remove(path);

  // Frames at 0, 0.2, ... 1.8 s; records every 0.5 s: 0, 0.6, 1.0, 1.6 and the last one.
  std::vector<Replay> expected;
  std::vector<double> record_t;
  {
    MapRecorder rec(m, 0.5, path.string());
    ASSERT_TRUE(rec.enabled());
    for (int k = 0; k < 10; ++k) {
      const double t = 0.2 * k;
      const Isometry3 T = testing_world::lookAlong(Vec3(2.0, 2.0 + 0.2 * k, 1.2),
                                                   Vec3(std::cos(0.6 * k), std::sin(0.6 * k), 0));
      const CameraFrame f_th = testing_world::render(w, th, T, false);
      m.integrate(testing_world::render(w, tof, T, false), &f_th);
      const std::int64_t before = rec.records();
      rec.sample(m, t);
      if (rec.records() > before) {
        record_t.push_back(t);
        Replay r;
        r.log_odds = testing_maps::denseLogOdds(m);
        r.temperature = testing_maps::denseThermalMean(m);
        r.flags = testing_maps::denseFlags(m);
        expected.push_back(r);
      }
    }
    const std::vector<double> want_t{0.0, 0.6, 1.0, 1.6};
    ASSERT_EQ(record_t.size(), want_t.size());
    for (std::size_t j = 0; j < want_t.size(); ++j) EXPECT_NEAR(record_t[j], want_t[j], 1e-9);
    EXPECT_FALSE(fs::exists(path));  // only the temporary file until commit
    rec.commit(m, 1.8);
  }
  const std::string s = test::readBytes(path);
  ASSERT_GT(s.size(), 60u);
  EXPECT_EQ(s.substr(0, 8), "MMXMAPC1");
  std::size_t pos = 8;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(get<std::int32_t>(s, pos), m.geometry().dims[k]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(get<double>(s, pos), m.geometry().origin[k]);
  EXPECT_EQ(get<double>(s, pos), c.resolution);
  EXPECT_EQ(get<float>(s, pos), m.occupiedLogOdds());
  EXPECT_EQ(get<float>(s, pos), m.freeLogOdds());
  ASSERT_EQ(pos, 60u);

  Replay r;
  r.log_odds.assign(m.numCells(), static_cast<float>(c.log_odds_prior));
  r.temperature.assign(m.numCells(), NAN);
  r.flags.assign(m.numCells(), 0);
  std::size_t records = 0, total_changes = 0;
  while (pos < s.size()) {
    const double t = get<double>(s, pos);
    const std::uint32_t n = get<std::uint32_t>(s, pos);
    total_changes += n;
    for (std::uint32_t j = 0; j < n; ++j) {
      const std::uint32_t i = get<std::uint32_t>(s, pos);
      ASSERT_LT(i, m.numCells());
      r.log_odds[i] = get<float>(s, pos);
      r.temperature[i] = get<float>(s, pos);
      r.flags[i] = get<std::uint8_t>(s, pos);
    }
    const Replay* want = nullptr;
    Replay final_state;
    if (records < expected.size()) {
      EXPECT_EQ(t, record_t[records]);
      want = &expected[records];
    } else {
      EXPECT_EQ(t, 1.8);
      final_state.log_odds = testing_maps::denseLogOdds(m);
      final_state.temperature = testing_maps::denseThermalMean(m);
      final_state.flags = testing_maps::denseFlags(m);
      want = &final_state;
    }
    std::int64_t wrong = 0;
    for (std::int64_t i = 0; i < m.numCells(); ++i) {
      const bool temp_ok = (want->flags[i] & VoxelMap::kTemperature)
                               ? r.temperature[i] == want->temperature[i]
                               : std::isnan(r.temperature[i]);
      wrong += r.log_odds[i] != want->log_odds[i] || r.flags[i] != want->flags[i] || !temp_ok;
    }
    EXPECT_EQ(wrong, 0) << "record " << records;
    ++records;
  }
  EXPECT_EQ(pos, s.size());
  EXPECT_EQ(records, 5u);
  // Compact: far fewer entries than the cells times the records.
  EXPECT_LT(total_changes, std::size_t(m.numCells()) * 2);
}

TEST(MapRecorder, OffWritesNothing) {
  MapConfig c;
  VoxelMap m(c, Vec3::Zero(), Vec3(1, 1, 1));
  const fs::path path = test::tempDir("map_recorder") / "map_changes_off.bin";
  fs::remove(path);
  MapRecorder rec(m, 0.0, path.string());
  EXPECT_FALSE(rec.enabled());
  rec.sample(m, 0.0);
  rec.commit(m, 1.0);
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace mmx
