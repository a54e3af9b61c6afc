#pragma once
// One exploration experiment end to end (DESIGN.md "Data flow"): physics at a fixed step,
// both cameras at their rate from the true pose, map integration, ground-truth metrics,
// replanning every planner.replan_period (or at the end of the executed primitive) from the
// reference state; simulated time only, no sleeping.
#include <atomic>
#include <ostream>
#include <stdexcept>
#include <string>

#include "mmx/experiment/config.hpp"

namespace mmx {

struct RunOptions {
  std::string out_dir;                           // created; must not hold a run unless force
  bool force = false;                            // overwrite an existing run folder
  bool quiet = false;                            // no progress line
  const std::atomic<bool>* interrupt = nullptr;  // set by SIGINT/SIGTERM: stop after this frame
  std::ostream* progress = nullptr;              // progress line (stderr), null = none
  bool progress_in_place = false;                // a terminal: rewrite the line with \r
};

struct RunResult {
  bool complete = false;     // ran for the whole duration
  bool interrupted = false;  // stopped by the interrupt flag
  bool crashed = false;      // the vehicle touched the mesh
  double sim_seconds = 0.0;
  double wall_seconds = 0.0;
  std::int64_t frames = 0;
  std::int64_t plans = 0;
};

/// Runs the experiment and writes entropy.csv, trajectory.csv, plans.csv, map.ply and
/// summary.json into options.out_dir. Throws SceneError (input), OutputError (the folder),
/// ConfigError (inconsistent settings found at start-up), MapBudgetError.
RunResult runExperiment(const ExperimentConfig& config, const RunOptions& options);

/// The run folder already holds files and --force was not given (a usage error, exit 2).
class RunFolderExists : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Refuses a folder that exists and is not empty (unless force); creates it otherwise.
void prepareRunFolder(const std::string& dir, bool force);

}  // namespace mmx
