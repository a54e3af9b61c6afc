#pragma once
// Global repositioning (DESIGN.md "Modes in the run loop", issue 10): when the local lattice
// runs dry, travel through known free space to the frontier or thermal target whose view
// promises the most information per second of travel.
//
// One global plan:
//  1. From the reference state, the vehicle first comes to rest (the lattice's stop-and-hover
//     piece), so that the path proper starts at rest.
//  2. A box of the map's cells around the start and every cluster (frontiers.hpp) is copied
//     into a local state grid (clear only when known free, as feasibility.hpp) and its
//     clearance masks are built for the fully inflated vehicle; a cell is traversable when
//     its centre lies in the altitude band and the inflated vehicle there is clear.
//  3. Dijkstra from the rest point over traversable cells (26 neighbours, metric cost) gives
//     the travel distance to every reachable cell. Its sources: the rest point's cell, or,
//     where that cell's centre is not clear (the vehicle rests within a few centimetres of
//     touching, as under a door's lintel), the clear cells within two cells that a clear
//     segment from the rest point reaches.
//  4. Viewpoints: per cluster, reachable cells (sampled every other cell) within
//     [view_distance_min, view_distance_max] of its centroid with a line of sight to it
//     through cells not known occupied, the `viewpoints_per_target` nearest by travel.
//  5. Each viewpoint is scored by the strategy's own information terms (Planner::select) over
//     three views yawed towards the centroid (-0.5, 0, +0.5 rad), divided by an estimated
//     travel time (1.5 x path length / max_speed + the turns at rest to the viewpoint's
//     bearing and from it to the view, as for a straight path + a hover): mi, mi_mi and
//     cmi_mi choose differently here as they do locally. Targets below `min_gain` bits are not
//     worth a move.
//  6. The six best by that estimate get their paths shortened by line of sight (every segment
//     checked by dense samples against the masks) and turned into trajectories three ways:
//     through the waypoints without stopping (at 0.9 of the speed limit times the cosine of
//     the turn there), the same at half that speed, and stopping at every waypoint; straight
//     runs long enough cruise at 0.9 of the limit between a speed-up and a slow-down piece.
//     The ToF camera sees where the vehicle goes: the heading stays within
//     heading_tolerance_deg of the horizontal direction of travel, larger changes of heading
//     are turned at rest, segments the camera does not see from their heading (steep climbs
//     and descents) are flown at blind_speed at most, and every piece keeps within the
//     lattice's yaw acceleration and jerk. The vehicle stops facing the target, or up to
//     0.5 rad short of it towards its arrival where the target stays in the middle of its
//     camera's image. The fastest of the three that the strict rule finds clear is kept (passes
//     bend the path at waypoints, and doors leave the inflated vehicle centimetres of play), and
//     the best by gain per second of the actual trajectory is returned. The runner re-checks it
//     against every new map.
//  Paths and viewpoints keep to `view_z_min` and above (from a lower start they climb).
//  A person candidate to inspect (TargetCluster::inspect, inspection.hpp) has its viewpoints
//  in its sectors not yet seen at inspect_distance (min_travel does not apply), the
//  inspect_viewpoints nearest, each keeping inspect_margin more clearance, and its trajectory
//  hovers inspect_dwell at the end.
//
// Thread-safety: plan() is const (OpenMP inside the scoring only).
#include <cstdint>
#include <set>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/frontiers.hpp"
#include "mmx/planning/planner.hpp"

