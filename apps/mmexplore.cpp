// mmexplore: the command line. Parsing only; the work is in the library (experiment/).
// Exit codes: 0 done, 1 runtime failure, 2 usage or config error, 3 an input file that
// cannot be read, 130 interrupted.
#include <CLI/CLI.hpp>
#include <charconv>
#include <climits>
#include <iostream>
#include <sstream>

#include "mmx/experiment/cli.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/version.hpp"

int main(int argc, char** argv) {
  using namespace mmx;
  preferPassiveOpenMPWait(argv);
  CLI::App app{"mmexplore: multimodal information-theoretic exploration experiments"};
  app.require_subcommand(0, 1);
  bool version = false;
  app.add_flag("--version", version, "print the version and git revision");

  // Options every subcommand shares: the config file and --set overrides.
  CommonOptions common;
  const auto add_common = [&](CLI::App* sub) {
    sub->add_option("-c,--config", common.config_file,
                    "YAML config (default: configs/default.yaml)");
    sub->add_option("--set", common.overrides,
                    "override a key by dotted path, KEY=VALUE (repeatable)");
  };

  CLI::App* validate =
      app.add_subcommand("validate", "print the fully resolved config, or every problem");
  add_common(validate);
  bool reference = false;
  validate->add_flag("--reference", reference,
                     "print the markdown reference of every key instead (configs/README.md)");

  RenderRequest render_req;
  CLI::App* render = app.add_subcommand("render", "write what both cameras see from one pose");
  add_common(render);
  render->add_option("--pose", render_req.pose, "x,y,z,yaw_deg (m, m, m, deg)")
      ->required()
      ->delimiter(',')
      ->expected(4);
  render->add_option("--out", render_req.out_dir, "output folder")->required();
  render
      ->add_option("--thermal-range", render_req.thermal_range,
                   "degC at the ends of the thermal colour map (min,max)")
      ->delimiter(',')
      ->expected(2);
  render->add_option("--upscale", render_req.upscale, "PNG magnification")
      ->check(CLI::Range(1, 64));
  render->add_flag("--no-noise", render_req.no_noise, "exact ranges and temperatures");

  SceneRequest scene_req;
  CLI::App* scene = app.add_subcommand(
      "scene", "measure a scene before a run: transform, floor, views, free start poses");
  add_common(scene);
  scene->add_option("--out", scene_req.out_dir, "output folder (top.png, side.png, scene.json)")
      ->required();
  scene->add_option("--clearance", scene_req.clearance, "free radius of a start pose (m)")
      ->check(CLI::PositiveNumber);

  RunRequest run_req;
  CLI::App* run = app.add_subcommand("run", "run one exploration experiment");
  add_common(run);
  run->add_option("--strategy", run_req.strategy, "mi | mi_mi | cmi_mi");
  // CLI11 saturates an integer too large for its type; refuse it instead.
  const CLI::Validator whole_seed(
      [](const std::string& text) {
        long long v = 0;
        const char* end = text.data() + text.size();
        const auto r = std::from_chars(text.data(), end, v);
        if (r.ec != std::errc() || r.ptr != end || v < 0)
          return "expected an integer in [0, " + std::to_string(LLONG_MAX) + "], got " + text;
        return std::string();
      },
      "SEED");
  run->add_option("--seed", run_req.seed, "seed of the run")->check(whole_seed);
  run->add_option("--duration", run_req.duration, "simulated seconds");
  run->add_option("--out", run_req.out_dir,
                  "output folder (default: a new folder under results/runs/)");
  run->add_flag("--force", run_req.force, "overwrite an existing output folder");
  run->add_flag("--quiet", run_req.quiet, "no progress line");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "mmexplore: " << e.what() << "\n";  // one line, like every other error
    return kExitUsage;
  }
  if (version) {
    std::cout << "mmexplore " << versionString() << " (" << gitRevision() << ")\n";
    return 0;
  }
  if (*validate && reference) {
    std::cout << configReference();
    return 0;
  }
  if (*validate) return runValidate(common, std::cout, std::cerr);
  if (*render) return runRender(common, render_req, std::cout, std::cerr);
  if (*scene) return runScene(common, scene_req, std::cout, std::cerr);
  if (*run) return runExperimentCommand(common, run_req, std::cerr);
  std::cerr << app.help();
  return kExitUsage;
}
