#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "analytic_world.hpp"
#include "mmx/map/ply.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {
namespace {

VoxelMap observedRoom() {
  testing_world::World w;
  w.room = {Vec3(0, 0, 0), Vec3(4, 4, 3)};
  w.temperature = [](const Vec3& p) { return p.y() > 2.0 ? 35.0f : 20.0f; };
  const testing_world::Camera tof(CameraConfig::tofDefaults()), th(CameraConfig::thermalDefaults());
  MapConfig c;
  VoxelMap m(c, w.room.lo, w.room.hi);
  const Isometry3 T = testing_world::lookAlong(Vec3(2.0, 2.0, 1.5), Vec3::UnitX());
  const CameraFrame f_th = testing_world::render(w, th, T, true);
  m.integrate(testing_world::render(w, tof, T, false), &f_th);
  return m;
}

std::int64_t countOccupied(const VoxelMap& m) {
  std::int64_t n = 0;
  for (std::int64_t i = 0; i < m.numCells(); ++i) n += m.occupied(i);
  return n;
}

TEST(Ply, AsciiHeaderAndRows) {
  const VoxelMap m = observedRoom();
  std::ostringstream out;
  PlyOptions o;
  o.binary = false;
  const std::int64_t n = writePly(m, out, o);
  EXPECT_EQ(n, countOccupied(m));
  EXPECT_GT(n, 100);
  std::istringstream in(out.str());
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line) && line != "end_header") header.push_back(line);
  ASSERT_GE(header.size(), 3u);
  EXPECT_EQ(header[0], "ply");
  EXPECT_EQ(header[1], "format ascii 1.0");
  EXPECT_NE(std::find(header.begin(), header.end(), "element vertex " + std::to_string(n)),
            header.end());
  EXPECT_NE(std::find(header.begin(), header.end(), "property float thermal_variance"),
            header.end());
  std::int64_t rows = 0, hot = 0, cold = 0;
  const GridGeometry& g = m.geometry();
  while (std::getline(in, line)) {
    std::istringstream row(line);
    float x, y, z, occ, var;
    int r, gr, b;
    std::string temp;
    row >> x >> y >> z >> r >> gr >> b >> occ >> temp >> var;
    ASSERT_FALSE(row.fail()) << line;
    const std::int64_t i = g.index(g.cellOf(Vec3(x, y, z)));
    EXPECT_TRUE(m.occupied(i));
    EXPECT_NEAR(occ, m.probability(i), 1e-5);
    EXPECT_NEAR(var, m.thermalVariance(i), 1e-5);
    if (m.hasTemperature(i)) {
      const double t = std::stod(temp);
      EXPECT_NEAR(t, m.thermalMean(i), 1e-3);
      hot += t > 30;
      cold += t < 25;
    } else {
      EXPECT_EQ(temp, "nan");
      EXPECT_EQ(r, 160);
    }
    ++rows;
  }
  EXPECT_EQ(rows, n);
  EXPECT_GT(hot, 10);
  EXPECT_GT(cold, 10);
}

TEST(Ply, BinaryBodySizeAndValues) {
  const VoxelMap m = observedRoom();
  std::ostringstream out;
  const std::int64_t n = writePly(m, out);
  const std::string s = out.str();
  const std::string end = "end_header\n";
  const std::size_t body = s.find(end) + end.size();
  EXPECT_NE(s.find("format binary_little_endian 1.0"), std::string::npos);
  const std::size_t record = 3 * 4 + 3 + 3 * 4;
  ASSERT_EQ(s.size() - body, static_cast<std::size_t>(n) * record);
  // First record: a cell centre of an occupied cell, p(o) as stored.
  float xyz[3], occ;
  std::memcpy(xyz, s.data() + body, 12);
  std::memcpy(&occ, s.data() + body + 15, 4);
  const GridGeometry& g = m.geometry();
  const std::int64_t i = g.index(g.cellOf(Vec3(xyz[0], xyz[1], xyz[2])));
  EXPECT_TRUE(m.occupied(i));
  EXPECT_FLOAT_EQ(occ, static_cast<float>(m.probability(i)));
}

TEST(Ply, ColourRampEndsAndMissingTemperature) {
  PlyOptions o;
  const auto cold = temperatureColor(0.0, o), hot = temperatureColor(100.0, o);
  EXPECT_EQ(cold, temperatureColor(o.color_min_c, o));
  EXPECT_EQ(hot, temperatureColor(o.color_max_c, o));
  EXPECT_GT(hot[0], hot[2]);    // red end
  EXPECT_GT(cold[2], cold[0]);  // blue end
  EXPECT_EQ(temperatureColor(std::nan(""), o), o.no_temperature_rgb);
}

}  // namespace
}  // namespace mmx
