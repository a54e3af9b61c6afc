#include "mmx/info/thermal.hpp"

#include <algorithm>
#include <cmath>

namespace mmx {

double occupancyAfterHit(double p, double delta) {
  // eq. (8): -delta p / (delta + p - 2 delta p - 1), the Bayes update of a hit with l0 = 0.
  const double num = delta * p;
  const double den = num + (1.0 - delta) * (1.0 - p);
  return den > 0.0 ? num / den : p;
}

double thermalNoiseVariance(const ThermalModel& m, double p, double range_m) {
  return thermalNoiseVariance(m.noise, m.noise_sigma0, m.noise_sigma_per_m, m.min_noise_variance, p,
                              range_m);
}

double gaussianMiBits(double var, double noise_var) {
  // I(m; m + eps) = 1/2 log2(1 + var / noise_var), = the entropy drop of eq. (6) with sigma_q = 0.
  return 0.5 * std::log2(1.0 + var / noise_var);
}

double gaussianCsqmiBits(double var, double noise_var) {
  // For a bivariate Gaussian with correlation rho the three CS integrals are
  // 1/(4 pi sx sy sqrt(1 - rho^2)), 1/(4 pi sx sy), 1/(2 pi sx sy sqrt(4 - rho^2)).
  const double one_minus_rho2 = noise_var / (var + noise_var);
  const double rho2 = 1.0 - one_minus_rho2;
  return std::log2((4.0 - rho2) / (4.0 * std::sqrt(one_minus_rho2)));
}

double printedEq9(double var, double p, double floor_1mp) {
  // eq. (9): sigma^2_{m,t-1} (1 - sigma^2_{m,t-1} / (sigma^2_{m,t-1} + (1 - p(o))))
  const double r = std::max(1.0 - p, floor_1mp);
  return var * (1.0 - var / (var + r));
}

double printedCase1(double p_prev, double var, double delta, double floor_1mp) {
  const double p_t = occupancyAfterHit(p_prev, delta);          // eq. (8)
  if (!(p_t > 0.0)) return 0.0;                                 // x log x -> 0
  const double m_given_z = printedEq9(var, p_prev, floor_1mp);  // eq. (9)
  const double joint = p_t * printedEq9(var, p_t, floor_1mp);   // eq. (10), reconstructed
  // eq. (7) with p(z) = 1.
  return joint * std::log2(joint / (m_given_z * p_t));
}

double printedCase2(double p, double var, double floor_1mp) {
  if (!(p > 0.0) || !(var > 0.0)) return 0.0;
  const double m_given_o = var;                                           // eq. (13)
  const double m_given_zo = (1.0 - printedEq9(var, p, floor_1mp)) / var;  // eq. (12)
  const double joint = p * m_given_zo;               // p(m, z, o) = p(z) p(o) p(m | z, o), p(z) = 1
  return joint * std::log2(m_given_zo / m_given_o);  // eq. (11)
}

double thermalMiBeam(const ThermalBeam& b, const ThermalModel& m) {
  for (int k = 0; k < b.n; ++k) {
    if (!(b.flags[k] & kCellKnownOccupied)) continue;
    const double noise = thermalNoiseVariance(m, b.p[k], b.range[k]);
    return b.weightOf(k) * (m.mi_form == ThermalMiForm::kShannon
                                ? gaussianMiBits(b.var[k], noise)
                                : gaussianCsqmiBits(b.var[k], noise));
  }
  return 0.0;
}

CmiTerms cmiBeam(const ThermalBeam& b, const ThermalModel& m) {
  CmiTerms t;
  const bool exact = m.reading == CmiReading::kExact;
  double free_before = 1.0;  // prod_{j<k} (1 - p_j)
  bool first_known_seen = false;
  for (int k = 0; k < b.n; ++k) {
    const double p = b.p[k];
    const double event = free_before * p;  // P(k* = k)
    const std::uint8_t f = b.flags[k];
    if (f & kCellTofCovered) {
      // Case 1: the same frame's ToF return at k updates p(o) first (eq. 8), then m_k.
      double v;
      if (exact) {
        const double p_t = std::min(occupancyAfterHit(p, m.delta_occupied), m.p_max);
        v = gaussianMiBits(b.var[k], thermalNoiseVariance(m, p_t, b.range[k]));
      } else {
        v = printedCase1(p, b.var[k], m.delta_occupied, m.min_noise_variance);
        if (m.clamp_negative) v = std::max(0.0, v);
      }
      t.m_o_given_z += event * v * b.weightOf(k);
    } else if ((f & kCellKnownOccupied) && !first_known_seen) {
      // Case 2: no ToF return in this pixel; the map gives the reading to the first cell known
      // occupied, which is real information about m_k only when k is the cell seen (k* = k).
      double v;
      if (exact) {
        v = gaussianMiBits(b.var[k], thermalNoiseVariance(m, p, b.range[k]));
      } else {
        v = printedCase2(p, b.var[k], m.min_noise_variance);
        if (m.clamp_negative) v = std::max(0.0, v);
      }
      t.m_z_given_o += event * v * b.weightOf(k);
    }
    if (f & kCellKnownOccupied) first_known_seen = true;
    free_before *= 1.0 - p;
  }
  return t;
}

}  // namespace mmx
