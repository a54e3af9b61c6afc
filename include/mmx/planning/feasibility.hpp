#pragma once
// Plan-time feasibility of the candidates (Sect. IV-A, III-C), conservative by design.
//
// Map view: a cell is clear only when it is known free (observed, p(o) < free_probability),
// no surface (hit again while occupied, or a return deep inside it), and firmly free if it held a
// return (clearForFlight: misses through a partly filled cell erase it; found by crashes onto a
// table's edge in the building and a chair backrest in the office). Occupied, unknown and uncertain
// cells block, and so does the outside of the map. The vehicle is its collision ellipsoid
// (semi-axes r, r, h) inflated by safety_margin plus tracking_bound on every axis. A position p
// collides with cell b (the closed box [lo, hi]) iff
//     sum_i (gap_i / a_i)^2 < 1,   gap_i = max(0, lo_i - p_i, p_i - hi_i),
// the inflated ellipsoid around p overlaps the box (touching a face is not overlapping; no
// exception relies on surfaces lying on cell faces). The "contact depth" of p is that sum
// minimised over the blocked cells, capped at 1 (1 = clear).
//
// What is checked: every sample (lattice.hpp: at most sample_spacing apart) of every edge
// of a candidate's chain, and the stop from the end of its first edge: the vehicle executes
// the first edge and then that stop unless a later plan replaces it, so edge + stop is the
// committed fallback, verified before it is flown. The stop-and-hover candidate is checked
// like any other; it is infeasible when its path is not clear. Each new map re-checks what is
// left of the committed motion (pathClear): with safety_margin to decide whether to replan at
// once, with keep_margin (Margin::kKeep) whether it may be flown on when nothing new is.
//
// The distance needed to stop is not a speed-dependent inflation here: the stop itself
// (stopAndHoverPiece from the first edge's end, the piece the vehicle would fly) is sampled
// and checked, which bounds it exactly instead of by a margin.
//
// Three rules keep the vehicle from being pinned without exempting anything:
//  - At rest, a candidate that does not translate (yaw in place, hover) keeps the vehicle in
//    the volume it already occupies (the ellipsoid is symmetric about z): it is feasible iff
//    no occupied cell overlaps the true ellipsoid inflated by tracking_bound alone.
//  - Backing out of contact: when the start itself is in contact (depth d0 < 1, e.g. a cell
//    turned uncertain after the vehicle got there), a path may begin in contact as long as
//    its depth never decreases until it is clear, and once clear it must stay clear.
//  - Altitude band [z_min, z_max], widened to the start's altitude when it is outside.
//
// How (chosen by measurement, tests/bench/bench_lattice.cpp; on the office map the masks
// take 3.3 ms CPU per depth-1 step against 8.5 ms for the exact test of every sample, 16 ms
// against 117 ms at depth 2): once per planning step the
// cells around all candidates are copied into a local state grid, and two inflated masks
// are built by separable min-convolutions (exact): "maybe" (some point of the cell may
// collide) and "surely" (every point of the cell collides). A sample is one lookup, except
// in the thin shell between the masks where the exact depth is computed over the few
// blocked cells in reach. Equal to the brute-force test (tested). Edges are checked once
// and inherited down the tree.
//
// Thread-safety: a FeasibilityChecker keeps no state between calls; its const methods may
// run concurrently with each other and with const use of the map.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/map/grid.hpp"
#include "mmx/planning/lattice.hpp"

