#include "mmx/planning/frontiers.hpp"

#include <algorithm>
#include <map>

namespace mmx {
namespace {

constexpr int kFace[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

}  // namespace

bool FrontierTracker::isFrontier(const VoxelMap& map, std::int64_t i) const {
  if (!map.free(i)) return false;
  const GridGeometry& g = map.geometry();
  const Vec3i c = g.coords(i);
  for (const auto& f : kFace) {
    const Vec3i n = c + Vec3i(f[0], f[1], f[2]);
    if (g.inside(n) && !map.known(g.index(n))) return true;
  }
  return false;
}

bool FrontierTracker::isThermalTarget(const VoxelMap& map, std::int64_t i) const {
  if (!map.occupied(i) || !(map.thermalVariance(i) > target_variance_)) return false;
  const GridGeometry& g = map.geometry();
  const Vec3i c = g.coords(i);
  for (const auto& f : kFace) {
    const Vec3i n = c + Vec3i(f[0], f[1], f[2]);
    if (g.inside(n) && map.free(g.index(n))) return true;
  }
  return false;
}

std::uint8_t FrontierTracker::warmth(const VoxelMap& map, std::int64_t i) const {
  if (!(warm_lo_ < warm_hi_) || !map.occupied(i) || !map.hasTemperature(i)) return 0;
  const double t = map.thermalMean(i);
  return t > warm_hi_ ? kInHot : t >= warm_lo_ ? kInWarm : 0;
}

bool FrontierTracker::isWarm(const VoxelMap& map, std::int64_t i) const {
  return warmth(map, i) == kInWarm;
}

bool FrontierTracker::isHot(const VoxelMap& map, std::int64_t i) const {
  return warmth(map, i) == kInHot;
}

std::uint8_t& FrontierTracker::status(std::int64_t i) {
  const std::size_t page = static_cast<std::size_t>(i >> kPageBits);
  if (page >= pages_.size()) pages_.resize(page + 1);
  std::unique_ptr<std::uint8_t[]>& p = pages_[page];
  if (!p) p = std::make_unique<std::uint8_t[]>(std::size_t(1) << kPageBits);  // zeroed
  return p[static_cast<std::size_t>(i & ((std::int64_t(1) << kPageBits) - 1))];
}

void FrontierTracker::examine(const VoxelMap& map, std::int64_t i) {
  const std::uint8_t now = (isFrontier(map, i) ? kInFrontier : 0) |
                           (isThermalTarget(map, i) ? kInThermal : 0) | warmth(map, i);
  std::uint8_t& was = status(i);
  if (now == was) return;
  const auto apply = [&](std::uint8_t bit, std::unordered_set<std::int64_t>& set) {
    if ((now ^ was) & bit) {
      if (now & bit)
        set.insert(i);
      else
        set.erase(i);
    }
  };
  apply(kInFrontier, frontier_);
  apply(kInThermal, thermal_);
  apply(kInWarm, warm_);
  apply(kInHot, hot_);
  was = now;
}

void FrontierTracker::update(const VoxelMap& map) {
  // The changed cells and their face neighbours, each examined once.
  const GridGeometry& g = map.geometry();
  scratch_.clear();
  for (const std::int64_t i : map.changedCells()) {
    scratch_.push_back(i);
    const Vec3i c = g.coords(i);
    for (const auto& f : kFace) {
      const Vec3i n = c + Vec3i(f[0], f[1], f[2]);
      if (g.inside(n)) scratch_.push_back(g.index(n));
    }
  }
  std::sort(scratch_.begin(), scratch_.end());
  scratch_.erase(std::unique(scratch_.begin(), scratch_.end()), scratch_.end());
  for (const std::int64_t i : scratch_) examine(map, i);
}

void FrontierTracker::rebuild(const VoxelMap& map) {
  frontier_.clear();
  thermal_.clear();
  warm_.clear();
  hot_.clear();
  pages_.clear();
  for (std::int64_t i = 0; i < map.numCells(); ++i) examine(map, i);
}

std::vector<TargetCluster> FrontierTracker::clusters(const GridGeometry& g, double bin_size,
                                                     int min_cells) const {
  const int bin = std::max(1, static_cast<int>(std::lround(bin_size / g.resolution)));
  const Vec3i bins((g.dims.x() + bin - 1) / bin, (g.dims.y() + bin - 1) / bin,
                   (g.dims.z() + bin - 1) / bin);
  // Integer sums of cell coordinates: exact, so independent of the sets' iteration order.
  struct Acc {
    std::int64_t sum[3] = {0, 0, 0};
    int n = 0;
  };
  // Ordered by (kind, bin key): the same clusters in the same order on every run.
  std::map<std::pair<int, std::int64_t>, Acc> acc;
  // Key of the bin with bin coordinates b.
  auto binKey = [&](const Vec3i& b) {
    return (static_cast<std::int64_t>(b.z()) * bins.y() + b.y()) * bins.x() + b.x();
  };
  auto add = [&](const std::unordered_set<std::int64_t>& cells, int kind) {
    for (const std::int64_t i : cells) {
      const Vec3i c = g.coords(i);
      Acc& a = acc[{kind, binKey(c / bin)}];
      for (int k = 0; k < 3; ++k) a.sum[k] += c[k];
      ++a.n;
    }
  };
  add(frontier_, TargetCluster::kFrontier);
  add(thermal_, TargetCluster::kThermal);
  // The bins holding a warm cell and their neighbours: a thermal cluster in one is warm.
  std::unordered_set<std::int64_t> warm_bins, near_warm;
  for (const std::int64_t i : warm_) {
    const Vec3i b = g.coords(i) / bin;
    if (!warm_bins.insert(binKey(b)).second) continue;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Vec3i n = b + Vec3i(dx, dy, dz);
          if ((n.array() >= 0).all() && (n.array() < bins.array()).all())
            near_warm.insert(binKey(n));
        }
  }
  std::vector<TargetCluster> out;
  for (const auto& [k, a] : acc) {
    if (a.n < min_cells) continue;
    TargetCluster t;
    t.kind = static_cast<TargetCluster::Kind>(k.first);
    t.bin = k.second;
    const Vec3 mean(static_cast<double>(a.sum[0]) / a.n, static_cast<double>(a.sum[1]) / a.n,
                    static_cast<double>(a.sum[2]) / a.n);
    t.centroid = g.origin + (mean.array() + 0.5).matrix() * g.resolution;
    t.cells = a.n;
    t.warm = t.kind == TargetCluster::kThermal && near_warm.count(t.bin) > 0;
    out.push_back(t);
  }
  return out;
}

}  // namespace mmx
