#pragma once
// Frontiers and thermal targets, the places a global move can go to (DESIGN.md, "Modes in
// the run loop"), kept incrementally from each update's changed cells (VoxelMap::
// changedCells()), never by a pass over the whole map:
//  - a frontier cell is known free with an unknown face neighbour (what the depth camera has
//    still to see, as in Yamauchi's frontiers and FUEL);
//  - a thermal target is an occupied cell whose temperature variance is still above
//    `target_variance` (seen by depth, not yet well by the thermal camera: the thermal
//    frontier) with a known-free face neighbour (its surface faces space a view can be
//    taken from);
//  - a warm cell is an occupied cell whose temperature estimate lies in a band (a person's
//    skin or clothing, not a radiator): where a person may have been glimpsed. Kept only when
//    the band is set (GlobalConfig::warm_band).
// A cell's status depends only on itself and its six face neighbours, so re-examining the
// changed cells and their neighbours after each update keeps the sets exact (tested against
// a full scan).
//
// Clusters: cells binned into cubes of `bin_size` (m) of the map's cells; a bin with at least
// `min_cells` cells of one kind is a cluster at the centroid of those cells.
//
// Each examined cell's membership of the three sets is kept as bits beside them (pages of
// the map's flat index, allocated on first touch), so that the sets are only touched where a
// cell's status changes: most re-examined cells keep theirs, and a hash lookup per set and
// cell was ~3 % of a building run and 7 % of a cave run (its map stage 9.0 -> 7.1 s).
//
// Thread-safety: update() mutates; the const members may run concurrently with each other.
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "mmx/common/types.hpp"
#include "mmx/map/voxel_map.hpp"

namespace mmx {

/// A cluster of frontier cells or thermal targets.
struct TargetCluster {
  enum Kind : int { kFrontier = 0, kThermal = 1 };
  Kind kind = kFrontier;
  std::int64_t bin = 0;  // key of its bin (deterministic order)
  Vec3 centroid = Vec3::Zero();
  int cells = 0;
  /// A thermal cluster whose bin or a neighbouring bin holds a warm cell.
  bool warm = false;
  /// A person candidate to inspect (inspection.hpp; kind kThermal, `bin` its column key):
  /// viewpoints only in the sectors of `allowed_sectors` around the centroid (bit s = sector
  /// s of bearingSector), and the candidate's own cells (horizontally within `radius` of the
  /// centroid) do not block the line of sight.
  bool inspect = false;
  std::uint8_t allowed_sectors = 0xFF;
  double radius = 0.0;
  /// Identifies the cluster's bin and kind across updates (for give-up lists); candidates to
  /// inspect have negative keys.
  std::int64_t key() const { return inspect ? -(bin + 1) : bin * 2 + kind; }
};

class FrontierTracker {
 public:
  /// Warm cells are tracked when warm_lo < warm_hi (degC).
  explicit FrontierTracker(double target_variance, double warm_lo = 0.0, double warm_hi = 0.0)
      : target_variance_(target_variance), warm_lo_(warm_lo), warm_hi_(warm_hi) {}

  /// Re-examines the cells changed by the map's last update and their face neighbours.
  void update(const VoxelMap& map);
  /// Re-examines every cell (the reference of update(), for tests; O(cells)).
  void rebuild(const VoxelMap& map);

  bool isFrontier(const VoxelMap& map, std::int64_t i) const;
  bool isThermalTarget(const VoxelMap& map, std::int64_t i) const;
  bool isWarm(const VoxelMap& map, std::int64_t i) const;
  /// Occupied with a temperature estimate above the warm band (a hot object, not a person).
  bool isHot(const VoxelMap& map, std::int64_t i) const;

  const std::unordered_set<std::int64_t>& frontiers() const { return frontier_; }
  const std::unordered_set<std::int64_t>& thermalTargets() const { return thermal_; }
  const std::unordered_set<std::int64_t>& warmCells() const { return warm_; }
  const std::unordered_set<std::int64_t>& hotCells() const { return hot_; }

  /// Clusters of both kinds, sorted by (kind, bin).
  std::vector<TargetCluster> clusters(const GridGeometry& g, double bin_size, int min_cells) const;

 private:
  void examine(const VoxelMap& map, std::int64_t i);
  /// kInWarm, kInHot or 0: one read of the cell for both.
  std::uint8_t warmth(const VoxelMap& map, std::int64_t i) const;

  double target_variance_;
  double warm_lo_, warm_hi_;
  std::unordered_set<std::int64_t> frontier_;
  std::unordered_set<std::int64_t> thermal_;
  std::unordered_set<std::int64_t> warm_;
  std::unordered_set<std::int64_t> hot_;
  std::vector<std::int64_t> scratch_;
  // Membership bits of cell i (kInFrontier | kInThermal | kInWarm | kInHot): page i >>
  // kPageBits.
  static constexpr int kPageBits = 12;
  enum : std::uint8_t { kInFrontier = 1, kInThermal = 2, kInWarm = 4, kInHot = 8 };
  std::vector<std::unique_ptr<std::uint8_t[]>> pages_;
  std::uint8_t& status(std::int64_t i);
};

}  // namespace mmx
