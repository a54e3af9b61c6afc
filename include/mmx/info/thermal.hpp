#pragma once
// Thermal information terms per thermal beam (Sect. III-B, eqs. 7-13, and the mi_mi
// baseline of Sect. IV-A). Pure functions over flat per-beam arrays, no map. MODEL.md has
// both readings of eqs. 7-13 and the derivations.
//
// Beam model. Cells 0..n-1 in order along the thermal beam within thermal range. Cell k has
// occupancy o_k ~ Bernoulli(p_k) and temperature m_k ~ N(s_hat_k, var_k) (var_k is the
// prior variance for a cell never observed), all independent. The pixel measures
// s = m_{k*} + eps with k* the first occupied cell and eps ~ N(0, sigma_r^2), sigma_r^2 given
// by the map's noise model (1 - p(o), eq. 9, optionally plus the sensor noise). The map
// associates the pixel with a cell by the paper's two cases:
//   case 1: the ToF camera sees the cell in the same frame; its occupancy is first updated as
//           a hit (eq. 8) and the temperature uses the updated p(o|z);  -> I(M; O | Z)
//   case 2: otherwise the first cell already known occupied (frames up to t-1) is updated
//           with its existing p(o);                                       -> I(M; Z | O)
//
// Thread-safety: every function is reentrant and keeps no state.
#include <cstdint>

#include "mmx/map/voxel_map.hpp"

namespace mmx {

/// sigma_r^2 of a thermal observation: the map's model (MapConfig::thermal_noise).
using ThermalNoiseKind = ThermalNoise;

/// Which form of MI scores the mi_mi thermal term of one Gaussian cell.
enum class ThermalMiForm {
  kShannon,        // 1/2 log2(1 + var / sigma_r^2): the exact drop of the map's thermal entropy
  kCauchySchwarz,  // log2((4 - rho^2) / (4 sqrt(1 - rho^2))), rho^2 = var / (var + sigma_r^2)
};

/// Which reading of eqs. 7-13 scores the cmi_mi terms.
enum class CmiReading {
  kExact,      // Bernoulli-Gaussian derivation: event-weighted Gaussian MI (MODEL.md, sect. 3)
  kAsPrinted,  // the paper's equations as printed, eq. 10 reconstructed (MODEL.md, sect. 4)
};

/// The thermal side of the map model that the gains must predict (filled from the map's
/// config by the planner, so the prediction matches the update), plus the reading choices
/// (keys of the planner's config).
struct ThermalModel {
  ThermalNoiseKind noise = ThermalNoiseKind::kOccupancy;
  double noise_sigma0 = 0.2;         // degC
  double noise_sigma_per_m = 0.2;    // degC per m from the thermal camera
  double min_noise_variance = 1e-4;  // floor of sigma_r^2 (degC^2): a certain cell stays finite
  double delta_occupied = 0.7;       // inverse sensor model value of a hit, delta_o of eq. 8
  double p_max = 0.97;               // the map's upper clamp of p(o) (log_odds_max)
  CmiReading reading = CmiReading::kExact;
  bool clamp_negative = true;  // as-printed only: negative per-event values count as 0
  ThermalMiForm mi_form = ThermalMiForm::kShannon;
};

/// Flags of a cell of a thermal beam.
enum ThermalCellFlags : std::uint8_t {
  kCellKnownOccupied = 1,  // occupied in the map before this frame (case 2 candidate)
  kCellTofCovered = 2,     // the ToF camera of the same view sees this cell (case 1)
};

/// One thermal beam's inputs, n cells in order: occupancy p[k], thermal variance var[k]
/// (degC^2; 0 = nothing left to learn, contributes 0), distance range[k] (m) from the thermal
/// camera, flags[k], and optionally weight[k], the factor on cell k's contribution (the share
/// of the pixels the beam stands for that would see a cell of their own there; null = 1).
struct ThermalBeam {
  const double* p = nullptr;
  const double* var = nullptr;
  const double* range = nullptr;
  const std::uint8_t* flags = nullptr;
  int n = 0;
  const double* weight = nullptr;
  double weightOf(int k) const { return weight ? weight[k] : 1.0; }
};

/// The two cmi_mi terms of one beam, bits.
struct CmiTerms {
  double m_z_given_o = 0.0;  // I(M; Z | O): case 2, existing occupancy (eqs. 11-13)
  double m_o_given_z = 0.0;  // I(M; O | Z): case 1, occupancy updated by the same beam (7-10)
};

// ---- Per-cell pieces (exposed for the hand-computed tests) ----

/// p(o_t | z) after a hit, eq. (8): delta p / (delta p + (1 - delta)(1 - p)).
double occupancyAfterHit(double p, double delta);
/// sigma_r^2 of an observation of a cell with occupancy p at range r (m), floored.
double thermalNoiseVariance(const ThermalModel& model, double p, double range_m);
/// Shannon MI (bits) between a N(., var) cell and one reading with noise variance noise_var.
double gaussianMiBits(double var, double noise_var);
/// Cauchy-Schwarz QMI (bits) of the same pair.
double gaussianCsqmiBits(double var, double noise_var);

/// Eq. (9): sigma^2 (1 - sigma^2 / (sigma^2 + (1 - p))), with 1 - p floored at floor_1mp.
double printedEq9(double var, double p, double floor_1mp);
/// Eqs. (7), (8), (9), (10) as printed (eq. 10 reconstructed): one case-1 event, bits.
double printedCase1(double p_prev, double var, double delta, double floor_1mp);
/// Eqs. (11), (12), (13) as printed: one case-2 event, bits.
double printedCase2(double p, double var, double floor_1mp);

// ---- Per-beam terms ----

/// The mi_mi thermal term: the first known-occupied cell of the beam scored against its
/// variance, as if it were certainly the cell seen (thermal and depth independent). 0 if none.
double thermalMiBeam(const ThermalBeam& beam, const ThermalModel& model);

/// The cmi_mi terms of one beam under model.reading (see the top of this file).
CmiTerms cmiBeam(const ThermalBeam& beam, const ThermalModel& model);

}  // namespace mmx