namespace mmx {

/// Config section `global`.
struct GlobalConfig {
  bool enabled = true;
  double dry_fraction = 0.2;        // local is dry below this share of the reference rate
  int dry_plans = 2;                // consecutive dry plans before a global move
  double handback_fraction = 0.25;  // a local plan this good ends a global move early
  // During a global move the local plan is scored at this beam stride first (0: the
  // planner's own stride); see ExplorationPlanner::plan.
  int handback_beam_stride = 16;
  double min_gain = 100.0;         // bits: a target's views must promise this much
  double bin_size = 1.0;           // m: frontier clustering
  int min_cells = 8;               // cells of a cluster
  double target_variance = 0.5;    // degC^2: occupied cells above this are thermal targets
  double view_distance_min = 0.6;  // m
  double view_distance_max = 2.0;  // m
  double min_travel = 1.5;         // m: closer viewpoints are the local planner's business
  double view_z_min = 1.0;         // m: global paths and viewpoints keep to this and above
  int viewpoints_per_target = 3;
  int max_targets = 256;        // the clusters nearest to the vehicle (straight line) considered
  double search_radius = 40.0;  // m: half-size of the searched box around the vehicle
  double max_speed = 1.0;       // m/s along a global path (at most the lattice's limit)
  int visit_limit = 2;          // a cluster bin chosen this often is given up
  double heading_tolerance_deg = 20.0;  // heading within this of the direction of travel
  double blind_speed = 0.25;            // m/s on segments the ToF camera does not see
  // Person search: thermal targets next to a cell whose temperature estimate is in warm_band
  // (degC) score warm_weight x their rate; 1 = off.
  std::vector<double> warm_band = {28.0, 38.0};
  double warm_weight = 1.0;
  // Person inspection (inspection.hpp): a warm candidate seen from fewer than
  // inspect_sectors of 8 bearings is flown to (a global move to a viewpoint in a sector not
  // yet seen) as soon as it is within inspect_radius; 0 = off.
  int inspect_sectors = 0;
  int inspect_min_cells = 4;  // warm cells of a candidate's column
  // A candidate with at least this many hot cells (occupied, estimated above warm_band) in
  // its columns is the fringe of a hot object (a rack, a radiator), not a person: no
  // candidate; 0 = off.
  int inspect_hot_cells = 0;
  int inspect_attempts = 5;     // searches that chose or failed a candidate before it is left
  double inspect_radius = 8.0;  // m, straight line from the vehicle
  double inspect_retry = 5.0;   // s after a search that found no move before the next
  // m from a candidate's centroid: far enough that a person's height fits in the thermal
  // image (+-17 deg: 1.5 m at 2.4 m), within its range (2.5 m).
  std::vector<double> inspect_distance = {1.2, 2.4};
  int inspect_viewpoints = 12;  // viewpoints scored per candidate
  double inspect_dwell = 2.0;   // s of hover at an inspection viewpoint (at least the lattice's)
  double inspect_margin = 0.1;  // m more clearance than a path's at an inspection viewpoint
  /// Warm cells are tracked (FrontierTracker) for the person search or the inspection.
  bool tracksWarm() const { return warm_weight > 1.0 || inspect_sectors > 0; }

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled, "travel to frontiers and thermal targets when local gain runs dry");
    v.field("dry_fraction", dry_fraction,
            "local planning is dry when its best rate is below this share of the reference "
            "rate (the largest median of 10 consecutive chosen local rates so far)",
            Range::open(0, 1));
    v.field("dry_plans", dry_plans, "consecutive dry plans before a global move",
            Range::atLeast(1));
    v.field("handback_fraction", handback_fraction,
            "during a global move, a local plan with at least this share of the reference rate "
            "takes over (at the lattice's speeds only, lattice.speed_values)",
            Range::open(0, 1));
    v.field("handback_beam_stride", handback_beam_stride,
            "during a global move still clear, the local plan that could take over is scored "
            "at this beam stride first (every n-th pixel per image axis, as "
            "planner.beam_stride), and again at planner.beam_stride, which decides, only if it "
            "reaches half of handback_fraction; otherwise the cheap plan is the move's fallback "
            "(its candidates checked for collision as any; a blocked move's replacement is "
            "planned at planner.beam_stride). 0: planner.beam_stride (no screening)",
            Range::atLeast(0));
    v.field("min_gain", min_gain, "bits a target's views must promise to be worth a move",
            Range::nonNegative());
    v.field("bin_size", bin_size, "edge of the cubes frontier cells are clustered in (m)",
            Range::positive());
    v.field("min_cells", min_cells, "cells a cluster needs", Range::atLeast(1));
    v.field("target_variance", target_variance,
            "occupied cells with a temperature variance above this are thermal targets (degC^2)",
            Range::positive());
    v.field("view_distance_min", view_distance_min, "closest viewpoint to a target (m)",
            Range::nonNegative());
    v.field("view_distance_max", view_distance_max, "farthest viewpoint from a target (m)",
            Range::positive());
    v.field("min_travel", min_travel,
            "viewpoints closer than this (path length, m) are left to the local planner",
            Range::nonNegative());
    v.field("view_z_min", view_z_min,
            "global paths and viewpoints keep to this altitude and above (m; from a lower start "
            "they climb): low flight among furniture is left to the local planner");
    v.field("viewpoints_per_target", viewpoints_per_target, "viewpoints scored per target",
            Range::closed(1, 64));
    v.field("max_targets", max_targets,
            "targets considered per global plan (the nearest, half of each kind)",
            Range::closed(1, 4096));
    v.field("search_radius", search_radius, "half-size of the box searched for paths (m)",
            Range::positive());
    v.field("max_speed", max_speed, "speed limit along a global path (m/s)", Range::positive());
    v.field("visit_limit", visit_limit, "times a target may be chosen before it is given up",
            Range::atLeast(1));
    v.field("heading_tolerance_deg", heading_tolerance_deg,
            "along a global path the heading stays within this angle of the horizontal "
            "direction of travel, so that the ToF camera sees where the vehicle goes; larger "
            "changes of heading are turned at rest (deg)",
            Range::closed(0, 90));
    v.field("blind_speed", blind_speed,
            "speed limit on a global path's segments the ToF camera does not see from the "
            "heading flown (steep climbs and descents; m/s)",
            Range::positive());
    v.field("warm_band", warm_band,
            "[min, max] temperature estimate (degC) of a warm cell, where a person may have been "
            "glimpsed (skin and clothing; a radiator is hotter)");
    v.field("warm_weight", warm_weight,
            "factor on the rate of thermal targets whose bin (bin_size) or a neighbouring one "
            "holds a warm cell, so that a glimpsed person is looked at from more sides (1 = off)",
            Range::atLeast(1));
    v.field("inspect_sectors", inspect_sectors,
            "person inspection: a candidate (a bin_size column with inspect_min_cells warm cells, "
            "warm_band) seen by the thermal camera from fewer than this many of 8 bearings "
            "(45-deg sectors around it) is flown to, to a viewpoint in a sector not yet seen, "
            "without waiting for local planning to run dry (0 = off)",
            Range::closed(0, 8));
    v.field("inspect_min_cells", inspect_min_cells, "warm cells a candidate's column needs",
            Range::atLeast(1));
    v.field("inspect_hot_cells", inspect_hot_cells,
            "hot cells (occupied, estimated above warm_band) in a candidate's columns that make "
            "it the fringe of a hot object, not a person: no candidate (0 = off)",
            Range::atLeast(0));
    v.field("inspect_attempts", inspect_attempts,
            "inspection searches that chose a candidate, or found no move to it, before it is "
            "left alone",
            Range::atLeast(1));
    v.field("inspect_radius", inspect_radius,
            "candidates within this straight-line distance of the vehicle are inspected (m)",
            Range::positive());
    v.field("inspect_retry", inspect_retry,
            "seconds after an inspection search that found no move before the next one",
            Range::nonNegative());
    v.field("inspect_distance", inspect_distance,
            "[min, max] distance of an inspection viewpoint from the candidate's centroid (m): "
            "far enough for a person's height to fit in the thermal image, within its range");
    v.field("inspect_viewpoints", inspect_viewpoints,
            "viewpoints scored per inspected candidate (the nearest by travel in its unseen "
            "sectors)",
            Range::closed(1, 256));
    v.field("inspect_dwell", inspect_dwell,
            "seconds an inspection move hovers at its viewpoint (at least lattice.hover_duration): "
            "more thermal frames of the candidate's side",
            Range::nonNegative());
    v.field("inspect_margin", inspect_margin,
            "an inspection viewpoint keeps this much more clearance to cells not clear for flight "
            "than a path does (m): inspections go round objects into narrow aisles, where a face "
            "seen only edge-on is held free by misses (traced: 6 cm from a server rack)",
            Range::nonNegative());
    v.check(inspect_distance.size() == 2 && 0.0 <= inspect_distance[0] &&
                inspect_distance[0] < inspect_distance[1],
            "inspect_distance", "must be [min, max] with 0 <= min < max");
    v.check(warm_band.size() == 2 && warm_band[0] < warm_band[1], "warm_band",
            "must be [min, max] with min < max");
    v.check(view_distance_max > view_distance_min, "view_distance_max",
            "must be greater than view_distance_min");
  }
};

