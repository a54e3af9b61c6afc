#include "mmx/map/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

#include "mmx/map/voxel_map.hpp"

namespace mmx {

namespace {

// Projections of the triangle (v0, v1, v2) and of the box (half extents h) onto `axis`
// overlap; box centred at the origin.
bool overlapOnAxis(const Vec3& axis, const Vec3& v0, const Vec3& v1, const Vec3& v2,
                   const Vec3& h) {
  const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
  const double r =
      h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
  return !(std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r);
}

// Barycentric weights of the point of triangle (a, b, c) closest to p (Ericson, Real-Time
// Collision Detection, 5.1.5).
Vec3 closestBarycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return Vec3(1, 0, 0);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return Vec3(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return Vec3(1 - v, v, 0);
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return Vec3(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return Vec3(1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return Vec3(0, 1 - w, w);
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3);  // degenerate
  const double v = vb / denom, w = vc / denom;
  return Vec3(1 - v - w, v, w);
}

}  // namespace

bool triangleOverlapsBox(const Vec3& box_center, const Vec3& box_half, const Vec3& a, const Vec3& b,
                         const Vec3& c) {
  const Vec3 v0 = a - box_center, v1 = b - box_center, v2 = c - box_center;
  const Vec3& h = box_half;
  // The box's face normals: the triangle's bounding box against the box.
  for (int k = 0; k < 3; ++k) {
    if (std::min({v0[k], v1[k], v2[k]}) > h[k] || std::max({v0[k], v1[k], v2[k]}) < -h[k])
      return false;
  }
  // The triangle's normal.
  const Vec3 e0 = v1 - v0, e1 = v2 - v1, e2 = v0 - v2;
  const Vec3 n = e0.cross(e1);
  if (n.squaredNorm() > 0 && !overlapOnAxis(n, v0, v1, v2, h)) return false;
  // The nine cross products of box axes and triangle edges.
  for (const Vec3& e : {e0, e1, e2}) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 axis = Vec3::Unit(k).cross(e);
      if (axis.squaredNorm() > 0 && !overlapOnAxis(axis, v0, v1, v2, h)) return false;
    }
  }
  return true;
}

