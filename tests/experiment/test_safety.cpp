// Closed-loop safety: whole runs of every strategy from seeded take-off poses, on the bundled
// office and (where the workplace's shared/scenes holds it) on the Replica office_0 scan,
// asserting what a user of a flight planner must be able to rely on: no contact with the
// mesh, a positive clearance of the true vehicle at all times, complete runs, and no run
// pinned in place (pinned_seconds, the time after plans in which no candidate could move
// the vehicle, stays under 10 % of the run). The long form is scripts/safety_sweep.sh.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "mmx/experiment/config.hpp"
#include "mmx/experiment/runner.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

struct SafetyCase {
  const char* config;  // relative to the source tree
  const char* strategy;
  int seed;
  double duration;
};

std::string caseName(const ::testing::TestParamInfo<SafetyCase>& info) {
  std::string c = fs::path(info.param.config).stem().string();
  for (char& ch : c)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return c + "_" + info.param.strategy + "_seed" + std::to_string(info.param.seed);
}

class ClosedLoopSafety : public ::testing::TestWithParam<SafetyCase> {};

TEST_P(ClosedLoopSafety, NoCrashNoPinningPositiveClearance) {
  const SafetyCase& sc = GetParam();
  const std::string config_file = std::string(MMX_SOURCE_DIR) + "/" + sc.config;
  std::vector<Override> sets = {
      {"planner.strategy", sc.strategy, ""},
      {"run.seed", std::to_string(sc.seed), ""},
      {"run.duration", std::to_string(sc.duration), ""},
      {"run.start_jitter", "[0.3, 0.3, 0.1]", ""},
      {"run.start_yaw_jitter_deg", "180", ""},
  };
  ExperimentConfig config;
  try {
    config = loadConfig(config_file, sets);
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  if (!fs::exists(config.scene.mesh)) GTEST_SKIP() << config.scene.mesh << " is not here";
  RunOptions options;
  options.out_dir = (fs::temp_directory_path() /
                     ("mmx_safety_" + caseName({sc, 0}) + "_" + std::to_string(::getpid())))
                        .string();
  options.force = true;
  options.quiet = true;
  const RunResult r = runExperiment(config, options);
  std::ifstream in(options.out_dir + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_FALSE(r.crashed) << j.value("crash", "");
  EXPECT_TRUE(r.complete);
  EXPECT_GT(j["min_clearance"].get<double>(), 0.0);
  EXPECT_LT(j["pinned_seconds"].get<double>(), 0.1 * sc.duration);
  EXPECT_GT(j["final"]["surface_coverage"].get<double>(), 0.3);  // it explored, too
  fs::remove_all(options.out_dir);
}

std::vector<SafetyCase> cases() {
  std::vector<SafetyCase> out;
  for (const char* s : {"mi", "mi_mi", "cmi_mi"})
    for (int seed : {1, 2}) {
      out.push_back({"configs/default.yaml", s, seed, 120.0});
      out.push_back({"configs/replica_office0.yaml", s, seed, 120.0});
    }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Runs, ClosedLoopSafety, ::testing::ValuesIn(cases()), caseName);

}  // namespace
}  // namespace mmx
