#include "mmx/experiment/planning_step.hpp"

namespace mmx {

ExplorationPlanner::ExplorationPlanner(const ExperimentConfig& config)
    : lattice_(config.lattice),
      checker_(config.feasibility,
               Vec3(config.vehicle.collision_radius, config.vehicle.collision_radius,
                    config.vehicle.collision_half_height),
               config.lattice.hover_duration),
      planner_(config.planner, config.sensors.tof, config.sensors.thermal, config.map) {}

PlanOutcome ExplorationPlanner::plan(const VoxelMap& map, const FlatState& start) const {
  const CandidateSet set = lattice_.expand(start);
  const FeasibilityResult feasible = checker_.check(map, set);
  const PlanResult r = planner_.plan(map, set, feasible.candidate_ok);
  PlanOutcome out;
  out.candidates = static_cast<int>(set.candidates.size());
  out.feasible = feasible.num_feasible;
  // The hover candidate is always feasible, so there is always a choice.
  out.chosen = r.selection.chosen >= 0 ? r.selection.chosen : set.hover_candidate;
  out.hover = out.chosen == set.hover_candidate;
  out.gain = r.selection.gain;
  out.gain_total = r.selection.gain.total(strategy());
  out.duration = set.candidates[static_cast<std::size_t>(out.chosen)].duration;
  out.rate = r.selection.rate;
  // Receding horizon: execute the first primitive, then replan from its end state.
  const int first_edge = set.chain(out.chosen).front();
  out.executed = Trajectory({set.edges[static_cast<std::size_t>(first_edge)].piece});
  return out;
}

}  // namespace mmx
