#include "mmx/experiment/runner.hpp"

#include <omp.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "mmx/common/random.hpp"
#include "mmx/dynamics/controller.hpp"
#include "mmx/dynamics/quadrotor.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/map_recorder.hpp"  // viewers: run.record_map_every
#include "mmx/experiment/planning_step.hpp"
#include "mmx/experiment/resources.hpp"
#include "mmx/experiment/thread_tuner.hpp"
#include "mmx/map/ground_truth.hpp"
#include "mmx/map/octomap_export.hpp"  // viewers: run.write_octomap
#include "mmx/map/ply.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/lattice.hpp"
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

// A metric that is NaN until defined, as JSON: null until then.
nlohmann::json orNull(double x) { return std::isnan(x) ? nlohmann::json() : nlohmann::json(x); }

Isometry3 bodyPose(const QuadState& s) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = s.R_world_body();
  T.translation() = s.p;
  return T;
}

/// Safety events of a run, for summary.json.
struct SafetyStats {
  double min_clearance = std::numeric_limits<double>::infinity();     // m, true ellipsoid to mesh
  double min_clearance_t = std::numeric_limits<double>::quiet_NaN();  // s, when (NaN: > cap)
  Vec3 min_clearance_at = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());  // where
  double pinned_seconds = 0.0;        // time after plans with no feasible translation
  double pinned_stretch = 0.0;        // the current run of such time
  double longest_pinned = 0.0;        // the longest run of such time
  double max_tracking_error = 0.0;    // m, largest distance of the vehicle from its reference
  double max_tracking_error_t = 0.0;  // s, when
  int fallbacks = 0;                  // plans that found nothing and kept the committed motion
  int fallback_episodes = 0;          // runs of consecutive such plans
  // Emergency stops: nothing feasible, the committed motion blocked and no stop clear; and
  // the plans that found nothing feasible, the committed motion blocked, but a stop clear.
  int emergencies = 0;
  int checked_stops = 0;
  int checked_stops_no_nearer = 0;  // of them, from within keep_margin (Margin::kNoNearer)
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

// The vehicle's ellipsoid as every translation is checked (FeasibilityChecker::semiAxes).
Vec3 inflatedAxes(const ExperimentConfig& config) {
  const QuadrotorConfig& v = config.vehicle;
  return FeasibilityChecker(config.feasibility,
                            Vec3(v.collision_radius, v.collision_radius, v.collision_half_height))
      .semiAxes();
}

