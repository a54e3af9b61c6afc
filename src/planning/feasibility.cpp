#include "mmx/planning/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace mmx {
namespace {

// Margin on the normalised squared distance: cells closer to the threshold than this go to
// the exact test, so float rounding of the masks can never change a decision.
constexpr float kMaskEps = 1e-4f;

// One pass of a separable min-convolution along `axis` (1 = y or 2 = z): out(c) =
// min_d in(c + d e_axis) + kernel[|d|], |d| <= K. Values are normalised squared distances
// (>= 1 means clear; inf: no blocked cell near). Row by row along x, each output row the
// minimum of the 2K + 1 input rows shifted along the axis: contiguous, branch-free and
// vectorised, the same minima as cell by cell. Its planes are independent: taken
// dynamically, so that a thread the OS delays (another process on its core) does not hold up
// the region with a static share.
void minConvolve(const Vec3i& dims, int axis, const std::vector<float>& kernel,
                 const std::vector<float>& in, std::vector<float>& out) {
  const int K = static_cast<int>(kernel.size()) - 1;
  const std::int64_t row_stride = dims.x();
  const std::int64_t plane_stride = static_cast<std::int64_t>(dims.x()) * dims.y();
  const std::int64_t stride = axis == 1 ? row_stride : plane_stride;
  const int n = dims[axis];
  const int nx = dims.x();
#pragma omp parallel for schedule(dynamic, 1)
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y) {
      const std::int64_t base = z * plane_stride + y * row_stride;
      const int i = axis == 1 ? y : z;
      const int lo = std::max(0, i - K), hi = std::min(n - 1, i + K);
      float* o = out.data() + base;
      const float* first = in.data() + base + (lo - i) * stride;
      const float k_first = kernel[static_cast<size_t>(i - lo)];
      for (int x = 0; x < nx; ++x) o[x] = first[x] + k_first;
      for (int j = lo + 1; j <= hi; ++j) {
        const float* r = in.data() + base + (j - i) * stride;
        const float k = kernel[static_cast<size_t>(std::abs(i - j))];
        for (int x = 0; x < nx; ++x) o[x] = std::min(o[x], r[x] + k);
      }
    }
}

// Walks the samples of a path, keeping `cur`, the contact depth so far (1 = clear): while in
// contact the depth may not decrease; once clear it must stay clear. depth_at(p, in_contact)
// gives the depth at p (it may answer 0 for "surely colliding" when not in contact).
template <class DepthAt>
bool walkSamples(const Vec3* samples, int n, double z_lo, double z_hi, double& cur,
                 DepthAt&& depth_at) {
  for (int k = 0; k < n; ++k) {
    const Vec3& p = samples[k];
    if (!p.allFinite() || p.z() < z_lo || p.z() > z_hi) return false;
    const double d = depth_at(p, cur < 1.0);
    if (d >= 1.0) {
      cur = 1.0;
    } else if (cur < 1.0 && d >= cur - 1e-12) {
      cur = d;
    } else {
      return false;
    }
  }
  return true;
}

// Normalised squared gap of the ellipsoid `axes` at p to the box of cell c of g.
inline double cellGap(const GridGeometry& g, const Vec3i& c, const Vec3& p, const Vec3& axes) {
  const Vec3 lo = g.origin + c.cast<double>() * g.resolution;
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double gap = std::max({0.0, lo[k] - p[k], p[k] - (lo[k] + g.resolution)}) / axes[k];
    sum += gap * gap;
  }
  return sum;
}

}  // namespace

FeasibilityChecker::FeasibilityChecker(const FeasibilityConfig& config,
                                       const Vec3& collision_semi_axes)
    : config_(config),
      axes_(collision_semi_axes + Vec3::Constant(config.safety_margin + config.tracking_bound)),
      rest_axes_(collision_semi_axes + Vec3::Constant(config.tracking_bound)),
      keep_axes_(collision_semi_axes + Vec3::Constant(config.keep_margin + config.tracking_bound)) {
}

