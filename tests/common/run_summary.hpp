// One quiet run of a test's config into a folder, and its summary.json.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "mmx/experiment/runner.hpp"

namespace mmx::test {

// Runs `config` into `out_dir` (replaced if it exists); the run must complete without a crash
// (a crash is reported with summary.json's message).
inline nlohmann::json runForSummary(const ExperimentConfig& config, const std::string& out_dir) {
  RunOptions options;
  options.out_dir = out_dir;
  options.force = true;
  options.quiet = true;
  const RunResult r = runExperiment(config, options);
  std::ifstream in(out_dir + "/summary.json");
  nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_FALSE(r.crashed) << j.value("crash", "");
  EXPECT_TRUE(r.complete);
  return j;
}

}  // namespace mmx::test