GroundTruth voxelizeSurface(const GridGeometry& g, const std::vector<Vec3f>& vertices,
                            const std::vector<std::uint32_t>& indices,
                            const std::vector<float>& vertex_temperature,
                            const std::vector<int>& triangle_source) {
  if (indices.size() % 3 != 0)
    throw std::invalid_argument("voxelizeSurface: index count is not a multiple of 3");
  if (vertex_temperature.size() != vertices.size())
    throw std::invalid_argument("voxelizeSurface: one temperature per vertex needed");
  const std::size_t n_tri = indices.size() / 3;
  if (!triangle_source.empty() && triangle_source.size() != n_tri)
    throw std::invalid_argument("voxelizeSurface: one source id per triangle needed");
  for (const std::uint32_t i : indices)
    if (i >= vertices.size())
      throw std::invalid_argument("voxelizeSurface: vertex index " + std::to_string(i) +
                                  " out of range");

  // Half-open cells: the upper faces are pulled in by a hair so that a triangle lying on a
  // face between two cells overlaps only the upper one.
  const double shrink = 1e-6 * g.resolution;
  const Vec3 half = Vec3::Constant(0.5 * (g.resolution - shrink));

  struct Acc {
    double temperature_sum = 0;
    int count = 0;
  };
  std::unordered_map<std::int64_t, Acc> acc;
  std::unordered_map<std::int64_t, std::vector<int>> sources_of;  // cell -> source ids
  int n_sources = 0;
  for (std::size_t t = 0; t < n_tri; ++t) {
    const std::uint32_t ia = indices[3 * t], ib = indices[3 * t + 1], ic = indices[3 * t + 2];
    const Vec3 a = vertices[ia].cast<double>(), b = vertices[ib].cast<double>(),
               c = vertices[ic].cast<double>();
    const int source = triangle_source.empty() ? -1 : triangle_source[t];
    n_sources = std::max(n_sources, source + 1);
    // Candidate cells: the triangle's bounding box, clipped to the grid.
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    Vec3i c0 = g.cellOf(lo), c1 = g.cellOf(hi);
    for (int k = 0; k < 3; ++k) {
      c0[k] = std::max(c0[k], 0);
      c1[k] = std::min(c1[k], g.dims[k] - 1);
    }
    for (int z = c0.z(); z <= c1.z(); ++z) {
      for (int y = c0.y(); y <= c1.y(); ++y) {
        for (int x = c0.x(); x <= c1.x(); ++x) {
          const Vec3 cell_lo = g.origin + Vec3(x, y, z) * g.resolution;
          const Vec3 center = cell_lo + half;
          if (!triangleOverlapsBox(center, half, a, b, c)) continue;
          const std::int64_t i = g.index(x, y, z);
          const Vec3 w = closestBarycentric(g.center(Vec3i(x, y, z)), a, b, c);
          Acc& e = acc[i];
          e.temperature_sum += w.x() * vertex_temperature[ia] + w.y() * vertex_temperature[ib] +
                               w.z() * vertex_temperature[ic];
          ++e.count;
          if (source >= 0) {
            std::vector<int>& s = sources_of[i];
            if (std::find(s.begin(), s.end(), source) == s.end()) s.push_back(source);
          }
        }
      }
    }
  }

  GroundTruth gt;
  gt.cells.reserve(acc.size());
  for (const auto& kv : acc) gt.cells.push_back(kv.first);
  std::sort(gt.cells.begin(), gt.cells.end());
  gt.temperature.reserve(gt.cells.size());
  for (const std::int64_t i : gt.cells) {
    const Acc& e = acc[i];
    gt.temperature.push_back(static_cast<float>(e.temperature_sum / e.count));
  }
  gt.source_cells.assign(static_cast<std::size_t>(n_sources), {});
  for (const auto& kv : sources_of)
    for (const int s : kv.second) gt.source_cells[static_cast<std::size_t>(s)].push_back(kv.first);
  for (auto& v : gt.source_cells) std::sort(v.begin(), v.end());
  return gt;
}

namespace {

// Fibonacci hashing of a cell index to one of 2^(64 - shift) slots.
std::size_t slotOf(std::int64_t i, int shift) {
  return static_cast<std::size_t>((static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull) >> shift);
}

}  // namespace

GroundTruthTracker::GroundTruthTracker(GroundTruth truth, const MetricsConfig& config)
    : truth_(std::move(truth)), config_(config) {
  const std::size_t n_sources = truth_.source_cells.size();
  metrics_.source_fraction.assign(n_sources, 0.0);
  metrics_.source_seen_fraction.assign(n_sources, 0.0);
  metrics_.source_first_observed.assign(n_sources, std::numeric_limits<double>::quiet_NaN());
  source_known_.assign(n_sources, 0);
  source_seen_.assign(n_sources, 0);
  // Which sources each truth cell belongs to (a cell where two sources touch is in both).
  const std::size_t n = truth_.cells.size();
  std::vector<std::pair<std::size_t, std::int32_t>> pairs;
  for (std::size_t s = 0; s < n_sources; ++s)
    for (const std::int64_t i : truth_.source_cells[s]) {
      const auto it = std::lower_bound(truth_.cells.begin(), truth_.cells.end(), i);
      if (it == truth_.cells.end() || *it != i)
        throw std::invalid_argument("GroundTruthTracker: a source cell is no surface cell");
      pairs.push_back(
          {static_cast<std::size_t>(it - truth_.cells.begin()), static_cast<std::int32_t>(s)});
    }
  std::sort(pairs.begin(), pairs.end());
  source_begin_.assign(n + 1, 0);
  for (const auto& ks : pairs) ++source_begin_[ks.first + 1];
  for (std::size_t k = 0; k < n; ++k) source_begin_[k + 1] += source_begin_[k];
  for (const auto& ks : pairs) source_of_.push_back(ks.second);
  state_.assign(n, 0);
  error2_.assign(n, 0.0);
  nees_.assign(n, 0.0);
  // A table at most half full: a changed cell is found (or not) in about one probe.
  std::size_t cap = 16;
  while (cap < 2 * n) cap *= 2;
  slot_shift_ = 64;
  for (std::size_t c = cap; c > 1; c >>= 1) --slot_shift_;
  slot_key_.assign(cap, -1);
  slot_cell_.assign(cap, 0);
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t h = slotOf(truth_.cells[k], slot_shift_);
    while (slot_key_[h] != -1) h = (h + 1) & (cap - 1);
    slot_key_[h] = truth_.cells[k];
    slot_cell_[h] = static_cast<std::int32_t>(k);
  }
}

