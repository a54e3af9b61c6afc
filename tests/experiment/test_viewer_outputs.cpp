// A short run of the bundled office with run.write_octomap and run.record_map_every: map.bt
// reads back in OctoMap with as many occupied leaves as map.ply has points, replaying
// map_changes.bin ends in the same occupied cells, and neither file exists by default.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/read_bytes.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/cli.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/runner.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

using mmx::test::readBytes;

std::int64_t plyVertices(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  for (std::string line; std::getline(in, line) && line != "end_header";)
    if (line.rfind("element vertex ", 0) == 0) return std::stoll(line.substr(15));
  return -1;
}

TEST(ViewerOutputs, OctomapAndMapChangesAgreeWithMapPly) {
  const std::string cfg = std::string(MMX_SOURCE_DIR) + "/configs/default.yaml";
  ExperimentConfig c =
      loadConfig(cfg, {parseOverride("run.duration=6"), parseOverride("run.write_octomap=true"),
                       parseOverride("run.record_map_every=1.5")});
  const fs::path dir = test::tempDir("viewer_outputs", true);
  RunOptions o;
  o.out_dir = dir.string();
  o.quiet = true;
  ASSERT_TRUE(runExperiment(c, o).complete);
  const std::int64_t occupied = plyVertices(dir / "map.ply");
  ASSERT_GT(occupied, 1000);

  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((dir / "map.bt").string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), c.map.resolution);
  // Leaves may be merged by pruning: count occupied volume in cells.
  double occupied_cells = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    if (tree.isNodeOccupied(*it)) occupied_cells += std::pow(it.getSize() / c.map.resolution, 3);
  EXPECT_NEAR(occupied_cells, occupied, 1e-6 * occupied);

  // Replay map_changes.bin (format in map_recorder.hpp) and count the occupied cells.
  const std::string s = readBytes(dir / "map_changes.bin");
  ASSERT_EQ(s.substr(0, 8), "MMXMAPC1");
  std::int32_t dims[3];
  float occ_lo;
  std::memcpy(dims, s.data() + 8, sizeof(dims));
  std::memcpy(&occ_lo, s.data() + 52, sizeof(float));
  const std::size_t n = std::size_t(dims[0]) * dims[1] * dims[2];
  std::vector<float> lo(n, 0.0f);
  std::vector<std::uint8_t> flags(n, 0);
  std::size_t pos = 60;
  std::vector<double> times;
  while (pos < s.size()) {
    double t;
    std::uint32_t k;
    std::memcpy(&t, s.data() + pos, 8);
    std::memcpy(&k, s.data() + pos + 8, 4);
    times.push_back(t);
    pos += 12;
    for (std::uint32_t j = 0; j < k; ++j, pos += 13) {
      std::uint32_t i;
      std::memcpy(&i, s.data() + pos, 4);
      std::memcpy(&lo[i], s.data() + pos + 4, 4);
      flags[i] = static_cast<std::uint8_t>(s[pos + 12]);
    }
  }
  ASSERT_EQ(pos, s.size());
  // Frames at 0, 0.2, ... 6 s; records at 0, 1.6 (the first frame at or after 1.5), 3.0,
  // 4.6, 6.0 (the last one, at the end).
  ASSERT_EQ(times.size(), 5u);
  EXPECT_NEAR(times[1], 1.6, 1e-9);
  EXPECT_NEAR(times.back(), 6.0, 1e-9);
  std::int64_t replayed = 0;
  for (std::size_t i = 0; i < n; ++i) replayed += (flags[i] & 1) && lo[i] > occ_lo;
  EXPECT_EQ(replayed, occupied);

  // Off by default: a plain run (into the same folder, --force) leaves neither file.
  c.run.write_octomap = false;
  c.run.record_map_every = 0;
  o.force = true;
  ASSERT_TRUE(runExperiment(c, o).complete);
  EXPECT_FALSE(fs::exists(dir / "map.bt"));
  EXPECT_FALSE(fs::exists(dir / "map_changes.bin"));
  EXPECT_TRUE(fs::exists(dir / "map.ply"));
}

TEST(ViewerOutputs, SceneCommandExitCodes) {
  CommonOptions common;
  common.config_file = std::string(MMX_SOURCE_DIR) + "/configs/default.yaml";
  common.overrides = {"scene.mesh=/nonexistent/mesh.ply"};
  SceneRequest req;
  req.out_dir = (test::tempDir("scene_cli", true)).string();
  std::ostringstream out, err;
  EXPECT_EQ(runScene(common, req, out, err), kExitInput);
  EXPECT_NE(err.str().find("/nonexistent/mesh.ply"), std::string::npos) << err.str();
  common.overrides = {"scene.bogus=1"};
  EXPECT_EQ(runScene(common, req, out, err), kExitUsage);
  // The bundled office: already z-up with its floor at 0.
  common.overrides.clear();
  std::ostringstream ok_out, ok_err;
  ASSERT_EQ(runScene(common, req, ok_out, ok_err), kExitOk) << ok_err.str();
  EXPECT_NE(ok_out.str().find("transform     ok"), std::string::npos) << ok_out.str();
  EXPECT_TRUE(fs::exists(fs::path(req.out_dir) / "top.png"));
}

}  // namespace
}  // namespace mmx
