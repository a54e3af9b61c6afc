#pragma once
// Template implementation of escape.hpp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>

namespace mmx {

template <class Map>
std::vector<Vec3> escapeWaypoints(const Map& map, const FeasibilityChecker& checker,
                                  const Vec3& start, double radius) {
  const GridGeometry& mg = map.geometry();
  // The cells within radius, plus a margin for the depth tests, copied once.
  const std::vector<Vec3> corners = {start - Vec3::Constant(radius + mg.resolution),
                                     start + Vec3::Constant(radius + mg.resolution)};
  LocalBlockedGrid local = checker.localBox(mg, start, corners, {});
  FeasibilityChecker::fill(map, local);
  const GridGeometry& g = local.geometry;
  const Vec3i start_c = g.cellOf(start);
  if (!g.inside(start_c)) return {};
  const int reach = static_cast<int>(std::ceil(radius / g.resolution));
  auto traversable = [&](const Vec3i& c) {
    if (!g.inside(c)) return false;
    if ((c - start_c).cwiseAbs().maxCoeff() > reach) return false;
    if (c != start_c && local.blocked[static_cast<size_t>(g.index(c))] != kCellClear) return false;
    return FeasibilityChecker::depthNear(local, g.center(c), checker.restAxes(), kCellOccupied) >=
           1.0;
  };
  // The goal: clear by the strict rule with a cell to spare on every side, so that the
  // vehicle can set off from it in any direction.
  const Vec3 goal_axes = checker.semiAxes() + Vec3::Constant(g.resolution);
  auto clear = [&](const Vec3& p) {
    return p.z() >= checker.config().z_min && p.z() <= checker.config().z_max &&
           FeasibilityChecker::depthNear(local, p, goal_axes) >= 1.0;
  };
  std::vector<std::int64_t> parent(static_cast<size_t>(g.numCells()), -2);
  std::deque<std::int64_t> queue;
  const std::int64_t s = g.index(start_c);
  parent[static_cast<size_t>(s)] = -1;
  queue.push_back(s);
  std::int64_t goal = -1;
  while (!queue.empty() && goal < 0) {
    const std::int64_t i = queue.front();
    queue.pop_front();
    const Vec3i c = g.coords(i);
    // Face neighbours only, in a fixed order: a step between adjacent cell centres stays
    // inside the two cells.
    static const int kSteps[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                     {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    for (const auto& st : kSteps) {
      const Vec3i n = c + Vec3i(st[0], st[1], st[2]);
      if (!g.inside(n)) continue;
      const std::int64_t j = g.index(n);
      if (parent[static_cast<size_t>(j)] != -2 || !traversable(n)) continue;
      parent[static_cast<size_t>(j)] = i;
      if (clear(g.center(n))) {
        goal = j;
        break;
      }
      queue.push_back(j);
    }
  }
  if (goal < 0) return {};
  std::vector<Vec3> cells;
  for (std::int64_t i = goal; i >= 0; i = parent[static_cast<size_t>(i)])
    cells.push_back(i == s ? start : g.center(g.coords(i)));
  std::reverse(cells.begin(), cells.end());
  // Line of sight: from each kept point, the farthest later point whose straight segment
  // passes the relaxed rule.
  auto segmentOk = [&](const Vec3& a, const Vec3& b) {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.025)));
    std::vector<Vec3> samples;
    for (int k = 0; k <= n; ++k) samples.push_back(a + (b - a) * (static_cast<double>(k) / n));
    return checker.escapeClearLocal(local, samples);
  };
  std::vector<Vec3> out = {cells.front()};
  std::size_t at = 0;
  while (at + 1 < cells.size()) {
    std::size_t next = at + 1;
    for (std::size_t k = cells.size() - 1; k > at + 1; --k)
      if (segmentOk(cells[at], cells[k])) {
        next = k;
        break;
      }
    out.push_back(cells[next]);
    at = next;
  }
  return out;
}

}  // namespace mmx
