#include "mmx/experiment/planning_step.hpp"

#include <algorithm>
#include <cmath>

namespace mmx {
const char* flightModeName(FlightMode mode) {
  switch (mode) {
    case FlightMode::kLocal:
      return "local";
    case FlightMode::kGlobal:
      return "global";
    case FlightMode::kRecovery:
      return "recovery";
    case FlightMode::kFallback:
      return "fallback";
    default:
      return "emergency";
  }
}

namespace {

// The share of the handback rate a screened plan (global.handback_beam_stride) must reach to
// be planned again at full stride. Measured (office mi / mi_mi / cmi_mi, building, Replica,
// 600 s each, 1,424 screened steps): a plan's screened rate was at least 0.39 of its rate at
// full stride, and at least 0.87 of it where the full rate came within 0.8 of the threshold;
// at 0.5 no plan that takes over at full stride was screened out, and 8 % of the steps were
// planned twice.
constexpr double kScreenShare = 0.5;

// A local plan that ends a global move: one that moves the vehicle at `rate` bits/s or more.
bool takesOver(const PlanOutcome& plan, double rate) {
  return plan.mode == FlightMode::kLocal && plan.chosen >= 0 && plan.moves > 0 && plan.rate >= rate;
}

PlannerConfig screenConfig(const ExperimentConfig& config) {
  PlannerConfig c = config.planner;
  if (config.global.handback_beam_stride > 0) c.beam_stride = config.global.handback_beam_stride;
  return c;
}

}  // namespace

ExplorationPlanner::ExplorationPlanner(const ExperimentConfig& config)
    : checker_(config.feasibility,
               Vec3(config.vehicle.collision_radius, config.vehicle.collision_radius,
                    config.vehicle.collision_half_height)),
      planner_(config.planner, config.sensors.tof, config.sensors.thermal, config.map),
      screen_(screenConfig(config), config.sensors.tof, config.sensors.thermal, config.map),
      // The blind_speed rule (the lattice calls this while it is built only).
      lattice_(config.lattice, [this](const Vec3& d) { return planner_.viewGain().tofSees(d); }),
      recovery_(config.recovery),
      global_(config.global, checker_, config.lattice, planner_) {}

PlanOutcome ExplorationPlanner::plan(const VoxelMap& map, const FrontierTracker* frontiers,
                                     const FlatState& start, double t, PilotState& pilot,
                                     const InspectionTracker* inspection) const {
  const GlobalConfig& gc = global_.config();
  const bool global = frontiers != nullptr && gc.enabled;
  // During a global move that is still clear, the local plan only decides whether to hand
  // back (and stands as the move's fallback, should the move be blocked later): scored at the
  // coarser handback_beam_stride first, and at the planner's own stride only if it comes
  // within kScreenShare of taking over. Most steps of a global move do not hand back (in the
  // office, 80 % of a run's planning time went to them at full stride).
  const bool screening = global && pilot.global_active && !pilot.global_blocked &&
                         t < pilot.global_end_t - 1e-9 &&
                         screen_.config().beam_stride != planner_.config().beam_stride;
  PlanOutcome out = planLocal(map, start, pilot, screening ? screen_ : planner_);
  if (!global) return out;
  const bool local = out.mode == FlightMode::kLocal && out.chosen >= 0;

  // The reference rate: the largest median of 10 consecutive chosen local rates so far (the
  // rate this scene's exploration ran at when it went well).
  if (!pilot.global_active && local && !out.hover) {
    pilot.recent_rates.push_back(out.rate);
    if (pilot.recent_rates.size() > 10) pilot.recent_rates.pop_front();
    if (pilot.recent_rates.size() == 10) {
      std::vector<double> r(pilot.recent_rates.begin(), pilot.recent_rates.end());
      std::nth_element(r.begin(), r.begin() + 5, r.end());
      pilot.reference_rate = std::max(pilot.reference_rate, r[5]);
    }
  }
  const double ref = pilot.reference_rate;

  if (pilot.global_active) {
    if (t >= pilot.global_end_t - 1e-9) {
      pilot.global_active = false;  // arrived: the local planner takes over
    } else if (ref > 0.0 && !pilot.inspecting && handbackPossible(start) &&
               takesOver(out, (screening ? kScreenShare : 1.0) * gc.handback_fraction * ref) &&
               (!screening || handsBack(map, start, pilot, gc.handback_fraction * ref, out))) {
      pilot.global_active = false;  // local gain is back
      ++pilot.global_handbacks;
      return out;
    } else {
      // The global move goes on; the local plan stays in `committed` for the runner to take
      // should the move turn out blocked on this map.
      out.mode = FlightMode::kGlobal;
      out.keep_reference = true;
      return out;
    }
  }

  pilot.inspecting = false;

  // Person inspection: a candidate seen from too few sides is flown round at once (local
  // planning would look at it again only by chance), each candidate at most inspect_attempts
  // times; a search that finds no move waits inspect_retry before the next.
  if (inspection && gc.inspect_sectors > 0 && t >= pilot.inspect_next_t - 1e-9) {
    const std::vector<TargetCluster> open = toInspect(*inspection, start.p, pilot);
    if (!open.empty()) {
      const GlobalPlan g = global_.plan(map, open, pilot.given_up, start);
      out.global_tried = true;
      out.global = g;
      // Attempts count per column: a candidate's columns change as more of it is seen.
      auto spend = [&](std::int64_t column) {
        for (const InspectionCandidate& c : inspection->candidates())
          if (c.column == column)
            for (const std::int64_t k : c.columns) ++pilot.inspect_attempts[k];
      };
      if (g.found) {
        spend(g.target.bin);
        ++pilot.inspections;
        startGlobal(g, t, pilot, out);
        pilot.inspecting = true;
        return out;
      }
      for (const TargetCluster& c : open) spend(c.bin);
      pilot.inspect_next_t = t + gc.inspect_retry;
    }
  }

  // Dry: nothing moves the vehicle, or the best rate is a small share of the reference.
  const bool dry = !local || out.moves == 0 || (ref > 0.0 && out.rate < gc.dry_fraction * ref);
  pilot.dry_plans = dry ? pilot.dry_plans + 1 : 0;
  if (pilot.dry_plans < gc.dry_plans) return out;
  pilot.dry_plans = 0;
  const GlobalPlan g = global_.plan(
      map, frontiers->clusters(map.geometry(), gc.bin_size, gc.min_cells), pilot.given_up, start);
  out.global_tried = true;
  out.global = g;
  if (!g.found) {
    ++pilot.global_failures;
    return out;
  }
  if (++pilot.visits[g.target.key()] >= gc.visit_limit) pilot.given_up.insert(g.target.key());
  startGlobal(g, t, pilot, out);
  return out;
}

std::vector<TargetCluster> ExplorationPlanner::toInspect(const InspectionTracker& inspection,
                                                         const Vec3& p,
                                                         const PilotState& pilot) const {
  const GlobalConfig& gc = global_.config();
  std::vector<TargetCluster> open;
  for (const InspectionCandidate& c : inspection.candidates()) {
    TargetCluster t;
    t.kind = TargetCluster::kThermal;
    t.inspect = true;
    t.bin = c.column;
    t.centroid = c.centroid;
    t.cells = c.cells;
    t.radius = c.radius;
    t.warm = true;
    t.allowed_sectors = static_cast<std::uint8_t>(~c.seen);
    int attempts = 0;
    for (const std::int64_t k : c.columns) {
      const auto a = pilot.inspect_attempts.find(k);
      if (a != pilot.inspect_attempts.end()) attempts = std::max(attempts, a->second);
    }
    if (c.sectorsSeen() >= gc.inspect_sectors || attempts >= gc.inspect_attempts ||
        (c.centroid - p).norm() > gc.inspect_radius)
      continue;
    open.push_back(t);
  }
  return open;
}

void ExplorationPlanner::startGlobal(const GlobalPlan& g, double t, PilotState& pilot,
                                     PlanOutcome& out) const {
  ++pilot.global_moves;
  pilot.global_active = true;
  pilot.global_end_t = t + g.trajectory.duration() - 0.5 * lattice_.config().hover_duration;
  pilot.turns_left = 0;
  pilot.stuck_plans = 0;
  out.mode = FlightMode::kGlobal;
  out.committed = g.trajectory;
  out.escape = false;
  out.chosen = -1;
  out.hover = false;
  out.gain = GainTerms();
  out.views.clear();
  out.gain_total = g.gain;
  out.duration = g.trajectory.duration();
  out.rate = g.travel_time > 0.0 ? g.gain / g.travel_time : 0.0;
}

bool ExplorationPlanner::handsBack(const VoxelMap& map, const FlatState& start, PilotState& pilot,
                                   double rate, PlanOutcome& out) const {
  // The screen passed: the plan at the planner's stride decides (the same candidates and
  // feasibility, so the recovery state planLocal keeps is the same after either), and is
  // the move's fallback if it goes on.
  PlanOutcome full = planLocal(map, start, pilot, planner_);
  full.views_scored += out.views_scored;
  const bool back = takesOver(full, rate);
  out = std::move(full);
  return back;
}

bool ExplorationPlanner::handbackPossible(const FlatState& start) const {
  // A local plan takes over a global move only at the lattice's own speeds (Table I): from a
  // cruise at 0.9 m/s its primitives, which turn the heading by up to 90 deg while the
  // vehicle still flies on, sent it sideways past what its camera had seen (emergency stops
  // in the sweeps).
  const std::vector<double>& speeds = lattice_.config().speed_values;
  return start.v.norm() <= *std::max_element(speeds.begin(), speeds.end()) + 1e-6;
}

PlanOutcome ExplorationPlanner::planLocal(const VoxelMap& map, const FlatState& start,
                                          PilotState& pilot, const Planner& scorer) const {
  const CandidateSet set = lattice_.expand(start);
  // FeasibilityConfig::hit_keep: the root edges that (or whose stops) move blind.
  std::vector<std::uint8_t> blind_roots;
  if (checker_.config().hit_keep) {
    const SeenDirection seen = [this](const Vec3& d) { return planner_.viewGain().tofSees(d); };
    blind_roots.assign(set.edges.size(), 0);
    for (std::size_t e = 0; e < set.edges.size(); ++e) {
      const LatticeEdge& edge = set.edges[e];
      blind_roots[e] = edge.parent < 0 && (movesBlind(edge.piece, kHitKeepBlindSpeed, seen) ||
                                           movesBlind(edge.stop, kHitKeepBlindSpeed, seen));
    }
  }
  const FeasibilityResult feasible = checker_.check(map, set, blind_roots);
  const PlanResult r = scorer.plan(map, set, feasible.candidate_ok);
  PlanOutcome out;
  out.candidates = static_cast<int>(set.candidates.size());
  out.feasible = feasible.num_feasible;
  out.moves = feasible.num_moves;
  out.views_scored = r.selection.views_scored;
  out.start_depth = feasible.start_depth;
  out.chosen = r.selection.chosen;

  // Recovery: after `after_plans` plans without a feasible translation, at rest: turn in
  // place by the lattice's largest yaw for `turns` plans (a full turn with the default
  // lattice) unless a translation becomes feasible meanwhile; when no turn is feasible or the
  // turns are done, escape to the nearest clear pose. Then wait as long again. A start in
  // contact (the inflated vehicle touches an occupied cell) escapes at once: turning shows
  // the flanks but does not move the vehicle off the cell (a turn and its waits take 4 s).
  if (out.moves > 0) {
    pilot.stuck_plans = 0;
    pilot.turns_left = 0;
    pilot.next_recovery_at = recovery_.after_plans;
  } else {
    ++pilot.stuck_plans;
    if (pilot.turns_left == 0 && pilot.stuck_plans >= pilot.next_recovery_at && set.start_at_rest) {
      const int turns = out.start_depth < 1.0 ? 0 : recovery_.turns;
      pilot.turns_left = turns + 1;  // the turns, then the escape
      pilot.next_recovery_at = pilot.stuck_plans + turns + 1 + recovery_.after_plans;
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
  out.views = score.views;
  out.gain_total = score.gain.total(strategy());
  out.duration = set.candidates[static_cast<std::size_t>(out.chosen)].duration;
  out.rate = score.rate;
  // Receding horizon: the first primitive, then its stop unless a later plan replaces it.
  out.committed = set.committed(out.chosen);
  return out;
}

bool ExplorationPlanner::committedClear(const VoxelMap& map, const Trajectory& reference,
                                        double tau, bool escape, Margin margin) const {
  const LatticeConfig& lc = lattice_.config();
  std::vector<Vec3> samples =
      pathSamples(reference, tau, escape ? 0.025 : lc.sample_spacing, lc.limits.max_speed);
  // A long (global) path is re-checked over its next few metres, which every frame moves
  // along: the check's box stays small, and the far part is checked before it is reached.
  constexpr double kHorizon = 6.0;
  for (std::size_t k = 1; k < samples.size(); ++k)
    if ((samples[k] - samples.front()).cwiseAbs().maxCoeff() > kHorizon) {
      samples.resize(k);
      break;
    }
  if (escape) return checker_.escapeClear(map, samples);
  const FlatState now = reference.sample(tau);
  const bool at_rest = now.v.norm() < 1e-9 && now.a.norm() < 1e-9;
  return checker_.pathClear(map, samples, at_rest, margin);
}

}  // namespace mmx
