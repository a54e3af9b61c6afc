#pragma once
// The multimodal voxel map of Sect. II-B/II-C: a grid whose cells hold {p(o), sigma_m^2,
// s_hat}, updated from one ToF frame and (optionally) one thermal frame at a time, with the
// spatial and thermal entropies (the experiment's output) kept incrementally.
//
// Layout: the grid is an index space (GridGeometry::index, x fastest); the cells are stored
// sparsely in blocks of 8^3 allocated on first write (cell_blocks.hpp), so memory follows the
// observed volume, not the grid's. A cell never written reads as the prior (unknown, l0, prior
// thermal variance, no temperature). Per block, parallel channels:
//   log-odds (float), flags (uint8: known, has temperature), thermal mean (float, degC),
//   thermal variance (float, degC^2, the prior where no estimate), frame stamp (uint16).
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"
#include "mmx/map/cell_blocks.hpp"
#include "mmx/map/grid.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {

/// What a ToF beam without a return (NaN: nothing within [min_range, max_range]) does.
/// Where the map's grid comes from (MapConfig::extent).
enum class MapExtent {
  kScene,        // the ground-truth mesh's bounds + margin, their faces at cell centres
  kBox,          // bounds_min .. bounds_max, cell faces at whole multiples of the resolution
  kAroundStart,  // a box of `size` centred on the take-off position, cells as for kBox
};

enum class NoReturn {
  kClear,   // the beam's cells up to max_range are observed free
  kIgnore,  // the beam is dropped
};

/// Measurement variance sigma_r^2 of a thermal observation of a cell (eqs. 4-6).
enum class ThermalNoise {
  kOccupancy,            // sigma_r^2 = 1 - p(o): the paper's reading of eq. (9)
  kOccupancyPlusSensor,  // sigma_r^2 = 1 - p(o) + (sigma0 + sigma_per_m * r)^2
  kSensor,               // sigma_r^2 = (sigma0 + sigma_per_m * r)^2
};

/// Which cell a thermal pixel updates (Sect. III-B; the baseline of Sect. IV-A).
enum class ThermalAssociation {
  kStrategy,       // chosen by the planner's strategy (the experiment resolves it; the map
                   // alone reads it as kDependent): first_occupied for mi_mi, else dependent
  kDependent,      // the paper's two cases: the same frame's ToF point projected into the
                   // pixel (case 1), else the first cell known occupied up to t-1 (case 2)
  kFirstOccupied,  // the naive baseline: the first cell occupied after this frame's depth
                   // update along the pixel's beam within thermal range, depth used only
                   // to say whether a cell is occupied
};

/// sigma_r^2 of a thermal observation of a cell with occupancy p at range r_m (m) from the
/// thermal camera, floored at min_variance: the one formula the map's update and the
/// planner's prediction share.
inline double thermalNoiseVariance(ThermalNoise kind, double sigma0, double sigma_per_m,
                                   double min_variance, double p, double r_m) {
  const double sensor_sigma = sigma0 + sigma_per_m * r_m;
  double var = 0.0;
  switch (kind) {
    case ThermalNoise::kOccupancy:  // eq. (9): sigma_r^2 = 1 - p(o)
      var = 1.0 - p;
      break;
    case ThermalNoise::kOccupancyPlusSensor:
      var = 1.0 - p + sensor_sigma * sensor_sigma;
      break;
    case ThermalNoise::kSensor:
      var = sensor_sigma * sensor_sigma;
      break;
  }
  return var > min_variance ? var : min_variance;
}