LocalBlockedGrid FeasibilityChecker::localBox(const GridGeometry& mg, const Vec3& origin,
                                              const std::vector<Vec3>& samples,
                                              const std::vector<Vec3>& more_samples) const {
  // Samples far outside any sensible box (a root edge refitted from a fast state may fail
  // its limits wildly) are infeasible anyway (walkSamples rejects them by their altitude or
  // the edge by within_limits); the box is capped at 8 m around the origin so that they
  // never size it.
  constexpr double kReach = 8.0;
  Vec3 lo = origin, hi = origin;
  for (const auto* list : {&samples, &more_samples})
    for (const Vec3& p : *list) {
      if (!p.allFinite() || (p - origin).cwiseAbs().maxCoeff() > kReach) continue;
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
  local.blocked.assign(static_cast<size_t>(local.geometry.numCells()), kCellClear);
  return local;
}

double FeasibilityChecker::depthNear(const LocalBlockedGrid& local, const Vec3& p, const Vec3& axes,
                                     std::uint8_t min_state) {
  // Cells whose box can overlap the ellipsoid: per axis those overlapping [p - a, p + a].
  // Outside the local box counts as blocked (the box covers every sample with a margin, so
  // only a sample outside it reaches there).
  const GridGeometry& g = local.geometry;
  const Vec3i& dims = g.dims;
  const Vec3i lo_c = g.cellOf(p - axes), hi_c = g.cellOf(p + axes);
  if ((lo_c.array() < 0).any() || (hi_c.array() >= dims.array()).any()) return 0.0;
  const double res = g.resolution;
  auto gap = [&](int c, int k) {
    const double lo = g.origin[k] + c * res;
    const double d = std::max({0.0, lo - p[k], p[k] - (lo + res)}) / axes[k];
    return d * d;
  };
  double best = 1.0;
  for (int z = lo_c.z(); z <= hi_c.z(); ++z) {
    const double gz = gap(z, 2);
    for (int y = lo_c.y(); y <= hi_c.y(); ++y) {
      const double yz = gap(y, 1) + gz;
      if (yz >= best) continue;
      const std::uint8_t* row = &local.blocked[static_cast<size_t>(g.index(0, y, z))];
      for (int x = lo_c.x(); x <= hi_c.x(); ++x)
        if (row[x] >= min_state) best = std::min(best, gap(x, 0) + yz);
    }
  }
  return best;
}

double FeasibilityChecker::depthBruteForce(const LocalBlockedGrid& local, const Vec3& p,
                                           const Vec3& axes, std::uint8_t min_state) {
  const GridGeometry& g = local.geometry;
  double best = 1.0;
  for (std::int64_t i = 0; i < g.numCells(); ++i)
    if (local.blocked[static_cast<size_t>(i)] >= min_state)
      best = std::min(best, cellGap(g, g.coords(i), p, axes));
  return best;
}

ClearanceMasks FeasibilityChecker::masks(const LocalBlockedGrid& local, const Vec3& axes) {
  const GridGeometry& g = local.geometry;
  const Vec3i& dims = g.dims;
  const size_t n_cells = static_cast<size_t>(g.numCells());
  const double res = g.resolution;
  int K[3];
  for (int k = 0; k < 3; ++k) K[k] = static_cast<int>(std::ceil(axes[k] / res)) + 1;

  // Inflated masks by three separable passes each (the kernel is a sum over axes):
  // maybe(c) = min_b sum_i ((max(0, |d_i| - 1) res) / a_i)^2, surely(c) = ... (|d_i| res / a_i)^2.
  ClearanceMasks m;
  m.any_blocked =
      std::any_of(local.blocked.begin(), local.blocked.end(), [](std::uint8_t b) { return b; });
  if (!m.any_blocked) return m;
  const float inf = std::numeric_limits<float>::infinity();
  // x: the distance (cells) to the nearest blocked cell of the row, by two sweeps; both
  // masks start from it. y, z: min-convolutions of the x result.
  std::vector<int> near_x(n_cells);
  const int cap = K[0] + 1;
#pragma omp parallel for schedule(dynamic, 1)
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
        const double gap = (farthest ? d : std::max(0, d - 1)) * res / axes[axis];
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
  inflate(false, m.maybe);
  inflate(true, m.surely);
  return m;
}

double FeasibilityChecker::depthMasked(const LocalBlockedGrid& local, const ClearanceMasks& m,
                                       const Vec3& p, const Vec3& axes, bool in_contact,
                                       std::int64_t& n_exact) {
  // The masks decide all but the thin shell between them; "surely colliding" is final only
  // when the path is not backing out of contact.
  if (!m.any_blocked) return 1.0;
  const GridGeometry& g = local.geometry;
  const Vec3i c = g.cellOf(p);
  if (!g.inside(c)) return 0.0;
  const size_t i = static_cast<size_t>(g.index(c));
  if (m.maybe[i] >= 1.0f + kMaskEps) return 1.0;
  if (!in_contact && m.surely[i] < 1.0f - kMaskEps) return 0.0;
  ++n_exact;
  return depthNear(local, p, axes);
}

FeasibilityResult FeasibilityChecker::checkBlocked(
    const LocalBlockedGrid& local, const CandidateSet& set, const LocalBlockedGrid& hits,
    const std::vector<std::uint8_t>& blind_roots) const {
  const ClearanceMasks m = masks(local, axes_);
  // hits empty: no mask, hm.any_blocked false and its depth 1 everywhere.
  const ClearanceMasks hm = hits.blocked.empty() ? ClearanceMasks() : masks(hits, keep_axes_);
  // With the hit_keep rule the contact depth is the smaller of the two ellipsoids' (each 1
  // when clear).
  auto depthAt = [&](const Vec3& p, bool in_contact, bool keep_hits,
                     std::int64_t& n_exact) -> double {
    const double d = depthMasked(local, m, p, axes_, in_contact, n_exact);
    if (!keep_hits || !hm.any_blocked || d <= 0.0) return d;
    return std::min(d, depthMasked(hits, hm, p, keep_axes_, in_contact, n_exact));
  };

  const double z_lo = std::min(config_.z_min, set.origin.z());
  const double z_hi = std::max(config_.z_max, set.origin.z());
  FeasibilityResult r;
  r.start_depth = depthNear(local, set.origin, axes_);
  const double start_depth_hits =
      hm.any_blocked ? std::min(r.start_depth, depthNear(hits, set.origin, keep_axes_))
                     : r.start_depth;
  // At rest, staying in the occupied volume (yaw in place, hover) needs only the true
  // ellipsoid plus the tracking bound clear of occupied cells.
  const bool rest_ok =
      set.start_at_rest && depthNear(local, set.origin, rest_axes_, kCellOccupied) >= 1.0;

  // Depth by depth, so that the children of an infeasible edge are never checked; the
  // edges of one depth are independent (parallel, deterministic: one result per edge).
  const int n_edges = static_cast<int>(set.edges.size());
  r.edge_ok.assign(static_cast<size_t>(n_edges), 0);
  r.stop_ok.assign(static_cast<size_t>(n_edges), 0);
  std::vector<double> depth_end(static_cast<size_t>(n_edges), 1.0);
  std::vector<std::int64_t> exact_count(static_cast<size_t>(n_edges), 0);
  int max_depth = 0;
  for (const LatticeEdge& e : set.edges) max_depth = std::max(max_depth, e.depth);
  for (int depth = 1; depth <= max_depth; ++depth) {
#pragma omp parallel for schedule(dynamic, 64)
    for (int e = 0; e < n_edges; ++e) {
      const LatticeEdge& edge = set.edges[static_cast<size_t>(e)];
      if (edge.depth != depth || !edge.within_limits) continue;
      if (edge.parent >= 0 && !r.edge_ok[static_cast<size_t>(edge.parent)]) continue;
      const Vec3* s = set.samples.data() + edge.sample_begin;
      const int n = edge.sample_end - edge.sample_begin;
      const bool keep_hits =
          edge.parent < 0 && !blind_roots.empty() && blind_roots[static_cast<size_t>(e)];
      double cur = edge.parent >= 0 ? depth_end[static_cast<size_t>(edge.parent)]
                   : keep_hits      ? start_depth_hits
                                    : r.start_depth;
      std::int64_t& n_exact = exact_count[static_cast<size_t>(e)];
      auto at = [&](const Vec3& p, bool in_contact) {
        return depthAt(p, in_contact, keep_hits, n_exact);
      };
      bool ok;
      const bool stays = std::all_of(
          s, s + n, [&](const Vec3& p) { return (p - set.origin).squaredNorm() < 1e-12; });
      if (stays && set.start_at_rest) {
        ok = rest_ok;  // cur stays the start's depth
      } else {
        ok = walkSamples(s, n, z_lo, z_hi, cur, at);
      }
      r.edge_ok[static_cast<size_t>(e)] = ok;
      depth_end[static_cast<size_t>(e)] = cur;
      if (ok && edge.parent < 0) {
        // The committed stop from the end of a root edge; where it comes to rest the vehicle
        // must be clear (a path backing out of contact must get out).
        const Vec3* ss = set.stop_samples.data() + edge.stop_begin;
        r.stop_ok[static_cast<size_t>(e)] =
            walkSamples(ss, edge.stop_end - edge.stop_begin, z_lo, z_hi, cur, at) &&
            (cur >= 1.0 || (stays && set.start_at_rest));
      }
    }
  }
  for (std::int64_t n : exact_count) r.exact_tests += n;
  r.samples_checked = static_cast<std::int64_t>(set.samples.size() + set.stop_samples.size());
  r.candidate_ok.resize(set.candidates.size());
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    const Candidate& cand = set.candidates[c];
    int root = cand.end_edge;
    while (set.edges[static_cast<size_t>(root)].parent >= 0)
      root = set.edges[static_cast<size_t>(root)].parent;
    r.candidate_ok[c] =
        r.edge_ok[static_cast<size_t>(cand.end_edge)] && r.stop_ok[static_cast<size_t>(root)];
    r.num_feasible += r.candidate_ok[c];
    if (r.candidate_ok[c] && !cand.hover && set.translates(static_cast<int>(c))) ++r.num_moves;
  }
  return r;
}

