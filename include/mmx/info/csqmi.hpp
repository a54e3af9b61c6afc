#pragma once
// Cauchy-Schwarz quadratic mutual information between the occupancy of the cells one ToF
// beam crosses and its range measurement (Charrow et al., ICRA 2015; the paper's Sect. III-A).
// Pure functions over flat per-beam arrays: no map, no geometry. MODEL.md derives the closed
// form from the definition and states the truncation bound.
//
// Beam model. Cells 0..n-1 in order along the beam, occupancy o_k ~ Bernoulli(p_k),
// independent. Event e_k (k < n): cell k is the first occupied cell,
//   P(e_k) = p_k prod_{j<k} (1 - p_j);
// event e_n ("no hit"): every cell free, P(e_n) = prod_j (1 - p_j), the sensor reporting
// max range. Given e_k the range is z ~ N(mu_k, sigma_k^2).
//
// Thread-safety: every function is reentrant; a CsqmiScratch must not be shared between
// threads (one per thread).
#include <cstddef>
#include <vector>

namespace mmx {

/// Reusable per-thread buffers of csqmiBeam (grow to the longest beam, never shrink).
struct CsqmiScratch {
  std::vector<double> pe;  // P(e_k), k = 0..n
  std::vector<double> w;   // w_k / prod_all q: the rescaled diagonal weights (see MODEL.md)
  std::vector<double> mu;  // event means including the no-hit event
  std::vector<double> sigma;
};

/// One beam's inputs: n cells, each with its occupancy probability p[k], the distance mu[k]
/// (m) of the cell along the beam (increasing), and the range noise sigma[k] (m, > 0) of a
/// return from it. The no-hit event sits at mu_nohit >= mu[n-1] with noise sigma_nohit.
struct CsqmiBeam {
  const double* p = nullptr;
  const double* mu = nullptr;
  const double* sigma = nullptr;
  int n = 0;
  double mu_nohit = 0.0;
  double sigma_nohit = 1.0;
  // Fast path: mu[n] and sigma[n] already hold the no-hit event (mu_nohit, sigma_nohit are
  // then ignored) and are read in place instead of copied.
  bool nohit_in_arrays = false;
};

/// I_CS[O; z] in bits for one beam. truncation_sigmas = k > 0 keeps, in the double sums,
/// only the pairs of events with |mu_j - mu_l| <= k * sqrt(2) * max_sigma (an O(n) window for
/// a fixed k); k <= 0 evaluates the full O(n^2) double sums. Always finite and >= 0 up to
/// rounding (it is a Cauchy-Schwarz divergence); 0 for a beam whose cells are all known.
double csqmiBeam(const CsqmiBeam& beam, double truncation_sigmas, CsqmiScratch& scratch);

/// A posteriori bound (bits) on |csqmiBeam(beam, k) - csqmiBeam(beam, 0)| for k > 0, from the
/// terms the window drops (MODEL.md, "Truncation"). +inf if the bound is vacuous. O(n).
double csqmiTruncationBound(const CsqmiBeam& beam, double truncation_sigmas, CsqmiScratch& scratch);

}  // namespace mmx
