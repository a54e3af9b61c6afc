#pragma once
// Plan-time feasibility of the candidates (Sect. IV-A, III-C): every feasibility sample of a
// path (lattice.hpp: at most sample_spacing apart) must lie within z in [z_min, z_max] and
// keep the vehicle's collision ellipsoid (semi-axes r, r, h) clear of every blocked cell:
// occupied, and by config unknown (cells outside the map count as unknown; unknown cells
// that overlap the vehicle at the start are free, since the vehicle is there). A sample p
// collides with cell b (the closed box [lo, hi]) iff
//     sum_i (gap_i / a_i)^2 < 1,   gap_i = max(0, lo_i - p_i, p_i - hi_i),  a = (r, r, h),
// i.e. the ellipsoid around p overlaps the box: "cells inflated by the robot radius".
//
// How (chosen by measurement, tests/bench/bench_lattice.cpp): once per planning step the
// cells around all candidates are copied into a local blocked mask, and two inflated
// masks are built from it by separable min-convolutions (exact, O(cells * window)):
//   - "maybe": some point of the cell may collide (box-to-box gaps),
//   - "surely": every point of the cell collides (farthest-point gaps).
// A sample is then one lookup, except in the thin shell between the two masks where the
// exact test above runs over the few blocked cells of its window. The result equals the
// brute-force test of every sample against every blocked cell (tested), at a cost per
// sample that does not grow with the radius. The per-segment alternative (traverseSegment
// between consecutive samples on the "maybe" mask) is measured in the benchmark too.
//
// Edges are checked once and inherited down the tree: an edge is feasible iff its own
// samples are and its parent is. The stop-and-hover candidate is always reported feasible
// (so the planner always has an action); whether its path is actually clear is reported
// separately.
//
// Thread-safety: a FeasibilityChecker keeps no state between calls; check() is const and
// may run concurrently with other check() calls and with const use of the map.
#include <cstdint>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/map/grid.hpp"
#include "mmx/planning/lattice.hpp"

namespace mmx {

/// Config section `planning.feasibility`.
struct FeasibilityConfig {
  double z_min = 0.33;              // m, world (Sect. IV-A)
  double z_max = 3.0;               // m
  bool unknown_is_blocked = false;  // treat unknown cells (and outside the map) as occupied
  double safety_margin = 0.0;       // added to the vehicle's collision semi-axes (m)
  bool touching_blocks = false;     // an ellipsoid exactly touching a blocked cell's face
  bool braking_check = true;        // a candidate ending at speed must be able to stop

  template <class V>
  void visit(V& v) {
    v.field("z_min", z_min, "lowest allowed altitude of a path (m)");
    v.field("z_max", z_max, "highest allowed altitude of a path (m)");
    v.field("unknown_is_blocked", unknown_is_blocked,
            "paths must also keep clear of unknown cells (and of the outside of the map)");
    v.field("safety_margin", safety_margin, "margin added to the vehicle's collision size (m)",
            Range::nonNegative());
    v.field("braking_check", braking_check,
            "a candidate that ends at speed is feasible only if the stop from its end (coasting "
            "v * lattice.hover_duration / 2) is clear too");
    v.field("touching_blocks", touching_blocks,
            "a vehicle volume exactly touching a blocked cell's face collides (lattice altitudes "
            "put it on cell faces; false: touching is clear, see results/README.md)");
    v.check(z_max > z_min, "z_max", "must be greater than z_min");
  }
};

/// Outcome of one planning step's check.
struct FeasibilityResult {
  std::vector<std::uint8_t> edge_ok;       // per edge of the CandidateSet, inherited
  std::vector<std::uint8_t> candidate_ok;  // per candidate; the hover candidate is always 1
  bool hover_clear = true;                 // the hover path itself is clear
  int num_feasible = 0;                    // candidates with candidate_ok, hover included
  std::int64_t samples_checked = 0;
  std::int64_t exact_tests = 0;  // samples that needed the exact per-cell test
};

/// The blocked cells around a planning step: a box of the map's cells (local coordinates,
/// x fastest), 1 = blocked.
struct LocalBlockedGrid {
  GridGeometry geometry;             // aligned with the map's cells
  Vec3i map_offset = Vec3i::Zero();  // local cell (0,0,0) is map cell map_offset
  std::vector<std::uint8_t> blocked;
};

class FeasibilityChecker {
 public:
  /// collision_semi_axes: the vehicle's ellipsoid (r, r, h), normally
  /// (collision_radius, collision_radius, collision_half_height) of QuadrotorConfig.
  /// stop_duration: of the stop-and-hover piece from speed (LatticeConfig::hover_duration),
  /// for the braking check.
  FeasibilityChecker(const FeasibilityConfig& config, const Vec3& collision_semi_axes,
                     double stop_duration = 1.0);

