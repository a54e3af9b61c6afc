#pragma once
// The information-gain planner (Sect. III-D): score every feasible candidate path by the
// information its future ToF and thermal frames would bring (predicted by casting the
// cameras' beams through the map), divide by its duration, take the argmax.
//
// Work sharing: candidates form a tree of edges (the lattice's pruned tree); each edge's
// views are scored once and summed along parent chains (overlap: sum), or each candidate is
// scored on its own with its cells counted once (overlap: count_once). OpenMP over views
// (sum) or candidates (count_once), per-thread scratch, reductions in index order: every
// gain and the choice are identical for any number of threads.
#include <cstdint>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"
#include "mmx/info/view_gain.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/trajectory.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {

/// How views of one candidate that see the same cells are counted (MODEL.md sect. 5).
enum class OverlapPolicy {
  kSum,        // every view in full, as the paper sums over measurements
  kCountOnce,  // each cell's information once per candidate
};

/// Config section `planner`.
struct PlannerConfig {
  Strategy strategy = Strategy::kCmiMi;
  // Strides measured against full resolution (bench_planner --stride_study, MODEL.md sect. 5).
  int view_stride = 5;  // score one in view_stride camera frames along a path
  int beam_stride = 8;  // every beam_stride-th pixel per image axis
  OverlapPolicy overlap = OverlapPolicy::kSum;
  double replan_period = 1.0;      // s; also replan when the current path ends
  double truncation_sigmas = 4.0;  // CSQMI truncation window (sigmas), 0 = none
  double stop_probability = 0.97;  // beams stop after the first cell with p(o) >= this
  CmiReading cmi_reading = CmiReading::kExact;
  bool clamp_negative = true;
  ThermalMiForm thermal_mi = ThermalMiForm::kShannon;
  ThermalPixels thermal_pixels = ThermalPixels::kPerCell;
  bool saturated_free_certain = true;  // cells at the map's lower clamp predicted free (p = 0)

  template <class V>
  void visit(V& v) {
    v.choice("strategy", strategy,
             {{"mi", Strategy::kMi}, {"mi_mi", Strategy::kMiMi}, {"cmi_mi", Strategy::kCmiMi}},
             "gain: ToF CSQMI only (mi), + naive thermal MI (mi_mi), + CMI terms (cmi_mi)");
    v.field("view_stride", view_stride,
            "score every n-th camera frame along a candidate (each stands for n frames)",
            Range::atLeast(1));
    v.field("beam_stride", beam_stride,
            "score every n-th pixel per image axis (each stands for n^2 pixels)",
            Range::atLeast(1));
    v.choice("overlap", overlap,
             {{"sum", OverlapPolicy::kSum}, {"count_once", OverlapPolicy::kCountOnce}},
             "views of one candidate seeing the same cells: summed (paper) or counted once");
    v.field("replan_period", replan_period, "replanning period (s)", Range::positive());
    v.field("truncation_sigmas", truncation_sigmas,
            "CSQMI: keep event pairs within this many sigmas (0: exact O(n^2) sums)",
            Range::nonNegative());
    v.field("stop_probability", stop_probability,
            "a predicted beam stops after the first cell with p(o) at least this",
            Range::open(0.5, 1.0 + 1e-12));
    v.choice("cmi_reading", cmi_reading,
             {{"exact", CmiReading::kExact}, {"as_printed", CmiReading::kAsPrinted}},
             "reading of eqs. 7-13: exact Bernoulli-Gaussian derivation or as printed with "
             "eq. 10 reconstructed (MODEL.md)");
    v.field("clamp_negative", clamp_negative,
            "as_printed: count negative per-event values of eqs. 7 and 11 as 0");
    v.choice(
        "thermal_mi", thermal_mi,
        {{"shannon", ThermalMiForm::kShannon}, {"cauchy_schwarz", ThermalMiForm::kCauchySchwarz}},
        "mi_mi thermal term of a Gaussian cell: Shannon or Cauchy-Schwarz (MODEL.md)");
    v.choice("thermal_pixels", thermal_pixels,
             {{"per_cell", ThermalPixels::kPerCell}, {"per_pixel", ThermalPixels::kPerPixel}},
             "thermal pixels of one view on the same cell: credited once per cell, as the map "
             "fuses them into one update (MODEL.md sect. 3), or each in full");
  }
};

