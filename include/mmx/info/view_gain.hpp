#pragma once
// Predicted information of one sensor view: the ToF and thermal beams of a body pose cast
// through the MAP (never the mesh) with the shared traversal, their cells gathered into the
// flat per-beam arrays of csqmi.hpp / thermal.hpp, and the terms of every strategy summed.
//
// Thread-safety: ViewGain is immutable after construction and score() is const; each thread
// passes its own ViewScratch (and, for count-once scoring, its own ViewMarks).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "mmx/common/types.hpp"
#include "mmx/info/csqmi.hpp"
#include "mmx/info/thermal.hpp"
#include "mmx/map/cell_blocks.hpp"
#include "mmx/map/grid.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {

/// The exploration strategies of the paper (Sect. IV-A).
enum class Strategy {
  kMi,     // I(O; Z): CSQMI of the ToF camera only
  kMiMi,   // + the naive thermal MI of the first known-occupied cell per thermal beam
  kCmiMi,  // + I(M; Z | O) + I(M; O | Z), eqs. 7-13
};

/// How the thermal pixels of one view that land on the same cell are credited (MODEL.md
/// sect. 3): the map fuses them into one update per cell and frame, with their mean reading.
enum class ThermalPixels {
  kPerCell,   // once per cell: a sampled beam's cells weighted by the share of its pixels
              // that would see a cell of their own (pixel footprint against a cell face)
  kPerPixel,  // every pixel in full, as if each were an update of its own
};

/// Read-only view of the map's storage (the layout of VoxelMap: blocks of cells with log-odds,
/// flags with a "known" bit, thermal variance with the prior where never observed; a block
/// never written reads as the prior). No ownership.
struct MapView {
  GridGeometry geometry;
  const CellBlocks* cells = nullptr;
  std::uint8_t known_flag = 1;
  float occupied_log_odds = 0.405f;  // known and log-odds above this = occupied
  // Known cells at or below this log-odds (the map's lower clamp, log_odds_min) are predicted
  // certainly free (p = 0); -inf keeps their clamped p. See MODEL.md sect. 5.
  float saturated_free_log_odds = -std::numeric_limits<float>::infinity();
};

/// p(o) of cell i as the gains use it: eq. (2) of its log-odds, or 0 for a known cell at or
/// below saturated_free_log_odds.
double predictedProbability(const MapView& map, std::int64_t i);

/// Eq. (2), p(o) = 1 - 1 / (1 + e^l), memoised by the bits of the float log-odds: the map's
/// log-odds take few distinct values (sums of the hit and miss steps, clamped), so the exp
/// runs rarely and no pass over the map is needed before a plan. Bit-identical to evaluating
/// it. Direct-mapped, per thread (part of ViewScratch).
class ProbabilityMemo {
 public:
  ProbabilityMemo() { key_.fill(kEmpty); }
  double operator()(float l) {
    std::uint32_t bits;
    std::memcpy(&bits, &l, sizeof bits);
    const std::size_t slot = (bits * 2654435761u) >> (32 - kBits);
    if (key_[slot] == bits) return value_[slot];
    const double p = 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(l)));  // eq. (2)
    if (bits != kEmpty) {
      key_[slot] = bits;
      value_[slot] = p;
    }
    return p;
  }

 private:
  static constexpr int kBits = 10;
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;  // a NaN, never a log-odds
  std::array<std::uint32_t, std::size_t(1) << kBits> key_;
  std::array<double, std::size_t(1) << kBits> value_{};
};

/// Information terms of a view or a sum of views (bits).
struct GainTerms {
  double occupancy = 0.0;    // I(O; Z), Sect. III-A
  double thermal_mi = 0.0;   // mi_mi thermal term
  double m_z_given_o = 0.0;  // I(M; Z | O), case 2
  double m_o_given_z = 0.0;  // I(M; O | Z), case 1

  /// The strategy's objective (numerator of Sect. III-D).
  double total(Strategy s) const {
    switch (s) {
      case Strategy::kMi:
        return occupancy;
      case Strategy::kMiMi:
        return occupancy + thermal_mi;
      case Strategy::kCmiMi:
        return occupancy + m_z_given_o + m_o_given_z;
    }
    return occupancy;
  }
  GainTerms& operator+=(const GainTerms& o) {
    occupancy += o.occupancy;
    thermal_mi += o.thermal_mi;
    m_z_given_o += o.m_z_given_o;
    m_o_given_z += o.m_o_given_z;
    return *this;
  }
  GainTerms scaled(double f) const {
    return {occupancy * f, thermal_mi * f, m_z_given_o * f, m_o_given_z * f};
  }
};

