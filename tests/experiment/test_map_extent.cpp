// map.extent: a grid that takes nothing from the ground-truth mesh (issue 10). around_start
// centres a box of map.size on the take-off position, box uses map.bounds_min/max; both put
// the cell faces at whole multiples of the resolution. Short runs on the bundled office.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/run_summary.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/config_io.hpp"
#include "mmx/experiment/runner.hpp"

namespace mmx {
namespace {

nlohmann::json runOffice(const std::vector<Override>& extra, const std::string& name) {
  std::vector<Override> sets = {{"run.duration", "6", ""}};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const ExperimentConfig config =
      loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/default.yaml", sets);
  return test::runForSummary(config, (test::tempDir("extent") / name).string());
}

// Whole multiples of the resolution, to rounding.
bool onFaces(const nlohmann::json& origin, double res) {
  for (int a = 0; a < 3; ++a) {
    const double k = origin[a].get<double>() / res;
    if (std::abs(k - std::round(k)) > 1e-9) return false;
  }
  return true;
}

TEST(MapExtent, AroundStartCentresAWorldAlignedBoxOnTheTakeOff) {
  const nlohmann::json j = runOffice(
      {{"map.extent", "around_start", ""}, {"map.size", "[12, 10, 5]", ""}}, "around_start");
  const nlohmann::json& m = j["map"];
  const double res = m["resolution"].get<double>();
  EXPECT_TRUE(onFaces(m["origin"], res));
  const std::vector<double> start = j["start"]["position"].get<std::vector<double>>();
  const std::vector<double> size = {12, 10, 5};
  for (int a = 0; a < 3; ++a) {
    const double lo = m["origin"][a].get<double>();
    const double hi = lo + m["dims"][a].get<int>() * res;
    EXPECT_LE(lo, start[a] - 0.5 * size[a] + 1e-9) << a;
    EXPECT_GT(lo, start[a] - 0.5 * size[a] - res) << a;
    EXPECT_GE(hi, start[a] + 0.5 * size[a] - 1e-9) << a;
    EXPECT_LT(hi, start[a] + 0.5 * size[a] + res + 1e-9) << a;
  }
  EXPECT_GT(j["final"]["surface_coverage"].get<double>(), 0.0);  // it mapped the office
}

TEST(MapExtent, SceneExtentKeepsTheBoundsFacesAtCellCentres) {
  const nlohmann::json j = runOffice({}, "scene");
  const double res = j["map"]["resolution"].get<double>();
  const double lo = j["map"]["origin"][0].get<double>();
  const double k = (j["scene"]["bounds_min"][0].get<double>() - lo) / res;
  EXPECT_NEAR(k - std::floor(k), 0.5, 1e-9);
}

TEST(MapExtent, ABoxThatDoesNotHoldTheTakeOffIsAConfigError) {
  const std::vector<Override> sets = {{"run.duration", "1", ""},
                                      {"map.extent", "box", ""},
                                      {"map.bounds_min", "[2, 2, 0]", ""},
                                      {"map.bounds_max", "[4, 4, 3]", ""}};
  const ExperimentConfig config =
      loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/default.yaml", sets);
  RunOptions options;
  options.out_dir = (test::tempDir("extent") / "bad_box").string();
  options.force = true;
  options.quiet = true;
  try {
    runExperiment(config, options);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("map.bounds_min"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/default.yaml",
                          {{"map.extent", "box", ""},
                           {"map.bounds_min", "[0, 0, 0]", ""},
                           {"map.bounds_max", "[4, 0, 3]", ""}}),
               ConfigError);
}

}  // namespace
}  // namespace mmx
