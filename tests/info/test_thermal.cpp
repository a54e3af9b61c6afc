// Thermal gain terms: the exact reading against enumeration of the occupancy configurations
// and numerical integration of the MI definition, the as-printed reading against values of
// eqs. 7-13 worked out by hand, the Gaussian MI forms against numerical integration, and
// finiteness on the corner cases.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "mmx/common/random.hpp"
#include "mmx/info/thermal.hpp"

namespace mmx {
namespace {

double normalPdf(double x, double var) {
  return std::exp(-0.5 * x * x / var) / std::sqrt(2.0 * M_PI * var);
}

// I(m; s), s = m + eps, m ~ N(0, v), eps ~ N(0, r), bits: the definition
// int int p(m) p(eps) log2 [p(s | m) / p(s)] dm deps on a trapezoid grid (+-11 sd each).
double numericGaussianMi(double v, double r) {
  const int n = 401;
  const double sm = std::sqrt(v), se = std::sqrt(r);
  const double hm = 22.0 * sm / (n - 1), he = 22.0 * se / (n - 1);
  double acc = 0.0;
  for (int i = 0; i < n; ++i) {
    const double m = -11.0 * sm + hm * i;
    const double wm = (i == 0 || i == n - 1) ? 0.5 : 1.0;
    for (int j = 0; j < n; ++j) {
      const double e = -11.0 * se + he * j;
      const double we = (j == 0 || j == n - 1) ? 0.5 : 1.0;
      const double ratio = normalPdf(e, r) / normalPdf(m + e, v + r);
      acc += wm * we * normalPdf(m, v) * normalPdf(e, r) * std::log2(ratio);
    }
  }
  return acc * hm * he;
}

// Cauchy-Schwarz QMI of the same pair, bits, from its three integrals (grid in (m, eps)).
double numericGaussianCsqmi(double v, double r) {
  const int n = 401;
  const double sm = std::sqrt(v), se = std::sqrt(r), ss = std::sqrt(v + r);
  const double hm = 22.0 * sm / (n - 1), he = 22.0 * se / (n - 1), hs = 22.0 * ss / (n - 1);
  auto w = [&](int i) { return (i == 0 || i == n - 1) ? 0.5 : 1.0; };
  double joint2 = 0.0, cross = 0.0, pm2 = 0.0, ps2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double m = -11.0 * sm + hm * i;
    const double s = -11.0 * ss + hs * i;
    pm2 += w(i) * normalPdf(m, v) * normalPdf(m, v) * hm;
    ps2 += w(i) * normalPdf(s, v + r) * normalPdf(s, v + r) * hs;
    for (int j = 0; j < n; ++j) {
      const double e = -11.0 * se + he * j;
      const double pj = normalPdf(m, v) * normalPdf(e, r);  // p(m, s = m + e)
      joint2 += w(i) * w(j) * pj * pj * hm * he;
      cross += w(i) * w(j) * pj * normalPdf(m, v) * normalPdf(m + e, v + r) * hm * he;
    }
  }
  return std::log2(joint2 * pm2 * ps2 / (cross * cross));
}

struct BeamData {
  std::vector<double> p, var, range;
  std::vector<std::uint8_t> flags;
  ThermalBeam view() const {
    ThermalBeam b;
    b.p = p.data();
    b.var = var.data();
    b.range = range.data();
    b.flags = flags.data();
    b.n = static_cast<int>(p.size());
    return b;
  }
};

ThermalModel exactModel(ThermalNoiseKind noise) {
  ThermalModel m;
  m.noise = noise;
  m.reading = CmiReading::kExact;
  return m;
}

// The map's noise model written out independently of the library.
double noiseOf(const ThermalModel& m, double p, double r) {
  const double s = m.noise_sigma0 + m.noise_sigma_per_m * r;
  double v = m.noise == ThermalNoiseKind::kSensor ? s * s : 1.0 - p;
  if (m.noise == ThermalNoiseKind::kOccupancyPlusSensor) v += s * s;
  return v < m.min_noise_variance ? m.min_noise_variance : v;
}

// The exact reading by brute force: every occupancy configuration x enumerated; the pixel sees
// the first occupied cell k*; the map's association decides which cell's temperature it
// updates (case 1: k* seen by the ToF, updated with p(o) after the hit, computed here with
// log-odds; case 2: the first cell known occupied, informative only if it is k*); the MI of
// that update is the numerical integral of the definition.
CmiTerms bruteForceExact(const BeamData& b, const ThermalModel& m) {
  std::map<std::pair<double, double>, double> mi_cache;
  auto mi = [&](double v, double r) {
    auto it = mi_cache.find({v, r});
    if (it != mi_cache.end()) return it->second;
    const double val = numericGaussianMi(v, r);
    mi_cache[{v, r}] = val;
    return val;
  };
  const int n = static_cast<int>(b.p.size());
  int first_known = -1;
  for (int k = 0; k < n && first_known < 0; ++k)
    if (b.flags[k] & kCellKnownOccupied) first_known = k;
  CmiTerms t;
  for (std::size_t x = 0; x < (std::size_t(1) << n); ++x) {
    double px = 1.0;
    int seen = -1;
    for (int k = 0; k < n; ++k) {
      const bool occ = (x >> k) & 1u;
      px *= occ ? b.p[k] : 1.0 - b.p[k];
      if (occ && seen < 0) seen = k;
    }
    if (seen < 0 || px == 0.0) continue;  // no return: nothing updated
    if (b.flags[seen] & kCellTofCovered) {
      const double lo = std::log(b.p[seen] / (1.0 - b.p[seen])) +
                        std::log(m.delta_occupied / (1.0 - m.delta_occupied));
      double p_t = b.p[seen] >= 1.0 ? 1.0 : 1.0 / (1.0 + std::exp(-lo));
      p_t = std::min(p_t, m.p_max);
      t.m_o_given_z += px * mi(b.var[seen], noiseOf(m, p_t, b.range[seen]));
    } else if (seen == first_known) {
      t.m_z_given_o += px * mi(b.var[seen], noiseOf(m, b.p[seen], b.range[seen]));
    }
  }
  return t;
}

BeamData randomBeam(int n, std::uint64_t seed) {
  Rng rng(streamSeed(seed, 23, static_cast<std::uint64_t>(n)));
  BeamData b;
  for (int k = 0; k < n; ++k) {
    b.p.push_back(0.03 + 0.94 * rng.uniform());
    b.var.push_back(rng.uniform() < 0.5 ? 1.0 : 0.02 + rng.uniform());  // prior or observed
    b.range.push_back(0.3 + 0.2 * k);
    std::uint8_t f = 0;
    if (b.p.back() > 0.6 && rng.uniform() < 0.7) f |= kCellKnownOccupied;
    if (rng.uniform() < 0.6) f |= kCellTofCovered;
    b.flags.push_back(f);
  }
  return b;
}

class ExactCmiBruteForce : public ::testing::TestWithParam<std::tuple<int, ThermalNoiseKind>> {};

TEST_P(ExactCmiBruteForce, MatchesEnumerationAndIntegration) {
  const auto [n, noise] = GetParam();
  const ThermalModel m = exactModel(noise);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const BeamData b = randomBeam(n, seed);
    const CmiTerms closed = cmiBeam(b.view(), m);
    const CmiTerms brute = bruteForceExact(b, m);
    EXPECT_NEAR(closed.m_o_given_z, brute.m_o_given_z, 1e-6) << "n=" << n << " seed=" << seed;
    EXPECT_NEAR(closed.m_z_given_o, brute.m_z_given_o, 1e-6) << "n=" << n << " seed=" << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Sizes, ExactCmiBruteForce,
    ::testing::Combine(::testing::Values(1, 3, 6, 10),
                       ::testing::Values(ThermalNoiseKind::kOccupancy,
                                         ThermalNoiseKind::kOccupancyPlusSensor,
                                         ThermalNoiseKind::kSensor)));

TEST(GaussianMi, ShannonAndCauchySchwarzMatchTheirDefinitions) {
  for (double v : {0.05, 1.0, 4.0}) {
    for (double r : {0.03, 0.3, 1.0}) {
      EXPECT_NEAR(gaussianMiBits(v, r), numericGaussianMi(v, r), 1e-6) << v << " " << r;
      EXPECT_NEAR(gaussianCsqmiBits(v, r), numericGaussianCsqmi(v, r), 1e-6) << v << " " << r;
      EXPECT_LT(gaussianCsqmiBits(v, r), gaussianMiBits(v, r));
    }
  }
}

TEST(Eq8, IsTheLogOddsUpdateOfAHit) {
  for (double p : {0.01, 0.3, 0.5, 0.9, 0.99}) {
    for (double d : {0.55, 0.7, 0.9}) {
      const double l = std::log(p / (1 - p)) + std::log(d / (1 - d));
      EXPECT_NEAR(occupancyAfterHit(p, d), 1.0 / (1.0 + std::exp(-l)), 1e-12);
    }
  }
  EXPECT_EQ(occupancyAfterHit(0.0, 0.7), 0.0);
  EXPECT_EQ(occupancyAfterHit(1.0, 0.7), 1.0);
}

TEST(AsPrinted, Case1MatchesHandComputedEquations7To10) {
  // p(o_{t-1}) = 1/2, sigma^2 = 1, delta_o = 0.7:
  //   eq. 8: p_t = 0.35 / (0.35 + 0.15) = 0.7
  //   eq. 9: p(m|z) = 1 (1 - 1 / 1.5) = 1/3
  //   eq. 10: p(m,o|z) = 0.7 * (1 - 1 / 1.3) = 0.7 * 3/13
  //   eq. 7: 0.7 * 3/13 * log2((0.7 * 3/13) / (1/3 * 0.7)) = 2.1/13 log2(9/13) < 0
  EXPECT_NEAR(printedCase1(0.5, 1.0, 0.7, 1e-4), 2.1 / 13.0 * std::log2(9.0 / 13.0), 1e-12);
  // p = 0.2, sigma^2 = 0.5: p_t = 0.14 / (0.14 + 0.24) = 7/19; 1 - p_t = 12/19.
  //   eq. 9 at p: 0.5 (1 - 0.5 / 1.3) = 0.4/1.3; at p_t: 0.5 (1 - 0.5 / (0.5 + 12/19)) = 6/21.5
  const double p_t = 7.0 / 19.0, v_prev = 0.4 / 1.3, v_t = 6.0 / 21.5;
  EXPECT_NEAR(printedCase1(0.2, 0.5, 0.7, 1e-4), p_t * v_t * std::log2(v_t / v_prev), 1e-12);
}

TEST(AsPrinted, Case2MatchesHandComputedEquations11To13) {
  // p = 0.9, sigma^2 = 1/4: eq. 9 = 1/4 (1 - 0.25 / 0.35) = 1/14; eq. 12 = (13/14) / (1/4)
  // = 26/7; eq. 13 = 1/4; eq. 11 = 0.9 * 26/7 * log2((26/7) / (1/4)) = 0.9 * 26/7 log2(104/7).
  EXPECT_NEAR(printedCase2(0.9, 0.25, 1e-4), 0.9 * 26.0 / 7.0 * std::log2(104.0 / 7.0), 1e-12);
  // sigma^2 = 1 (an unobserved cell): eq. 9 = 1/11, eq. 12 = 10/11, negative: 0.9 * 10/11
  // log2(10/11).
  EXPECT_NEAR(printedCase2(0.9, 1.0, 1e-4), 0.9 * 10.0 / 11.0 * std::log2(10.0 / 11.0), 1e-12);
}

TEST(AsPrinted, BeamWeightsEventsAndClampsNegatives) {
  // Two cells: an unknown one seen by the ToF, then a known-occupied one it does not see.
  BeamData b;
  b.p = {0.5, 0.9};
  b.var = {1.0, 0.25};
  b.range = {1.0, 1.5};
  b.flags = {kCellTofCovered, kCellKnownOccupied};
  ThermalModel m;
  m.reading = CmiReading::kAsPrinted;
  m.clamp_negative = false;
  CmiTerms t = cmiBeam(b.view(), m);
  EXPECT_NEAR(t.m_o_given_z, 0.5 * 2.1 / 13.0 * std::log2(9.0 / 13.0), 1e-12);
  EXPECT_NEAR(t.m_z_given_o, 0.5 * 0.9 * 0.9 * 26.0 / 7.0 * std::log2(104.0 / 7.0), 1e-12);
  m.clamp_negative = true;
  t = cmiBeam(b.view(), m);
  EXPECT_EQ(t.m_o_given_z, 0.0);
  EXPECT_NEAR(t.m_z_given_o, 0.5 * 0.9 * 0.9 * 26.0 / 7.0 * std::log2(104.0 / 7.0), 1e-12);
}

TEST(Exact, HandComputedSingleCells) {
  ThermalModel m = exactModel(ThermalNoiseKind::kOccupancy);
  BeamData b;
  b.p = {0.5};
  b.var = {1.0};
  b.range = {1.0};
  b.flags = {kCellTofCovered};
  // Case 1: P(k* = 0) = 1/2, p_t = 0.7, sigma_r^2 = 0.3: 1/2 * 1/2 log2(1 + 1/0.3).
  EXPECT_NEAR(cmiBeam(b.view(), m).m_o_given_z, 0.25 * std::log2(13.0 / 3.0), 1e-12);
  // Case 2: a known-occupied cell out of the ToF view, p = 0.9: 0.9 * 1/2 log2(1 + 1/0.1).
  b.p = {0.9};
  b.flags = {kCellKnownOccupied};
  EXPECT_NEAR(cmiBeam(b.view(), m).m_z_given_o, 0.45 * std::log2(11.0), 1e-12);
  EXPECT_EQ(cmiBeam(b.view(), m).m_o_given_z, 0.0);
  // mi_mi: the same cell, unweighted (the naive baseline assumes it is the cell seen).
  EXPECT_NEAR(thermalMiBeam(b.view(), m), 0.5 * std::log2(11.0), 1e-12);
  m.mi_form = ThermalMiForm::kCauchySchwarz;
  const double rho2 = 1.0 / 1.1;
  EXPECT_NEAR(thermalMiBeam(b.view(), m), std::log2((4 - rho2) / (4 * std::sqrt(1 - rho2))), 1e-12);
}

TEST(ThermalMi, ZeroWithoutAKnownOccupiedCellAndOnlyTheFirstCounts) {
  ThermalModel m;
  BeamData b;
  b.p = {0.5, 0.95, 0.95};
  b.var = {1.0, 0.1, 1.0};
  b.range = {0.5, 1.0, 1.5};
  b.flags = {kCellTofCovered, 0, 0};
  EXPECT_EQ(thermalMiBeam(b.view(), m), 0.0);
  b.flags = {kCellTofCovered, kCellKnownOccupied, kCellKnownOccupied};
  EXPECT_NEAR(thermalMiBeam(b.view(), m), gaussianMiBits(0.1, 0.05), 1e-12);
}

TEST(ThermalTerms, CertainlyFreeCellsChangeNothing) {
  // The view scorer drops p = 0 cells from thermal beams: exact, as for CSQMI.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const BeamData b = randomBeam(7, seed);
    BeamData w;
    for (std::size_t k = 0; k < b.p.size(); ++k) {
      if (k % 2 == 0) {
        w.p.push_back(0.0);
        w.var.push_back(1.0);
        w.range.push_back(b.range[k] - 0.05);
        w.flags.push_back(kCellTofCovered);
      }
      w.p.push_back(b.p[k]);
      w.var.push_back(b.var[k]);
      w.range.push_back(b.range[k]);
      w.flags.push_back(b.flags[k]);
    }
    for (auto reading : {CmiReading::kExact, CmiReading::kAsPrinted}) {
      ThermalModel m;
      m.reading = reading;
      const CmiTerms x = cmiBeam(b.view(), m), y = cmiBeam(w.view(), m);
      EXPECT_NEAR(x.m_o_given_z, y.m_o_given_z, 1e-12);
      EXPECT_NEAR(x.m_z_given_o, y.m_z_given_o, 1e-12);
      EXPECT_EQ(thermalMiBeam(b.view(), m), thermalMiBeam(w.view(), m));
    }
  }
}