bool FeasibilityChecker::pathClearLocal(const LocalBlockedGrid& local,
                                        const std::vector<Vec3>& samples, bool at_rest,
                                        Margin margin) const {
  const Vec3& axes = margin == Margin::kPlan ? axes_ : keep_axes_;
  const Vec3& p0 = samples.front();
  if (margin == Margin::kNoNearer) {
    double cur = depthNear(local, p0, axes);
    const double z_lo = std::min(config_.z_min, p0.z());
    const double z_hi = std::max(config_.z_max, p0.z());
    return walkSamples(samples.data(), static_cast<int>(samples.size()), z_lo, z_hi, cur,
                       [&](const Vec3& p, bool) { return depthNear(local, p, axes); });
  }
  const bool stays = std::all_of(samples.begin(), samples.end(),
                                 [&](const Vec3& p) { return (p - p0).squaredNorm() < 1e-12; });
  if (stays && at_rest) return depthNear(local, p0, rest_axes_, kCellOccupied) >= 1.0;
  double cur = depthNear(local, p0, axes);
  const double z_lo = std::min(config_.z_min, p0.z());
  const double z_hi = std::max(config_.z_max, p0.z());
  return walkSamples(samples.data(), static_cast<int>(samples.size()), z_lo, z_hi, cur,
                     [&](const Vec3& p, bool) { return depthNear(local, p, axes); }) &&
         cur >= 1.0;
}