/// Config section `map`. Log-odds values are natural-log odds, eq. (1).
struct MapConfig {
  double resolution = 0.1;  // cell edge (m)
  // The grid's extent and alignment. kScene reads the ground-truth mesh's bounds, which a
  // real vehicle does not know, and puts their faces at cell centres; kBox and kAroundStart
  // know nothing of the scene: the world frame's cell faces lie at multiples of resolution.
  MapExtent extent = MapExtent::kScene;
  double margin = 0.5;  // kScene: grid = scene bounds grown by this on every side (m, whole cells)
  Vec3 bounds_min = Vec3::Zero(), bounds_max = Vec3::Zero();  // kBox (m, world)
  Vec3 size = Vec3(40.0, 40.0, 8.0);                          // kAroundStart (m)
  // Inverse sensor model, eq. (3): l_t = clamp(l_{t-1} + ism - l0, min, max).
  double log_odds_hit = 0.85;   // ism value of the cell holding a return (p = 0.70)
  double log_odds_miss = -0.4;  // ism value of a cell a beam passes through (p = 0.40)
  double log_odds_min = -2.0;   // clamping bounds (p = 0.12 .. 0.97)
  double log_odds_max = 3.5;
  double log_odds_prior = 0.0;        // l0: every cell starts here (p = 0.5)
  double occupied_probability = 0.6;  // occupied(i): known and p(o) > this
  double free_probability = 0.45;     // free(i): known and p(o) < this
  NoReturn no_return = NoReturn::kClear;
  // A return lying at least surface_margin0 + surface_margin_per_m * range from its cell's
  // faces along its beam, both ways, marks the cell a surface at once (never clear for
  // flight): range noise cannot have carried it in from a neighbour. 2 sigma of the default
  // ToF noise (sensors.tof.noise_sigma0 and noise_sigma_per_m 0.005).
  double surface_margin0 = 0.01;       // m
  double surface_margin_per_m = 0.01;  // m per m of range
  // A miss leaves a cell that has held a return (kHit) as it is when its beam's return lies
  // less than this beyond the cell: a beam grazing a slanted surface passes through the empty
  // part of the cells the surface cuts and ends on the same surface close by, and would drive
  // them firmly free until a view face-on hits them again (the cave's emergency stops,
  // README). Beams through a doorway end far beyond it and still clear it. 0: off.
  double hit_keep_distance = 0.3;  // m
  // With hit_keep_distance: only beams that meet their surface more than this angle away from
  // its normal leave the cells as they are (the normal estimated from the neighbouring returns
  // of the ToF image, as a real pipeline would); beams meeting it face-on clear as without the
  // rule, so that a cell in front of a wall that range noise once hit is still cleared. 0: every
  // beam.
  double hit_keep_grazing_deg = 60.0;  // degrees
  // Bound of the map's storage: the block table and the blocks allocated (MapBudgetError at
  // construction when the table alone exceeds it, after the integrate() or markFree() call
  // that allocated past it otherwise).
  double memory_budget_mb = 1024.0;
  // OpenMP threads of integrate(): 0 = the OpenMP default (OMP_NUM_THREADS), n = at most n,
  // 1 = serial. A run uses one or all of them, whichever is faster (the runner times them,
  // ThreadTuner). Results do not depend on it.
  int threads = 0;
  // Thermal layer, eqs. (4)-(6).
  double thermal_prior_variance = 1.0;  // sigma_m^2 of a cell never observed (degC^2)
  double thermal_process_noise = 0.0;   // sigma_q^2 (degC^2), 0 = stationary, as in the paper
  ThermalAssociation thermal_association = ThermalAssociation::kStrategy;
  ThermalNoise thermal_noise = ThermalNoise::kOccupancy;
  double thermal_noise_sigma0 = 0.2;       // sensor term of sigma_r at zero range (degC)
  double thermal_noise_sigma_per_m = 0.2;  // its growth per metre from the thermal camera
  double thermal_min_variance = 1e-4;      // floor of sigma_r^2 (degC^2), keeps gains finite