TEST(ThermalTerms, FiniteForZeroHalfOneAndUnobservedCells) {
  // Every beam of three cells with p in {0, 0.5, 1}, variance at the prior (unobserved) or
  // tiny, and every flag combination, in both readings.
  const double ps[3] = {0.0, 0.5, 1.0};
  const double vars[2] = {1.0, 1e-6};
  for (int pc = 0; pc < 27; ++pc) {
    for (int vc = 0; vc < 8; ++vc) {
      for (int fc = 0; fc < 64; ++fc) {
        BeamData b;
        for (int k = 0, a = pc; k < 3; ++k, a /= 3) b.p.push_back(ps[a % 3]);
        for (int k = 0; k < 3; ++k) b.var.push_back(vars[(vc >> k) & 1]);
        for (int k = 0; k < 3; ++k) b.range.push_back(0.5 * (k + 1));
        for (int k = 0; k < 3; ++k)
          b.flags.push_back(static_cast<std::uint8_t>((fc >> (2 * k)) & 3));
        for (auto reading : {CmiReading::kExact, CmiReading::kAsPrinted}) {
          for (bool clamp : {false, true}) {
            ThermalModel m;
            m.reading = reading;
            m.clamp_negative = clamp;
            const CmiTerms t = cmiBeam(b.view(), m);
            ASSERT_TRUE(std::isfinite(t.m_o_given_z) && std::isfinite(t.m_z_given_o))
                << pc << " " << vc << " " << fc;
            if (reading == CmiReading::kExact || clamp) {
              EXPECT_GE(t.m_o_given_z, 0.0);
              EXPECT_GE(t.m_z_given_o, 0.0);
            }
            for (auto form : {ThermalMiForm::kShannon, ThermalMiForm::kCauchySchwarz}) {
              m.mi_form = form;
              const double v = thermalMiBeam(b.view(), m);
              ASSERT_TRUE(std::isfinite(v));
              EXPECT_GE(v, 0.0);
            }
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace mmx
