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
#pragma omp parallel for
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
                                       const Vec3& collision_semi_axes, double stop_duration)
    : config_(config),
      axes_(collision_semi_axes + Vec3::Constant(config.safety_margin)),
      overlap_(config.touching_blocks ? 1.0 : 1.0 - 1e-9),
      stop_duration_(stop_duration) {}

LocalBlockedGrid FeasibilityChecker::localBox(const GridGeometry& mg,
                                              const CandidateSet& set) const {
  // Only edges that can be feasible count: a root edge refitted from a fast mid-edge state
  // may violate the limits wildly (samples km away), and is rejected in ownOk anyway.
  // Children inherit the flag (parents come first).
  Vec3 lo = set.origin, hi = set.origin;
  std::vector<std::uint8_t> usable(set.edges.size(), 0);
  for (std::size_t k = 0; k < set.edges.size(); ++k) {
    const LatticeEdge& e = set.edges[k];
    usable[k] = e.within_limits && (e.parent < 0 || usable[static_cast<size_t>(e.parent)]);
    if (!usable[k]) continue;
    if (config_.braking_check) {
      // The braking check looks along the coast from the edge's end as well.
      const FlatState end = e.piece.sample(e.duration);
      const Vec3 p = end.p + 0.5 * stop_duration_ * end.v;
      if (p.allFinite()) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    for (int s = e.sample_begin; s < e.sample_end; ++s) {
      const Vec3& p = set.samples[static_cast<size_t>(s)];
      if (!p.allFinite()) continue;  // infeasible too (ownOk)
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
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

bool FeasibilityChecker::overlapsVehicle(const GridGeometry& g, const Vec3i& c,
                                         const Vec3& p) const {
  const Vec3 lo = g.origin + c.cast<double>() * g.resolution;
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double gap = std::max({0.0, lo[k] - p[k], p[k] - (lo[k] + g.resolution)});
    sum += (gap / axes_[k]) * (gap / axes_[k]);
  }
  return sum < overlap_;
}

// Exact test against the blocked cells whose box can be within reach of p: per axis the
// cells overlapping [p - a, p + a].
bool FeasibilityChecker::collidesNear(const LocalBlockedGrid& local, const Vec3& p) const {
  const GridGeometry& g = local.geometry;
  const Vec3i& dims = g.dims;
  const double res = g.resolution;
  Vec3i lo_c = g.cellOf(p - axes_), hi_c = g.cellOf(p + axes_);
  for (int k = 0; k < 3; ++k) {
    lo_c[k] = std::max(lo_c[k], 0);
    hi_c[k] = std::min(hi_c[k], dims[k] - 1);
  }
  for (int z = lo_c.z(); z <= hi_c.z(); ++z) {
    const double lz = g.origin.z() + z * res;
    const double gz = std::max({0.0, lz - p.z(), p.z() - (lz + res)}) / axes_.z();
    for (int y = lo_c.y(); y <= hi_c.y(); ++y) {
      const double ly = g.origin.y() + y * res;
      const double gy = std::max({0.0, ly - p.y(), p.y() - (ly + res)}) / axes_.y();
      const double yz = gy * gy + gz * gz;
      if (yz >= overlap_) continue;
      const std::uint8_t* row = &local.blocked[static_cast<size_t>(g.index(0, y, z))];
      for (int x = lo_c.x(); x <= hi_c.x(); ++x) {
        if (!row[x]) continue;
        const double lx = g.origin.x() + x * res;
        const double gx = std::max({0.0, lx - p.x(), p.x() - (lx + res)}) / axes_.x();
        if (gx * gx + yz < overlap_) return true;
      }
    }
  }
  return false;
}

void FeasibilityChecker::brakingClear(const LocalBlockedGrid& local, const CandidateSet& set,
                                      double spacing, FeasibilityResult& result) const {
  for (std::size_t k = 0; k < set.candidates.size(); ++k) {
    if (!result.candidate_ok[k] || set.candidates[k].hover) continue;
    const LatticeEdge& e = set.edges[static_cast<std::size_t>(set.candidates[k].end_edge)];
    const FlatState end = e.piece.sample(e.duration);
    // The stop-and-hover piece from the end state coasts v T / 2 along the velocity.
    const Vec3 coast = 0.5 * stop_duration_ * end.v;
    const int n = static_cast<int>(std::ceil(coast.norm() / spacing));
    for (int q = 1; q <= n; ++q) {
      const Vec3 p = end.p + coast * (static_cast<double>(q) / n);
      if (!local.geometry.inside(local.geometry.cellOf(p)) || collidesNear(local, p)) {
        result.candidate_ok[k] = 0;
        --result.num_feasible;
        break;
      }
    }
  }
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
    if (sum < overlap_) return true;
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
    // x: the distance (cells) to the nearest blocked cell of the row, by two sweeps; both
    // masks start from it. y, z: min-convolutions of the x result.
    std::vector<int> near_x(n_cells);
    const int cap = K[0] + 1;
#pragma omp parallel for
    for (int z = 0; z < dims.z(); ++z)
      for (int y = 0; y < dims.y(); ++y) {
        const size_t row = static_cast<size_t>(g.index(0, y, z));
        int d = cap;
        for (int x = 0; x < dims.x(); ++x) {
          d = local.blocked[row + static_cast<size_t>(x)] ? 0 : std::min(d + 1, cap);
          near_x[row + static_cast<size_t>(x)] = d;
        }
        d = cap;
        for (int x = dims.x() - 1; x >= 0; --x) {
          d = local.blocked[row + static_cast<size_t>(x)] ? 0 : std::min(d + 1, cap);
          int& v = near_x[row + static_cast<size_t>(x)];
          v = std::min(v, d);
        }
      }
    std::vector<float> tmp(n_cells), tmp2(n_cells);
    auto inflate = [&](bool farthest, std::vector<float>& out) {
      auto kernelOf = [&](int axis) {
        std::vector<float> kernel(static_cast<size_t>(K[axis]) + 1);
        for (int d = 0; d <= K[axis]; ++d) {
          const double gap = (farthest ? d : std::max(0, d - 1)) * res / axes_[axis];
          kernel[static_cast<size_t>(d)] = static_cast<float>(gap * gap);
        }
        return kernel;
      };
      const std::vector<float> kx = kernelOf(0);
      for (size_t i = 0; i < n_cells; ++i)
        tmp[i] = near_x[i] <= K[0] ? kx[static_cast<size_t>(near_x[i])] : inf;
      out.resize(n_cells);
      minConvolve(dims, 1, kernelOf(1), tmp, tmp2);
      minConvolve(dims, 2, kernelOf(2), tmp2, out);
    };
    inflate(false, maybe);
    inflate(true, surely);
  }

  auto exact = [&](const Vec3& p) { return collidesNear(local, p); };

  // Altitude band: [z_min, z_max], widened to the start's altitude if the vehicle is outside
  // it (a stop from a descent can overshoot), so that it can always climb back.
  const double z_lo = std::min(config_.z_min, set.origin.z());
  const double z_hi = std::max(config_.z_max, set.origin.z());

  // Own samples of an edge.
  auto ownOk = [&](const LatticeEdge& edge, std::int64_t& n_exact) -> std::uint8_t {
    if (!edge.within_limits) return 0;
    for (int s = edge.sample_begin; s < edge.sample_end; ++s) {
      const Vec3& p = set.samples[static_cast<size_t>(s)];
      if (!p.allFinite() || p.z() < z_lo || p.z() > z_hi) return 0;
      if (!any_blocked) continue;
      Vec3i c = g.cellOf(p);
      for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k], 0, dims[k] - 1);
      const size_t i = static_cast<size_t>(g.index(c));
      if (maybe[i] >= 1.0f + kMaskEps) continue;
      if (surely[i] < 1.0f - kMaskEps) return 0;
      ++n_exact;
      if (exact(p)) return 0;
    }
    return 1;
  };

  // Depth by depth, so that the children of an infeasible edge are never checked; the
  // edges of one depth are independent (parallel, deterministic: one result per edge).
  const int n_edges = static_cast<int>(set.edges.size());
  FeasibilityResult r;
  r.edge_ok.assign(static_cast<size_t>(n_edges), 0);
  std::vector<std::int64_t> exact_count(static_cast<size_t>(n_edges), 0);
  int max_depth = 0;
  for (const LatticeEdge& e : set.edges) max_depth = std::max(max_depth, e.depth);
  for (int depth = 1; depth <= max_depth; ++depth) {
#pragma omp parallel for schedule(dynamic, 64)
    for (int e = 0; e < n_edges; ++e) {
      const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
      if (edge.depth != depth) continue;
      if (edge.parent >= 0 && !r.edge_ok[static_cast<size_t>(edge.parent)]) continue;
      r.edge_ok[static_cast<size_t>(e)] = ownOk(edge, exact_count[static_cast<size_t>(e)]);
    }
  }
  for (std::int64_t n : exact_count) r.exact_tests += n;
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

void FeasibilityChecker::leaveStartContact(const GridGeometry& g, const std::vector<Vec3i>& cells,
                                           const CandidateSet& set,
                                           FeasibilityResult& result) const {
  for (std::size_t k = 0; k < set.candidates.size(); ++k) {
    if (!result.candidate_ok[k] || set.candidates[k].hover) continue;
    const Vec3& end = set.edges[static_cast<std::size_t>(set.candidates[k].end_edge)].end_p;
    for (const Vec3i& c : cells) {
      if (overlapsVehicle(g, c, end)) {
        result.candidate_ok[k] = 0;
        --result.num_feasible;
        break;
      }
    }
  }
}

}  // namespace mmx
