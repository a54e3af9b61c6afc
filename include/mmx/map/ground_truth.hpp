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
/// source was observed with confidence. Cost per update: O(surface cells), a block-table load
/// and the cell's channels per cell (where each cell is stored is worked out at the first
/// update on a grid of new dimensions).
/// Thread-safety: none (one tracker per run).
class GroundTruthTracker {
 public:
  GroundTruthTracker(GroundTruth truth, const MetricsConfig& config);
  /// Metrics of the map at time t (s). The map must have the grid the truth was made on.
  const MapMetrics& update(const VoxelMap& map, double t);
  const MapMetrics& metrics() const { return metrics_; }
  const GroundTruth& truth() const { return truth_; }

 private:
  // Where the truth's cells are stored in the blocks of a grid of dimensions located_dims_:
  // block id << (3 * CellBlock::kShift) | offset in the block, per cell and per source cell.
  void locate(const VoxelMap& map);

  GroundTruth truth_;
  MetricsConfig config_;
  MapMetrics metrics_;
  Vec3i located_dims_ = Vec3i::Zero();
  std::vector<std::int64_t> cell_at_;
  std::vector<std::vector<std::int64_t>> source_cell_at_;
};

}  // namespace mmx
