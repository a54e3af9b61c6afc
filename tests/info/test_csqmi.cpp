// CSQMI of one beam against a brute-force evaluation of the Cauchy-Schwarz definition:
// every one of the 2^n occupancy configurations enumerated, the range integrated numerically.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "mmx/common/random.hpp"
#include "mmx/info/csqmi.hpp"

namespace mmx {
namespace {

struct BeamData {
  std::vector<double> p, mu, sigma;
  double mu_nohit = 0.0;
  double sigma_nohit = 0.0;
  CsqmiBeam view() const {
    CsqmiBeam b;
    b.p = p.data();
    b.mu = mu.data();
    b.sigma = sigma.data();
    b.n = static_cast<int>(p.size());
    b.mu_nohit = mu_nohit;
    b.sigma_nohit = sigma_nohit;
    return b;
  }
};

// Cells every `spacing` m from 0.3 m; the noise grows with range like the ToF model,
// sigma(r) = sigma0 (1 + r).
BeamData makeBeam(int n, double spacing, double sigma0, std::uint64_t seed, bool extremes) {
  Rng rng(streamSeed(seed, 11, static_cast<std::uint64_t>(n)));
  BeamData b;
  for (int k = 0; k < n; ++k) {
    double p = rng.uniform();
    if (extremes) {
      const double choices[3] = {0.0, 0.5, 1.0};
      const int c = static_cast<int>(rng.uniform() * 4.0);  // 0..3, 3 = keep the random p
      if (c < 3) p = choices[c];
    }
    b.p.push_back(p);
    b.mu.push_back(0.3 + spacing * k);
    b.sigma.push_back(sigma0 * (1.0 + b.mu.back()));
  }
  b.mu_nohit = 0.3 + spacing * n;
  b.sigma_nohit = sigma0 * (1.0 + b.mu_nohit);
  return b;
}

double gauss(double z, double mu, double s) {
  const double d = (z - mu) / s;
  return std::exp(-0.5 * d * d) / (std::sqrt(2.0 * M_PI) * s);
}

// The definition, in bits: -log2 (sum_x int p(x,z) p(x) p(z) dz)^2 /
// (sum_x int p(x,z)^2 dz * sum_x int p(x)^2 p(z)^2 dz), x over all 2^n configurations,
// z on a trapezoid grid fine enough for Gaussians (spectrally accurate) and wide enough for
// their tails.
double bruteForceCsqmi(const BeamData& b) {
  const int n = static_cast<int>(b.p.size());
  std::vector<double> mu = b.mu, sg = b.sigma;
  mu.push_back(b.mu_nohit);
  sg.push_back(b.sigma_nohit);
  double s_min = sg[0], s_max = sg[0];
  for (double s : sg) s_min = std::min(s_min, s), s_max = std::max(s_max, s);
  const double lo = mu.front() - 14.0 * s_max, hi = mu.back() + 14.0 * s_max;
  const double h = s_min / 10.0;
  const int nz = static_cast<int>((hi - lo) / h) + 1;

  const std::size_t nx = std::size_t(1) << n;
  std::vector<double> px(nx);
  std::vector<int> event(nx);
  for (std::size_t x = 0; x < nx; ++x) {
    double pr = 1.0;
    int first = n;
    for (int k = 0; k < n; ++k) {
      const bool occ = (x >> k) & 1u;
      pr *= occ ? b.p[k] : 1.0 - b.p[k];
      if (occ && first == n) first = k;
    }
    px[x] = pr;
    event[x] = first;
  }
  double sum_px2 = 0.0;
  for (double v : px) sum_px2 += v * v;

  double a = 0.0, bb = 0.0, c = 0.0;
  std::vector<double> pz_given_event(mu.size());
  for (int iz = 0; iz < nz; ++iz) {
    const double z = lo + h * iz;
    const double wt = (iz == 0 || iz == nz - 1) ? 0.5 * h : h;
    for (std::size_t e = 0; e < mu.size(); ++e) pz_given_event[e] = gauss(z, mu[e], sg[e]);
    double pz = 0.0;
    for (std::size_t x = 0; x < nx; ++x) pz += px[x] * pz_given_event[event[x]];
    double ai = 0.0, ci = 0.0;
    for (std::size_t x = 0; x < nx; ++x) {
      const double pzx = pz_given_event[event[x]];
      ai += px[x] * px[x] * pzx * pzx;  // p(x, z)^2
      ci += px[x] * pzx * px[x] * pz;   // p(x, z) p(x) p(z)
    }
    a += wt * ai;
    bb += wt * sum_px2 * pz * pz;
    c += wt * ci;
  }
  return -std::log2(c * c / (a * bb));
}

// (cells, spacing m, sigma0 m): from kernels much narrower than a cell to wider than three.
class CsqmiBruteForce : public ::testing::TestWithParam<std::tuple<int, double, double>> {};

TEST_P(CsqmiBruteForce, ExactWithoutTruncation) {
  const auto [n, spacing, sigma0] = GetParam();
  CsqmiScratch scratch;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (bool extremes : {false, true}) {
      const BeamData b = makeBeam(n, spacing, sigma0, seed, extremes);
      const double closed = csqmiBeam(b.view(), 0.0, scratch);
      const double brute = bruteForceCsqmi(b);
      EXPECT_NEAR(closed, brute, 1e-6) << "n=" << n << " seed=" << seed;
      EXPECT_GE(closed, 0.0);
    }
  }
}

TEST_P(CsqmiBruteForce, TruncationWithinItsBound) {
  const auto [n, spacing, sigma0] = GetParam();
  CsqmiScratch scratch;
  for (double k : {2.0, 3.0, 4.0, 6.0}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const BeamData b = makeBeam(n, spacing, sigma0, seed, false);
      const double full = csqmiBeam(b.view(), 0.0, scratch);
      const double trunc = csqmiBeam(b.view(), k, scratch);
      const double bound = csqmiTruncationBound(b.view(), k, scratch);
      EXPECT_LE(std::fabs(trunc - full), bound + 1e-12) << "k=" << k << " n=" << n;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, CsqmiBruteForce,
                         ::testing::Combine(::testing::Values(1, 2, 4, 7, 10),
                                            ::testing::Values(0.1),
                                            ::testing::Values(0.01, 0.04, 0.15)));

TEST(Csqmi, BoundIsTightAtTheDefaultTruncation) {
  // At k = 4 and the ToF noise (sigma ~ 1-3 cm against 10 cm cells) the stated bound is small.
  CsqmiScratch scratch;
  const BeamData b = makeBeam(40, 0.1, 0.01, 7, false);
  const double bound = csqmiTruncationBound(b.view(), 4.0, scratch);
  const double err =
      std::fabs(csqmiBeam(b.view(), 4.0, scratch) - csqmiBeam(b.view(), 0.0, scratch));
  EXPECT_LT(bound, 1e-2);
  EXPECT_LE(err, bound);
  EXPECT_LT(err, 1e-4);  // measured: 1.1e-5 bits on this 40-cell beam
}

TEST(Csqmi, CertainlyFreeCellsChangeNothing) {
  // p = 0 cells are no event and factor 1 in every product: removing them is exact (the view
  // scorer relies on it to skip explored space).
  CsqmiScratch scratch;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const BeamData b = makeBeam(8, 0.1, 0.03, seed, false);
    BeamData with_free = b;
    with_free.p.clear();
    with_free.mu.clear();
    with_free.sigma.clear();
    for (std::size_t k = 0; k < b.p.size(); ++k) {
      for (int extra = 0; extra < static_cast<int>(k % 3); ++extra) {
        with_free.p.push_back(0.0);
        with_free.mu.push_back(b.mu[k] - 0.01 * (extra + 1));
        with_free.sigma.push_back(b.sigma[k]);
      }
      with_free.p.push_back(b.p[k]);
      with_free.mu.push_back(b.mu[k]);
      with_free.sigma.push_back(b.sigma[k]);
    }
    for (double trunc : {0.0, 4.0})
      EXPECT_NEAR(csqmiBeam(with_free.view(), trunc, scratch), csqmiBeam(b.view(), trunc, scratch),
                  1e-12);
  }
}

TEST(Csqmi, ZeroOnAFullyKnownBeam) {
  CsqmiScratch scratch;
  for (int n : {0, 1, 5, 30}) {
    for (int first_occupied : {-1, 0, 2, 4}) {
      BeamData b = makeBeam(n, 0.1, 0.02, 3, false);
      for (int k = 0; k < n; ++k) b.p[k] = (k == first_occupied) ? 1.0 : (k < 3 ? 0.0 : 1.0);
      if (first_occupied < 0)
        for (auto& p : b.p) p = 0.0;
      for (double trunc : {0.0, 4.0}) EXPECT_NEAR(csqmiBeam(b.view(), trunc, scratch), 0.0, 1e-12);
    }
  }
}

TEST(Csqmi, FiniteAndNonNegativeForEveryCombinationOfZeroHalfOne) {
  // All 3^5 beams of five cells with p in {0, 0.5, 1}; 0.5 is an unobserved cell.
  CsqmiScratch scratch;
  const double values[3] = {0.0, 0.5, 1.0};
  for (int code = 0; code < 243; ++code) {
    BeamData b = makeBeam(5, 0.1, 0.03, 1, false);
    int c = code;
    for (int k = 0; k < 5; ++k, c /= 3) b.p[k] = values[c % 3];
    for (double trunc : {0.0, 4.0}) {
      const double v = csqmiBeam(b.view(), trunc, scratch);
      EXPECT_TRUE(std::isfinite(v)) << code;
      EXPECT_GE(v, 0.0);
    }
    EXPECT_NEAR(csqmiBeam(b.view(), 0.0, scratch), bruteForceCsqmi(b), 1e-6) << code;
  }
}

TEST(Csqmi, UnknownCellsAddInformationKnownOnesDoNot) {
  // Analytic limit: one unknown cell in front of a certain wall, kernels that do not overlap:
  // a fair coin read without error. Events e0, e1 with P = 1/2 each, q0 = 1/2, q1 = 1, so
  // w0 = w1 = 1/4 and A = G/2, B = (1/2) G/2, C = G/4: I = log2(A B / C^2) = log2(2) = 1 bit.
  CsqmiScratch scratch;
  BeamData b;
  b.p = {0.5, 1.0};
  b.mu = {1.0, 2.0};
  b.sigma = {1e-3, 1e-3};
  b.mu_nohit = 3.0;
  b.sigma_nohit = 1e-3;
  EXPECT_NEAR(csqmiBeam(b.view(), 0.0, scratch), 1.0, 1e-9);
  b.p[0] = 0.0;
  EXPECT_NEAR(csqmiBeam(b.view(), 0.0, scratch), 0.0, 1e-12);
}

}  // namespace
}  // namespace mmx