  template <class V>
  void visit(V& v) {
    v.field("resolution", resolution, "voxel edge length (m)", Range::positive());
    v.choice("extent", extent,
             {{"scene", MapExtent::kScene},
              {"box", MapExtent::kBox},
              {"around_start", MapExtent::kAroundStart}},
             "the grid: the ground-truth mesh's bounds plus margin (faces at cell centres), the "
             "box bounds_min..bounds_max, or a box of size centred on the take-off position "
             "(both with cell faces at multiples of resolution, nothing taken from the scene)");
    v.field("margin", margin, "extent scene: the grid extends the scene bounds by this (m)",
            Range::nonNegative());
    v.field("bounds_min", bounds_min, "extent box: the grid's lower corner (m, world)");
    v.field("bounds_max", bounds_max, "extent box: the grid's upper corner (m, world)");
    v.field("size", size, "extent around_start: the grid's size, centred on the take-off (m)");
    v.check(bounds_min.allFinite() && bounds_max.allFinite(), "bounds_min",
            "bounds_min and bounds_max must be finite");
    if (extent == MapExtent::kBox) {
      const bool box_ok = (bounds_max.array() > bounds_min.array()).all();
      v.check(box_ok, "bounds_max", "must exceed bounds_min on every axis");
    }
    v.check((size.array() > 0.0).all(), "size", "must be positive on every axis");
    v.field("log_odds_hit", log_odds_hit, "inverse sensor model: log-odds of a cell with a return",
            Range::any());
    v.field("log_odds_miss", log_odds_miss,
            "inverse sensor model: log-odds of a cell a beam passes through", Range::any());
    v.field("log_odds_min", log_odds_min, "lower clamping bound of the log-odds", Range::any());
    v.field("log_odds_max", log_odds_max, "upper clamping bound of the log-odds", Range::any());
    v.field("log_odds_prior", log_odds_prior, "prior log-odds l0 of every cell (0: p = 0.5)",
            Range::any());
    v.field("occupied_probability", occupied_probability,
            "a known cell with p(o) above this is occupied", Range::open(0, 1));
    v.field("free_probability", free_probability, "a known cell with p(o) below this is free",
            Range::open(0, 1));
    v.choice("no_return", no_return, {{"clear", NoReturn::kClear}, {"ignore", NoReturn::kIgnore}},
             "ToF beams without a return: clear free space up to max range, or ignore them");
    v.field("surface_margin0", surface_margin0,
            "a return at least surface_margin0 + surface_margin_per_m * range inside its cell "
            "along its beam (both ways) marks the cell a surface, never clear for flight: range "
            "noise cannot have carried it in from a neighbouring cell (m)",
            Range::nonNegative());
    v.field("surface_margin_per_m", surface_margin_per_m,
            "growth of that margin per metre of range (m/m); about 2 sigma of the ToF range noise",
            Range::nonNegative());
    v.field("hit_keep_distance", hit_keep_distance,
            "a ToF miss leaves a cell that has held a return as it is when the beam's return lies "
            "less than this beyond the cell (beams grazing a slanted surface do not clear the "
            "cells it cuts); 0: off (m)",
            Range::nonNegative());
    v.field("hit_keep_grazing_deg", hit_keep_grazing_deg,
            "with hit_keep_distance, only beams meeting their surface more than this angle from "
            "its normal (estimated from neighbouring returns) leave such cells; 0: every beam "
            "(degrees)",
            Range::closed(0.0, 89.0));
    v.field("memory_budget_mb", memory_budget_mb,
            "largest map storage allowed (MiB): block table plus the blocks allocated as cells "
            "are observed; the run stops with an error when exceeded",
            Range::positive());
    v.field("threads", threads,
            "OpenMP threads of the map update: 0 = the OpenMP default, n = at most n, 1 = "
            "serial; a run times one against all and uses the faster (results are the same for "
            "any value)",
            Range::closed(0, 1024));
    v.field("thermal_prior_variance", thermal_prior_variance,
            "temperature variance of an unobserved cell (degC^2)", Range::positive());
    v.field("thermal_process_noise", thermal_process_noise,
            "Kalman process noise sigma_q^2 (degC^2), eq. (4)", Range::nonNegative());
    v.choice("thermal_association", thermal_association,
             {{"strategy", ThermalAssociation::kStrategy},
              {"dependent", ThermalAssociation::kDependent},
              {"first_occupied", ThermalAssociation::kFirstOccupied}},
             "which cell a thermal pixel updates: the paper's two dependent cases, the first "
             "occupied cell along the pixel's beam (the naive MI+MI baseline), or by strategy "
             "(first_occupied for mi_mi, dependent otherwise)");
    v.choice("thermal_noise", thermal_noise,
             {{"occupancy", ThermalNoise::kOccupancy},
              {"occupancy_plus_sensor", ThermalNoise::kOccupancyPlusSensor},
              {"sensor", ThermalNoise::kSensor}},
             "measurement variance sigma_r^2: 1 - p(o) (eq. 9), plus the sensor noise, or the "
             "sensor noise alone");
    v.field("thermal_noise_sigma0", thermal_noise_sigma0,
            "sensor term of sigma_r at zero range (degC)", Range::nonNegative());
    v.field("thermal_noise_sigma_per_m", thermal_noise_sigma_per_m,
            "growth of the sensor term of sigma_r per metre (degC/m)", Range::nonNegative());
    v.field("thermal_min_variance", thermal_min_variance, "floor of sigma_r^2 (degC^2)",
            Range::positive());
    v.check(log_odds_min < log_odds_max, "log_odds_max", "must be greater than log_odds_min");
    v.check(log_odds_prior >= log_odds_min && log_odds_prior <= log_odds_max, "log_odds_prior",
            "must lie within [log_odds_min, log_odds_max]");
    v.check(log_odds_hit > log_odds_prior, "log_odds_hit", "must be greater than log_odds_prior");
    v.check(log_odds_miss < log_odds_prior, "log_odds_miss", "must be less than log_odds_prior");
    v.check(free_probability <= occupied_probability, "free_probability",
            "must not exceed occupied_probability");
  }
};

