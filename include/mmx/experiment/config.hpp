#pragma once
// The whole experiment's configuration: one section per module, all defaults in code.
#include <cstdint>
#include <string>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/dynamics/controller.hpp"
#include "mmx/dynamics/quadrotor.hpp"
#include "mmx/experiment/config_io.hpp"
#include "mmx/map/ground_truth.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/planner.hpp"
#include "mmx/scene/scene.hpp"
#include "mmx/sensors/simulator.hpp"

namespace mmx {

/// Section `run`: what one experiment does.
struct RunConfig {
  std::int64_t seed = 1;
  double duration = 600.0;  // simulated seconds
  double physics_rate_hz = 500.0;
  double trajectory_rate_hz = 10.0;  // rows per second in trajectory.csv
  Vec3 start_position = Vec3(1.0, 2.5, 1.2);
  double start_yaw_deg = 0.0;
  enum class OnCrash { kEnd, kHover };
  OnCrash on_crash = OnCrash::kEnd;
  bool mark_vehicle_free = true;
  double record_map_every = 0.0;  // s of simulated time between map records, 0 = off
  bool write_octomap = false;

  template <class V>
  void visit(V& v) {
    v.field("seed", seed, "seed of every random stream of the run", Range::nonNegative());
    v.field("duration", duration, "simulated time to explore (s)", Range::positive());
    v.field("trajectory_rate_hz", trajectory_rate_hz, "rows per second of trajectory.csv",
            Range::positive());
    v.field("start_position", start_position, "take-off position [x, y, z] (m, world)");
    v.field("start_yaw_deg", start_yaw_deg, "take-off heading (deg)");
    v.choice("on_crash", on_crash, {{"end", OnCrash::kEnd}, {"hover", OnCrash::kHover}},
             "contact with the mesh: end the run, or stop and hover");
    v.field("mark_vehicle_free", mark_vehicle_free,
            "each frame, unknown cells within the vehicle's collision volume become free (it "
            "is there), so that it can fly back the way it came");
    v.field("record_map_every", record_map_every,
            "write the map's changed cells every this many simulated seconds to "
            "map_changes.bin (for scripts/animate_run.py); 0 = off",
            Range::nonNegative());
    v.field("write_octomap", write_octomap,
            "also write the final occupancy map as map.bt (OctoMap binary tree, log-odds)");
  }
};

struct ExperimentConfig {
  SceneConfig scene;
  SensorsConfig sensors;
  MapConfig map;
  MetricsConfig metrics;
  QuadrotorConfig vehicle;
  ControllerConfig controller;
  LatticeConfig lattice;
  FeasibilityConfig feasibility;
  PlannerConfig planner;
  RunConfig run;

  template <class V>
  void visit(V& v) {
    v.section("scene", scene, "ground-truth scene");
    v.section("sensors", sensors, "simulated cameras");
    v.section("map", map, "occupancy and thermal voxel map");
    v.section("metrics", metrics, "ground-truth metrics");
    v.section("vehicle", vehicle, "quadrotor dynamics");
    v.section("controller", controller, "SE(3) tracking controller");
    v.section("lattice", lattice, "state-lattice motion primitives (Table I)");
    v.section("feasibility", feasibility, "plan-time feasibility of candidates");
    v.section("planner", planner, "information-gain planner (Sect. III-D)");
    v.section("run", run, "the experiment");
    v.check(std::abs(sensors.tof.rate_hz - sensors.thermal.rate_hz) < 1e-9, "sensors",
            "tof.rate_hz and thermal.rate_hz must be equal (frames are integrated in pairs)");
  }
};

/// Reads `file` (empty: defaults only) and applies the overrides (later wins). Paths in the
/// file are taken relative to its folder, paths given with --set relative to the working
/// directory; both are stored resolved. Throws ConfigError (every problem at once) or
/// ConfigFileError (the file cannot be read).
ExperimentConfig loadConfig(const std::string& file, const std::vector<Override>& overrides);

/// The fully resolved config as YAML, every default explicit, each key with its meaning.
std::string configToYaml(const ExperimentConfig& config);
/// The same as a JSON string (for summary.json).
std::string configToJson(const ExperimentConfig& config);
/// Markdown table of every key, its default and meaning (configs/README.md).
std::string configReference();

/// The folder holding the bundled configs/ and scenes/ (the source tree).
std::string dataDir();

}  // namespace mmx
