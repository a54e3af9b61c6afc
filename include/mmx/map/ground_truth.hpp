#pragma once
// Ground truth for the map (beyond the paper): the scene's surface voxelised once at map
// resolution, and per-frame metrics of a VoxelMap against it. Independent of the scene
// module: the input is a plain triangle soup.
#include <cstdint>
#include <limits>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"
#include "mmx/map/grid.hpp"

namespace mmx {

class VoxelMap;

/// The surface cells of a mesh on a grid, with their true temperature and the cells of
/// each person / heat source.
struct GroundTruth {
  std::vector<std::int64_t> cells;  // flat indices of the surface cells, ascending
  std::vector<float> temperature;   // true temperature of cells[k] (degC)
  std::vector<std::vector<std::int64_t>> source_cells;  // per source id, ascending
};

/// Voxelise a triangle soup on grid g. A cell is a surface cell if a triangle overlaps it
/// (exact separating-axis test), a cell being the half-open box [lo, hi) as in
/// GridGeometry::cellOf, so a triangle lying on a face between two cells belongs to the
/// upper one only. Cells outside the grid are dropped.
///   vertices: mesh vertices (world frame, m); indices: 3 per triangle;
///   vertex_temperature: degC per vertex; triangle_source: per triangle, -1 = none, else the
///   index of the person / heat source the triangle belongs to (empty = no sources).
/// The true temperature of a cell is the mean, over the triangles overlapping it, of the
/// temperature (barycentric interpolation) at the triangle's point closest to the cell
/// centre.
GroundTruth voxelizeSurface(const GridGeometry& g, const std::vector<Vec3f>& vertices,
                            const std::vector<std::uint32_t>& indices,
                            const std::vector<float>& vertex_temperature,
                            const std::vector<int>& triangle_source);

/// Whether a triangle overlaps an axis-aligned box (closed), separating-axis theorem
/// (Akenine-Moeller).
bool triangleOverlapsBox(const Vec3& box_center, const Vec3& box_half, const Vec3& a, const Vec3& b,
                         const Vec3& c);

/// The surface cells of `truth` that `map` holds clear for flight (VoxelMap::clearForFlight):
/// cells a planner may fly through although the mesh passes through them. A diagnostic of the
/// map's flight safety, O(surface cells).
std::int64_t surfaceCellsClearForFlight(const GroundTruth& truth, const VoxelMap& map);

/// Config section `metrics`.
struct MetricsConfig {
  // A cell's temperature counts as known once its variance is below this (degC^2).
  double thermal_variance_threshold = 0.1;
  // A source is observed with confidence once this share of its cells has a known
  // temperature.
  double source_confidence_fraction = 0.5;

  template <class V>
  void visit(V& v) {
    v.field("thermal_variance_threshold", thermal_variance_threshold,
            "a cell's temperature is known once its variance is below this (degC^2)",
            Range::positive());
    v.field("source_confidence_fraction", source_confidence_fraction,
            "a person / heat source is observed with confidence once this share of its cells "
            "has a known temperature",
            Range::closed(0.0, 1.0));
  }
};

/// Metrics of one frame.
struct MapMetrics {
  double surface_coverage = 0.0;  // share of ground-truth surface cells known occupied
  double thermal_coverage = 0.0;  // share with a temperature of variance below the threshold
  double thermal_rmse = std::numeric_limits<double>::quiet_NaN();  // of s_hat on surface cells
                                                                   // with an estimate (degC)
  // Calibration of the thermal filter over the same cells: the share whose error
  // |s_hat - true| is at most 2 sigma (sigma^2 the cell's variance), and the mean of
  // error^2 / sigma^2 (normalised squared error, 1 for a calibrated Gaussian filter); NaN
  // before any estimate.
  double thermal_within_2sigma = std::numeric_limits<double>::quiet_NaN();
  double thermal_nees = std::numeric_limits<double>::quiet_NaN();
  std::int64_t estimated_cells = 0;     // surface cells with a temperature estimate
  std::vector<double> source_fraction;  // per source: share of its cells with known temperature
  // per source: share of its cells with a temperature estimate (seen by the thermal camera at
  // least once, known or not)
  std::vector<double> source_seen_fraction;
  std::vector<double> source_first_observed;  // per source: time first observed with
                                              // confidence (s), NaN until then
};

/// Per-frame metrics of a map against the ground truth, remembering the first time each
/// source was observed with confidence. Kept incrementally: each surface cell's contribution
/// is stored, and only the cells a map update changed (VoxelMap::changedCells) are looked at
/// again, so an update costs O(changed cells), not O(surface cells) (a large scan has millions).
/// Counts are exact; the error sums are kept as integers in units of 2^-32 (degC^2 and
/// normalised), so they do not depend on the order in which cells changed. A map update not
/// absorbed, or another map, is detected by the map's change-set count and answered with a full
/// pass: a missed call costs time, never a wrong metric.
/// Thread-safety: none (one tracker per run).
class GroundTruthTracker {
 public:
  GroundTruthTracker(GroundTruth truth, const MetricsConfig& config);
  /// Takes in the cells the map's last integrate() or markFree() changed; call after each of
  /// them (update() does it for the last one). The map must have the grid the truth was made on.
  void absorb(const VoxelMap& map);
  /// Metrics of the map at time t (s).
  const MapMetrics& update(const VoxelMap& map, double t);
  const MapMetrics& metrics() const { return metrics_; }
  const GroundTruth& truth() const { return truth_; }

 private:
  // Where the truth's cells are stored in the blocks of a grid of dimensions located_dims_:
  // block id << (3 * CellBlock::kShift) | offset in the block, per cell.
  void locate(const VoxelMap& map);
  // Every cell from the map again.
  void rebuild(const VoxelMap& map);
  // Truth cell k from the map: its contribution replaces the stored one in the totals.
  void refresh(const VoxelMap& map, std::size_t k);

  // State bits of a truth cell.
  static constexpr std::uint8_t kOccupied = 1, kKnownTemperature = 2, kEstimated = 4,
                                kWithin2Sigma = 8;

  GroundTruth truth_;
  MetricsConfig config_;
  MapMetrics metrics_;
  Vec3i located_dims_ = Vec3i::Zero();
  std::vector<std::int64_t> cell_at_;
  // Truth cell of a map index: open addressing over (index, k) pairs, key -1 = empty slot.
  std::vector<std::int64_t> slot_key_;
  std::vector<std::int32_t> slot_cell_;
  int slot_shift_ = 64;
  std::int64_t truthCellOf(std::int64_t i) const;  // -1: not a surface cell
  // The sources each truth cell belongs to: source_of_[source_begin_[k] .. source_begin_[k+1]).
  std::vector<std::int32_t> source_begin_, source_of_;
  // Per truth cell: state bits, squared error and normalised squared error (0 without an
  // estimate).
  std::vector<std::uint8_t> state_;
  std::vector<double> error2_, nees_;
  // Totals over the truth cells, and per source the cells with a known temperature / any.
  std::int64_t occupied_ = 0, known_temperature_ = 0, estimated_ = 0, within_2sigma_ = 0;
  __int128 error2_q_ = 0, nees_q_ = 0;
  std::vector<std::int64_t> source_known_, source_seen_;
  // The map and change set absorbed last (nullptr: none yet).
  const VoxelMap* absorbed_map_ = nullptr;
  std::int64_t absorbed_sets_ = -1;
};

}  // namespace mmx
