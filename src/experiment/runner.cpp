#include "mmx/experiment/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mmx/common/random.hpp"
#include "mmx/dynamics/controller.hpp"
#include "mmx/dynamics/quadrotor.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/map_recorder.hpp"  // viewers: run.record_map_every
#include "mmx/experiment/planning_step.hpp"
#include "mmx/experiment/resources.hpp"
#include "mmx/map/ground_truth.hpp"
#include "mmx/map/octomap_export.hpp"  // viewers: run.write_octomap
#include "mmx/map/ply.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/sensors/simulator.hpp"
#include "mmx/version.hpp"

namespace mmx {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Wall time per stage of the loop, for summary.json.
struct StageTimes {
  double load = 0, sensors = 0, map = 0, metrics = 0, planning = 0, physics = 0, output = 0;
};

/// Accumulates the time of a scope into a stage.
class StageTimer {
 public:
  explicit StageTimer(double& acc) : acc_(acc), t0_(Clock::now()) {}
  ~StageTimer() { acc_ += secondsSince(t0_); }

 private:
  double& acc_;
  Clock::time_point t0_;
};

// Fixed formatting of CSV numbers: the same bytes on every machine and thread count.
std::string fmt(double x, int decimals = 6) {
  if (std::isnan(x)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, x);
  return buf;
}

Isometry3 bodyPose(const QuadState& s) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = s.R_world_body();
  T.translation() = s.p;
  return T;
}

/// Safety events of a run, for summary.json.
struct SafetyStats {
  double min_clearance = std::numeric_limits<double>::infinity();  // m, true ellipsoid to mesh
  double pinned_seconds = 0.0;  // time after plans with no feasible translation
  double pinned_stretch = 0.0;  // the current run of such time
  double longest_pinned = 0.0;  // the longest run of such time
  int fallbacks = 0;            // plans that found nothing and kept the committed motion
  int emergencies = 0;          // emergency stops: nothing feasible, committed motion blocked
};

struct StartPose {
  Vec3 position;
  double yaw = 0.0;  // rad
};

// The take-off volume known to be empty: the inflated vehicle, taller by up to 0.2 m and
// wider up to run.takeoff_clear_radius as far as it stays clear of the mesh (a cell's
// diagonal to spare), in 5 cm steps. Its cells are marked free at take-off: the operator's
// survey of the spot. A forward-looking camera never sees the cells right beside, above and
// below the vehicle, so without it the vehicle could not set off.
Vec3 takeoffVolume(const ExperimentConfig& config, const Scene& scene, const Vec3& p,
                   const Vec3& axes, double resolution) {
  const Vec3 spare = Vec3::Constant(resolution * std::sqrt(3.0));
  Vec3 volume = axes;
  for (double h = axes.z() + 0.2; h > axes.z() + 1e-9; h -= 0.05) {
    if (!scene.touchesEllipsoid(p, Vec3(axes.x(), axes.y(), h) + spare)) {
      volume.z() = h;
      break;
    }
  }
  for (double r = axes.x() + 0.05; r <= config.run.takeoff_clear_radius + 1e-9; r += 0.05) {
    const Vec3 wider(r, r, volume.z());
    if (scene.touchesEllipsoid(p, wider + spare)) break;
    volume = wider;
  }
  return volume;
}

