#include "mmx/experiment/planning_step.hpp"

#include <cmath>

namespace mmx {
namespace {
constexpr double kBrakeSeconds = 0.05;  // shortest stop tried; lengthened until within limits
}  // namespace

const char* flightModeName(FlightMode mode) {
  switch (mode) {
    case FlightMode::kLocal:
      return "local";
    case FlightMode::kRecovery:
      return "recovery";
    case FlightMode::kFallback:
      return "fallback";
    default:
      return "emergency";
  }
}

ExplorationPlanner::ExplorationPlanner(const ExperimentConfig& config)
    : lattice_(config.lattice),
      checker_(config.feasibility,
               Vec3(config.vehicle.collision_radius, config.vehicle.collision_radius,
                    config.vehicle.collision_half_height)),
      planner_(config.planner, config.sensors.tof, config.sensors.thermal, config.map),
      recovery_(config.recovery) {}

PlanOutcome ExplorationPlanner::plan(const VoxelMap& map, const FlatState& start,
                                     PilotState& pilot) const {
  const CandidateSet set = lattice_.expand(start);
  const FeasibilityResult feasible = checker_.check(map, set);
  const PlanResult r = planner_.plan(map, set, feasible.candidate_ok);
  PlanOutcome out;
  out.candidates = static_cast<int>(set.candidates.size());
  out.feasible = feasible.num_feasible;
  out.moves = feasible.num_moves;
  out.start_depth = feasible.start_depth;
  // The hardest stop within the limits (the shortest stop-and-hover piece), for emergencies.
  out.stop_now = stopAndHoverPiece(start, lattice_.config().limits, kBrakeSeconds);
  out.chosen = r.selection.chosen;

  // Recovery: after `after_plans` plans without a feasible translation, at rest: turn in
  // place by the lattice's largest yaw for `turns` plans (a full turn with the default
  // lattice) unless a translation becomes feasible meanwhile; when no turn is feasible or the
  // turns are done, escape to the nearest clear pose. Then wait as long again.
  if (out.moves > 0) {
    pilot.stuck_plans = 0;
    pilot.turns_left = 0;
    pilot.next_recovery_at = recovery_.after_plans;
  } else {
    ++pilot.stuck_plans;
    if (pilot.turns_left == 0 && pilot.stuck_plans >= pilot.next_recovery_at && set.start_at_rest) {
      pilot.turns_left = recovery_.turns + 1;  // the turns, then the escape
      pilot.next_recovery_at = pilot.stuck_plans + recovery_.turns + 1 + recovery_.after_plans;
      ++pilot.recoveries;
    }
  }
  if (pilot.turns_left > 0 && out.moves == 0 && set.start_at_rest) {
    int turn = -1;
    double best_yaw = 0.0;
    for (std::size_t k = 0; pilot.turns_left > 1 && k < set.candidates.size(); ++k) {
      const Candidate& c = set.candidates[k];
      if (!feasible.candidate_ok[k] || c.hover || set.translates(static_cast<int>(k))) continue;
      const double dyaw = set.edges[static_cast<std::size_t>(c.end_edge)].end_yaw - set.yaw;
      if (dyaw > best_yaw + 1e-9) {
        best_yaw = dyaw;
        turn = static_cast<int>(k);
      }
    }
    if (turn >= 0) {
      out.chosen = turn;
      out.mode = FlightMode::kRecovery;
      --pilot.turns_left;
    } else {
      pilot.turns_left = 0;
      const std::vector<Vec3> waypoints =
          escapeWaypoints(map, checker_, start.p, recovery_.escape_radius);
      if (waypoints.size() >= 2) {
        out.mode = FlightMode::kRecovery;
        out.escape = true;
        out.committed = restToRestPath(waypoints, start.yaw, lattice_.config().limits,
                                       lattice_.config().hover_duration);
        out.chosen = -1;
        out.duration = out.committed.duration();
        return out;
      }
    }
  }
  if (out.chosen < 0) return out;  // nothing feasible: the runner falls back

  const CandidateScore& score = r.selection.candidates[static_cast<std::size_t>(out.chosen)];
  out.hover = out.chosen == set.hover_candidate;
  out.gain = score.gain;
  out.gain_total = score.gain.total(strategy());
  out.duration = set.candidates[static_cast<std::size_t>(out.chosen)].duration;
  out.rate = score.rate;
  // Receding horizon: the first primitive, then its stop unless a later plan replaces it.
  out.committed = set.committed(out.chosen);
  return out;
}

bool ExplorationPlanner::committedClear(const VoxelMap& map, const Trajectory& reference,
                                        double tau, bool escape) const {
  const LatticeConfig& lc = lattice_.config();
  const std::vector<Vec3> samples =
      pathSamples(reference, tau, escape ? 0.025 : lc.sample_spacing, lc.limits.max_speed);
  if (escape) return checker_.escapeClear(map, samples);
  const FlatState now = reference.sample(tau);
  const bool at_rest = now.v.norm() < 1e-9 && now.a.norm() < 1e-9;
  return checker_.pathClear(map, samples, at_rest);
}

}  // namespace mmx