std::int64_t GroundTruthTracker::truthCellOf(std::int64_t i) const {
  const std::size_t mask = slot_key_.size() - 1;
  for (std::size_t h = slotOf(i, slot_shift_);; h = (h + 1) & mask) {
    if (slot_key_[h] == i) return slot_cell_[h];
    if (slot_key_[h] == -1) return -1;
  }
}

namespace {

constexpr int kOffsetBits = 3 * CellBlock::kShift;
constexpr std::int64_t kOffsetMask = CellBlock::kCells - 1;

// A non-negative error term in integer units of 2^-32: the same value always gives the same
// integer, so totals kept by adding and subtracting these are exact and order-free. Terms
// beyond 2^90 (a variance near zero with a large error) are capped there.
__int128 quanta(double x) {
  if (!(x >= 0.0)) return 0;  // NaN: no estimate to speak of
  return static_cast<__int128>(std::nearbyint(std::ldexp(std::min(x, 0x1p90), 32)));
}

double fromQuanta(__int128 q) { return std::ldexp(static_cast<double>(q), -32); }

}  // namespace

void GroundTruthTracker::locate(const VoxelMap& map) {
  const std::int64_t n_cells = map.numCells();
  const CellBlocks& blocks = map.blocks();
  cell_at_.clear();
  for (const std::int64_t i : truth_.cells) {
    if (i < 0 || i >= n_cells)
      throw std::invalid_argument("GroundTruthTracker: truth made on another grid");
    const Vec3i c = blocks.coords(i);
    cell_at_.push_back(blocks.blockOf(c.x(), c.y(), c.z()) << kOffsetBits |
                       CellBlock::offset(c.x(), c.y(), c.z()));
  }
  located_dims_ = map.geometry().dims;
}

