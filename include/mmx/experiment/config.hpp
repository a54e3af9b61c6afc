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
#include "mmx/planning/global_planner.hpp"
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
  Vec3 start_jitter = Vec3::Zero();   // half-widths of the seeded start box (m); 0: off
  double start_yaw_jitter_deg = 0.0;  // half-width of the seeded start heading (deg)
  enum class OnCrash { kEnd, kHover };
  OnCrash on_crash = OnCrash::kEnd;
  bool mark_vehicle_free = true;
  double takeoff_clear_radius = 0.9;  // m: horizontal radius of the surveyed take-off volume
  double record_map_every = 0.0;      // s of simulated time between map records, 0 = off
  bool write_octomap = false;

  template <class V>
  void visit(V& v) {
    v.field("seed", seed, "seed of every random stream of the run", Range::nonNegative());
    v.field("duration", duration, "simulated time to explore (s)", Range::positive());
    v.field("trajectory_rate_hz", trajectory_rate_hz, "rows per second of trajectory.csv",
            Range::positive());
    v.field("start_position", start_position, "take-off position [x, y, z] (m, world)");
    v.field("start_yaw_deg", start_yaw_deg, "take-off heading (deg)");
    v.field("start_jitter", start_jitter,
            "half-widths [x, y, z] of the box the take-off position is drawn from by the seed, "
            "around start_position (m); each draw is checked clear of the mesh; 0: off");
    v.field("start_yaw_jitter_deg", start_yaw_jitter_deg,
            "half-width of the interval the take-off heading is drawn from by the seed (deg)",
            Range::closed(0.0, 180.0));
    bool jitter_ok = (start_jitter.array() >= 0.0).all();
    v.check(jitter_ok, "start_jitter", "half-widths must be >= 0");
    v.choice("on_crash", on_crash, {{"end", OnCrash::kEnd}, {"hover", OnCrash::kHover}},
             "contact with the mesh: end the run, or stop and hover");
    v.field("mark_vehicle_free", mark_vehicle_free,
            "each frame, unknown cells lying wholly inside the vehicle's true collision "
            "ellipsoid become free (it is there, and nothing touched it); at take-off the "
            "inflated volume, checked clear of the mesh, is free");
    v.field("takeoff_clear_radius", takeoff_clear_radius,
            "largest horizontal radius of the take-off volume known to be empty (the operator's "
            "survey: as wide as it stays clear of the mesh, a cell's diagonal to spare); a "
            "forward-looking camera never sees the cells right beside and below the vehicle (m)",
            Range::nonNegative());
    v.field("record_map_every", record_map_every,
            "write the map's changed cells every this many simulated seconds to "
            "map_changes.bin (for scripts/animate_run.py); 0 = off",
            Range::nonNegative());
    v.field("write_octomap", write_octomap,
            "also write the final occupancy map as map.bt (OctoMap binary tree, log-odds)");
  }
};

/// Section `recovery`: what the pilot does when no candidate moves the vehicle.
struct RecoveryConfig {
  int after_plans = 3;         // plans without a feasible translation before a recovery starts
  int turns = 4;               // turns in place (by the lattice's largest yaw) of one recovery
  double escape_radius = 1.5;  // m: how far the escape looks for a clear pose

  template <class V>
  void visit(V& v) {
    v.field("after_plans", after_plans,
            "plans without a feasible translation before a recovery (turn in place) starts",
            Range::atLeast(1));
    v.field("turns", turns,
            "turns in place, each by the lattice's largest yaw, of one recovery (4 x 90 deg: a "
            "full turn); none from a start in contact, which escapes at once",
            Range::atLeast(1));
    v.field("escape_radius", escape_radius,
            "after the turns, how far the escape searches for the nearest clear pose through "
            "known-free cells (m)",
            Range::positive());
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
  RecoveryConfig recovery;
  GlobalConfig global;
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
    v.section("recovery", recovery, "what the pilot does when no candidate moves the vehicle");
    v.section("global", global, "global moves to frontiers and thermal targets");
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

/// Settings that are valid but work against each other, one sentence each naming the keys
/// and values (the runner prints them and keeps them in summary.json `warnings`): the map's
/// surface margin below 2 sigma of the ToF range noise it guards against.
std::vector<std::string> configWarnings(const ExperimentConfig& config);

/// The fully resolved config as YAML, every default explicit, each key with its meaning.
std::string configToYaml(const ExperimentConfig& config);
/// The same as a JSON string (for summary.json).
std::string configToJson(const ExperimentConfig& config);
/// Markdown table of every key, its default and meaning (configs/README.md).
std::string configReference();

/// The folder holding the bundled configs/ and scenes/ (the source tree).
std::string dataDir();

}  // namespace mmx