// The take-off pose: run.start_position / start_yaw_deg, or with run.start_jitter a draw
// from the seed around them. A pose is usable when it lies inside the scene's bounds and the
// altitude band and the inflated vehicle, grown by a cell's diagonal, touches no triangle
// (its cells are then marked free). Throws ConfigError naming the values otherwise.
StartPose chooseStart(const ExperimentConfig& config, const Scene& scene, const Vec3& axes,
                      double resolution) {
  const RunConfig& rc = config.run;
  const Vec3 grown = axes + Vec3::Constant(resolution * std::sqrt(3.0));
  auto usable = [&](const Vec3& p) {
    return (p.array() >= scene.boundsMin().array()).all() &&
           (p.array() <= scene.boundsMax().array()).all() && p.z() >= config.feasibility.z_min &&
           p.z() <= config.feasibility.z_max && !scene.touchesEllipsoid(p, grown);
  };
  StartPose pose{rc.start_position, rc.start_yaw_deg * kDegToRad};
  const bool jitter = (rc.start_jitter.array() > 0.0).any() || rc.start_yaw_jitter_deg > 0.0;
  if (jitter) {
    constexpr std::uint64_t kStartStream = 0x5354415254ull;  // "START"
    Rng rng(streamSeed(static_cast<std::uint64_t>(rc.seed), kStartStream, 0));
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const Vec3 u(rng.uniform(), rng.uniform(), rng.uniform());
      const Vec3 p = rc.start_position + (2.0 * u - Vec3::Ones()).cwiseProduct(rc.start_jitter);
      const double yaw =
          (rc.start_yaw_deg + (2.0 * rng.uniform() - 1.0) * rc.start_yaw_jitter_deg) * kDegToRad;
      if (usable(p)) return {p, yaw};
    }
    throw ConfigError(
        {"run.start_jitter: no clear take-off pose found in 1000 draws around "
         "run.start_position"});
  }
  if (!usable(pose.position)) {
    const Vec3& p = pose.position;
    throw ConfigError({"run.start_position: [" + fmt(p.x(), 3) + ", " + fmt(p.y(), 3) + ", " +
                       fmt(p.z(), 3) +
                       "] is not a clear take-off pose: it must lie inside the scene bounds and "
                       "feasibility.z_min..z_max, with the inflated vehicle (collision "
                       "ellipsoid + safety_margin + tracking_bound + one cell diagonal) clear "
                       "of the mesh"});
  }
  return pose;
}

const char* strategyName(Strategy s) {
  switch (s) {
    case Strategy::kMi:
      return "mi";
    case Strategy::kMiMi:
      return "mi_mi";
    default:
      return "cmi_mi";
  }
}

}  // namespace