/// Thrown when the map's storage would exceed memory_budget_mb: by the constructor (the block
/// table), by integrate() and markFree() (the blocks allocated so far; the map is complete
/// and consistent, only over budget).
class MapBudgetError : public std::runtime_error {
 public:
  MapBudgetError(const std::string& what, std::int64_t bytes_needed, std::int64_t budget_bytes)
      : std::runtime_error(what), bytes_needed_(bytes_needed), budget_bytes_(budget_bytes) {}
  std::int64_t bytesNeeded() const { return bytes_needed_; }
  std::int64_t budgetBytes() const { return budget_bytes_; }

 private:
  std::int64_t bytes_needed_;
  std::int64_t budget_bytes_;
};

/// Counts of one integrate() call.
struct IntegrateStats {
  std::int64_t tof_beams = 0;      // pixels of the ToF frame
  std::int64_t hit_cells = 0;      // cells updated as hits (one per cell per frame)
  std::int64_t miss_cells = 0;     // cells updated as misses (not those at the lower clamp)
  std::int64_t thermal_case1 = 0;  // thermal pixels associated with a ToF point (case 1)
  std::int64_t thermal_case2 = 0;  // thermal pixels that met a cell known occupied (case 2, or
                                   // the naive association's first occupied cell)
  std::int64_t thermal_cells = 0;  // cells whose temperature was updated
};

/// Entropy of a Bernoulli variable with log-odds l, in bits (stable for large |l|).
inline double binaryEntropyBitsFromLogOdds(double l) {
  const double a = std::fabs(l);
  const double e = std::exp(-a);  // = min(p, 1-p) / max(p, 1-p)
  // H = log(1 + e^-a) + a e^-a / (1 + e^-a), in nats.
  return (std::log1p(e) + a * e / (1.0 + e)) * 1.4426950408889634;
}

/// p(o) from the log-odds, eq. (2).
inline double probabilityFromLogOdds(double l) { return 1.0 - 1.0 / (1.0 + std::exp(l)); }

/// Differential entropy of a Gaussian of variance var, in bits: 1/2 log2(2 pi e var).
inline double gaussianEntropyBits(double var) {
  return 0.5 * std::log2(2.0 * kPi * 2.718281828459045 * var);
}

