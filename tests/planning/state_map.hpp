#pragma once
// A map with a cell-state array a test controls, for the feasibility and escape tests:
// 0 unknown, 1 free, 2 occupied, 3 uncertain (observed, neither free nor occupied).
#include <cstdint>
#include <vector>

#include "mmx/map/grid.hpp"

namespace mmx::test {

struct StateMap {
  GridGeometry g;
  std::vector<std::uint8_t> state;
  std::vector<std::uint8_t> hit;  // per cell, 1: has held a return (empty: none has)
  StateMap(const Vec3& origin, double res, const Vec3i& dims, std::uint8_t fill)
      : g(origin, res, dims), state(static_cast<size_t>(g.numCells()), fill) {}
  const GridGeometry& geometry() const { return g; }
  bool free(std::int64_t i) const { return state[static_cast<size_t>(i)] == 1; }
  bool clearForFlight(std::int64_t i) const { return free(i); }
  bool occupied(std::int64_t i) const { return state[static_cast<size_t>(i)] == 2; }
  bool clearForFlight(const Vec3i& c) const { return clearForFlight(g.index(c)); }
  bool everHit(const Vec3i& c) const {
    return !hit.empty() && hit[static_cast<size_t>(g.index(c))];
  }
  bool occupied(const Vec3i& c) const { return occupied(g.index(c)); }
  /// Every cell whose centre lies in the box [lo, hi] gets state v.
  void paint(const Vec3& lo, const Vec3& hi, std::uint8_t v) {
    for (std::int64_t i = 0; i < g.numCells(); ++i) {
      const Vec3 c = g.center(g.coords(i));
      if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all())
        state[static_cast<size_t>(i)] = v;
    }
  }
};

}  // namespace mmx::test
