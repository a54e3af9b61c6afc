#include "mmx/planning/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mmx {
namespace {

// Margin on the normalised squared distance: cells closer to the threshold than this go to
// the exact test, so float rounding of the masks can never change a decision.
constexpr float kMaskEps = 1e-4f;

// One pass of a separable min-convolution along `axis`: out(c) = min_d in(c + d e_axis) +
// kernel[|d|], |d| <= K. Values are normalised squared distances (>= 1 means clear).
void minConvolve(const Vec3i& dims, int axis, const std::vector<float>& kernel,
                 const std::vector<float>& in, std::vector<float>& out) {
  const int K = static_cast<int>(kernel.size()) - 1;
  const std::int64_t strides[3] = {1, dims.x(), static_cast<std::int64_t>(dims.x()) * dims.y()};
  const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
  const std::int64_t stride = strides[axis];
  const int n = dims[axis];
  const float inf = std::numeric_limits<float>::infinity();
  for (int a = 0; a < dims[o1]; ++a)
    for (int b = 0; b < dims[o2]; ++b) {
      const std::int64_t base = a * strides[o1] + b * strides[o2];
      for (int i = 0; i < n; ++i) {
        float best = inf;
        const int lo = std::max(0, i - K), hi = std::min(n - 1, i + K);
        for (int j = lo; j <= hi; ++j) {
          const float v = in[static_cast<size_t>(base + j * stride)];
          if (v != inf) best = std::min(best, v + kernel[static_cast<size_t>(std::abs(i - j))]);
        }
        out[static_cast<size_t>(base + i * stride)] = best;
      }
    }
}

}  // namespace

FeasibilityChecker::FeasibilityChecker(const FeasibilityConfig& config,
                                       const Vec3& collision_semi_axes)
    : config_(config), axes_(collision_semi_axes + Vec3::Constant(config.safety_margin)) {}

LocalBlockedGrid FeasibilityChecker::localBox(const GridGeometry& mg,
                                              const CandidateSet& set) const {
  Vec3 lo = set.origin, hi = set.origin;
  for (const Vec3& p : set.samples) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 margin = axes_ + Vec3::Constant(mg.resolution);
  const Vec3i c_lo = mg.cellOf(lo - margin);
  const Vec3i c_hi = mg.cellOf(hi + margin);
  LocalBlockedGrid local;
  local.map_offset = c_lo;
  local.geometry = GridGeometry(mg.origin + c_lo.cast<double>() * mg.resolution, mg.resolution,
                                c_hi - c_lo + Vec3i::Ones());
  local.blocked.assign(static_cast<size_t>(local.geometry.numCells()), 0);
  return local;
}

bool FeasibilityChecker::collidesBruteForce(const LocalBlockedGrid& local, const Vec3& p) const {
  const GridGeometry& g = local.geometry;
  for (std::int64_t i = 0; i < g.numCells(); ++i) {
    if (!local.blocked[static_cast<size_t>(i)]) continue;
    const Vec3 lo = g.origin + g.coords(i).cast<double>() * g.resolution;
    double sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double gap = std::max({0.0, lo[k] - p[k], p[k] - (lo[k] + g.resolution)});
      sum += (gap / axes_[k]) * (gap / axes_[k]);
    }
    if (sum < 1.0) return true;
  }
  return false;
}

