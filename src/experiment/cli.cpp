#include "mmx/experiment/cli.hpp"

#include <filesystem>

#include "mmx/experiment/config.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/render.hpp"

namespace mmx {

namespace {

std::string defaultConfigFile() {
  const std::string f = dataDir() + "/configs/default.yaml";
  std::error_code ec;
  return std::filesystem::exists(f, ec) ? f : std::string();
}

/// Loads the config named by the common options (and extra overrides placed before the
/// user's, so that the user's --set wins). Prints problems and sets the exit code on failure.
std::optional<ExperimentConfig> loadOrReport(const CommonOptions& common,
                                             const std::vector<Override>& extra, std::ostream& err,
                                             int& code) {
  try {
    std::vector<Override> all = extra;
    for (const std::string& s : common.overrides) all.push_back(parseOverride(s));
    const std::string file = common.config_file.empty() ? defaultConfigFile() : common.config_file;
    return loadConfig(file, all);
  } catch (const ConfigFileError& e) {
    err << "mmexplore: " << e.what() << "\n";
    code = kExitInput;
  } catch (const ConfigError& e) {
    for (const std::string& p : e.problems()) err << "mmexplore: " << p << "\n";
    code = kExitUsage;
  }
  return std::nullopt;
}

}  // namespace

int runValidate(const CommonOptions& common, std::ostream& out, std::ostream& err) {
  int code = kExitOk;
  const auto config = loadOrReport(common, {}, err, code);
  if (!config) return code;
  out << configToYaml(*config);
  return kExitOk;
}

int runRender(const CommonOptions& common, const RenderRequest& req, std::ostream& out,
              std::ostream& err) {
  int code = kExitOk;
  const auto config = loadOrReport(common, {}, err, code);
  if (!config) return code;
  RenderOptions options;
  options.upscale = req.upscale;
  options.noise = !req.no_noise;
  if (req.thermal_range.size() == 2) {
    options.thermal_min = req.thermal_range[0];
    options.thermal_max = req.thermal_range[1];
    if (!(options.thermal_max > options.thermal_min)) {
      err << "mmexplore: --thermal-range: expected min,max with max > min\n";
      return kExitUsage;
    }
  }
  try {
    std::vector<std::string> warnings;
    const Scene scene = loadScene(config->scene, ".", &warnings);
    for (const auto& w : warnings) err << "mmexplore: warning: " << w << "\n";
    const std::string what =
        renderViews(*config, scene, Vec3(req.pose[0], req.pose[1], req.pose[2]),
                    req.pose[3] * kDegToRad, req.out_dir, options);
    out << req.out_dir << ": " << what << "\n";
  } catch (const SceneError& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    err << "mmexplore: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

int runExperimentCommand(const CommonOptions&, const RunRequest&, std::ostream& err) {
  err << "mmexplore: run: not available in this build yet\n";
  return kExitFailure;
}

}  // namespace mmx
