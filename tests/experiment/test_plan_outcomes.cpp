// What a run writes about its plans and its thermal filter, read back from the files: the
// realised gains of plans.csv tile the run (their sum is the map's entropy decrease from the
// first plan to the end), each predicted part of a plan is a part of its candidate's gain,
// and entropy.csv's calibration columns agree with summary.json.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/run_summary.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/runner.hpp"

namespace mmx {
namespace {

// A CSV file as rows of named cells (every cell kept as text).
std::vector<std::map<std::string, std::string>> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::stringstream ss(s);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!s.empty() && s.back() == ',') cells.emplace_back();
    return cells;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << path << ": " << line;
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < header.size() && k < cells.size(); ++k) row[header[k]] = cells[k];
    rows.push_back(row);
  }
  return rows;
}

double num(const std::string& cell) { return cell.empty() ? NAN : std::stod(cell); }

class PlanOutcomes : public ::testing::TestWithParam<std::string> {};

TEST_P(PlanOutcomes, RealisedGainsTileTheRunAndPredictionsArePartsOfTheirPlans) {
  const std::string strategy = GetParam();
  const ExperimentConfig config =
      loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/default.yaml",
                 {{"planner.strategy", strategy, ""}, {"run.duration", "30", ""}});
  const std::string dir = test::tempDir("plan_outcomes_" + strategy, true).string();
  const nlohmann::json summary = test::runForSummary(config, dir);  // complete, no crash
  const auto plans = readCsv(dir + "/plans.csv");
  const auto entropy = readCsv(dir + "/entropy.csv");
  ASSERT_EQ(static_cast<int>(plans.size()), summary["plans"].get<int>());
  ASSERT_GT(plans.size(), 10u);

  double realised_spatial = 0.0, realised_thermal = 0.0;
  int predicted = 0;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const auto& p = plans[k];
    const double end = k + 1 < plans.size() ? num(plans[k + 1].at("t")) : 30.0;
    EXPECT_NEAR(num(p.at("flown")), end - num(p.at("t")), 1.5e-3) << k;
    realised_spatial += num(p.at("realised_spatial"));
    realised_thermal += num(p.at("realised_thermal"));
    const double spatial = num(p.at("predicted_spatial_flown"));
    const double thermal = num(p.at("predicted_thermal_flown"));
    // A prediction exactly when a lattice candidate was taken and flown.
    const std::string& mode = p.at("mode");
    const bool candidate = (mode == "local" || mode == "recovery") && p.at("chosen") != "-1";
    EXPECT_EQ(!std::isnan(spatial), candidate) << k << " " << mode;
    EXPECT_EQ(std::isnan(spatial), std::isnan(thermal)) << k;
    if (!candidate) continue;
    ++predicted;
    const double thermal_terms = num(p.at("gain_thermal_mi")) + num(p.at("gain_m_z_given_o")) +
                                 num(p.at("gain_m_o_given_z"));
    EXPECT_GE(spatial, 0.0) << k;
    EXPECT_LE(spatial, num(p.at("gain_spatial")) + 1e-5) << k;
    EXPECT_GE(thermal, 0.0) << k;
    EXPECT_LE(thermal, thermal_terms + 1e-5) << k;
    if (strategy == "mi") {
      EXPECT_EQ(thermal, 0.0) << k;
    }
  }
  EXPECT_GT(predicted, 10);
  // The intervals tile (first plan, end]: the realised gains add up to the entropy decrease.
  // The first plan is made on the map of frame 0.
  const nlohmann::json& final = summary["final"];
  EXPECT_NEAR(realised_spatial,
              num(entropy.front().at("spatial_entropy")) - final["spatial_entropy"].get<double>(),
              1e-3);
  EXPECT_NEAR(realised_thermal,
              num(entropy.front().at("thermal_entropy")) - final["thermal_entropy"].get<double>(),
              1e-3);

  // Calibration: defined once there are estimates, a share and a non-negative mean; the last
  // row is summary.json's final value.
  for (const auto& e : entropy) {
    const bool estimated = !e.at("thermal_rmse").empty();
    ASSERT_EQ(!e.at("thermal_within_2sigma").empty(), estimated);
    ASSERT_EQ(!e.at("thermal_nees").empty(), estimated);
    if (!estimated) continue;
    EXPECT_GE(num(e.at("thermal_within_2sigma")), 0.0);
    EXPECT_LE(num(e.at("thermal_within_2sigma")), 1.0);
    EXPECT_GE(num(e.at("thermal_nees")), 0.0);
  }
  ASSERT_FALSE(final["thermal_nees"].is_null());
  EXPECT_NEAR(final["thermal_within_2sigma"].get<double>(),
              num(entropy.back().at("thermal_within_2sigma")), 1e-6);
  EXPECT_NEAR(final["thermal_nees"].get<double>(), num(entropy.back().at("thermal_nees")),
              1e-6 * (1.0 + final["thermal_nees"].get<double>()));
}

INSTANTIATE_TEST_SUITE_P(Strategies, PlanOutcomes, ::testing::Values("mi", "cmi_mi"));

}  // namespace
}  // namespace mmx
