// Lattice figures: dictionary and pruned-tree sizes and build time per depth, and the cost
// of one planning step's expand (body -> world) + feasibility check on a partly explored
// office map. The map is analytic: an 8 x 6 x 3 m room with walls, floor, ceiling, desks,
// a cabinet and a pillar at 0.1 m; cells with x < 4.5 m are explored (known free or
// occupied by the geometry), the rest unknown. The alternative to the inflated masks, an
// exact windowed test of every sample (no masks), runs on the same data.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"

namespace mmx {
namespace {

struct OfficeMap {
  GridGeometry g;
  std::vector<std::uint8_t> state;  // 0 unknown, 1 free, 2 occupied
  const GridGeometry& geometry() const { return g; }
  bool known(std::int64_t i) const { return state[static_cast<size_t>(i)] != 0; }
  bool free(std::int64_t i) const { return state[static_cast<size_t>(i)] == 1; }
  bool clearForFlight(std::int64_t i) const { return free(i); }
  bool occupied(std::int64_t i) const { return state[static_cast<size_t>(i)] == 2; }
  bool clearForFlight(const Vec3i& c) const { return clearForFlight(g.index(c)); }
  bool everHit(const Vec3i&) const { return false; }
  bool occupied(const Vec3i& c) const { return occupied(g.index(c)); }
};

OfficeMap makeOffice() {
  OfficeMap m;
  const double res = 0.1;
  m.g = GridGeometry(Vec3(-0.5, -0.5, -0.5), res, Vec3i(90, 70, 40));
  m.state.assign(static_cast<size_t>(m.g.numCells()), 0);
  struct Box {
    Vec3 lo, hi;
  };
  const std::vector<Box> solids = {
      {Vec3(-0.5, -0.5, -0.5), Vec3(8.5, 6.5, 0.0)},  // floor
      {Vec3(-0.5, -0.5, 3.0), Vec3(8.5, 6.5, 3.5)},   // ceiling
      {Vec3(-0.5, -0.5, 0.0), Vec3(0.0, 6.5, 3.0)},   // walls
      {Vec3(8.0, -0.5, 0.0), Vec3(8.5, 6.5, 3.0)},
      {Vec3(-0.5, -0.5, 0.0), Vec3(8.5, 0.0, 3.0)},
      {Vec3(-0.5, 6.0, 0.0), Vec3(8.5, 6.5, 3.0)},
      {Vec3(1.0, 0.5, 0.7), Vec3(2.6, 1.3, 0.75)},  // desk tops
      {Vec3(5.0, 4.5, 0.7), Vec3(6.6, 5.3, 0.75)},
      {Vec3(3.0, 4.2, 0.7), Vec3(4.0, 5.8, 0.75)},
      {Vec3(7.4, 1.0, 0.0), Vec3(8.0, 2.2, 2.0)},  // cabinet
      {Vec3(3.8, 2.6, 0.0), Vec3(4.2, 3.0, 3.0)},  // pillar
  };
  for (std::int64_t i = 0; i < m.g.numCells(); ++i) {
    const Vec3 c = m.g.center(m.g.coords(i));
    bool solid = false;
    for (const Box& b : solids)
      solid = solid || ((c.array() >= b.lo.array()).all() && (c.array() < b.hi.array()).all());
    const bool explored = c.x() < 4.5;
    m.state[static_cast<size_t>(i)] = explored ? (solid ? 2 : 1) : 0;
  }
  return m;
}

const OfficeMap& office() {
  static const OfficeMap m = makeOffice();
  return m;
}

const Lattice& latticeOfDepth(int depth) {
  static std::map<int, Lattice> cache;
  auto it = cache.find(depth);
  if (it == cache.end()) {
    LatticeConfig c;
    c.depth = depth;
    it = cache.emplace(depth, Lattice(c)).first;
  }
  return it->second;
}

// The vehicle of the default config: Pelican, 0.34 m radius, 0.1 m half height.
const Vec3 kAxes(0.34, 0.34, 0.1);

FlatState officeStart() {
  FlatState s;
  s.p = Vec3(3.0, 2.0, 1.4);  // explored side, near the pillar, looking into the unknown
  s.yaw = 0.3;
  s.v = 0.25 * Vec3(std::cos(s.yaw), std::sin(s.yaw), 0.0);
  return s;
}

void BM_BuildLattice(benchmark::State& state) {
  LatticeConfig c;
  c.depth = static_cast<int>(state.range(0));
  std::size_t prims = 0, cands0 = 0, cands1 = 0, edges0 = 0, edges1 = 0;
  std::int64_t enumerated = 0, nodes = 0;
  for (auto _ : state) {
    const Lattice l(c);
    prims = l.primitives().size();
    cands0 = l.tree(0).candidates.size();
    cands1 = l.tree(1).candidates.size();
    edges0 = l.tree(0).edges.size();
    edges1 = l.tree(1).edges.size();
    enumerated = l.tree(0).graph_edges + l.tree(1).graph_edges;
    nodes = l.tree(0).graph_nodes + l.tree(1).graph_nodes;
    benchmark::DoNotOptimize(l.tree(0).edges.data());
  }
  state.counters["primitives"] = static_cast<double>(prims);
  state.counters["paths_v0"] = static_cast<double>(cands0);
  state.counters["paths_v025"] = static_cast<double>(cands1);
  state.counters["tree_edges_v0"] = static_cast<double>(edges0);
  state.counters["tree_edges_v025"] = static_cast<double>(edges1);
  state.counters["graph_nodes"] = static_cast<double>(nodes);
  state.counters["graph_edges"] = static_cast<double>(enumerated);
}
BENCHMARK(BM_BuildLattice)->DenseRange(1, 3)->Unit(benchmark::kMillisecond)->Iterations(1);

// Expand alone (body -> world: pieces and samples).
void BM_Expand(benchmark::State& state) {
  const Lattice& l = latticeOfDepth(static_cast<int>(state.range(0)));
  const FlatState s = officeStart();
  for (auto _ : state) {
    CandidateSet set = l.expand(s);
    benchmark::DoNotOptimize(set.edges.data());
  }
}
BENCHMARK(BM_Expand)->DenseRange(1, 3)->Unit(benchmark::kMillisecond);

// One planning step: expand + feasibility (everything but known-free cells blocks).
void BM_ExpandAndCheck(benchmark::State& state) {
  const Lattice& l = latticeOfDepth(static_cast<int>(state.range(0)));
  FeasibilityConfig cfg;
  const FeasibilityChecker checker(cfg, kAxes);
  const FlatState s = officeStart();
  FeasibilityResult r;
  std::size_t n_samples = 0, n_cands = 0;
  for (auto _ : state) {
    const CandidateSet set = l.expand(s);
    r = checker.check(office(), set);
    n_samples = set.samples.size();
    n_cands = set.candidates.size();
    benchmark::DoNotOptimize(r.edge_ok.data());
  }
  state.counters["candidates"] = static_cast<double>(n_cands);
  state.counters["feasible"] = r.num_feasible;
  state.counters["samples"] = static_cast<double>(n_samples);
  state.counters["exact_tests"] = static_cast<double>(r.exact_tests);
}
BENCHMARK(BM_ExpandAndCheck)->DenseRange(1, 3)->Unit(benchmark::kMillisecond);

// The check alone on an expanded set (mask build + samples), to split the step's time.
void BM_CheckOnly(benchmark::State& state) {
  const Lattice& l = latticeOfDepth(static_cast<int>(state.range(0)));
  FeasibilityConfig cfg;
  const FeasibilityChecker checker(cfg, kAxes);
  const CandidateSet set = l.expand(officeStart());
  const LocalBlockedGrid local =
      checker.localBox(office().geometry(), set.origin, set.samples, set.stop_samples);
  for (auto _ : state) {
    FeasibilityResult r = checker.check(office(), set);
    benchmark::DoNotOptimize(r.edge_ok.data());
  }
  state.counters["local_cells"] = static_cast<double>(local.geometry.numCells());
}
BENCHMARK(BM_CheckOnly)->DenseRange(1, 3)->Unit(benchmark::kMillisecond);

// The alternative without inflated masks: every sample scans the blocked cells of its
// window exactly (same local grid, same answer).
void BM_ExpandAndCheckNoMasks(benchmark::State& state) {
  const Lattice& l = latticeOfDepth(static_cast<int>(state.range(0)));
  FeasibilityConfig cfg;
  const FeasibilityChecker checker(cfg, kAxes);
  const FlatState s = officeStart();
  const OfficeMap& map = office();
  int feasible = 0;
  for (auto _ : state) {
    const CandidateSet set = l.expand(s);
    LocalBlockedGrid local =
        checker.localBox(map.geometry(), set.origin, set.samples, set.stop_samples);
    const GridGeometry& g = local.geometry;
    const Vec3i& d = g.dims;
    for (int z = 0; z < d.z(); ++z)
      for (int y = 0; y < d.y(); ++y)
        for (int x = 0; x < d.x(); ++x) {
          const Vec3i c = local.map_offset + Vec3i(x, y, z);
          const std::int64_t i = map.g.index(c);
          local.blocked[static_cast<size_t>(g.index(x, y, z))] = !map.free(i);
        }
    const Vec3& a = checker.semiAxes();
    int K[3];
    for (int k = 0; k < 3; ++k) K[k] = static_cast<int>(std::ceil(a[k] / g.resolution)) + 1;
    std::vector<std::uint8_t> ok(set.edges.size());
    for (size_t e = 0; e < set.edges.size(); ++e) {
      const LatticeEdge& edge = set.edges[e];
      bool own = edge.parent < 0 || ok[static_cast<size_t>(edge.parent)];
      for (int si = edge.sample_begin; si < edge.sample_end && own; ++si) {
        const Vec3& p = set.samples[static_cast<size_t>(si)];
        if (p.z() < cfg.z_min || p.z() > cfg.z_max) own = false;
        const Vec3i c = g.cellOf(p);
        for (int z = std::max(0, c.z() - K[2]); own && z <= std::min(d.z() - 1, c.z() + K[2]); ++z)
          for (int y = std::max(0, c.y() - K[1]); own && y <= std::min(d.y() - 1, c.y() + K[1]);
               ++y)
            for (int x = std::max(0, c.x() - K[0]); own && x <= std::min(d.x() - 1, c.x() + K[0]);
                 ++x) {
              if (!local.blocked[static_cast<size_t>(g.index(x, y, z))]) continue;
              const Vec3 lo = g.origin + Vec3(x, y, z) * g.resolution;
              double sum = 0.0;
              for (int k = 0; k < 3; ++k) {
                const double gap = std::max({0.0, lo[k] - p[k], p[k] - (lo[k] + g.resolution)});
                sum += (gap / a[k]) * (gap / a[k]);
              }
              if (sum < 1.0) own = false;
            }
      }
      ok[e] = own;
    }
    feasible = 0;
    for (const Candidate& c : set.candidates)
      feasible += ok[static_cast<size_t>(c.end_edge)] || c.hover;
    benchmark::DoNotOptimize(ok.data());
  }
  state.counters["feasible"] = feasible;
}
BENCHMARK(BM_ExpandAndCheckNoMasks)->DenseRange(1, 2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mmx

BENCHMARK_MAIN();