/// The sparse occupancy + thermal map.
///
/// Thread-safety: const members may be called concurrently from any number of threads;
/// integrate() must not run concurrently with any other member (it parallelises itself with
/// OpenMP over the ToF beams when config.threads != 1). Results are bit-identical whatever
/// the number of threads. Movable, not copyable. The entropies sum over every cell of the grid,
/// margin included, so only their differences (information gained) are meaningful.
class VoxelMap {
 public:
  static constexpr std::uint8_t kKnown = 1;        // flag: observed at least once
  static constexpr std::uint8_t kTemperature = 2;  // flag: has a temperature estimate
  static constexpr std::uint8_t kHit = 4;          // flag: has held a return at least once
  static constexpr std::uint8_t kSurface = 8;      // flag: hit again while occupied, or deep
  /// Bytes of storage per allocated cell (all channels).
  static constexpr std::int64_t kBytesPerCell = 4 + 1 + 4 + 4 + 2;
  static_assert(CellBlocks::kBlockBytes == CellBlock::kCells * kBytesPerCell + 12, "block layout");

  /// The grid over the bounds given, as config.extent says. kScene: over [bounds_min -
  /// margin, bounds_max + margin], the margin rounded up to whole cells and grown by half a
  /// cell on each side so that the faces of the bounds lie at cell centres: origin =
  /// bounds_min - (ceil(margin / resolution) + 1/2) * resolution. kBox, kAroundStart (the
  /// caller passes the box): the cells with faces at whole multiples of the resolution that
  /// cover [bounds_min, bounds_max], no margin. No cell is allocated yet. Throws MapBudgetError
  /// when the block table would exceed config.memory_budget_mb, std::invalid_argument on an invalid
  /// config or bounds.
  VoxelMap(const MapConfig& config, const Vec3& bounds_min, const Vec3& bounds_max);

  const GridGeometry& geometry() const { return geometry_; }
  const MapConfig& config() const { return config_; }
  std::int64_t numCells() const { return geometry_.numCells(); }

  // Per-cell state. i is a flat index of geometry(); O(1), no integer division.
  bool known(std::int64_t i) const {
    int o;
    return blocks_.cell(i, o)->flags[o] & kKnown;
  }
  float logOdds(std::int64_t i) const {
    int o;
    return blocks_.cell(i, o)->log_odds[o];
  }
  /// p(o), eq. (2); the prior (0.5 for l0 = 0) for an unknown cell.
  double probability(std::int64_t i) const { return probabilityFromLogOdds(logOdds(i)); }
  bool occupied(std::int64_t i) const {
    int o;
    const CellBlock* b = blocks_.cell(i, o);
    return occupiedAt(b, o);
  }
  /// occupied() and clearForFlight() of the cell at coordinates c (inside the grid), without
  /// the flat index's decomposition (the feasibility checks copy boxes of cells).
  bool occupied(const Vec3i& c) const {
    int o;
    const CellBlock* b = blocks_.cell(c, o);
    return occupiedAt(b, o);
  }
  bool clearForFlight(const Vec3i& c) const {
    int o;
    const CellBlock* b = blocks_.cell(c, o);
    return clearForFlightAt(b, o);
  }
  bool free(std::int64_t i) const {
    int o;
    const CellBlock* b = blocks_.cell(i, o);
    return (b->flags[o] & kKnown) && b->log_odds[o] < free_log_odds_;
  }
  /// What a flight may pass through: known free, never a surface (a cell hit again while it
  /// was occupied: a return confirmed by a later frame; or one that held a return deeper
  /// inside it along its beam than range noise reaches, MapConfig::surface_margin0: a 4 cm
  /// table top in the middle of a cell row, seen at grazing angles, was erased by beams over
  /// it and flown into in the building), and firmly free (log-odds below
  /// twice the miss step, p < 0.31 by default) if it ever held a return. Misses only say that
  /// some of a cell's volume is empty: a 5 cm chair backrest in a 10 cm cell collects hits
  /// from the front and misses through its empty half, and the misses drove it to the lower
  /// clamp (a crash in the office sweep). Stray returns of range noise in a cell beside a
  /// surface find it free (the beams to the surface keep clearing it) and are forgiven once
  /// beams crossed it since: counting every cell with returns in two frames as a surface
  /// closed doorways of the building (coverage 0.88 -> 0.75, one run trapped in a room).
  bool clearForFlight(std::int64_t i) const {
    int o;
    const CellBlock* b = blocks_.cell(i, o);
    return clearForFlightAt(b, o);
  }
  /// The cell has held a return at least once (flag kHit).
  bool everHit(std::int64_t i) const {
    int o;
    return blocks_.cell(i, o)->flags[o] & kHit;
  }
  bool everHit(const Vec3i& c) const {
    int o;
    return blocks_.cell(c, o)->flags[o] & kHit;
  }
  /// The cell was hit again while occupied (flag kSurface): never clear for flight.
  bool surface(std::int64_t i) const {
    int o;
    return blocks_.cell(i, o)->flags[o] & kSurface;
  }
  bool hasTemperature(std::int64_t i) const {
    int o;
    return blocks_.cell(i, o)->flags[o] & kTemperature;
  }
  /// Filtered temperature s_hat (degC); NaN if the cell has no temperature estimate.
  float thermalMean(std::int64_t i) const {
    int o;
    return blocks_.cell(i, o)->thermal_mean[o];
  }
  /// sigma_m^2 (degC^2); thermal_prior_variance if the cell has no estimate.
  float thermalVariance(std::int64_t i) const {
    int o;
    return blocks_.cell(i, o)->thermal_var[o];
  }