/// Settings of the per-view prediction (keys of the planner config).
struct ViewGainConfig {
  Strategy strategy = Strategy::kCmiMi;
  int beam_stride = 8;             // every beam_stride-th pixel per image axis
  double truncation_sigmas = 4.0;  // CSQMI window (csqmiBeam); 0 = full double sums
  double stop_probability = 0.97;  // a beam stops after the first cell with p(o) >= this
  ThermalModel thermal;            // noise model (from the map) + reading choices
  ThermalPixels thermal_pixels = ThermalPixels::kPerCell;
};

/// Per-thread scratch of ViewGain::score; keeping it across views and plans saves the
/// allocations (results do not depend on its history).
struct ViewScratch {
  std::vector<double> p, mu, sigma, var, range, weight;
  std::vector<std::uint8_t> flags;
  std::vector<std::int64_t> cells;                         // thermal beam's cell indices
  std::vector<std::int64_t> seen_occupancy, seen_thermal;  // cells to mark after the view
  CsqmiScratch csqmi;
  ProbabilityMemo probability;
};

/// A set of flat cell indices cleared in O(1): open addressing with a generation per slot,
/// sized by what is inserted (a candidate's views), not by the map.
class CellSet {
 public:
  void clear();
  bool contains(std::int64_t i) const {
    if (key_.empty()) return false;
    for (std::size_t s = slot(i);; s = (s + 1) & mask_) {
      if (gen_[s] != current_) return false;
      if (key_[s] == i) return true;
    }
  }
  void insert(std::int64_t i);
  std::size_t size() const { return size_; }

 private:
  std::size_t slot(std::int64_t i) const {
    return static_cast<std::size_t>((static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull) >>
                                    shift_);
  }
  void grow();
  std::vector<std::int64_t> key_;
  std::vector<std::uint32_t> gen_;
  std::uint32_t current_ = 1;
  std::size_t size_ = 0, mask_ = 0;
  int shift_ = 64;
};

/// Cells already credited to the candidate being scored (count-once policy), per channel.
/// Per thread.
struct ViewMarks {
  CellSet occupancy, thermal;
  /// Start a new candidate (clears all marks in O(1)).
  void reset() {
    occupancy.clear();
    thermal.clear();
  }
};

class ViewGain {
 public:
  ViewGain(const ViewGainConfig& config, const CameraConfig& tof, const CameraConfig& thermal);

  /// Terms of the strategy for a view from a level body pose, per frame (the strided beams'
  /// sums scaled by pixels / sampled beams of each camera). Terms the strategy does not use
  /// stay 0. marks == nullptr: every view counts in full (the paper's sum); otherwise cells
  /// marked are treated as already observed and the view's cells are marked afterwards.
  GainTerms score(const MapView& map, const Isometry3& T_world_body, ViewScratch& scratch,
                  ViewMarks* marks = nullptr) const;

  /// Whether `point` (world) is in the image of the thermal camera (else the ToF camera) of a
  /// body pose and within that camera's range.
  bool inView(const Isometry3& T_world_body, const Vec3& point, bool thermal) const;
  /// Whether the ToF camera sees the unit direction d of the body frame (a point 1 m along it
  /// in its image): the `seen` of the blind rules (LatticeConfig::blind_speed,
  /// FeasibilityConfig::hit_keep).
  bool tofSees(const Vec3& d) const { return inView(Isometry3::Identity(), d, false); }

  const ViewGainConfig& config() const { return config_; }
  int numTofBeams() const { return static_cast<int>(tof_rays_.size()); }
  int numThermalBeams() const { return static_cast<int>(thermal_rays_.size()); }

 private:
  double tofBeam(const MapView& map, const Vec3& o_world, const Vec3& d_world, ViewScratch& s,
                 ViewMarks* marks) const;
  void thermalBeam(const MapView& map, const Vec3& o_world, const Vec3& d_world, double pixel_angle,
                   const Isometry3& T_cam_world_tof, ViewScratch& s, ViewMarks* marks,
                   GainTerms& out) const;

  ViewGainConfig config_;
  CameraConfig tof_, thermal_;
  PinholeModel tof_model_, thermal_model_;
  Isometry3 T_body_tof_, T_body_thermal_;
  std::vector<Vec3> tof_rays_, thermal_rays_;     // strided, camera frame, unit
  std::vector<double> thermal_pixel_angle_;       // angular size of one pixel at each ray
  double tof_scale_ = 1.0, thermal_scale_ = 1.0;  // pixels per sampled beam
};

}  // namespace mmx