namespace mmx {

/// Config section `feasibility`. The defaults are the safe ones.
struct FeasibilityConfig {
  double z_min = 0.33;           // m, world (Sect. IV-A)
  double z_max = 3.0;            // m
  double safety_margin = 0.05;   // m, added to every semi-axis of the collision ellipsoid
  double tracking_bound = 0.03;  // m, bound on the controller's position error (measured 9 mm)
  // A motion already committed to is given up (nothing feasible: an emergency stop) only when
  // it comes within keep_margin of a blocked cell, not within safety_margin: a cell beside the
  // path that turns blocked in the outer shell of the planning margin (a return deep in a
  // rock cell the vehicle passes, README "Safe flight") leaves the vehicle a checked motion.
  double keep_margin = 0.0;  // m
  // New motions that move where the ToF camera does not look (a lattice candidate's first
  // edge or its stop, the blind samples of a global move) keep the keep ellipsoid (true +
  // keep_margin + tracking_bound) clear of cells that are clear for flight but have held a
  // return: such a cell lies at a surface, partly filled, and a later return can block it
  // again beside a motion just planned past it sideways, climbing or lifting off (the
  // emergency stops traced in session 20); the motion then still keeps keep_margin to it and
  // is flown on. For every motion (not only blind ones) it shut the building's doors. On by
  // default since session 21 (README "Safe flight": 120 + 30 runs, the reference results'
  // only emergency stop gone, coverage and gains within the seed-to-seed noise).
  bool hit_keep = true;

  template <class V>
  void visit(V& v) {
    v.field("z_min", z_min, "lowest allowed altitude of a path (m)");
    v.field("z_max", z_max, "highest allowed altitude of a path (m)");
    v.field("safety_margin", safety_margin,
            "margin added to every semi-axis of the vehicle's collision ellipsoid (m)",
            Range::nonNegative());
    v.field("tracking_bound", tracking_bound,
            "bound on the tracking error, added to the semi-axes as well (m); at rest it alone "
            "inflates the vehicle for yaw in place and hover",
            Range::nonNegative());
    v.field("keep_margin", keep_margin,
            "margin a committed motion (lattice step, escape or global move) must keep to "
            "blocked cells to be flown on when no new plan is feasible (m, at most "
            "safety_margin); new plans keep safety_margin, tracking_bound applies to both",
            Range::nonNegative());
    v.field("hit_keep", hit_keep,
            "new motions that move where the ToF camera does not look (a candidate's first edge "
            "or its stop, a global move's blind samples) keep the vehicle's keep ellipsoid "
            "(keep_margin) clear of cells clear for flight that have held a return, so that "
            "they stay flyable if such a cell is hit again");
    v.check(z_max > z_min, "z_max", "must be greater than z_min");
    v.check(keep_margin <= safety_margin, "keep_margin", "must not exceed safety_margin");
  }
};

/// Which margin a path is checked with: safety_margin (a new plan) or keep_margin (a motion
/// already committed to, flown on when nothing new is feasible). kNoNearer: keep_margin, but a
/// path that starts within it need only never come nearer to a blocked cell (the contact
/// depth never decreasing) and need not end clear: the test of a stop from a state a new
/// return has put within keep_margin of a cell (a stop can only end near where it starts).
enum class Margin { kPlan, kKeep, kNoNearer };

/// FeasibilityConfig::hit_keep: a motion slower than this (m/s) counts as seen wherever it
/// goes (a hover's drift, a turn in place).
constexpr double kHitKeepBlindSpeed = 0.05;

/// Outcome of one planning step's check.
struct FeasibilityResult {
  std::vector<std::uint8_t> edge_ok;       // per edge of the CandidateSet, inherited
  std::vector<std::uint8_t> stop_ok;       // per edge: its stop is clear (root edges)
  std::vector<std::uint8_t> candidate_ok;  // per candidate: chain and committed stop clear
  int num_feasible = 0;                    // candidates with candidate_ok
  int num_moves = 0;       // feasible candidates that translate (not yaw/hover in place)
  double start_depth = 1;  // contact depth of the start (1 = clear)
  std::int64_t samples_checked = 0;
  std::int64_t exact_tests = 0;  // samples that needed the exact per-cell test
};

/// Cell states of a local grid.
enum : std::uint8_t { kCellClear = 0, kCellBlocked = 1, kCellOccupied = 2 };

/// The cells around a planning step: a box of the map's cells (local coordinates, x
/// fastest) holding kCellClear, kCellBlocked (unknown, uncertain, outside) or kCellOccupied.
struct LocalBlockedGrid {
  GridGeometry geometry;             // aligned with the map's cells
  Vec3i map_offset = Vec3i::Zero();  // local cell (0,0,0) is map cell map_offset
  std::vector<std::uint8_t> blocked;
};

/// Inflated masks of a local grid for one ellipsoid (see "How" above): maybe(c) < 1 where
/// some point of cell c may collide, surely(c) < 1 where every point does.
struct ClearanceMasks {
  bool any_blocked = false;  // false: nothing blocked, every point is clear (masks empty)
  std::vector<float> maybe, surely;
};

class FeasibilityChecker {
 public:
  /// collision_semi_axes: the vehicle's true ellipsoid (r, r, h), normally
  /// (collision_radius, collision_radius, collision_half_height) of QuadrotorConfig.
  FeasibilityChecker(const FeasibilityConfig& config, const Vec3& collision_semi_axes);