  /// The storage, for loops over many cells (one block lookup per 8^3 cells; a block not
  /// allocated reads as the prior) and for writers that visit the observed cells only.
  const CellBlocks& blocks() const { return blocks_; }
  /// Bytes of the map's storage now (block table and allocated blocks).
  std::int64_t memoryBytes() const { return blocks_.bytes(); }

  /// Integrate one ToF frame and, if given, the thermal frame taken at the same time:
  /// occupancy by eqs. (1)-(3), then temperature by eqs. (4)-(6) with the two association
  /// cases of Sect. III-B. Each cell gets at most one occupancy and one thermal update per
  /// call; a cell holding a return is never cleared by another beam of the same frame.
  ///
  /// Occupancy: a ToF value in [min_range, max_range] is a return: hit on its cell, misses on
  /// the cells the DDA crosses from the camera up to it; NaN or a value beyond max_range is
  /// no return (config.no_return); a value below min_range is dropped.
  /// Temperature (only on cells the depth camera has seen; thermal beams never create
  /// occupancy):
  ///  - case 1: every ToF return of this frame is projected into the thermal image; a thermal
  ///    pixel with a reading takes the nearest return that falls into it (within the thermal
  ///    range) and updates that return's cell, sigma_r^2 from p(o|z) after this frame's hit;
  ///  - case 2: a thermal pixel with a reading and no such return updates the first cell
  ///    known occupied in the map of frames up to t-1 along its ray within the thermal range,
  ///    sigma_r^2 from that p(o).
  /// Several pixels on one cell make one update with their mean temperature and mean
  /// sigma_r^2; a cell with case-1 pixels ignores its case-2 pixels of the same frame.
  IntegrateStats integrate(const CameraFrame& tof, const CameraFrame* thermal);
  /// Threads of the following integrate() calls instead of config.threads (0: config.threads
  /// again). The runner chooses them by timing (ThreadTuner); results do not depend on it.
  void setThreads(int n) { threads_override_ = n; }