void prepareRunFolder(const std::string& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw OutputError(dir + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !force)
      throw RunFolderExists(
          dir + ": the run folder exists and is not empty (use --force to overwrite it)");
    if (force) {
      // Drop the files of the earlier run, so that nothing stale looks like this run's.
      for (const char* f : {"summary.json", "entropy.csv", "trajectory.csv", "plans.csv",
                            "global.csv", "map.ply", "map.bt", "map_changes.bin"})
        fs::remove(fs::path(dir) / f, ec);
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(dir + ": cannot create the folder (" + ec.message() + ")");
}

RunResult runExperiment(const ExperimentConfig& config, const RunOptions& options) {
  const auto wall0 = Clock::now();
  StageTimes times;
  RunResult result;
  prepareRunFolder(options.out_dir, options.force);
  const std::string dir = options.out_dir + "/";

  // Start-up: scene, ground truth, map, vehicle, planner.
  std::vector<std::string> warnings;
  const Scene scene = [&] {
    StageTimer timer(times.load);
    return loadScene(config.scene, ".", &warnings);
  }();
  if (options.progress)
    for (const auto& w : warnings) *options.progress << "mmexplore: warning: " << w << "\n";
  checkRunResources(config, scene);  // every large allocation below, the start pose
  VoxelMap map(config.map, scene.boundsMin(), scene.boundsMax());
  GroundTruthTracker tracker(
      voxelizeSurface(map.geometry(), scene.mesh().vertices, scene.mesh().indices,
                      scene.mesh().temperature, scene.mesh().source),
      config.metrics);
  const CameraSimulator tof(config.sensors.tof, SensorKind::kDepth);
  const CameraSimulator thermal(config.sensors.thermal, SensorKind::kThermal);
  const ExplorationPlanner planner(config);

  const QuadrotorConfig& vc = config.vehicle;
  const double dt = 1.0 / vc.physics_rate_hz;
  const auto steps_per_frame =
      static_cast<std::int64_t>(std::llround(vc.physics_rate_hz / config.sensors.tof.rate_hz));
  const auto steps_per_row =
      std::max<std::int64_t>(1, std::llround(vc.physics_rate_hz / config.run.trajectory_rate_hz));
  const auto total_steps =
      static_cast<std::int64_t>(std::llround(config.run.duration * vc.physics_rate_hz));
  if (std::abs(steps_per_frame * config.sensors.tof.rate_hz - vc.physics_rate_hz) >
      1e-6 * vc.physics_rate_hz) {
    throw ConfigError(
        {"vehicle.physics_rate_hz: must be a whole multiple of sensors.tof.rate_hz (" +
         fmt(config.sensors.tof.rate_hz, 3) + " Hz)"});
  }
  const Vec3 contact_axes(vc.collision_radius, vc.collision_radius, vc.collision_half_height);
  const auto seed = static_cast<std::uint64_t>(config.run.seed);
  const bool noise = config.sensors.noise;
  const StartPose start =
      chooseStart(config, scene, planner.checker().semiAxes(), map.geometry().resolution);
  Quadrotor quad(vc, Quadrotor(vc).hoverState(start.position, start.yaw));
  const SE3Controller controller(vc, config.controller);
  // The take-off volume is known to be empty (checked against the mesh with a cell's
  // diagonal to spare): its cells are free, so that the vehicle can set off.
  const Vec3 takeoff = takeoffVolume(config, scene, start.position, planner.checker().semiAxes(),
                                     map.geometry().resolution);
  map.markFree(start.position, takeoff, VoxelMap::FreeCells::kOverlapping);
  // Frontiers and thermal targets of the global moves, kept from each update's changes.
  const bool global = config.global.enabled;
  FrontierTracker frontiers(config.global.target_variance);
  if (global) frontiers.update(map);

  // Outputs, streamed to temporary names and renamed at the end.
  AtomicFile entropy_csv(dir + "entropy.csv");
  AtomicFile trajectory_csv(dir + "trajectory.csv");
  AtomicFile plans_csv(dir + "plans.csv");
  AtomicFile global_csv(dir + "global.csv");
  global_csv.stream() << "t,kind,target_x,target_y,target_z,target_cells,viewpoint_x,viewpoint_y,"
                         "viewpoint_z,gain,travel_time,path_length,duration,targets,reachable\n";
  entropy_csv.stream() << "t,frame,spatial_entropy,thermal_entropy,spatial_gain,thermal_gain,"
                          "surface_coverage,thermal_coverage,thermal_rmse,sources_found\n";
  trajectory_csv.stream() << "t,x,y,z,yaw,vx,vy,vz,yaw_rate,roll,pitch\n";
  plans_csv.stream() << "t,mode,candidates,feasible,moves,chosen,hover,start_depth,gain_spatial,"
                        "gain_thermal_mi,gain_m_z_given_o,gain_m_o_given_z,gain_total,duration,"
                        "rate,wall_ms\n";
  MapRecorder map_recorder(map, config.run.record_map_every, dir + "map_changes.bin");
  const double h0_spatial = map.spatialEntropy();
  const double h0_thermal = map.thermalEntropy();

  // The reference the controller follows: a piece of trajectory from t_ref0 on.
  Trajectory reference;
  double t_ref0 = 0.0;
  double next_plan_t = 0.0;
  bool replan_now = false;
  FlatState plan_start;
  plan_start.p = start.position;
  plan_start.yaw = start.yaw;
  PilotState pilot;
  SafetyStats safety;
  bool stuck = false;                        // the last plan had no feasible translation
  bool braking = false;                      // flying an emergency stop
  bool escaping = false;                     // flying a recovery's escape path
  FlightMode flying = FlightMode::kLocal;    // the mode of the last plan
  double mode_seconds[5] = {0, 0, 0, 0, 0};  // per FlightMode
  double path_length = 0.0;
  double all_found_t = NAN;
  std::int64_t frame = 0;
  std::string crash_reason;
  double t = 0.0;
  // Clearance of the true ellipsoid to the mesh, at 100 Hz (1 cm of flight at most between
  // two), up to 0.5 m.
  constexpr double kClearanceCap = 0.5;
  const std::int64_t safety_every =
      std::max<std::int64_t>(1, std::llround(vc.physics_rate_hz / 100));
  // Progress: every simulated second on a terminal, every simulated minute in a log.
  const std::int64_t progress_every = std::max<std::int64_t>(
      1, std::llround(vc.physics_rate_hz * (options.progress_in_place ? 1.0 : 60.0)));

  for (std::int64_t k = 0; k <= total_steps; ++k) {
    t = k * dt;
    // Both cameras from the true pose; then the map and the metrics.
    if (k % steps_per_frame == 0) {
      const Isometry3 T_world_body = bodyPose(quad.state());
      CameraFrame depth, heat;
      {
        StageTimer timer(times.sensors);
        depth = tof.render(scene, T_world_body, frame, t, seed, noise);
        heat = thermal.render(scene, T_world_body, frame, t, seed, noise);
      }
      {
        StageTimer timer(times.map);
        map.integrate(depth, &heat);
        if (global) frontiers.update(map);
        // The cells wholly inside the vehicle's true volume are empty: nothing touched it.
        if (config.run.mark_vehicle_free) {
          map.markFree(T_world_body.translation(), contact_axes);
          if (global) frontiers.update(map);
        }
        map_recorder.sample(map, t);
      }
      // The motion flown now must stay clear on the new map; if not, replan at once.
      if (!reference.empty()) {
        StageTimer timer(times.planning);
        if (!planner.committedClear(map, reference, t - t_ref0, escaping)) replan_now = true;
      }
      StageTimer timer(times.metrics);
      const MapMetrics& m = tracker.update(map, t);
      int found = 0;
      for (double ft : m.source_first_observed) found += !std::isnan(ft);
      if (std::isnan(all_found_t) && found > 0 &&
          found == static_cast<int>(m.source_first_observed.size()))
        all_found_t = t;
      const double hs = map.spatialEntropy(), ht = map.thermalEntropy();
      entropy_csv.stream() << fmt(t, 3) << ',' << frame << ',' << fmt(hs, 4) << ',' << fmt(ht, 4)
                           << ',' << fmt(h0_spatial - hs, 4) << ',' << fmt(h0_thermal - ht, 4)
                           << ',' << fmt(m.surface_coverage) << ',' << fmt(m.thermal_coverage)
                           << ',' << fmt(m.thermal_rmse) << ',' << found << '\n';
      ++frame;
      if (options.interrupt && options.interrupt->load()) {
        result.interrupted = true;
        break;
      }
    }
    if (k == total_steps) break;

    // Receding horizon: replan every replan_period (at the latest where the first primitive
    // ends), or at once when the committed motion got blocked, from the reference state then.
    if (reference.empty() || replan_now || t >= next_plan_t - 1e-9) {
      if (!reference.empty()) plan_start = reference.sample(t - t_ref0);
      StageTimer timer(times.planning);
      const auto w0 = Clock::now();
      PlanOutcome plan = planner.plan(map, global ? &frontiers : nullptr, plan_start, t, pilot);
      if (plan.keep_reference && !planner.committedClear(map, reference, t - t_ref0, escaping)) {
        // The global move got blocked: end it, fall back below, retry a global move next.
        plan.keep_reference = false;
        plan.mode = FlightMode::kFallback;
        pilot.global_active = false;
        pilot.dry_plans = config.global.dry_plans;
      }
      if (plan.keep_reference) {
        next_plan_t = t + config.planner.replan_period;
      } else if (!plan.committed.empty()) {
        braking = false;
        escaping = plan.escape;
        reference = plan.committed;
        t_ref0 = t;
        // An escape is flown to its end (it is re-checked every frame all the same); a global
        // move is re-examined every replan period (the local planner may take over).
        if (escaping)
          next_plan_t = t + reference.duration() - 0.5 * config.lattice.hover_duration;
        else if (plan.mode == FlightMode::kGlobal)
          next_plan_t = t + config.planner.replan_period;
        else
          next_plan_t =
              t + std::min(config.planner.replan_period, reference.pieces().front().duration);

      } else if (!reference.empty() &&
                 planner.committedClear(map, reference, t - t_ref0, escaping)) {
        // Nothing feasible: the committed motion, still clear, goes on.
        plan.mode = FlightMode::kFallback;
        ++safety.fallbacks;
        next_plan_t = t + config.planner.replan_period;
      } else {
        // Nothing feasible and the committed motion is blocked: brake as hard as the limits
        // allow, once (braking again from the braking state would never end), replanning
        // each frame until a candidate is feasible again.
        plan.mode = FlightMode::kEmergency;
        if (!braking) {
          ++safety.emergencies;
          escaping = false;
          reference = Trajectory({plan.stop_now});
          t_ref0 = t;
          braking = true;
        }
        next_plan_t = t + config.planner.replan_period;
      }
      replan_now = false;
      stuck = plan.moves == 0 && !plan.escape && plan.mode != FlightMode::kGlobal;
      flying = plan.mode;
      const double wall_ms = 1e3 * secondsSince(w0);
      ++result.plans;
      plans_csv.stream() << fmt(t, 3) << ',' << flightModeName(plan.mode) << ',' << plan.candidates
                         << ',' << plan.feasible << ',' << plan.moves << ',' << plan.chosen << ','
                         << (plan.hover ? 1 : 0) << ',' << fmt(plan.start_depth, 4) << ','
                         << fmt(plan.gain.occupancy) << ',' << fmt(plan.gain.thermal_mi) << ','
                         << fmt(plan.gain.m_z_given_o) << ',' << fmt(plan.gain.m_o_given_z) << ','
                         << fmt(plan.gain_total) << ',' << fmt(plan.duration, 4) << ','
                         << fmt(plan.rate) << ',' << fmt(wall_ms, 3) << '\n';
      if (plan.global_tried) {
        // Every search for a global move, found or not (kind "none": no target worth it).
        const GlobalPlan& g = plan.global;
        const char* kind = !g.found                                   ? "none"
                           : g.target.kind == TargetCluster::kThermal ? "thermal"
                                                                      : "frontier";
        global_csv.stream() << fmt(t, 3) << ',' << kind << ',' << fmt(g.target.centroid.x(), 3)
                            << ',' << fmt(g.target.centroid.y(), 3) << ','
                            << fmt(g.target.centroid.z(), 3) << ',' << g.target.cells << ','
                            << fmt(g.viewpoint.x(), 3) << ',' << fmt(g.viewpoint.y(), 3) << ','
                            << fmt(g.viewpoint.z(), 3) << ',' << fmt(g.gain, 3) << ','
                            << fmt(g.travel_time, 3) << ',' << fmt(g.path_length, 3) << ','
                            << fmt(g.trajectory.duration(), 3) << ',' << g.targets << ','
                            << g.reachable << '\n';
      }
    }

    // Physics: track the reference, integrate one fixed step, check contact with the mesh.
    {
      StageTimer timer(times.physics);
      const FlatState ref = reference.sample(t - t_ref0);
      const Vec3 p_before = quad.state().p;
      quad.step(controller.compute(quad.state(), ref), dt);
      const QuadState& s = quad.state();
      mode_seconds[static_cast<int>(flying)] += dt;
      path_length += (s.p - p_before).norm();
      if (k % steps_per_row == 0) {
        // Roll and pitch of R = Rz(yaw) Ry(pitch) Rx(roll), from its last row.
        const Mat3 R = s.R_world_body();
        const double roll = std::atan2(R(2, 1), R(2, 2));
        const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
        // Euler yaw rate from the body rates (ZYX kinematics).
        const Vec3& w = s.omega_body;
        const double yaw_rate = (w.y() * std::sin(roll) + w.z() * std::cos(roll)) / std::cos(pitch);
        trajectory_csv.stream() << fmt(t, 3) << ',' << fmt(s.p.x()) << ',' << fmt(s.p.y()) << ','
                                << fmt(s.p.z()) << ',' << fmt(s.yaw()) << ',' << fmt(s.v.x()) << ','
                                << fmt(s.v.y()) << ',' << fmt(s.v.z()) << ',' << fmt(yaw_rate)
                                << ',' << fmt(roll) << ',' << fmt(pitch) << '\n';
      }
      if (stuck) {
        safety.pinned_seconds += dt;
        safety.pinned_stretch += dt;
        safety.longest_pinned = std::max(safety.longest_pinned, safety.pinned_stretch);
      } else {
        safety.pinned_stretch = 0.0;
      }
      // Only the running minimum is reported: a sample whose ellipsoid, inflated by that
      // minimum, touches nothing cannot lower it (one point query instead of a bisection).
      if (k % safety_every == 0) {
        const double bound = std::min(safety.min_clearance, kClearanceCap);
        if (scene.touchesEllipsoid(s.p, contact_axes + Vec3::Constant(bound)))
          safety.min_clearance =
              std::min(safety.min_clearance, scene.ellipsoidClearance(s.p, contact_axes, bound));
      }
      if (!result.crashed && scene.touchesEllipsoid(s.p, contact_axes)) {
        result.crashed = true;
        crash_reason = "contact with the mesh at t = " + fmt(t + dt, 3) + " s, position (" +
                       fmt(s.p.x(), 3) + ", " + fmt(s.p.y(), 3) + ", " + fmt(s.p.z(), 3) + ")";
        if (options.progress) *options.progress << "\nmmexplore: crash: " << crash_reason << "\n";
        if (config.run.on_crash == RunConfig::OnCrash::kEnd) {
          t += dt;
          break;
        }
        // Stop and hover where the vehicle is.
        reference = Trajectory({PolyPiece::constant(s.p, s.yaw(), config.run.duration)});
        t_ref0 = t;
      }
    }

    if (options.progress && !options.quiet && k % progress_every == 0) {
      const double wall = secondsSince(wall0);
      std::ostringstream line;
      line << "t " << fmt(t, 1) << "/" << fmt(config.run.duration, 0) << " s  x"
           << fmt(wall > 0 ? t / wall : 0.0, 1) << " realtime  H_spatial "
           << fmt(map.spatialEntropy(), 0) << "  H_thermal " << fmt(map.thermalEntropy(), 0)
           << "  plans " << result.plans;
      *options.progress << (options.progress_in_place ? "\r" : "") << line.str()
                        << (options.progress_in_place ? "" : "\n") << std::flush;
    }
  }
  if (options.progress && options.progress_in_place && !options.quiet) *options.progress << "\n";

  result.sim_seconds = t;
  result.frames = frame;
  result.complete =
      !result.interrupted && !(result.crashed && config.run.on_crash == RunConfig::OnCrash::kEnd);

  // Files: the CSVs, the map, then the summary that marks the run as finished.
  {
    StageTimer timer(times.output);
    entropy_csv.commit();
    trajectory_csv.commit();
    plans_csv.commit();
    global_csv.commit();
    AtomicFile ply(dir + "map.ply", true);
    writePly(map, ply.stream());
    ply.commit();
    if (config.run.write_octomap) {
      AtomicFile bt(dir + "map.bt", true);
      writeOctomapBinary(map, bt.stream());
      bt.commit();
    }
    map_recorder.commit(map, t);
  }
  result.wall_seconds = secondsSince(wall0);

  nlohmann::json j;
  j["version"] = versionString();
  j["git"] = gitRevision();
  j["strategy"] = strategyName(planner.strategy());
  j["seed"] = config.run.seed;
  j["complete"] = result.complete;
  j["interrupted"] = result.interrupted;
  j["crashed"] = result.crashed;
  if (result.crashed) j["crash"] = crash_reason;
  j["sim_seconds"] = result.sim_seconds;
  j["wall_seconds"] = result.wall_seconds;
  j["realtime_factor"] = result.wall_seconds > 0 ? result.sim_seconds / result.wall_seconds : 0.0;
  j["frames"] = result.frames;
  j["plans"] = result.plans;
  j["start"] = {{"position", {start.position.x(), start.position.y(), start.position.z()}},
                {"yaw_deg", start.yaw / kDegToRad},
                {"clear_volume", {takeoff.x(), takeoff.y(), takeoff.z()}}};
  j["min_clearance"] = std::min(safety.min_clearance, kClearanceCap);  // capped at 0.5 m
  j["recoveries"] = pilot.recoveries;
  j["fallbacks"] = safety.fallbacks;
  j["emergency_stops"] = safety.emergencies;
  j["pinned_seconds"] = safety.pinned_seconds;
  j["longest_pinned_seconds"] = safety.longest_pinned;
  j["global_moves"] = pilot.global_moves;
  j["global_failures"] = pilot.global_failures;
  j["global_handbacks"] = pilot.global_handbacks;
  j["targets_given_up"] = pilot.given_up.size();
  j["path_length"] = path_length;
  j["all_found_t"] = std::isnan(all_found_t) ? nlohmann::json() : nlohmann::json(all_found_t);
  nlohmann::json modes;
  for (int m = 0; m < 5; ++m) modes[flightModeName(static_cast<FlightMode>(m))] = mode_seconds[m];
  j["mode_seconds"] = modes;
  j["stage_seconds"] = {{"load", times.load},         {"sensors", times.sensors},
                        {"map", times.map},           {"metrics", times.metrics},
                        {"planning", times.planning}, {"physics", times.physics},
                        {"output", times.output}};
  const MapMetrics& m = tracker.metrics();
  j["final"] = {{"spatial_entropy", map.spatialEntropy()},
                {"thermal_entropy", map.thermalEntropy()},
                {"spatial_gain", h0_spatial - map.spatialEntropy()},
                {"thermal_gain", h0_thermal - map.thermalEntropy()},
                {"surface_coverage", m.surface_coverage},
                {"thermal_coverage", m.thermal_coverage},
                {"thermal_rmse",
                 std::isnan(m.thermal_rmse) ? nlohmann::json() : nlohmann::json(m.thermal_rmse)}};
  nlohmann::json sources = nlohmann::json::array();
  for (std::size_t i = 0; i < scene.sources().size(); ++i) {
    const SourceInfo& s = scene.sources()[i];
    const double first = i < m.source_first_observed.size() ? m.source_first_observed[i] : NAN;
    sources.push_back(
        {{"name", s.name},
         {"kind", s.kind},
         {"position", {s.position.x(), s.position.y(), s.position.z()}},
         {"cells",
          i < tracker.truth().source_cells.size() ? tracker.truth().source_cells[i].size() : 0},
         {"first_found_t", std::isnan(first) ? nlohmann::json() : nlohmann::json(first)}});
  }
  j["sources"] = sources;
  j["scene"] = {
      {"mesh", config.scene.mesh},
      {"triangles", scene.mesh().numTriangles()},
      {"bounds_min", {scene.boundsMin().x(), scene.boundsMin().y(), scene.boundsMin().z()}},
      {"bounds_max", {scene.boundsMax().x(), scene.boundsMax().y(), scene.boundsMax().z()}}};
  j["warnings"] = warnings;
  j["config"] = nlohmann::json::parse(configToJson(config));
  writeFileAtomic(dir + "summary.json", j.dump(2) + "\n");
  return result;
}

}  // namespace mmx
