#pragma once
// The subcommands of `mmexplore`, callable from tests: each returns the process exit code
// and prints errors as one line per problem.
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace mmx {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInput = 3;
constexpr int kExitInterrupted = 130;

struct CommonOptions {
  std::string config_file;             // "" = the bundled configs/default.yaml
  std::vector<std::string> overrides;  // KEY=VALUE
};

struct RenderRequest {
  std::vector<double> pose;  // x, y, z, yaw_deg
  std::string out_dir;
  std::vector<double> thermal_range;  // min, max degC
  int upscale = 8;
  bool no_noise = false;
};

struct RunRequest {
  std::string strategy;
  std::optional<long long> seed;
  std::optional<double> duration;
  std::string out_dir;
  bool force = false;
  bool quiet = false;
};

struct SceneRequest {
  std::string out_dir;
  double clearance = 0.6;  // m around a suggested start pose
};

/// Makes the OpenMP threads of this process sleep, not spin, while they wait for work, unless
/// the user chose (OMP_WAIT_POLICY or GOMP_SPINCOUNT set): libgomp's default spins for ~300000
/// iterations, milliseconds after every parallel region, and on a machine shared with other
/// processes the spinning threads take the cores the working ones need (a 2-thread run 2-4x
/// slower than a 1-thread one). libgomp reads its environment when it is loaded, before
/// main(), so the policy is set by executing the program again once with
/// OMP_WAIT_POLICY=passive; call it first in main(). Returns when nothing is to be done or the
/// exec failed (the run then goes on with the default policy).
void preferPassiveOpenMPWait(char** argv);

int runValidate(const CommonOptions& common, std::ostream& out, std::ostream& err);
int runRender(const CommonOptions& common, const RenderRequest& req, std::ostream& out,
              std::ostream& err);
int runExperimentCommand(const CommonOptions& common, const RunRequest& req, std::ostream& err);
/// `mmexplore scene`: the scene report (experiment/scene_report.hpp) on `out`, files in out_dir.
int runScene(const CommonOptions& common, const SceneRequest& req, std::ostream& out,
             std::ostream& err);

}  // namespace mmx