FeasibilityResult FeasibilityChecker::checkBlocked(const LocalBlockedGrid& local,
                                                   const CandidateSet& set) const {
  const GridGeometry& g = local.geometry;
  const Vec3i& dims = g.dims;
  const size_t n_cells = static_cast<size_t>(g.numCells());
  const double res = g.resolution;
  int K[3];
  for (int k = 0; k < 3; ++k) K[k] = static_cast<int>(std::ceil(axes_[k] / res)) + 1;

  // Inflated masks by three separable passes each (the kernel is a sum over axes):
  // maybe(c) = min_b sum_i ((max(0, |d_i| - 1) res) / a_i)^2, surely(c) = ... (|d_i| res / a_i)^2.
  const bool any_blocked =
      std::any_of(local.blocked.begin(), local.blocked.end(), [](std::uint8_t b) { return b; });
  std::vector<float> maybe, surely;
  if (any_blocked) {
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> seed(n_cells), tmp(n_cells);
    for (size_t i = 0; i < n_cells; ++i) seed[i] = local.blocked[i] ? 0.0f : inf;
    auto inflate = [&](bool farthest, std::vector<float>& out) {
      out.resize(n_cells);
      std::vector<float> kernel;
      const std::vector<float>* in = &seed;
      for (int axis = 0; axis < 3; ++axis) {
        kernel.assign(static_cast<size_t>(K[axis]) + 1, 0.0f);
        for (int d = 0; d <= K[axis]; ++d) {
          const double gap = (farthest ? d : std::max(0, d - 1)) * res / axes_[axis];
          kernel[static_cast<size_t>(d)] = static_cast<float>(gap * gap);
        }
        std::vector<float>& dst = axis == 1 ? tmp : out;
        minConvolve(dims, axis, kernel, *in, dst);
        in = &dst;
      }
    };
    inflate(false, maybe);
    inflate(true, surely);
  }

  // Exact test against the blocked cells of the window around cell c.
  auto exact = [&](const Vec3& p, const Vec3i& c) {
    for (int z = std::max(0, c.z() - K[2]); z <= std::min(dims.z() - 1, c.z() + K[2]); ++z)
      for (int y = std::max(0, c.y() - K[1]); y <= std::min(dims.y() - 1, c.y() + K[1]); ++y)
        for (int x = std::max(0, c.x() - K[0]); x <= std::min(dims.x() - 1, c.x() + K[0]); ++x) {
          if (!local.blocked[static_cast<size_t>(g.index(x, y, z))]) continue;
          const Vec3 lo = g.origin + Vec3(x, y, z) * res;
          double sum = 0.0;
          for (int k = 0; k < 3; ++k) {
            const double gap = std::max({0.0, lo[k] - p[k], p[k] - (lo[k] + res)});
            sum += (gap / axes_[k]) * (gap / axes_[k]);
          }
          if (sum < 1.0) return true;
        }
    return false;
  };

  // Own samples of every edge, independent of each other (parallel, deterministic).
  const int n_edges = static_cast<int>(set.edges.size());
  std::vector<std::uint8_t> own(static_cast<size_t>(n_edges), 1);
  std::vector<std::int64_t> exact_count(static_cast<size_t>(n_edges), 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (int e = 0; e < n_edges; ++e) {
    const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
    std::uint8_t ok = 1;
    for (int s = edge.sample_begin; s < edge.sample_end && ok; ++s) {
      const Vec3& p = set.samples[static_cast<size_t>(s)];
      if (p.z() < config_.z_min || p.z() > config_.z_max) {
        ok = 0;
        break;
      }
      if (!any_blocked) continue;
      Vec3i c = g.cellOf(p);
      for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k], 0, dims[k] - 1);
      const size_t i = static_cast<size_t>(g.index(c));
      if (maybe[i] >= 1.0f + kMaskEps) continue;
      if (surely[i] < 1.0f - kMaskEps) {
        ok = 0;
        break;
      }
      ++exact_count[static_cast<size_t>(e)];
      if (exact(p, c)) ok = 0;
    }
    own[static_cast<size_t>(e)] = ok;
  }

  FeasibilityResult r;
  r.edge_ok.resize(static_cast<size_t>(n_edges));
  for (int e = 0; e < n_edges; ++e) {
    const int parent = set.edges[static_cast<size_t>(e)].parent;
    r.edge_ok[static_cast<size_t>(e)] =
        own[static_cast<size_t>(e)] && (parent < 0 || r.edge_ok[static_cast<size_t>(parent)]);
    r.exact_tests += exact_count[static_cast<size_t>(e)];
  }
  r.samples_checked = static_cast<std::int64_t>(set.samples.size());
  r.candidate_ok.resize(set.candidates.size());
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    const Candidate& cand = set.candidates[c];
    const bool ok = r.edge_ok[static_cast<size_t>(cand.end_edge)];
    if (cand.hover) r.hover_clear = ok;
    r.candidate_ok[c] = ok || cand.hover;
    r.num_feasible += r.candidate_ok[c];
  }
  return r;
}

}  // namespace mmx