void GroundTruthTracker::refresh(const VoxelMap& map, std::size_t k) {
  // The cell as stored (an unallocated block reads as the prior: unknown, no estimate).
  const std::int64_t at = cell_at_[k];
  const int o = static_cast<int>(at & kOffsetMask);
  const CellBlock& b = *map.blocks().table()[at >> kOffsetBits].load(std::memory_order_acquire);
  std::uint8_t st = 0;
  double error2 = 0.0, nees = 0.0;
  if ((b.flags[o] & VoxelMap::kKnown) && b.log_odds[o] > map.occupiedLogOdds()) st |= kOccupied;
  if (b.flags[o] & VoxelMap::kTemperature) {
    const float var = b.thermal_var[o];  // > 0: sigma_r^2 is floored
    const double e = static_cast<double>(b.thermal_mean[o]) - truth_.temperature[k];
    st |= kEstimated;
    if (var < static_cast<float>(config_.thermal_variance_threshold)) st |= kKnownTemperature;
    if (std::abs(e) <= 2.0 * std::sqrt(static_cast<double>(var))) st |= kWithin2Sigma;
    error2 = e * e;
    nees = e * e / var;
  }
  const std::uint8_t old = state_[k];
  auto bit = [](std::uint8_t s, std::uint8_t b) { return static_cast<std::int64_t>((s & b) != 0); };
  occupied_ += bit(st, kOccupied) - bit(old, kOccupied);
  known_temperature_ += bit(st, kKnownTemperature) - bit(old, kKnownTemperature);
  estimated_ += bit(st, kEstimated) - bit(old, kEstimated);
  within_2sigma_ += bit(st, kWithin2Sigma) - bit(old, kWithin2Sigma);
  error2_q_ += quanta(error2) - quanta(error2_[k]);
  nees_q_ += quanta(nees) - quanta(nees_[k]);
  for (std::int32_t j = source_begin_[k]; j < source_begin_[k + 1]; ++j) {
    const auto s = static_cast<std::size_t>(source_of_[static_cast<std::size_t>(j)]);
    source_known_[s] += bit(st, kKnownTemperature) - bit(old, kKnownTemperature);
    source_seen_[s] += bit(st, kEstimated) - bit(old, kEstimated);
  }
  state_[k] = st;
  error2_[k] = error2;
  nees_[k] = nees;
}

void GroundTruthTracker::rebuild(const VoxelMap& map) {
  if (map.geometry().dims != located_dims_ || cell_at_.size() != truth_.cells.size()) locate(map);
  for (std::size_t k = 0; k < truth_.cells.size(); ++k) refresh(map, k);
}

void GroundTruthTracker::absorb(const VoxelMap& map) {
  const std::int64_t sets = map.changeSets();
  if (&map == absorbed_map_ && sets == absorbed_sets_) return;
  if (&map != absorbed_map_ || sets != absorbed_sets_ + 1 || map.geometry().dims != located_dims_) {
    rebuild(map);
  } else {
    for (const std::int64_t i : map.changedCells()) {
      const std::int64_t k = truthCellOf(i);
      if (k >= 0) refresh(map, static_cast<std::size_t>(k));
    }
  }
  absorbed_map_ = &map;
  absorbed_sets_ = sets;
}

const MapMetrics& GroundTruthTracker::update(const VoxelMap& map, double t) {
  absorb(map);
  const double n = static_cast<double>(std::max<std::size_t>(truth_.cells.size(), 1));
  metrics_.surface_coverage = static_cast<double>(occupied_) / n;
  metrics_.thermal_coverage = static_cast<double>(known_temperature_) / n;
  metrics_.estimated_cells = estimated_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double n_estimated = static_cast<double>(estimated_);
  metrics_.thermal_rmse = estimated_ > 0 ? std::sqrt(fromQuanta(error2_q_) / n_estimated) : nan;
  metrics_.thermal_within_2sigma =
      estimated_ > 0 ? static_cast<double>(within_2sigma_) / n_estimated : nan;
  metrics_.thermal_nees = estimated_ > 0 ? fromQuanta(nees_q_) / n_estimated : nan;

  for (std::size_t s = 0; s < truth_.source_cells.size(); ++s) {
    const double n_cells =
        static_cast<double>(std::max<std::size_t>(truth_.source_cells[s].size(), 1));
    const double fraction = static_cast<double>(source_known_[s]) / n_cells;
    metrics_.source_fraction[s] = fraction;
    metrics_.source_seen_fraction[s] = static_cast<double>(source_seen_[s]) / n_cells;
    if (std::isnan(metrics_.source_first_observed[s]) && !truth_.source_cells[s].empty() &&
        fraction >= config_.source_confidence_fraction)
      metrics_.source_first_observed[s] = t;
  }
  return metrics_;
}

std::int64_t surfaceCellsClearForFlight(const GroundTruth& truth, const VoxelMap& map) {
  std::int64_t n = 0;
  for (std::int64_t i : truth.cells) n += map.clearForFlight(i);
  return n;
}

}  // namespace mmx
