#include "mmx/info/csqmi.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace mmx {
namespace {

constexpr double kInvSqrt2Pi = 0.39894228040143267794;
constexpr double kInvSqrt4Pi = 0.28209479177387814347;

// Overlap of two event densities: int N(z; mu_a, s_a^2) N(z; mu_b, s_b^2) dz
// = N(mu_a - mu_b; 0, s_a^2 + s_b^2).
inline double overlap(double d_mu, double var_sum) {
  return kInvSqrt2Pi / std::sqrt(var_sum) * std::exp(-0.5 * d_mu * d_mu / var_sum);
}

// Event probabilities P(e_k) and the rescaled diagonal weights w_k / prod_all q, k = 0..n.
// w_k = P(e_k)^2 prod_{l>k} q_l with q_l = p_l^2 + (1 - p_l)^2 is the sum of p(x)^2 over the
// configurations whose first occupied cell is k; dividing every term of the three CS integrals
// by the common factor prod_all q leaves their ratio unchanged and keeps every weight <= 1
// (no underflow on long beams): w'_k = prod_{j<k} ((1-p_j)^2 / q_j) * p_k^2 / q_k.
// Returns the event means and sigmas (n + 1 entries each): the caller's arrays on the fast
// path, else copies in the scratch.
std::pair<const double*, const double*> events(const CsqmiBeam& b, CsqmiScratch& s) {
  const std::size_t m = static_cast<std::size_t>(b.n) + 1;
  if (s.pe.size() < m) {
    s.pe.resize(m);
    s.w.resize(m);
  }
  const bool copy = !b.nohit_in_arrays;
  if (copy && s.mu.size() < m) {
    s.mu.resize(m);
    s.sigma.resize(m);
  }
  double free_before = 1.0;  // prod_{j<k} (1 - p_j)
  double ratio = 1.0;        // prod_{j<k} (1 - p_j)^2 / q_j
  for (int k = 0; k < b.n; ++k) {
    const double p = b.p[k];
    const double f = 1.0 - p;
    const double q = p * p + f * f;  // >= 1/2
    s.pe[k] = free_before * p;
    s.w[k] = ratio * p * p / q;
    free_before *= f;
    ratio *= f * f / q;
  }
  s.pe[b.n] = free_before;
  s.w[b.n] = ratio;
  if (!copy) return {b.mu, b.sigma};
  std::copy(b.mu, b.mu + b.n, s.mu.begin());
  std::copy(b.sigma, b.sigma + b.n, s.sigma.begin());
  s.mu[b.n] = b.mu_nohit;
  s.sigma[b.n] = b.sigma_nohit;
  return {s.mu.data(), s.sigma.data()};
}

}  // namespace

double csqmiBeam(const CsqmiBeam& b, double truncation_sigmas, CsqmiScratch& s) {
  const auto [mu, sg] = events(b, s);
  const int m = b.n + 1;
  const double* pe = s.pe.data();
  const double* w = s.w.data();

  // I_CS = log( (int sum p^2(x,z)) (int sum p^2(x) p^2(z)) / (int sum p(x,z) p(x) p(z))^2 )
  //      = log( A * B / C^2 ), Sect. III-A (Charrow et al. 2015), every term grouped by event:
  //   A = sum_k w_k G_kk,  B = sum_j sum_l pe_j pe_l G_jl,  C = sum_k w_k sum_j pe_j G_kj.
  double a = 0.0, bb = 0.0, c = 0.0;
  for (int k = 0; k < m; ++k) {
    const double g = kInvSqrt4Pi / sg[k];  // overlap(0, 2 sigma_k^2), no exp needed
    a += w[k] * g;
    bb += pe[k] * pe[k] * g;
    c += w[k] * pe[k] * g;
  }
  // Off-diagonal pairs (j < l), each counted for both orders. Means increase along the beam,
  // so the pairs within the truncation radius form a window that slides with j.
  double radius = std::numeric_limits<double>::infinity();
  if (truncation_sigmas > 0.0) {
    const double sigma_max = *std::max_element(sg, sg + m);
    radius = truncation_sigmas * std::sqrt(2.0) * sigma_max;
  }
  const double k2 = truncation_sigmas * truncation_sigmas;
  const bool truncate = truncation_sigmas > 0.0;
  for (int j = 0; j < m; ++j) {
    const double vj = sg[j] * sg[j];
    for (int l = j + 1; l < m; ++l) {
      const double d = mu[l] - mu[j];
      if (d > radius) break;
      const double var_sum = vj + sg[l] * sg[l];
      // Within the window, also drop the pairs beyond k of their own sigma (no exp needed);
      // the bound of csqmiTruncationBound covers exactly these.
      if (truncate && d * d > k2 * var_sum) continue;
      const double g = overlap(d, var_sum);
      bb += 2.0 * pe[j] * pe[l] * g;
      c += (w[j] * pe[l] + w[l] * pe[j]) * g;
    }
  }
  const double i_cs = std::log2(a) + std::log2(bb) - 2.0 * std::log2(c);
  // The divergence is >= 0 (Cauchy-Schwarz); only rounding can push a known beam below it.
  return std::max(0.0, i_cs);
}

double csqmiTruncationBound(const CsqmiBeam& b, double truncation_sigmas, CsqmiScratch& s) {
  if (!(truncation_sigmas > 0.0)) return 0.0;
  const double* sg = events(b, s).second;
  const int m = b.n + 1;
  const double sigma_max = *std::max_element(sg, sg + m);
  const double sigma_min = *std::min_element(sg, sg + m);
  // A dropped pair has |d mu| > k s_jl (s_jl^2 = sigma_j^2 + sigma_l^2, directly or through
  // the window k sqrt(2) sigma_max >= k s_jl), so its overlap is below
  // e^{-k^2/2} / (2 sqrt(pi) sigma_min), while each diagonal overlap is at least
  // 1 / (2 sqrt(pi) sigma_max). Bound the dropped mass of B and C relative to their diagonals.
  const double e = std::exp(-0.5 * truncation_sigmas * truncation_sigmas) * sigma_max / sigma_min;
  double sum_pe2 = 0.0, w_pe = 0.0, w_rest = 0.0;
  for (int k = 0; k < m; ++k) {
    sum_pe2 += s.pe[k] * s.pe[k];
    w_pe += s.w[k] * s.pe[k];
    w_rest += s.w[k] * std::max(0.0, 1.0 - s.pe[k]);
  }
  const double eps_b = e * std::max(0.0, 1.0 - sum_pe2) / sum_pe2;
  const double eps_c = e * w_rest / w_pe;
  if (!(eps_b < 1.0) || !(eps_c < 1.0)) return std::numeric_limits<double>::infinity();
  // Truncation only lowers B and C: dI in [log2(1 - eps_b), -2 log2(1 - eps_c)].
  return std::max(-std::log2(1.0 - eps_b), -2.0 * std::log2(1.0 - eps_c));
}

}  // namespace mmx