/// Candidates reduced to what scoring needs: a tree of edges, each with its sensor poses.
struct CandidateViews {
  std::vector<int> edge_parent;            // parent edge, -1 = from the start; parent < child
  std::vector<int> view_begin;             // edge e's views: [view_begin[e], view_begin[e + 1])
  std::vector<Isometry3> views;            // T_world_body of each view, time order per edge
  std::vector<int> candidate_end_edge;     // last edge of each candidate's chain
  std::vector<double> candidate_duration;  // D(u) (s)
  std::vector<std::uint8_t> feasible;      // 1 = in U_feasible
  std::vector<double> view_weight;         // frames each view stands for; empty = 1 each
  // Candidate-relative time of each view (s); given, each candidate's score lists its views.
  std::vector<double> view_time;

  int numEdges() const { return static_cast<int>(edge_parent.size()); }
  int numCandidates() const { return static_cast<int>(candidate_end_edge.size()); }
};

/// One scored view of a candidate: when it is taken and what it is credited with.
struct ViewCredit {
  double t = 0.0;  // candidate-relative time of the view (s)
  GainTerms gain;  // its terms times the frames it stands for (bits)
};

/// Score of one candidate.
struct CandidateScore {
  GainTerms gain;     // summed over the candidate's views (bits)
  double rate = 0.0;  // gain.total(strategy) / duration (bits/s); 0 if infeasible
  bool feasible = false;
  // Its views in time order when CandidateViews::view_time is given (feasible candidates
  // only): what the part of it that is flown is predicted to bring.
  std::vector<ViewCredit> views;
};

/// Outcome of a selection.
struct Selection {
  int chosen = -1;  // candidate index, -1 if none feasible
  GainTerms gain;
  double duration = 0.0;
  double rate = 0.0;
  int num_candidates = 0;
  int num_feasible = 0;
  std::int64_t views_scored = 0;
  std::vector<CandidateScore> candidates;
};

/// Outcome of one planning step, for the runner (and its plans.csv).
struct PlanResult {
  Selection selection;    // chosen index (into CandidateSet::candidates), gains, rate, counts
  Trajectory trajectory;  // the chosen candidate's path (world frame); empty if none
  bool hover = false;     // the stop-and-hover candidate was chosen
};

/// Thread-safety: immutable after construction; select() and plan() are const and may run
/// concurrently (their scratch is per OS thread, kept across plans). Their cost follows the
/// views' beams, not the map's volume: p(o) is looked up per cell visited, nothing runs
/// over the whole map.
class Planner {
 public:
  /// `thermal_noise` is the map's thermal noise model (so the prediction matches the update);
  /// its reading fields are overwritten from `config`.
  Planner(const PlannerConfig& config, const CameraConfig& tof, const CameraConfig& thermal,
          const ThermalModel& thermal_noise);
  /// The same with the thermal noise model taken from the map's config.
  Planner(const PlannerConfig& config, const CameraConfig& tof, const CameraConfig& thermal,
          const MapConfig& map_config);

  const PlannerConfig& config() const { return config_; }
  const ViewGain& viewGain() const { return view_gain_; }

  /// Score every feasible candidate and take argmax gain / duration (ties: lowest index).
  Selection select(const MapView& map, const CandidateViews& candidates) const;

  /// Sensor poses along the candidates of `set`: the ToF frames fall at candidate-relative
  /// times k / rate_hz, k >= 1, each in the edge whose (t_start, t_start + duration] holds
  /// it; of an edge's n frames, m = ceil(n / view_stride) evenly spread ones are scored, each
  /// standing for n / m frames, with their times. `candidate_ok` (FeasibilityChecker::check's)
  /// is the feasible set.
  CandidateViews candidateViews(const CandidateSet& set,
                                const std::vector<std::uint8_t>& candidate_ok) const;

  /// One planning step given the expanded, feasibility-checked candidates:
  ///   set = lattice.expand(state); ok = checker.check(map, set).candidate_ok;
  ///   result = planner.plan(map, set, ok);
  PlanResult plan(const VoxelMap& map, const CandidateSet& set,
                  const std::vector<std::uint8_t>& candidate_ok) const;

  /// The map's channels as the view scorer reads them, under this config.
  MapView mapView(const VoxelMap& map) const;

 private:
  PlannerConfig config_;
  ViewGain view_gain_;
  double frame_rate_hz_ = 5.0;
};

/// The thermal noise model and hit update (delta_o, clamp) a map config implies.
ThermalModel thermalModelFromMap(const MapConfig& map_config);

/// The ViewGainConfig a PlannerConfig implies.
ViewGainConfig viewGainConfig(const PlannerConfig& config, const ThermalModel& thermal_noise);

}  // namespace mmx