  /// Sum over all cells of the grid of H_b(p(o)) in bits (unknown cell: 1 bit for l0 = 0),
  /// allocated or not. O(1).
  double spatialEntropy() const { return fromQuanta(spatial_entropy_q_); }
  /// Sum over all cells of 1/2 log2(2 pi e sigma_m^2) in bits, unobserved cells at the prior.
  double thermalEntropy() const { return fromQuanta(thermal_entropy_q_); }
  /// The same sums recomputed, O(allocated cells) (the cells never written counted at the
  /// prior); equal to the incremental values exactly (both add the same per-cell terms,
  /// rounded to 2^-30 bit, as integers).
  double spatialEntropyFull() const;
  double thermalEntropyFull() const;

  /// Log-odds thresholds equivalent to occupied_probability and free_probability.
  float occupiedLogOdds() const { return occupied_log_odds_; }
  float freeLogOdds() const { return free_log_odds_; }

  /// sigma_r^2 of a thermal observation of a cell with occupancy p at range r_m (m) from the
  /// thermal camera, by config.thermal_noise, floored at thermal_min_variance.
  double thermalMeasurementVariance(double p_occupied, double r_m) const;

  /// Which cells markFree() marks: those overlapping the ellipsoid, or only those lying
  /// wholly inside it.
  enum class FreeCells { kOverlapping, kContained };
  /// Space known to be empty: every still-unknown cell overlapping (or wholly inside) the
  /// axis-aligned ellipsoid (centre, semi-axes, m) gets one miss update (eq. (3)). The runner
  /// marks the take-off volume (checked clear of the mesh) overlapping, and along the flight
  /// only the cells wholly inside the vehicle's true ellipsoid, which nothing touched.
  /// Observed cells are left as they are. Returns the number of cells marked.
  std::int64_t markFree(const Vec3& center, const Vec3& semi_axes,
                        FreeCells which = FreeCells::kContained);

  /// Number of integrate() calls so far.
  std::int64_t framesIntegrated() const { return frames_; }
  /// Number of integrate() and markFree() calls so far: each replaces changedCells(), so a
  /// consumer that saw every change set has seen this many.
  std::int64_t changeSets() const { return change_sets_; }

  /// The cells whose class changed in the last integrate() or markFree() call (became known,
  /// crossed the free or the occupied threshold) or whose temperature estimate was updated,
  /// sorted, each once: what incremental consumers (frontiers, thermal targets) re-examine
  /// instead of the whole map. Cleared at the start of each integrate() and markFree().
  const std::vector<std::int64_t>& changedCells() const { return changed_; }

 private:
  bool occupiedAt(const CellBlock* b, int o) const {
    return (b->flags[o] & kKnown) && b->log_odds[o] > occupied_log_odds_;
  }
  bool clearForFlightAt(const CellBlock* b, int o) const {
    const std::uint8_t f = b->flags[o];
    const float l = b->log_odds[o];
    return (f & (kKnown | kSurface)) == kKnown &&
           l < ((f & kHit) ? firm_free_log_odds_ : free_log_odds_);
  }
  struct ThermalObservation {
    std::int64_t cell;
    int pixel;         // thermal pixel index, for a deterministic order
    int kind;          // 1 or 2: association case of Sect. III-B
    float value;       // measured temperature (degC)
    float range_m;     // distance from the thermal camera
    float p_occupied;  // case 2: p(o) when associated: at t-1, or after this frame's depth
                       // update (naive association); case 1 reads p after the update
  };

  // A cell claimed by a beam of the miss pass: where it is stored (its flat index is
  // computed only when its class changes).
  struct Claim {
    CellBlock* block;
    int offset;
  };
  static constexpr double kQuantum = 1073741824.0;  // entropy quanta per bit (2^30)
  static std::int64_t toQuanta(double bits) { return std::llround(bits * kQuantum); }
  static double fromQuanta(std::int64_t q) { return static_cast<double>(q) / kQuantum; }
  std::int64_t spatialQuanta(float l) const { return toQuanta(binaryEntropyBitsFromLogOdds(l)); }
  // The same value through the memo of entropy_memo_ (see MissKernel in the .cpp).
  std::int64_t spatialQuantaMemo(float l) const;
  static constexpr int kMemoBits = 10;
  static constexpr std::size_t kMemoSize = std::size_t(1) << kMemoBits;
  static constexpr std::uint64_t kMemoEmpty = ~std::uint64_t(0);  // key 0xFFFFFFFF is a NaN
  std::int64_t thermalQuanta(float var) const { return toQuanta(gaussianEntropyBits(var)); }

