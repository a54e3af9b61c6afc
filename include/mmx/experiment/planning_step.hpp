#pragma once
// One receding-horizon planning step of the runner: expand the lattice at the start state,
// check the candidates against the map, score them (Sect. III-D), and hand back what the
// vehicle commits to: the first primitive of the best candidate followed by its verified
// stop. When no candidate moves the vehicle for a few plans, a recovery turns it in place
// (a full turn in steps of the largest yaw of the lattice) so that its cameras see its
// flanks, and if that does not free it, escapes to the nearest clear pose (escape.hpp);
// every recovery is counted. When local planning runs dry (its best rate a small share of
// the run's reference rate for a few plans) or the vehicle is pinned, a global move flies
// to the best frontier or thermal target (global_planner.hpp); a local plan that is good
// again, or the arrival, hands back to the local planner.
#include <deque>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "mmx/experiment/config.hpp"
#include "mmx/planning/escape.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/frontiers.hpp"
#include "mmx/planning/global_planner.hpp"
#include "mmx/planning/inspection.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/planner.hpp"

namespace mmx {

/// What a planning step (or the runner, when it found nothing) made the vehicle do.
enum class FlightMode {
  kLocal,      // the best candidate by rate of information gain
  kGlobal,     // a global move to a frontier or thermal target (started or going on)
  kRecovery,   // a turn in place chosen to see the surroundings
  kFallback,   // no feasible candidate: the committed motion (re-checked) goes on
  kEmergency,  // no feasible candidate and the committed motion is blocked: stop now
};
const char* flightModeName(FlightMode mode);

/// State of the pilot across planning steps (owned by the runner).
struct PilotState {
  int stuck_plans = 0;       // consecutive plans in which no candidate translated the vehicle
  int turns_left = 0;        // recovery turns still to fly
  int next_recovery_at = 0;  // stuck_plans at which the next recovery may start
  int recoveries = 0;
  // Global moves.
  bool global_active = false;          // flying a global move
  bool global_blocked = false;         // set by the runner before a plan: the move flown is
                                       // blocked on this map (its local plan will replace it)
  double global_end_t = 0.0;           // when it arrives (s)
  int dry_plans = 0;                   // consecutive dry local plans
  std::deque<double> recent_rates;     // the last chosen local rates (bits/s)
  double reference_rate = 0.0;         // the largest median of 10 consecutive chosen rates
  std::map<std::int64_t, int> visits;  // per target key: times chosen
  std::set<std::int64_t> given_up;     // target keys chosen visit_limit times
  int global_moves = 0;
  int global_failures = 0;   // dry spells in which no target was worth a move or reachable
  int global_handbacks = 0;  // global moves ended early by a good local plan
  // Person inspection (GlobalConfig::inspect_sectors).
  bool inspecting = false;                       // the global move flown is an inspection
  std::map<std::int64_t, int> inspect_attempts;  // per candidate column: searches spent on it
  double inspect_next_t = 0.0;                   // no inspection search before this time
  int inspections = 0;                           // inspection moves started
};

struct PlanOutcome {
  Trajectory committed;  // first primitive + its stop (world frame); empty if none feasible
  bool escape = false;   // `committed` is an escape path (checked by the relaxed rule)
  FlightMode mode = FlightMode::kLocal;
  int candidates = 0;
  int feasible = 0;
  int moves = 0;                  // feasible candidates that translate the vehicle
  std::int64_t views_scored = 0;  // by the local planner: the step's work, for the thread tuner
  double start_depth = 1.0;       // contact depth of the start on the map (1 = clear)
  int chosen = -1;
  bool hover = false;
  GainTerms gain;  // of the whole chosen candidate (bits)
  // The chosen candidate's scored views (candidate-relative times), empty for an escape or
  // a global move: what the part flown before the next plan is predicted to bring.
  std::vector<ViewCredit> views;
  double gain_total = 0.0;
  double duration = 0.0;  // of the whole chosen candidate (s)
  double rate = 0.0;      // gain_total / duration (bits/s)
  // A global move goes on: keep flying the current reference (`committed` then holds this
  // step's local plan, for the runner to take if the move is blocked).
  bool keep_reference = false;
  bool global_tried = false;  // this plan looked for a global move
  GlobalPlan global;          // what it found (global.found: the move started)
};

/// Lattice (built once), feasibility checker and information-gain planner of a run.
/// Thread-safety: plan() and committedClear() are const; the OpenMP parallelism is inside.
class ExplorationPlanner {
 public:
  explicit ExplorationPlanner(const ExperimentConfig& config);
  ExplorationPlanner(const ExplorationPlanner&) = delete;
  ExplorationPlanner& operator=(const ExplorationPlanner&) = delete;
  /// Plans from a reference state at time t; updates the pilot's state. With `frontiers`
  /// (kept up to date by the caller) and global.enabled, global moves are made as well.
  /// With `inspection` as well and global.inspect_sectors > 0, person candidates are
  /// inspected (a global move to a sector not yet seen) before local planning runs dry.
  PlanOutcome plan(const VoxelMap& map, const FrontierTracker* frontiers, const FlatState& start,
                   double t, PilotState& pilot,
                   const InspectionTracker* inspection = nullptr) const;
  /// Local planning and recovery only.
  PlanOutcome plan(const VoxelMap& map, const FlatState& start, PilotState& pilot) const {
    return plan(map, nullptr, start, 0.0, pilot);
  }
  /// Whether a local plan may take over a global move at `start`: at the lattice's speeds
  /// only (lattice.speed_values). Faster, while the move is clear, no local plan is needed
  /// (the runner makes none: it could neither take over nor is it a fallback).
  bool handbackPossible(const FlatState& start) const;
  /// Whether the rest of `reference` from local time tau may still be flown on `map` with the
  /// margin `margin` says (by the relaxed rule of escape.hpp for an escape path).
  bool committedClear(const VoxelMap& map, const Trajectory& reference, double tau,
                      bool escape = false, Margin margin = Margin::kPlan) const;
  Strategy strategy() const { return planner_.config().strategy; }
  const Lattice& lattice() const { return lattice_; }
  const FeasibilityChecker& checker() const { return checker_; }
  const GlobalPlanner& globalPlanner() const { return global_; }
  const ViewGain& viewGain() const { return planner_.viewGain(); }

 private:
  PlanOutcome planLocal(const VoxelMap& map, const FlatState& start, PilotState& pilot,
                        const Planner& scorer) const;
  // A screened local plan `out` of a global move came near the handback rate `rate`
  // (bits/s): planned again at the planner's own stride into `out`; true if that plan takes
  // over.
  bool handsBack(const VoxelMap& map, const FlatState& start, PilotState& pilot, double rate,
                 PlanOutcome& out) const;
  // Turns `out` into the start of the global move `g` found at time t.
  void startGlobal(const GlobalPlan& g, double t, PilotState& pilot, PlanOutcome& out) const;
  // The candidates of `inspection` to inspect now from `p`: seen from fewer than
  // inspect_sectors bearings, within inspect_radius, not left alone yet.
  std::vector<TargetCluster> toInspect(const InspectionTracker& inspection, const Vec3& p,
                                       const PilotState& pilot) const;

  FeasibilityChecker checker_;
  Planner planner_;
  // planner_ at global.handback_beam_stride: the cheap local plan of a global move.
  Planner screen_;
  Lattice lattice_;  // after planner_: its blind_speed rule asks planner_'s ToF camera
  RecoveryConfig recovery_;
  GlobalPlanner global_;  // refers to checker_ and planner_
};

}  // namespace mmx
