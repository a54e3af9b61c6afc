#pragma once
// One receding-horizon planning step of the runner: expand the lattice at the start state,
// check the candidates against the map, score them (Sect. III-D), and hand back the first
// primitive of the best one to execute.
#include "mmx/experiment/config.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/planner.hpp"

namespace mmx {

struct PlanOutcome {
  Trajectory executed;  // the chosen candidate's first primitive (world frame)
  int candidates = 0;
  int feasible = 0;
  int chosen = -1;
  bool hover = false;
  GainTerms gain;  // of the whole chosen candidate (bits)
  double gain_total = 0.0;
  double duration = 0.0;  // of the whole chosen candidate (s)
  double rate = 0.0;      // gain_total / duration (bits/s)
};

/// Lattice (built once), feasibility checker and information-gain planner of a run.
/// Thread-safety: plan() is const; the OpenMP parallelism is inside the planner.
class ExplorationPlanner {
 public:
  explicit ExplorationPlanner(const ExperimentConfig& config);
  /// Plans from a lattice state (the end of the previous primitive, or the take-off hover).
  PlanOutcome plan(const VoxelMap& map, const FlatState& start) const;
  Strategy strategy() const { return planner_.config().strategy; }
  const Lattice& lattice() const { return lattice_; }

 private:
  Lattice lattice_;
  FeasibilityChecker checker_;
  Planner planner_;
};

}  // namespace mmx