  struct MissKernel;  // the per-beam free-space update, in the .cpp
  // Case 2 / the naive association of thermal pixel j: queue an observation of the first cell
  // known occupied on its beam within thermal range (as the map is now); false if none.
  bool associateFirstOccupied(const CameraFrame& thermal, int j);
  void nextStamp();
  static void cacheRays(const PinholeModel& m, PinholeModel& cached, std::vector<Vec3>& rays);
  // tof_keeps_ of this frame (after the returns are placed; see the definition).
  void markKeepingBeams(const CameraFrame& tof, int threads);
  void updateThermal(const ThermalObservation* obs, std::size_t n);
  // Throws MapBudgetError if the storage exceeds config.memory_budget_mb.
  void checkBudget() const;

  MapConfig config_;
  GridGeometry geometry_;
  float hit_ = 0, miss_ = 0, lmin_ = 0, lmax_ = 0, l0_ = 0;
  float occupied_log_odds_ = 0, free_log_odds_ = 0;
  float firm_free_log_odds_ = 0;  // clearForFlight of a cell that held a return

  CellBlocks blocks_;
  // Frame stamps (CellBlock::stamp): hit_tag_ marks a cell that holds a return of the current
  // frame, miss_tag_ one already cleared by it.
  CellBlock::Stamp hit_tag_ = 0, miss_tag_ = 1;

  std::unique_ptr<std::atomic<std::uint64_t>[]> entropy_memo_;  // kMemoSize entries

  std::int64_t spatial_entropy_q_ = 0;
  std::int64_t thermal_entropy_q_ = 0;
  std::int64_t frames_ = 0;
  std::int64_t change_sets_ = 0;

  // Per-frame scratch, kept to avoid allocating per frame.
  PinholeModel tof_model_, thermal_model_;
  std::vector<Vec3> tof_rays_cam_, thermal_rays_cam_;
  std::vector<Vec3> tof_points_world_;    // return point per ToF pixel
  std::vector<Vec3> tof_clear_end_;       // end of the free-space segment per ToF pixel
  std::vector<std::uint8_t> tof_clears_;  // 1 if that pixel's beam clears free space
  std::vector<std::uint8_t> tof_deep_;    // 1 if its return lies deep inside its cell
  std::vector<std::uint8_t> tof_keeps_;   // 1 if its beam keeps once-hit cells (hit_keep_*)
  // Per thread of the miss pass: the cells it claimed and the class changes it found. A cache
  // line each, so that one thread's push_back does not invalidate another's vectors.
  struct alignas(64) MissScratch {
    std::vector<Claim> claimed;
    std::vector<std::int64_t> changed;
    // Several threads (MissKernel::gather/apply): cells to update (block id and offset in
    // one word) by block id modulo kBuckets, and the filter of repeats.
    static constexpr int kBuckets = 16;
    static constexpr int kFilterBits = 12;
    std::vector<std::uint64_t> bucket[kBuckets];
    std::vector<std::uint64_t> filter;
  };
  std::vector<MissScratch> miss_scratch_;
  int threads_override_ = 0;                // setThreads()
  std::vector<std::int64_t> changed_;       // changedCells()
  std::vector<std::int64_t> tof_hit_cell_;  // its cell, -1 for none
  std::vector<CellBlock*> tof_hit_block_;   // where that cell is stored
  std::vector<int> tof_hit_offset_;
  std::vector<std::uint8_t> hit_changed_;  // 1 if that pixel's hit changed a class
  std::vector<int> thermal_best_tof_;      // nearest associated ToF pixel per thermal pixel
  std::vector<float> thermal_best_range_;
  std::vector<ThermalObservation> thermal_obs_;
};

}  // namespace mmx