  const FeasibilityConfig& config() const { return config_; }
  /// Semi-axes of the inflated ellipsoid every translation is checked with (m).
  const Vec3& semiAxes() const { return axes_; }
  /// Semi-axes of the vehicle at rest: the true ellipsoid plus tracking_bound (m).
  const Vec3& restAxes() const { return rest_axes_; }
  /// Semi-axes a committed motion is kept with: the true ellipsoid plus keep_margin and
  /// tracking_bound (m).
  const Vec3& keepAxes() const { return keep_axes_; }

  /// Checks every candidate of `set` against `map`, any type with
  ///   const GridGeometry& geometry() const; bool clearForFlight(std::int64_t) const;
  ///   bool occupied(std::int64_t) const; and both of them of a cell's coordinates (const
  ///   Vec3i&), which fill() uses.
  /// (VoxelMap).
  /// With hit_keep, `blind_roots` (per edge of `set`, 1: a root edge that or whose stop
  /// moves where the ToF camera does not look) selects the edges the rule applies to.
  template <class Map>
  FeasibilityResult check(const Map& map, const CandidateSet& set,
                          const std::vector<std::uint8_t>& blind_roots = {}) const {
    LocalBlockedGrid local = localBox(map.geometry(), set.origin, set.samples, set.stop_samples);
    fill(map, local);
    const bool any_blind =
        std::find(blind_roots.begin(), blind_roots.end(), 1) != blind_roots.end();
    if (!config_.hit_keep || !any_blind) return checkBlocked(local, set);
    return checkBlocked(local, set, hitCells(map, local), blind_roots);
  }

  /// Whether the rest of a committed trajectory (its samples from now on, `samples[0]` the
  /// current reference position) may still be flown on `map`, by the same rules, with the
  /// margin `margin` says.
  template <class Map>
  bool pathClear(const Map& map, const std::vector<Vec3>& samples, bool at_rest,
                 Margin margin = Margin::kPlan) const {
    if (samples.empty()) return true;
    LocalBlockedGrid local = localBox(map.geometry(), samples.front(), samples, {});
    fill(map, local);
    return pathClearLocal(local, samples, at_rest, margin);
  }

  /// The box of map cells covering `origin` and every sample with a margin of the semi-axes
  /// plus one cell, states still all clear (0). Non-finite samples are left out.
  LocalBlockedGrid localBox(const GridGeometry& map_geometry, const Vec3& origin,
                            const std::vector<Vec3>& samples,
                            const std::vector<Vec3>& more_samples) const;

  /// Copies the map's states into `local`: clear only when clear for flight (known free,
  /// never hit).
  template <class Map>
  static void fill(const Map& map, LocalBlockedGrid& local) {
    const GridGeometry& mg = map.geometry();
    const Vec3i& d = local.geometry.dims;
    // Planes in parallel (each cell written once, from the map only): a global search fills
    // boxes of up to 4 M cells. Small boxes (a candidate's) stay on the calling thread.
#pragma omp parallel for schedule(static) if (local.geometry.numCells() >= 65536)
    for (int z = 0; z < d.z(); ++z)
      for (int y = 0; y < d.y(); ++y)
        for (int x = 0; x < d.x(); ++x) {
          const Vec3i c = local.map_offset + Vec3i(x, y, z);
          std::uint8_t state = kCellBlocked;
          if (mg.inside(c))
            state = map.occupied(c)         ? kCellOccupied
                    : map.clearForFlight(c) ? kCellClear
                                            : kCellBlocked;
          local.blocked[static_cast<size_t>(local.geometry.index(x, y, z))] = state;
        }
  }

