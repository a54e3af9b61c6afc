#include "mmx/experiment/cli.hpp"

#include <sstream>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>

#include "mmx/experiment/config.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/render.hpp"
#include "mmx/experiment/resources.hpp"
#include "mmx/experiment/runner.hpp"
#include "mmx/experiment/scene_report.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {

namespace {

std::string defaultConfigFile() {
  const std::string f = dataDir() + "/configs/default.yaml";
  std::error_code ec;
  return std::filesystem::exists(f, ec) ? f : std::string();
}

/// Loads the config named by the common options (then `flags`: the dedicated options of a
/// subcommand, blamed by their own name) and checks what the config alone decides about the
/// run's resources. Prints problems and sets the exit code on failure.
std::optional<ExperimentConfig> loadOrReport(const CommonOptions& common, std::ostream& err,
                                             int& code, const std::vector<Override>& flags = {}) {
  try {
    std::vector<Override> all;
    for (const std::string& s : common.overrides) all.push_back(parseOverride(s));
    all.insert(all.end(), flags.begin(), flags.end());
    const std::string file = common.config_file.empty() ? defaultConfigFile() : common.config_file;
    ExperimentConfig config = loadConfig(file, all);
    checkConfigResources(config);
    return config;
  } catch (const ConfigFileError& e) {
    err << "mmexplore: " << e.what() << "\n";
    code = kExitInput;
  } catch (const ConfigError& e) {
    for (const std::string& p : e.problems()) err << "mmexplore: " << p << "\n";
    code = kExitUsage;
  }
  return std::nullopt;
}

// Runs a subcommand's body: a scene (input) error is exit 3, any other error exit 1, each
// one line on err.
template <class Body>
int guarded(std::ostream& err, Body&& body) {
  try {
    body();
  } catch (const SceneError& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void preferPassiveOpenMPWait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  // The variable set is also what stops a second exec.
  if (setenv("OMP_WAIT_POLICY", "passive", 0) != 0) return;
  execv("/proc/self/exe", argv);
}

int runValidate(const CommonOptions& common, std::ostream& out, std::ostream& err) {
  int code = kExitOk;
  const auto config = loadOrReport(common, err, code);
  if (!config) return code;
  for (const std::string& w : configWarnings(*config)) err << "mmexplore: warning: " << w << "\n";
  out << configToYaml(*config);
  return kExitOk;
}

int runRender(const CommonOptions& common, const RenderRequest& req, std::ostream& out,
              std::ostream& err) {
  int code = kExitOk;
  const auto config = loadOrReport(common, err, code);
  if (!config) return code;
  std::string pose_text;
  bool pose_ok = req.pose.size() == 4;
  for (double x : req.pose) {
    pose_text += (pose_text.empty() ? "" : ",") + std::to_string(x);
    pose_ok = pose_ok && std::isfinite(x);
  }
  if (!pose_ok) {
    err << "mmexplore: --pose " << pose_text << ": expected 4 finite numbers x,y,z,yaw_deg\n";
    return kExitUsage;
  }
  // The PNGs are width x height x upscale^2 pixels of 3 bytes, indexed with int.
  for (const CameraConfig* cam : {&config->sensors.tof, &config->sensors.thermal}) {
    const double px = static_cast<double>(cam->width) * cam->height * req.upscale * req.upscale;
    if (3.0 * px > static_cast<double>(std::numeric_limits<int>::max())) {
      err << "mmexplore: --upscale " << req.upscale << ": a " << cam->width << " x " << cam->height
          << " image becomes a PNG of " << px << " pixels, more than "
          << std::numeric_limits<int>::max() / 3 << "\n";
      return kExitUsage;
    }
  }
  RenderOptions options;
  options.upscale = req.upscale;
  options.noise = !req.no_noise;
  if (req.thermal_range.size() == 2) {
    options.thermal_min = req.thermal_range[0];
    options.thermal_max = req.thermal_range[1];
    if (!(options.thermal_max > options.thermal_min) || !std::isfinite(options.thermal_min) ||
        !std::isfinite(options.thermal_max)) {
      err << "mmexplore: --thermal-range: expected finite min,max with max > min\n";
      return kExitUsage;
    }
  }
  return guarded(err, [&] {
    std::vector<std::string> warnings;
    const Scene scene = loadScene(config->scene, ".", &warnings);
    for (const auto& w : warnings) err << "mmexplore: warning: " << w << "\n";
    const std::string what =
        renderViews(*config, scene, Vec3(req.pose[0], req.pose[1], req.pose[2]),
                    req.pose[3] * kDegToRad, req.out_dir, options);
    out << req.out_dir << ": " << what << "\n";
  });
}

int runScene(const CommonOptions& common, const SceneRequest& req, std::ostream& out,
             std::ostream& err) {
  int code = kExitOk;
  const auto config = loadOrReport(common, err, code);
  if (!config) return code;
  SceneReportOptions options;
  options.clearance = req.clearance;
  return guarded(err,
                 [&] { out << formatSceneReport(analyseScene(*config, options, req.out_dir)); });
}

namespace {

std::atomic<bool> g_interrupt{false};

extern "C" void onSignal(int) { g_interrupt.store(true); }

// A fresh folder under results/runs/ named by time, strategy and seed.
std::string defaultRunFolder(const ExperimentConfig& c) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string strategy = "cmi_mi";
  if (c.planner.strategy == Strategy::kMi) strategy = "mi";
  if (c.planner.strategy == Strategy::kMiMi) strategy = "mi_mi";
  const std::string base =
      "results/runs/" + std::string(stamp) + "_" + strategy + "_seed" + std::to_string(c.run.seed);
  std::string dir = base;
  std::error_code ec;
  for (int k = 2; std::filesystem::exists(dir, ec); ++k) dir = base + "_" + std::to_string(k);
  return dir;
}

// Files a killed earlier run left behind (AtomicFile's `name.tmp.<pid>`): --force drops
// them with the rest of that run, so that nothing stale lies beside the new files.
void removeStaleTemporaries(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp.") != std::string::npos && entry.is_regular_file(ec))
      std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace

int runExperimentCommand(const CommonOptions& common, const RunRequest& req, std::ostream& err) {
  // The dedicated flags are the most specific settings: they come after the --set overrides,
  // and a problem with one is reported under its own name.
  std::vector<Override> flags;
  if (!req.strategy.empty())
    flags.push_back({"planner.strategy", req.strategy, "--strategy " + req.strategy});
  if (req.seed) {
    const std::string v = std::to_string(*req.seed);
    flags.push_back({"run.seed", v, "--seed " + v});
  }
  if (req.duration) {
    std::ostringstream d;
    d.precision(17);
    d << *req.duration;
    flags.push_back({"run.duration", d.str(), "--duration " + d.str()});
  }
  int code = kExitOk;
  const auto config = loadOrReport(common, err, code, flags);
  if (!config) return code;

  RunOptions options;
  options.out_dir = req.out_dir.empty() ? defaultRunFolder(*config) : req.out_dir;
  options.force = req.force;
  options.quiet = req.quiet;
  options.progress = &err;
  options.progress_in_place = ::isatty(STDERR_FILENO) != 0;
  options.interrupt = &g_interrupt;
  g_interrupt.store(false);
  // A closed terminal or pipe stops the run like an interrupt: partial files are dropped.
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) std::signal(sig, onSignal);
  std::error_code ec;
  const bool folder_existed = std::filesystem::exists(options.out_dir, ec);
  if (options.force) removeStaleTemporaries(options.out_dir);
  // A run that fails before it starts leaves no empty folder behind.
  struct EmptyFolderCleanup {
    std::string dir;
    bool armed;
    ~EmptyFolderCleanup() {
      std::error_code e;
      if (armed && std::filesystem::is_directory(dir, e) && std::filesystem::is_empty(dir, e))
        std::filesystem::remove(dir, e);
    }
  } cleanup{options.out_dir, !folder_existed};
  try {
    const RunResult r = runExperiment(*config, options);
    if (!req.quiet) {
      err << "mmexplore: " << options.out_dir << ": " << r.sim_seconds << " s simulated in "
          << r.wall_seconds << " s (" << (r.wall_seconds > 0 ? r.sim_seconds / r.wall_seconds : 0)
          << "x realtime), " << r.frames << " frames, " << r.plans << " plans"
          << (r.complete ? "" : ", incomplete") << "\n";
    }
    if (r.interrupted) {
      err << "mmexplore: interrupted; partial results in " << options.out_dir << "\n";
      return kExitInterrupted;
    }
    if (!r.complete) {
      err << "mmexplore: the run ended early (crash); see " << options.out_dir << "/summary.json\n";
      return kExitFailure;
    }
    return kExitOk;
  } catch (const SceneError& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitInput;
  } catch (const RunFolderExists& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitUsage;
  } catch (const ConfigError& e) {
    for (const std::string& p : e.problems()) err << "mmexplore: " << p << "\n";
    return kExitUsage;
  } catch (const MapBudgetError& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace mmx
