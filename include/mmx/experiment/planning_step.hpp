#pragma once
// One receding-horizon planning step of the runner: expand the lattice at the start state,
// check the candidates against the map, score them (Sect. III-D), and hand back what the
// vehicle commits to: the first primitive of the best candidate followed by its verified
// stop. When no candidate moves the vehicle for a few plans, a recovery turns it in place
// (a full turn in steps of the largest yaw of the lattice) so that its cameras see its
// flanks, and if that does not free it, escapes to the nearest clear pose (escape.hpp);
// every recovery is counted.
#include <string>

#include "mmx/experiment/config.hpp"
#include "mmx/planning/escape.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/planner.hpp"

namespace mmx {

/// What a planning step (or the runner, when it found nothing) made the vehicle do.
enum class FlightMode {
  kLocal,      // the best candidate by rate of information gain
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
};

struct PlanOutcome {
  Trajectory committed;  // first primitive + its stop (world frame); empty if none feasible
  bool escape = false;   // `committed` is an escape path (checked by the relaxed rule)
  FlightMode mode = FlightMode::kLocal;
  int candidates = 0;
  int feasible = 0;
  int moves = 0;             // feasible candidates that translate the vehicle
  double start_depth = 1.0;  // contact depth of the start on the map (1 = clear)
  int chosen = -1;
  bool hover = false;
  GainTerms gain;  // of the whole chosen candidate (bits)
  double gain_total = 0.0;
  double duration = 0.0;  // of the whole chosen candidate (s)
  double rate = 0.0;      // gain_total / duration (bits/s)
  PolyPiece stop_now;     // the hardest stop from the start within the limits (emergency)
};

/// Lattice (built once), feasibility checker and information-gain planner of a run.
/// Thread-safety: plan() and committedClear() are const; the OpenMP parallelism is inside.
class ExplorationPlanner {
 public:
  explicit ExplorationPlanner(const ExperimentConfig& config);
  /// Plans from a reference state; updates the pilot's recovery state.
  PlanOutcome plan(const VoxelMap& map, const FlatState& start, PilotState& pilot) const;
  /// Whether the rest of `reference` from local time tau may still be flown on `map` (by the
  /// relaxed rule of escape.hpp for an escape path).
  bool committedClear(const VoxelMap& map, const Trajectory& reference, double tau,
                      bool escape = false) const;
  Strategy strategy() const { return planner_.config().strategy; }
  const Lattice& lattice() const { return lattice_; }
  const FeasibilityChecker& checker() const { return checker_; }

 private:
  Lattice lattice_;
  FeasibilityChecker checker_;
  Planner planner_;
  RecoveryConfig recovery_;
};

}  // namespace mmx
