#pragma once
// Person inspection (issue 10, the building's people; GlobalConfig::inspect_sectors): a
// person is "found" when half of its cells are known, which takes thermal views from several
// sides, while information-driven flight looks at each person from wherever its path happens
// to pass. A glimpsed person is a *candidate*: a column (bin_size x bin_size in x, y) of the
// map holding at least `min_cells` warm cells (FrontierTracker::warmCells: occupied, the
// temperature estimate in global.warm_band), neighbouring columns merged. For each candidate the
// tracker keeps the bearings it has been seen from: 8 sectors of 45 deg around its centroid (sector
// 0 centred on +x, counter-clockwise), a sector marked when a thermal frame is taken from within it
// with the centroid in the thermal image and nothing occupied in between (the candidate's own
// columns excepted: from behind, its back is what the camera sees). The global planner flies
// to viewpoints in the sectors not yet seen (GlobalPlanner::plan, TargetCluster::
// allowed_sectors); ExplorationPlanner decides when and gives a candidate up.
//
// Candidates are rebuilt from the warm cells at each update (their centroids move as more of
// a person is seen); the sectors seen stay with the column. With GlobalConfig::
// inspect_hot_cells, warm cells in the columns of hot ones (estimated above the band) are a hot
// object's fringe (a server rack at 40 degC, a radiator at 52 degC: partial cells and estimates on
// their way up), not a person: a group of columns with that many hot cells in them is no candidate
// (in them only: a person a metre from a radiator stays one).
//
// Thread-safety: update() mutates; the const members may run concurrently with each other.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_set>
#include <vector>

#include "mmx/common/types.hpp"
#include "mmx/info/view_gain.hpp"
#include "mmx/map/grid.hpp"

namespace mmx {

/// The 45-deg sector (0-7, counter-clockwise from +x) of the horizontal bearing `d` from a
/// candidate's centroid.
int bearingSector(const Vec3& d);

struct InspectionCandidate {
  std::int64_t column = 0;  // key of its first x, y column of bins (its identity for a plan)
  std::vector<std::int64_t> columns;  // all of them, ascending (its identity over time)
  Vec3 centroid = Vec3::Zero();
  int cells = 0;          // warm cells
  double radius = 0.0;    // m, horizontal: its warm cells lie within this of the centroid
  std::uint8_t seen = 0;  // sectors it has been seen from (bit s = sector s)
  int sectorsSeen() const;
};

class InspectionTracker {
 public:
  /// hot_cells 0: hot cells are not looked at.
  InspectionTracker(double bin_size, int min_cells, int hot_cells = 0)
      : bin_size_(bin_size), min_cells_(min_cells), hot_cells_(hot_cells) {}

  /// Rebuilds the candidates from `warm` (and `hot`, FrontierTracker::hotCells) and marks the
  /// sector of each that the thermal frame just taken from `T_world_body` saw.
  /// Map: VoxelMap, or a test's map with geometry() and occupied(i).
  template <class Map>
  void update(const Map& map, const std::unordered_set<std::int64_t>& warm,
              const std::unordered_set<std::int64_t>& hot, const Isometry3& T_world_body,
              const ViewGain& view);

  /// Ordered by column key.
  const std::vector<InspectionCandidate>& candidates() const { return candidates_; }