  /// The cells of a filled `local` that are clear there but have held a return
  /// (FeasibilityConfig::hit_keep) as kCellBlocked, all others kCellClear; the map type also
  /// needs bool everHit(const Vec3i&) const.
  template <class Map>
  static LocalBlockedGrid hitCells(const Map& map, const LocalBlockedGrid& local) {
    LocalBlockedGrid hits;
    hits.geometry = local.geometry;
    hits.map_offset = local.map_offset;
    hits.blocked.assign(local.blocked.size(), kCellClear);
    const Vec3i& d = local.geometry.dims;
#pragma omp parallel for schedule(static) if (local.geometry.numCells() >= 65536)
    for (int z = 0; z < d.z(); ++z)
      for (int y = 0; y < d.y(); ++y)
        for (int x = 0; x < d.x(); ++x) {
          const size_t i = static_cast<size_t>(local.geometry.index(x, y, z));
          if (local.blocked[i] == kCellClear && map.everHit(local.map_offset + Vec3i(x, y, z)))
            hits.blocked[i] = kCellBlocked;
        }
    return hits;
  }

  /// Contact depth at p: min over cells of state >= min_state within reach of the
  /// ellipsoid `axes` around p of sum_i (gap_i / a_i)^2, capped at 1 (1 = clear).
  static double depthNear(const LocalBlockedGrid& local, const Vec3& p, const Vec3& axes,
                          std::uint8_t min_state = kCellBlocked);
  /// The same over every cell of the grid (the reference of the fast path, for tests).
  static double depthBruteForce(const LocalBlockedGrid& local, const Vec3& p, const Vec3& axes,
                                std::uint8_t min_state = kCellBlocked);

  /// The relaxed rule of an escape (escape.hpp) on `map`: occupied cells only, with the rest
  /// axes, the depth never decreasing while in contact; every sample's cell but the first's
  /// known free.
  template <class Map>
  bool escapeClear(const Map& map, const std::vector<Vec3>& samples) const {
    if (samples.empty()) return true;
    LocalBlockedGrid local = localBox(map.geometry(), samples.front(), samples, {});
    fill(map, local);
    return escapeClearLocal(local, samples);
  }
  bool escapeClearLocal(const LocalBlockedGrid& local, const std::vector<Vec3>& samples) const;

  /// The masks of `local` for the ellipsoid `axes` (separable min-convolutions, exact).
  static ClearanceMasks masks(const LocalBlockedGrid& local, const Vec3& axes);
  /// Contact depth at p by the masks, the exact test only in the shell between them; while
  /// not `in_contact` a surely colliding p answers 0. Counts exact tests in n_exact.
  static double depthMasked(const LocalBlockedGrid& local, const ClearanceMasks& masks,
                            const Vec3& p, const Vec3& axes, bool in_contact,
                            std::int64_t& n_exact);

  /// The check proper, on a filled local grid; with `hits` (hitCells of it), the root edges
  /// `blind_roots` marks and their stops also keep the keep ellipsoid outside its blocked
  /// cells (FeasibilityConfig::hit_keep).
  FeasibilityResult checkBlocked(const LocalBlockedGrid& local, const CandidateSet& set,
                                 const LocalBlockedGrid& hits = LocalBlockedGrid(),
                                 const std::vector<std::uint8_t>& blind_roots = {}) const;
  /// The hit_keep rule along a path on `hits` (hitCells): every sample `blind` marks keeps
  /// the keep ellipsoid clear of its blocked cells, but for a start in contact backing out
  /// (the depth never decreasing until clear); the other samples count as clear.
  bool blindClearLocal(const LocalBlockedGrid& hits, const std::vector<Vec3>& samples,
                       const std::vector<std::uint8_t>& blind) const;
  /// pathClear on a filled local grid.
  bool pathClearLocal(const LocalBlockedGrid& local, const std::vector<Vec3>& samples, bool at_rest,
                      Margin margin = Margin::kPlan) const;

 private:
  FeasibilityConfig config_;
  Vec3 axes_;
  Vec3 rest_axes_;
  Vec3 keep_axes_;
};

}  // namespace mmx