// The map over the extent map.extent names: the scene's bounds (ground truth), the box of
// the config, or a box of map.size centred on the take-off position. A box must hold the
// take-off pose with the inflated vehicle and a cell to spare.
VoxelMap makeMap(const ExperimentConfig& config, const Scene& scene, const Vec3& start) {
  const MapConfig& c = config.map;
  switch (c.extent) {
    case MapExtent::kScene:
      return VoxelMap(c, scene.boundsMin(), scene.boundsMax());
    case MapExtent::kAroundStart:
      return VoxelMap(c, start - 0.5 * c.size, start + 0.5 * c.size);
    case MapExtent::kBox:
      break;
  }
  const Vec3 reach = inflatedAxes(config) + Vec3::Constant(c.resolution);
  if (!((start - reach).array() >= c.bounds_min.array()).all() ||
      !((start + reach).array() <= c.bounds_max.array()).all())
    throw ConfigError({"map.bounds_min, map.bounds_max: the box [" + fmt(c.bounds_min.x(), 3) +
                       ", " + fmt(c.bounds_min.y(), 3) + ", " + fmt(c.bounds_min.z(), 3) +
                       "] .. [" + fmt(c.bounds_max.x(), 3) + ", " + fmt(c.bounds_max.y(), 3) +
                       ", " + fmt(c.bounds_max.z(), 3) + "] does not hold the take-off pose (" +
                       fmt(start.x(), 3) + ", " + fmt(start.y(), 3) + ", " + fmt(start.z(), 3) +
                       ") with the inflated vehicle and one cell around it"});
  return VoxelMap(c, c.bounds_min, c.bounds_max);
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

namespace {

// One run as a loop of named stages (DESIGN.md "Modes in the run loop"):
//   sense -> integrate -> record -> plan (in the current mode) -> fly
// Each stage is a member function over the run's state below; runExperiment() is the loop.
class Run {
 public:
  Run(const ExperimentConfig& config, const RunOptions& options);

  std::int64_t totalSteps() const { return total_steps_; }
  bool frameDue(std::int64_t k) const { return k % steps_per_frame_ == 0; }
  bool planDue(double t) const {
    return reference_.empty() || replan_now_ || t >= next_plan_t_ - 1e-9;
  }

  void sense(double t);      // both cameras from the true pose
  void integrate(double t);  // the map, the frontiers, and the re-check of the committed motion
  void record(double t);     // the ground-truth metrics and the entropy row
  void plan(double t);       // receding horizon in the current mode
  bool fly(std::int64_t k, double t);  // one physics step; false: the run ends (crash)
  void progress(std::int64_t k, double t) const;
  bool interrupted() const { return options_.interrupt && options_.interrupt->load(); }
  RunResult finish(double t, bool interrupted);

 private:
  void writeGlobalRow(double t, const PlanOutcome& plan);
  // The gentlest of the lattice's stop-and-hover and the emergency stop from `from` that is
  // clear by keep_margin on this map, made the reference; false if neither is.
  bool checkedStop(const FlatState& from);
  void closePlanRow(double t);
  void writeSummary();

  const ExperimentConfig& config_;
  const RunOptions& options_;
  const Clock::time_point wall0_ = Clock::now();
  StageTimes times_;
  RunResult result_;
  std::string dir_;
  std::vector<std::string> warnings_;

  // The world, the vehicle and what it knows.
  Scene scene_;
  StartPose start_;
  VoxelMap map_;
  GroundTruthTracker tracker_;
  CameraSimulator tof_, thermal_;
  ExplorationPlanner planner_;
  SE3Controller controller_;
  Vec3 takeoff_;
  Quadrotor quad_;
  FrontierTracker frontiers_;
  InspectionTracker inspection_;
  bool global_;
  bool inspect_;                               // global.inspect_sectors > 0
  Isometry3 T_sense_ = Isometry3::Identity();  // the body pose the last frame was taken from

  // Step counts and fixed quantities.
  double dt_;
  std::int64_t steps_per_frame_, steps_per_row_, total_steps_, safety_every_, progress_every_;
  Vec3 contact_axes_;
  double h0_spatial_, h0_thermal_;

  // Outputs, streamed to temporary names and renamed at the end.
  AtomicFile entropy_csv_, trajectory_csv_, plans_csv_, global_csv_;
  // The last plan's row, written when the next plan replaces it (or the run ends): its
  // realised gain is known only then.
  struct PendingPlan {
    std::string row;  // the columns known at planning time, without the line end
    double t = 0.0;
    double spatial_entropy = 0.0, thermal_entropy = 0.0;  // of the map planned on (bits)
    bool flown = false;  // `views` belong to the motion flown (a lattice candidate taken)
    std::vector<ViewCredit> views;
  };
  std::optional<PendingPlan> pending_plan_;
  std::optional<MapRecorder> map_recorder_;  // from the map after take-off

  // The frame of this step.
  std::int64_t frame_ = 0;
  CameraFrame depth_, heat_;

  // The reference the controller follows: a piece of trajectory from t_ref0 on.
  Trajectory reference_;
  double t_ref0_ = 0.0;
  double next_plan_t_ = 0.0;
  bool replan_now_ = false;
  PilotState pilot_;
  bool stuck_ = false;                        // the last plan had no feasible translation
  bool braking_ = false;                      // flying an emergency stop
  bool stop_no_nearer_ = false;               // flying a stop checked by Margin::kNoNearer
  bool escaping_ = false;                     // flying a recovery's escape path
  FlightMode flying_ = FlightMode::kLocal;    // the mode of the last plan
  double mode_seconds_[5] = {0, 0, 0, 0, 0};  // per FlightMode
  int mode_switches_ = 0;

  // Threads of the planning steps: one or all, whichever is faster on this machine now. A
  // probe runs half its steps on one thread, so it comes every ~2 s of wall time (100 timed
  // planning steps, 400 map updates of ~1 ms): soon enough for a machine whose load changes,
  // rarely enough that an idle one loses ~2 % to it.
  ThreadTuner planning_threads_{omp_get_max_threads(), 100};
  // And of the map updates (map.threads caps them).
  ThreadTuner map_threads_{config_.map.threads == 0 ? omp_get_max_threads() : config_.map.threads,
                           400};

  // Safety and search metrics.
  SafetyStats safety_;
  std::string crash_reason_;
  double path_length_ = 0.0;
  double all_found_t_ = NAN;
  // Surface cells the map holds clear for flight: most at a sample (every kClearCellsEvery
  // frames) and at the end.
  std::int64_t clear_surface_max_ = 0;
  static constexpr std::int64_t kClearCellsEvery = 25;
  static constexpr double kClearanceCap = 0.5;  // m: min_clearance is reported up to this
};

Scene loadTimed(const ExperimentConfig& config, StageTimes& times,
                std::vector<std::string>& warnings) {
  StageTimer timer(times.load);
  return loadScene(config.scene, ".", &warnings);
}

std::int64_t stepsPerFrame(const ExperimentConfig& config) {
  const double rate = config.vehicle.physics_rate_hz;
  const auto n = static_cast<std::int64_t>(std::llround(rate / config.sensors.tof.rate_hz));
  if (std::abs(n * config.sensors.tof.rate_hz - rate) > 1e-6 * rate)
    throw ConfigError(
        {"vehicle.physics_rate_hz: must be a whole multiple of sensors.tof.rate_hz (" +
         fmt(config.sensors.tof.rate_hz, 3) + " Hz)"});
  return n;
}

Run::Run(const ExperimentConfig& config, const RunOptions& options)
    : config_(config),
      options_(options),
      dir_((prepareRunFolder(options.out_dir, options.force), options.out_dir + "/")),
      scene_(loadTimed(config, times_, warnings_)),
      // checkRunResources (every large allocation below, the start pose) runs first.
      start_((checkRunResources(config, scene_),
              chooseStart(config, scene_, inflatedAxes(config), config.map.resolution))),
      map_(makeMap(config, scene_, start_.position)),
      tracker_(voxelizeSurface(map_.geometry(), scene_.mesh().vertices, scene_.mesh().indices,
                               scene_.mesh().temperature, scene_.mesh().source),
               config.metrics),
      tof_(config.sensors.tof, SensorKind::kDepth),
      thermal_(config.sensors.thermal, SensorKind::kThermal),
      planner_(config),
      controller_(config.vehicle, config.controller),
      takeoff_(takeoffVolume(config, scene_, start_.position, planner_.checker().semiAxes(),
                             map_.geometry().resolution)),
      quad_(config.vehicle, Quadrotor(config.vehicle).hoverState(start_.position, start_.yaw)),
      frontiers_(config.global.target_variance,
                 config.global.tracksWarm() ? config.global.warm_band[0] : 0.0,
                 config.global.tracksWarm() ? config.global.warm_band[1] : 0.0),
      inspection_(config.global.bin_size, config.global.inspect_min_cells,
                  config.global.inspect_hot_cells),
      global_(config.global.enabled),
      inspect_(config.global.enabled && config.global.inspect_sectors > 0),
      entropy_csv_(dir_ + "entropy.csv"),
      trajectory_csv_(dir_ + "trajectory.csv"),
      plans_csv_(dir_ + "plans.csv"),
      global_csv_(dir_ + "global.csv") {
  for (std::string& w : configWarnings(config)) warnings_.push_back(std::move(w));
  if (options.progress)
    for (const auto& w : warnings_) *options.progress << "mmexplore: warning: " << w << "\n";
  const QuadrotorConfig& vc = config.vehicle;
  dt_ = 1.0 / vc.physics_rate_hz;
  steps_per_frame_ = stepsPerFrame(config);
  steps_per_row_ =
      std::max<std::int64_t>(1, std::llround(vc.physics_rate_hz / config.run.trajectory_rate_hz));
  total_steps_ = static_cast<std::int64_t>(std::llround(config.run.duration * vc.physics_rate_hz));
  // Clearance of the true ellipsoid to the mesh at 100 Hz (1 cm of flight at most between
  // two samples); progress every simulated second on a terminal, every minute in a log.
  safety_every_ = std::max<std::int64_t>(1, std::llround(vc.physics_rate_hz / 100));
  progress_every_ = std::max<std::int64_t>(
      1, std::llround(vc.physics_rate_hz * (options.progress_in_place ? 1.0 : 60.0)));
  contact_axes_ = Vec3(vc.collision_radius, vc.collision_radius, vc.collision_half_height);

  // The take-off volume is known to be empty (checked against the mesh with a cell's
  // diagonal to spare): its cells are free, so that the vehicle can set off. Frontiers and
  // thermal targets of the global moves are kept from each update's changed cells.
  map_.markFree(start_.position, takeoff_, VoxelMap::FreeCells::kOverlapping);
  if (global_) frontiers_.update(map_);
  map_recorder_.emplace(map_, config.run.record_map_every, dir_ + "map_changes.bin");

  global_csv_.stream()
      << "t,kind,target_x,target_y,target_z,target_cells,viewpoint_x,viewpoint_y,"
         "viewpoint_z,gain,travel_time,path_length,duration,targets,reachable,outcome\n";
  entropy_csv_.stream() << "t,frame,spatial_entropy,thermal_entropy,spatial_gain,thermal_gain,"
                           "surface_coverage,thermal_coverage,thermal_rmse,sources_found,"
                           "thermal_within_2sigma,thermal_nees\n";
  trajectory_csv_.stream() << "t,x,y,z,yaw,vx,vy,vz,yaw_rate,roll,pitch\n";
  plans_csv_.stream() << "t,mode,candidates,feasible,moves,chosen,hover,start_depth,gain_spatial,"
                         "gain_thermal_mi,gain_m_z_given_o,gain_m_o_given_z,gain_total,duration,"
                         "rate,wall_ms,flown,predicted_spatial_flown,predicted_thermal_flown,"
                         "realised_spatial,realised_thermal\n";
  h0_spatial_ = map_.spatialEntropy();
  h0_thermal_ = map_.thermalEntropy();
}

void Run::sense(double t) {
  StageTimer timer(times_.sensors);
  const Isometry3 T_world_body = bodyPose(quad_.state());
  T_sense_ = T_world_body;
  const auto seed = static_cast<std::uint64_t>(config_.run.seed);
  depth_ = tof_.render(scene_, T_world_body, frame_, t, seed, config_.sensors.noise);
  heat_ = thermal_.render(scene_, T_world_body, frame_, t, seed, config_.sensors.noise);
}

void Run::integrate(double t) {
  {
    StageTimer timer(times_.map);
    // Incremental consumers take in each update's changed cells.
    map_.setThreads(map_threads_.next());
    const auto w0 = Clock::now();
    map_.integrate(depth_, &heat_);
    map_threads_.report(secondsSince(w0));
    if (global_) frontiers_.update(map_);
    if (inspect_)
      inspection_.update(map_, frontiers_.warmCells(), frontiers_.hotCells(), T_sense_,
                         planner_.viewGain());
    tracker_.absorb(map_);
    // The cells wholly inside the vehicle's true volume are empty: nothing touched it.
    if (config_.run.mark_vehicle_free) {
      map_.markFree(quad_.state().p, contact_axes_);
      if (global_) frontiers_.update(map_);
      tracker_.absorb(map_);
    }
    map_recorder_->sample(map_, t);
  }
  // The motion flown now must stay clear on the new map; if not, replan at once.
  if (!reference_.empty()) {
    StageTimer timer(times_.planning);
    if (!planner_.committedClear(map_, reference_, t - t_ref0_, escaping_)) replan_now_ = true;
  }
}

void Run::record(double t) {
  StageTimer timer(times_.metrics);
  const MapMetrics& m = tracker_.update(map_, t);
  int found = 0;
  for (double ft : m.source_first_observed) found += !std::isnan(ft);
  if (std::isnan(all_found_t_) && found > 0 &&
      found == static_cast<int>(m.source_first_observed.size()))
    all_found_t_ = t;
  const double hs = map_.spatialEntropy(), ht = map_.thermalEntropy();
  entropy_csv_.stream() << fmt(t, 3) << ',' << frame_ << ',' << fmt(hs, 4) << ',' << fmt(ht, 4)
                        << ',' << fmt(h0_spatial_ - hs, 4) << ',' << fmt(h0_thermal_ - ht, 4) << ','
                        << fmt(m.surface_coverage) << ',' << fmt(m.thermal_coverage) << ','
                        << fmt(m.thermal_rmse) << ',' << found << ','
                        << fmt(m.thermal_within_2sigma) << ',' << fmt(m.thermal_nees) << '\n';
  if (frame_ % kClearCellsEvery == 0)
    clear_surface_max_ =
        std::max(clear_surface_max_, surfaceCellsClearForFlight(tracker_.truth(), map_));
  ++frame_;
}

void Run::plan(double t) {
  // Receding horizon: replan every replan_period (at the latest where the first primitive
  // ends), or at once when the committed motion got blocked, from the reference state then.
  FlatState plan_start;
  plan_start.p = start_.position;
  plan_start.yaw = start_.yaw;
  if (!reference_.empty()) plan_start = reference_.sample(t - t_ref0_);
  StageTimer timer(times_.planning);
  closePlanRow(t);
  const auto w0 = Clock::now();
  omp_set_num_threads(planning_threads_.next());
  // A global move at cruise and clear on this map goes on without a local plan: none could
  // take over (ExplorationPlanner::handbackPossible) and none is needed as a fallback.
  const bool fast_global = global_ && pilot_.global_active && t < pilot_.global_end_t - 1e-9 &&
                           !planner_.handbackPossible(plan_start);
  // Whether the motion flown is still clear on this map, checked once (planning leaves the map
  // as it is) for a global move: the planner scores its local plan at full stride when it
  // will be needed as the move's replacement.
  const bool reference_clear = !pilot_.global_active || reference_.empty() ||
                               planner_.committedClear(map_, reference_, t - t_ref0_, escaping_);
  pilot_.global_blocked = !reference_clear;
  const bool cruising = fast_global && reference_clear;
  PlanOutcome plan;
  if (cruising) {
    plan.mode = FlightMode::kGlobal;
    plan.keep_reference = true;
  } else {
    plan = planner_.plan(map_, global_ ? &frontiers_ : nullptr, plan_start, t, pilot_,
                         inspect_ ? &inspection_ : nullptr);
    // Timed per view scored (steps differ 30-fold in work: a few feasible candidates or 180);
    // a step that also searched for a global move (a serial Dijkstra) or scored nothing says
    // nothing about the threads and is left out.
    if (plan.views_scored > 0 && !plan.global_tried)
      planning_threads_.report(secondsSince(w0), static_cast<double>(plan.views_scored));
  }
  const double replan_period = config_.planner.replan_period;
  // (reference_clear was checked before planning, on the same map.)
  if (plan.keep_reference && !cruising && !reference_clear) {
    // The global move got blocked: end it, take this step's local plan (or fall back below),
    // and look for a global move again at the next plan.
    plan.keep_reference = false;
    plan.mode = plan.committed.empty() ? FlightMode::kFallback
                : plan.escape          ? FlightMode::kRecovery
                                       : FlightMode::kLocal;
    pilot_.global_active = false;
    pilot_.dry_plans = config_.global.dry_plans;
  }
  bool flown = false;
  if (plan.keep_reference) {
    next_plan_t_ = t + replan_period;  // the global move goes on
  } else if (!plan.committed.empty()) {
    flown = plan.chosen >= 0;  // a lattice candidate, not an escape or a global move
    braking_ = false;
    stop_no_nearer_ = false;
    escaping_ = plan.escape;
    reference_ = plan.committed;
    t_ref0_ = t;
    // An escape is flown to its end (it is re-checked every frame all the same); a global
    // move is re-examined every replan period (the local planner may take over).
    if (escaping_)
      next_plan_t_ = t + reference_.duration() - 0.5 * config_.lattice.hover_duration;
    else if (plan.mode == FlightMode::kGlobal)
      next_plan_t_ = t + replan_period;
    else
      next_plan_t_ = t + std::min(replan_period, reference_.pieces().front().duration);
  } else if (!reference_.empty() &&
             planner_.committedClear(map_, reference_, t - t_ref0_, escaping_,
                                     stop_no_nearer_ ? Margin::kNoNearer : Margin::kKeep)) {
    // Nothing feasible: the committed motion, still clear by keep_margin, goes on (replanned
    // each frame while it has lost safety_margin, integrate()). In the sweeps, the cells that
    // ended committed motions were returns deep in cells beside the path, in the outer shell
    // of the margin: the motions kept 1-5 cm of safety_margin's 5 (README "Safe flight"). A
    // stop checked by kNoNearer goes on while it still comes no nearer (begun again each
    // frame, it would never come to rest, and recovery waits for rest).
    plan.mode = FlightMode::kFallback;
    ++safety_.fallbacks;
    safety_.fallback_episodes += flying_ != FlightMode::kFallback;
    next_plan_t_ = t + replan_period;
  } else if (!braking_ && checkedStop(plan_start)) {
    // Nothing feasible and the committed motion is blocked, but a stop from here is clear by
    // keep_margin (in the traced cases the block lay metres ahead on a global path through a
    // door, where no lattice candidate kept safety_margin): fly that stop, checked.
    plan.mode = FlightMode::kFallback;
    ++safety_.fallbacks;
    ++safety_.checked_stops;
    safety_.fallback_episodes += flying_ != FlightMode::kFallback;
    escaping_ = false;
    t_ref0_ = t;
    next_plan_t_ = t + replan_period;
  } else {
    // Nothing feasible, the committed motion blocked and no stop clear: brake as hard as the
    // limits allow and the vehicle can track (emergencyStopPiece), once (braking again from
    // the braking state would never end), replanning each frame until a candidate is feasible
    // again.
    plan.mode = FlightMode::kEmergency;
    if (!braking_) {
      ++safety_.emergencies;
      escaping_ = false;
      stop_no_nearer_ = false;
      reference_ = Trajectory({emergencyStopPiece(plan_start, config_.lattice.limits)});
      t_ref0_ = t;
      braking_ = true;
    }
    next_plan_t_ = t + replan_period;
  }
  replan_now_ = false;
  stuck_ = plan.moves == 0 && !plan.escape && plan.mode != FlightMode::kGlobal;
  mode_switches_ += plan.mode != flying_;
  flying_ = plan.mode;
  const double wall_ms = 1e3 * secondsSince(w0);
  ++result_.plans;
  std::ostringstream row;
  row << fmt(t, 3) << ',' << flightModeName(plan.mode) << ',' << plan.candidates << ','
      << plan.feasible << ',' << plan.moves << ',' << plan.chosen << ',' << (plan.hover ? 1 : 0)
      << ',' << fmt(plan.start_depth, 4) << ',' << fmt(plan.gain.occupancy) << ','
      << fmt(plan.gain.thermal_mi) << ',' << fmt(plan.gain.m_z_given_o) << ','
      << fmt(plan.gain.m_o_given_z) << ',' << fmt(plan.gain_total) << ',' << fmt(plan.duration, 4)
      << ',' << fmt(plan.rate) << ',' << fmt(wall_ms, 3);
  pending_plan_ = PendingPlan{
      row.str(), t, map_.spatialEntropy(), map_.thermalEntropy(), flown, std::move(plan.views)};
  if (plan.global_tried) writeGlobalRow(t, plan);
}

bool Run::checkedStop(const FlatState& from) {
  const LatticeConfig& lc = config_.lattice;
  // The lattice's stop, then the hardest one; clear by keep_margin, or else, from a state
  // already within keep_margin of a blocked cell (a return a turn in place revealed 0.35 m
  // away, in the traced case), coming no nearer to one: a stop cannot end far from where it
  // starts, and one that keeps its distance is checked, not a blind brake.
  const PolyPiece stops[2] = {stopAndHoverPiece(from, lc.limits, lc.hover_duration),
                              emergencyStopPiece(from, lc.limits)};
  for (const Margin margin : {Margin::kKeep, Margin::kNoNearer})
    for (const PolyPiece& stop : stops) {
      Trajectory t({stop});
      if (planner_.committedClear(map_, t, 0.0, false, margin)) {
        reference_ = std::move(t);
        stop_no_nearer_ = margin == Margin::kNoNearer;
        safety_.checked_stops_no_nearer += stop_no_nearer_;
        return true;
      }
    }
  return false;
}

void Run::closePlanRow(double t) {
  // The interval (t_plan, t] is what the plan was flown for: its frames are in the map now,
  // and its predicted part is that of the chosen candidate's views in it. Other motions
  // (global moves, escapes, fallbacks, stops) have no per-view prediction.
  if (!pending_plan_) return;
  const PendingPlan& p = *pending_plan_;
  const double flown = t - p.t;
  double spatial = NAN, thermal = NAN;
  if (p.flown) {
    spatial = thermal = 0.0;
    for (const ViewCredit& v : p.views) {
      if (v.t > flown + 1e-9) break;  // time order
      spatial += v.gain.occupancy;
      thermal += v.gain.thermal_mi + v.gain.m_z_given_o + v.gain.m_o_given_z;
    }
  }
  plans_csv_.stream() << p.row << ',' << fmt(flown, 3) << ',' << fmt(spatial) << ',' << fmt(thermal)
                      << ',' << fmt(p.spatial_entropy - map_.spatialEntropy()) << ','
                      << fmt(p.thermal_entropy - map_.thermalEntropy()) << '\n';
  pending_plan_.reset();
}

void Run::writeGlobalRow(double t, const PlanOutcome& plan) {
  // Every search for a global move, found or not (kind "none": no target worth it).
  const GlobalPlan& g = plan.global;
  const char* kind = !g.found                                   ? "none"
                     : g.target.inspect                         ? "inspect"
                     : g.target.kind == TargetCluster::kThermal ? "thermal"
                                                                : "frontier";
  global_csv_.stream() << fmt(t, 3) << ',' << kind << ',' << fmt(g.target.centroid.x(), 3) << ','
                       << fmt(g.target.centroid.y(), 3) << ',' << fmt(g.target.centroid.z(), 3)
                       << ',' << g.target.cells << ',' << fmt(g.viewpoint.x(), 3) << ','
                       << fmt(g.viewpoint.y(), 3) << ',' << fmt(g.viewpoint.z(), 3) << ','
                       << fmt(g.gain, 3) << ',' << fmt(g.travel_time, 3) << ','
                       << fmt(g.path_length, 3) << ',' << fmt(g.trajectory.duration(), 3) << ','
                       << g.targets << ',' << g.reachable << ','
                       << GlobalPlan::outcomeName(g.outcome) << '\n';
}

bool Run::fly(std::int64_t k, double t) {
  // Physics: track the reference, integrate one fixed step, check contact with the mesh.
  StageTimer timer(times_.physics);
  const FlatState ref = reference_.sample(t - t_ref0_);
  const Vec3 p_before = quad_.state().p;
  // The feasibility check assumes the vehicle within feasibility.tracking_bound of its
  // reference: measured here, not assumed.
  const double tracking_error = (p_before - ref.p).norm();
  if (tracking_error > safety_.max_tracking_error) {
    safety_.max_tracking_error = tracking_error;
    safety_.max_tracking_error_t = t;
  }
  quad_.step(controller_.compute(quad_.state(), ref), dt_);
  const QuadState& s = quad_.state();
  mode_seconds_[static_cast<int>(flying_)] += dt_;
  path_length_ += (s.p - p_before).norm();
  if (k % steps_per_row_ == 0) {
    // Roll and pitch of R = Rz(yaw) Ry(pitch) Rx(roll), from its last row.
    const Mat3 R = s.R_world_body();
    const double roll = std::atan2(R(2, 1), R(2, 2));
    const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
    // Euler yaw rate from the body rates (ZYX kinematics).
    const Vec3& w = s.omega_body;
    const double yaw_rate = (w.y() * std::sin(roll) + w.z() * std::cos(roll)) / std::cos(pitch);
    trajectory_csv_.stream() << fmt(t, 3) << ',' << fmt(s.p.x()) << ',' << fmt(s.p.y()) << ','
                             << fmt(s.p.z()) << ',' << fmt(s.yaw()) << ',' << fmt(s.v.x()) << ','
                             << fmt(s.v.y()) << ',' << fmt(s.v.z()) << ',' << fmt(yaw_rate) << ','
                             << fmt(roll) << ',' << fmt(pitch) << '\n';
  }
  if (stuck_) {
    safety_.pinned_seconds += dt_;
    safety_.pinned_stretch += dt_;
    safety_.longest_pinned = std::max(safety_.longest_pinned, safety_.pinned_stretch);
  } else {
    safety_.pinned_stretch = 0.0;
  }
  // Only the running minimum is reported: a sample whose ellipsoid, inflated by that
  // minimum, touches nothing cannot lower it (one point query instead of a bisection).
  if (k % safety_every_ == 0) {
    const double bound = std::min(safety_.min_clearance, kClearanceCap);
    if (scene_.touchesEllipsoid(s.p, contact_axes_ + Vec3::Constant(bound))) {
      const double clearance = scene_.ellipsoidClearance(s.p, contact_axes_, bound);
      if (clearance < safety_.min_clearance) {
        safety_.min_clearance = clearance;
        safety_.min_clearance_t = t + dt_;
        safety_.min_clearance_at = s.p;
      }
    }
  }
  if (!result_.crashed && scene_.touchesEllipsoid(s.p, contact_axes_)) {
    result_.crashed = true;
    crash_reason_ = "contact with the mesh at t = " + fmt(t + dt_, 3) + " s, position (" +
                    fmt(s.p.x(), 3) + ", " + fmt(s.p.y(), 3) + ", " + fmt(s.p.z(), 3) + ")";
    if (options_.progress) *options_.progress << "\nmmexplore: crash: " << crash_reason_ << "\n";
    if (config_.run.on_crash == RunConfig::OnCrash::kEnd) return false;
    // Stop and hover where the vehicle is.
    reference_ = Trajectory({PolyPiece::constant(s.p, s.yaw(), config_.run.duration)});
    t_ref0_ = t;
  }
  return true;
}

void Run::progress(std::int64_t k, double t) const {
  if (!options_.progress || options_.quiet || k % progress_every_ != 0) return;
  const double wall = secondsSince(wall0_);
  std::ostringstream line;
  line << "t " << fmt(t, 1) << "/" << fmt(config_.run.duration, 0) << " s  x"
       << fmt(wall > 0 ? t / wall : 0.0, 1) << " realtime  H_spatial "
       << fmt(map_.spatialEntropy(), 0) << "  H_thermal " << fmt(map_.thermalEntropy(), 0)
       << "  plans " << result_.plans;
  *options_.progress << (options_.progress_in_place ? "\r" : "") << line.str()
                     << (options_.progress_in_place ? "" : "\n") << std::flush;
}

RunResult Run::finish(double t, bool interrupted) {
  if (options_.progress && options_.progress_in_place && !options_.quiet)
    *options_.progress << "\n";
  result_.interrupted = interrupted;
  result_.sim_seconds = t;
  result_.frames = frame_;
  result_.complete = !result_.interrupted &&
                     !(result_.crashed && config_.run.on_crash == RunConfig::OnCrash::kEnd);
  // Files: the CSVs, the map, then the summary that marks the run as finished.
  {
    StageTimer timer(times_.output);
    entropy_csv_.commit();
    trajectory_csv_.commit();
    closePlanRow(t);
    plans_csv_.commit();
    global_csv_.commit();
    AtomicFile ply(dir_ + "map.ply", true);
    writePly(map_, ply.stream());
    ply.commit();
    if (config_.run.write_octomap) {
      AtomicFile bt(dir_ + "map.bt", true);
      writeOctomapBinary(map_, bt.stream());
      bt.commit();
    }
    map_recorder_->commit(map_, t);
  }
  result_.wall_seconds = secondsSince(wall0_);
  writeSummary();
  return result_;
}

void Run::writeSummary() {
  const RunResult& result = result_;
  nlohmann::json j;
  j["version"] = versionString();
  j["git"] = gitRevision();
  j["strategy"] = strategyName(planner_.strategy());
  j["seed"] = config_.run.seed;
  j["complete"] = result.complete;
  j["interrupted"] = result.interrupted;
  j["crashed"] = result.crashed;
  if (result.crashed) j["crash"] = crash_reason_;
  j["sim_seconds"] = result.sim_seconds;
  j["wall_seconds"] = result.wall_seconds;
  j["realtime_factor"] = result.wall_seconds > 0 ? result.sim_seconds / result.wall_seconds : 0.0;
  j["frames"] = result.frames;
  j["plans"] = result.plans;
  j["start"] = {{"position", {start_.position.x(), start_.position.y(), start_.position.z()}},
                {"yaw_deg", start_.yaw / kDegToRad},
                {"clear_volume", {takeoff_.x(), takeoff_.y(), takeoff_.z()}}};
  j["min_clearance"] = std::min(safety_.min_clearance, kClearanceCap);  // capped at 0.5 m
  j["min_clearance_t"] = orNull(safety_.min_clearance_t);
  j["min_clearance_position"] =
      std::isnan(safety_.min_clearance_t)
          ? nlohmann::json()
          : nlohmann::json({safety_.min_clearance_at.x(), safety_.min_clearance_at.y(),
                            safety_.min_clearance_at.z()});
  j["recoveries"] = pilot_.recoveries;
  j["fallbacks"] = safety_.fallbacks;
  j["fallback_episodes"] = safety_.fallback_episodes;
  j["max_tracking_error"] = safety_.max_tracking_error;
  j["max_tracking_error_t"] = safety_.max_tracking_error_t;
  j["emergency_stops"] = safety_.emergencies;
  j["checked_stops"] = safety_.checked_stops;
  j["checked_stops_no_nearer"] = safety_.checked_stops_no_nearer;
  j["pinned_seconds"] = safety_.pinned_seconds;
  j["longest_pinned_seconds"] = safety_.longest_pinned;
  j["global_moves"] = pilot_.global_moves;
  j["global_failures"] = pilot_.global_failures;
  j["global_handbacks"] = pilot_.global_handbacks;
  j["inspections"] = pilot_.inspections;
  j["targets_given_up"] = pilot_.given_up.size();
  j["path_length"] = path_length_;
  j["all_found_t"] = orNull(all_found_t_);
  nlohmann::json modes;
  for (int m = 0; m < 5; ++m) modes[flightModeName(static_cast<FlightMode>(m))] = mode_seconds_[m];
  j["mode_seconds"] = modes;
  j["mode_switches"] = mode_switches_;
  j["planning_threads"] = {{"cap", planning_threads_.cap()},
                           {"steps_with_cap", planning_threads_.stepsWithCap()},
                           {"steps_with_one", planning_threads_.stepsWithOne()}};
  j["map_threads"] = {{"cap", map_threads_.cap()},
                      {"steps_with_cap", map_threads_.stepsWithCap()},
                      {"steps_with_one", map_threads_.stepsWithOne()}};
  const StageTimes& times = times_;
  j["stage_seconds"] = {{"load", times.load},         {"sensors", times.sensors},
                        {"map", times.map},           {"metrics", times.metrics},
                        {"planning", times.planning}, {"physics", times.physics},
                        {"output", times.output}};
  const MapMetrics& m = tracker_.metrics();
  const std::int64_t clear_surface = surfaceCellsClearForFlight(tracker_.truth(), map_);
  j["final"] = {{"spatial_entropy", map_.spatialEntropy()},
                {"thermal_entropy", map_.thermalEntropy()},
                {"spatial_gain", h0_spatial_ - map_.spatialEntropy()},
                {"thermal_gain", h0_thermal_ - map_.thermalEntropy()},
                {"surface_coverage", m.surface_coverage},
                {"thermal_coverage", m.thermal_coverage},
                {"thermal_rmse", orNull(m.thermal_rmse)},
                {"thermal_within_2sigma", orNull(m.thermal_within_2sigma)},
                {"thermal_nees", orNull(m.thermal_nees)},
                {"surface_cells_clear", clear_surface}};
  j["surface_cells_clear_max"] = std::max(clear_surface_max_, clear_surface);
  nlohmann::json sources = nlohmann::json::array();
  for (std::size_t i = 0; i < scene_.sources().size(); ++i) {
    const SourceInfo& s = scene_.sources()[i];
    const double first = i < m.source_first_observed.size() ? m.source_first_observed[i] : NAN;
    const double fraction = i < m.source_fraction.size() ? m.source_fraction[i] : NAN;
    const double seen = i < m.source_seen_fraction.size() ? m.source_seen_fraction[i] : NAN;
    sources.push_back(
        {{"name", s.name},
         {"kind", s.kind},
         {"position", {s.position.x(), s.position.y(), s.position.z()}},
         {"cells",
          i < tracker_.truth().source_cells.size() ? tracker_.truth().source_cells[i].size() : 0},
         {"first_found_t", orNull(first)},
         {"known_fraction", orNull(fraction)},
         {"seen_fraction", orNull(seen)}});
  }
  j["sources"] = sources;
  j["scene"] = {
      {"mesh", config_.scene.mesh},
      {"triangles", scene_.mesh().numTriangles()},
      {"bounds_min", {scene_.boundsMin().x(), scene_.boundsMin().y(), scene_.boundsMin().z()}},
      {"bounds_max", {scene_.boundsMax().x(), scene_.boundsMax().y(), scene_.boundsMax().z()}}};
  const GridGeometry& g = map_.geometry();
  j["map"] = {{"origin", {g.origin.x(), g.origin.y(), g.origin.z()}},
              {"dims", {g.dims.x(), g.dims.y(), g.dims.z()}},
              {"resolution", g.resolution}};
  j["warnings"] = warnings_;
  j["config"] = nlohmann::json::parse(configToJson(config_));
  writeFileAtomic(dir_ + "summary.json", j.dump(2) + "\n");
}

}  // namespace

RunResult runExperiment(const ExperimentConfig& config, const RunOptions& options) {
  Run run(config, options);
  const double dt = 1.0 / config.vehicle.physics_rate_hz;
  double t = 0.0;
  bool interrupted = false;
  for (std::int64_t k = 0; k <= run.totalSteps(); ++k) {
    t = k * dt;
    if (run.frameDue(k)) {
      run.sense(t);
      run.integrate(t);
      run.record(t);
      if ((interrupted = run.interrupted())) break;
    }
    if (k == run.totalSteps()) break;
    if (run.planDue(t)) run.plan(t);
    if (!run.fly(k, t)) {
      t += dt;  // the crash happened during this step
      break;
    }
    run.progress(k, t);
  }
  return run.finish(t, interrupted);
}

}  // namespace mmx