struct GlobalPlan {
  bool found = false;
  Trajectory trajectory;  // stop, path, final turn and hover (world frame)
  TargetCluster target;
  Vec3 viewpoint = Vec3::Zero();
  double view_yaw = 0.0;
  double gain = 0.0;         // predicted bits of the views at the viewpoint
  double travel_time = 0.0;  // s, the score's denominator
  double path_length = 0.0;  // m
  int targets = 0;           // clusters considered
  int reachable = 0;         // of them, with a scored viewpoint
  /// How the search ended (global.csv `outcome`): the first step that left nothing.
  enum Outcome : int {
    kFound,         // a target and a clear trajectory to it
    kNoTargets,     // no cluster to consider (all given up, or none within search_radius)
    kStartBlocked,  // the rest point reaches no clear cell (it rests in contact)
    kNoViewpoint,   // no reachable viewpoint of any target
    kBelowMinGain,  // viewpoints, but none promising min_gain bits
    kNoClearPath,   // the best few found no trajectory clear by the strict rule
  };
  Outcome outcome = kNoTargets;
  static const char* outcomeName(Outcome o);
};

/// The clusters one global plan considers: those not in `given_up` within search_radius -
/// view_distance_max of `from` (per axis), nearest first by straight-line distance, at most
/// max_targets of them, half of the places for each kind (the rest to the other kind where a
/// kind has fewer): a room full of small thermal targets must not hide the frontiers beyond it.
std::vector<const TargetCluster*> consideredTargets(const std::vector<TargetCluster>& clusters,
                                                    const std::set<std::int64_t>& given_up,
                                                    const Vec3& from, const GlobalConfig& config);

class GlobalPlanner {
 public:
  GlobalPlanner(const GlobalConfig& config, const FeasibilityChecker& checker,
                const LatticeConfig& lattice, const Planner& planner);

  const GlobalConfig& config() const { return config_; }

  /// The best target among `clusters` (bins in `given_up` excluded) and the path to it.
  GlobalPlan plan(const VoxelMap& map, const std::vector<TargetCluster>& clusters,
                  const std::set<std::int64_t>& given_up, const FlatState& start) const;

 private:
  GlobalConfig config_;
  const FeasibilityChecker& checker_;
  LatticeConfig lattice_;
  const Planner& planner_;
};

}  // namespace mmx