  const FeasibilityConfig& config() const { return config_; }
  /// Semi-axes including the safety margin (m).
  const Vec3& semiAxes() const { return axes_; }

  /// Checks every candidate of `set` against `map`, any type with
  ///   const GridGeometry& geometry() const; bool known(std::int64_t) const;
  ///   bool occupied(std::int64_t) const;
  /// (VoxelMap). Blocked = occupied, or unknown when unknown_is_blocked.
  template <class Map>
  FeasibilityResult check(const Map& map, const CandidateSet& set) const {
    LocalBlockedGrid local = localBox(map.geometry(), set);
    const GridGeometry& mg = map.geometry();
    const Vec3i& d = local.geometry.dims;
    const bool unknown_blocked = config_.unknown_is_blocked;
    // Copy the cells' state once; outside the map counts as unknown. Cells the vehicle
    // overlaps at the start do not block its way: it is there (unknown cells there are free
    // space), and an occupied cell it already overlaps (a cell is coarser than the surface in
    // it, and tracking is not exact) must not pin it in place. Such an occupied cell must be
    // left, though: a candidate is only feasible if its end is clear of them (below).
    const Vec3i start_lo = mg.cellOf(set.origin - axes_), start_hi = mg.cellOf(set.origin + axes_);
    std::vector<Vec3i> start_occupied;
    for (int z = 0; z < d.z(); ++z)
      for (int y = 0; y < d.y(); ++y)
        for (int x = 0; x < d.x(); ++x) {
          const Vec3i c = local.map_offset + Vec3i(x, y, z);
          const bool inside = mg.inside(c);
          const std::int64_t i = inside ? mg.index(c) : -1;
          std::uint8_t b =
              (inside && map.occupied(i)) || (unknown_blocked && !(inside && map.known(i)));
          if (b && (c.array() >= start_lo.array()).all() && (c.array() <= start_hi.array()).all() &&
              overlapsVehicle(mg, c, set.origin)) {
            if (inside && map.occupied(i)) start_occupied.push_back(c);
            b = 0;
          }
          local.blocked[static_cast<size_t>(local.geometry.index(x, y, z))] = b;
        }
    FeasibilityResult result = checkBlocked(local, set);
    if (!start_occupied.empty()) leaveStartContact(mg, start_occupied, set, result);
    if (config_.braking_check) brakingClear(local, set, 0.5 * mg.resolution, result);
    return result;
  }

  /// The box of map cells that covers every sample of `set` with a margin of the semi-axes
  /// plus one cell, blocked mask still empty (all 0).
  LocalBlockedGrid localBox(const GridGeometry& map_geometry, const CandidateSet& set) const;

  /// Whether cell c of grid g overlaps the vehicle's ellipsoid centred at p (the collision
  /// test of the header comment).
  bool overlapsVehicle(const GridGeometry& g, const Vec3i& c, const Vec3& p) const;

  /// Exact collision of the vehicle at p with the blocked cells of `local` near it.
  bool collidesNear(const LocalBlockedGrid& local, const Vec3& p) const;

  /// Rejects the candidates (hover excepted) that end at speed and could not stop: the
  /// straight coast of the stop-and-hover piece from their end, sampled every `spacing` m,
  /// must be clear of blocked cells (and inside the local box).
  void brakingClear(const LocalBlockedGrid& local, const CandidateSet& set, double spacing,
                    FeasibilityResult& result) const;

  /// Rejects the candidates (hover excepted) whose end still overlaps one of the occupied
  /// cells the vehicle overlapped at the start, so that such contact is only ever left.
  void leaveStartContact(const GridGeometry& g, const std::vector<Vec3i>& cells,
                         const CandidateSet& set, FeasibilityResult& result) const;

  /// The check proper, on a filled local grid.
  FeasibilityResult checkBlocked(const LocalBlockedGrid& local, const CandidateSet& set) const;

  /// Exact test of one point against every blocked cell of the local grid (the reference
  /// the fast path must equal; O(cells), for tests).
  bool collidesBruteForce(const LocalBlockedGrid& local, const Vec3& p) const;

 private:
  FeasibilityConfig config_;
  Vec3 axes_;
  // Normalised squared distance below which a cell overlaps the vehicle: 1, or just under 1
  // when touching is clear (lattice altitudes put the volume exactly on cell faces, where
  // rounding decided either way and an unseen layer below the vehicle could block every move).
  double overlap_ = 1.0;
  double stop_duration_ = 1.0;
};

}  // namespace mmx