bool FeasibilityChecker::blindClearLocal(const LocalBlockedGrid& hits,
                                         const std::vector<Vec3>& samples,
                                         const std::vector<std::uint8_t>& blind) const {
  if (samples.empty()) return true;
  const double inf = std::numeric_limits<double>::infinity();
  double cur = blind[0] ? depthNear(hits, samples.front(), keep_axes_) : 1.0;
  // Altitudes are the strict check's (pathClearLocal); a sample not blind counts as clear.
  return walkSamples(samples.data(), static_cast<int>(samples.size()), -inf, inf, cur,
                     [&](const Vec3& p, bool) {
                       const auto k = static_cast<size_t>(&p - samples.data());
                       return blind[k] ? depthNear(hits, p, keep_axes_) : 1.0;
                     });
}

bool FeasibilityChecker::escapeClearLocal(const LocalBlockedGrid& local,
                                          const std::vector<Vec3>& samples) const {
  const GridGeometry& g = local.geometry;
  const Vec3i first = g.cellOf(samples.front());
  double cur = depthNear(local, samples.front(), rest_axes_, kCellOccupied);
  const double inf = std::numeric_limits<double>::infinity();
  // A sample outside a known-free cell (the start's excepted) is refused outright (-1).
  return walkSamples(
      samples.data(), static_cast<int>(samples.size()), -inf, inf, cur, [&](const Vec3& p, bool) {
        const Vec3i c = g.cellOf(p);
        if (!g.inside(c)) return -1.0;
        if (c != first && local.blocked[static_cast<size_t>(g.index(c))] != kCellClear) return -1.0;
        return depthNear(local, p, rest_axes_, kCellOccupied);
      });
}

}  // namespace mmx