 private:
  double bin_size_;
  int min_cells_;
  int hot_cells_;
  std::vector<InspectionCandidate> candidates_;
  std::map<std::int64_t, std::uint8_t> seen_;  // per column: the sectors seen so far
};

template <class Map>
void InspectionTracker::update(const Map& map, const std::unordered_set<std::int64_t>& warm,
                               const std::unordered_set<std::int64_t>& hot,
                               const Isometry3& T_world_body, const ViewGain& view) {
  const GridGeometry& g = map.geometry();
  const int bin = std::max(1, static_cast<int>(std::lround(bin_size_ / g.resolution)));
  const std::int64_t columns_x = g.dims.x() / bin + 1;
  // Integer sums: the same centroid whatever the order the set holds its cells in.
  struct Column {
    std::int64_t sum[3] = {0, 0, 0};
    int n = 0;
    Vec3i lo = Vec3i::Constant(std::numeric_limits<int>::max()), hi = -lo;  // cell box
  };
  auto columnOf = [&](const Vec3i& c) {
    return static_cast<std::int64_t>(c.y() / bin) * columns_x + c.x() / bin;
  };
  std::map<std::int64_t, Column> acc;  // ordered by column key: the same candidates on every run
  for (const std::int64_t i : warm) {
    const Vec3i c = g.coords(i);
    Column& a = acc[columnOf(c)];
    for (int k = 0; k < 3; ++k) a.sum[k] += c[k];
    ++a.n;
    a.lo = a.lo.cwiseMin(c);
    a.hi = a.hi.cwiseMax(c);
  }
  // Neighbouring columns (8-neighbourhood) are one candidate: a person standing on a bin's
  // edge is one person, seen from one set of bearings.
  std::vector<std::pair<std::int64_t, Column*>> columns;
  for (auto& [key, a] : acc) columns.push_back({key, &a});
  std::vector<std::size_t> parent(columns.size());
  for (std::size_t k = 0; k < columns.size(); ++k) parent[k] = k;
  auto find = [&](std::size_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  auto indexOf = [&](std::int64_t key) {
    const auto it = std::lower_bound(columns.begin(), columns.end(), key,
                                     [](const auto& c, std::int64_t v) { return c.first < v; });
    return it != columns.end() && it->first == key
               ? static_cast<std::ptrdiff_t>(it - columns.begin())
               : std::ptrdiff_t(-1);
  };
  for (std::size_t k = 0; k < columns.size(); ++k)
    for (const std::int64_t d : {std::int64_t(1), columns_x - 1, columns_x, columns_x + 1}) {
      const std::ptrdiff_t j = indexOf(columns[k].first + d);
      if (j < 0) continue;
      const std::int64_t dx = (columns[k].first + d) % columns_x - columns[k].first % columns_x;
      if (std::abs(dx) > 1) continue;  // across the grid's x edge
      const std::size_t a = find(k), b = find(static_cast<std::size_t>(j));
      parent[std::max(a, b)] = std::min(a, b);  // the root is the lowest key
    }
  std::map<std::size_t, std::vector<std::size_t>> components;  // root -> members, by key
  for (std::size_t k = 0; k < columns.size(); ++k) components[find(k)].push_back(k);
  // Hot cells per column.
  std::map<std::int64_t, int> hot_in;
  if (hot_cells_ > 0)
    for (const std::int64_t i : hot) ++hot_in[columnOf(g.coords(i))];
  // The hot cells in a group's columns.
  auto hotIn = [&](const std::vector<std::size_t>& members) {
    int n = 0;
    for (const std::size_t k : members) {
      const auto it = hot_in.find(columns[k].first);
      if (it != hot_in.end()) n += it->second;
    }
    return n;
  };

  candidates_.clear();
  const Vec3 eye = T_world_body.translation();
  for (const auto& [root, members] : components) {
    std::int64_t sum[3] = {0, 0, 0};
    int n = 0;
    std::uint8_t seen = 0;
    for (const std::size_t k : members) {
      for (int a = 0; a < 3; ++a) sum[a] += columns[k].second->sum[a];
      n += columns[k].second->n;
      seen |= seen_[columns[k].first];
    }
    if (n < min_cells_) continue;
    if (hot_cells_ > 0 && hotIn(members) >= hot_cells_) continue;  // a hot object's fringe
    InspectionCandidate c;
    c.column = columns[root].first;
    for (const std::size_t k : members) c.columns.push_back(columns[k].first);
    c.cells = n;
    const Vec3 mean(static_cast<double>(sum[0]) / n, static_cast<double>(sum[1]) / n,
                    static_cast<double>(sum[2]) / n);
    c.centroid = g.origin + (mean.array() + 0.5).matrix() * g.resolution;
    // Its horizontal radius: to the farthest corner of its warm cells' boxes.
    for (const std::size_t k : members) {
      const Column& a = *columns[k].second;
      const Vec3 lo = g.center(a.lo) - Vec3::Constant(0.5 * g.resolution);
      const Vec3 hi = g.center(a.hi) + Vec3::Constant(0.5 * g.resolution);
      c.radius = std::max(c.radius,
                          std::hypot(std::max(c.centroid.x() - lo.x(), hi.x() - c.centroid.x()),
                                     std::max(c.centroid.y() - lo.y(), hi.y() - c.centroid.y())));
    }
    // Seen from here: the centroid in the thermal image, nothing occupied on the way to it
    // but the candidate's own cells within its radius (its far side is what a view from
    // behind shows).
    if (view.inView(T_world_body, c.centroid, true) &&
        lineOfSight(
            g, eye, c.centroid, [&](std::int64_t k) { return map.occupied(k); },
            [&](const Vec3& d) { return std::hypot(d.x(), d.y()) <= c.radius; })) {
      const auto bit = static_cast<std::uint8_t>(1u << bearingSector(eye - c.centroid));
      for (const std::size_t k : members) seen_[columns[k].first] |= bit;
      seen |= bit;
    }
    c.seen = seen;
    candidates_.push_back(c);
  }
}

}  // namespace mmx
