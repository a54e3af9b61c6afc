// One full planning step on a partly explored office map: lattice expansion, feasibility
// (the lattice module's FeasibilityChecker), views along every feasible candidate, the gains
// of the strategy, selection. Per strategy, on 1 and 2 OpenMP threads, default config.
//
// `bench_planner --stride_study` instead prints how the chosen candidate changes with the
// view and beam strides against full resolution (view stride 1, beam stride 1), over a set of
// planning situations, for choosing the defaults; `--overlap_study` compares the choices of
// the sum and count-once policies on the same situations.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "../info/explored_office.hpp"
#include "mmx/dynamics/quadrotor.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/planner.hpp"

namespace {

using namespace mmx;
using testing_maps::ExploredOffice;

const ExploredOffice& office() {
  static const ExploredOffice o = testing_maps::exploredOffice(8, 1.5 * kPi, 0.05);
  return o;
}

const Lattice& lattice() {
  static const Lattice l{LatticeConfig{}};
  return l;
}

const FeasibilityChecker& checker() {
  static const QuadrotorConfig q;
  static const FeasibilityChecker c{
      FeasibilityConfig{}, Vec3(q.collision_radius, q.collision_radius, q.collision_half_height)};
  return c;
}

Planner makePlanner(Strategy s, int view_stride, int beam_stride,
                    OverlapPolicy overlap = OverlapPolicy::kSum) {
  PlannerConfig pc;
  pc.strategy = s;
  pc.overlap = overlap;
  if (view_stride > 0) pc.view_stride = view_stride;
  if (beam_stride > 0) pc.beam_stride = beam_stride;
  const ExploredOffice& o = office();
  return Planner(pc, o.sensors.tof, o.sensors.thermal, o.map->config());
}

// range(0): strategy, range(1): threads, range(2): overlap (0 sum, 1 count_once). Default
// strides of PlannerConfig.
void BM_PlanningStep(benchmark::State& state) {
  const ExploredOffice& o = office();
  const Strategy s = static_cast<Strategy>(state.range(0));
  const Planner planner = makePlanner(s, 0, 0, static_cast<OverlapPolicy>(state.range(2)));
  const int saved = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(1)));
  std::int64_t views = 0;
  int feasible = 0, candidates = 0;
  for (auto _ : state) {
    const CandidateSet set = lattice().expand(o.start);
    const FeasibilityResult f = checker().check(*o.map, set);
    const PlanResult r = planner.plan(*o.map, set, f.candidate_ok);
    views = r.selection.views_scored;
    feasible = f.num_feasible;
    candidates = static_cast<int>(set.candidates.size());
    benchmark::DoNotOptimize(r.selection.chosen);
  }
  omp_set_num_threads(saved);
  state.counters["views"] = static_cast<double>(views);
  state.counters["feasible"] = feasible;
  state.counters["candidates"] = candidates;
}
BENCHMARK(BM_PlanningStep)
    ->ArgsProduct({{0, 1, 2}, {1, 2}, {0, 1}})
    ->ArgNames({"strategy", "threads", "count_once"})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

// Planning situations of the studies: the start at several yaws at each stop.
std::vector<FlatState> situations() {
  std::vector<FlatState> starts;
  for (const Vec3& p : office().stops)
    for (int k = 0; k < 3; ++k) {
      FlatState s;
      s.p = p;
      s.yaw = -kPi + 2.0 * kPi / 3.0 * k;
      starts.push_back(s);
    }
  return starts;
}

// Sum vs count-once, default strides: the choice of each, whether it is the hover, and how
// the count-once choice scores under sum (and vice versa), relative to each policy's best.
int overlapStudy() {
  const ExploredOffice& o = office();
  const std::vector<FlatState> starts = situations();
  std::printf(
      "strategy situation chosen_sum chosen_once hover_sum hover_once "
      "once_choice_rate_under_sum sum_choice_rate_under_once\n");
  for (Strategy s : {Strategy::kMi, Strategy::kMiMi, Strategy::kCmiMi}) {
    const Planner sum = makePlanner(s, 0, 0, OverlapPolicy::kSum);
    const Planner once = makePlanner(s, 0, 0, OverlapPolicy::kCountOnce);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const CandidateSet set = lattice().expand(starts[i]);
      const FeasibilityResult f = checker().check(*o.map, set);
      const PlanResult a = sum.plan(*o.map, set, f.candidate_ok);
      const PlanResult b = once.plan(*o.map, set, f.candidate_ok);
      const auto& ca = a.selection.candidates;
      const auto& cb = b.selection.candidates;
      std::printf("%d %zu %d %d %d %d %.4f %.4f\n", static_cast<int>(s), i, a.selection.chosen,
                  b.selection.chosen, a.hover ? 1 : 0, b.hover ? 1 : 0,
                  ca[static_cast<std::size_t>(b.selection.chosen)].rate / a.selection.rate,
                  cb[static_cast<std::size_t>(a.selection.chosen)].rate / b.selection.rate);
      std::fflush(stdout);
    }
  }
  return 0;
}

// The stride study: planning situations = the start state at several yaws and positions.
int strideStudy() {
  const ExploredOffice& o = office();
  const std::vector<FlatState> starts = situations();
  const int view_strides[] = {1, 2, 5};
  const int beam_strides[] = {2, 4, 8};
  std::printf("strategy view_stride beam_stride same_choice mean_rate_ratio min_rate_ratio ms\n");
  for (Strategy s : {Strategy::kMi, Strategy::kMiMi, Strategy::kCmiMi}) {
    // Full resolution reference per situation.
    std::vector<Selection> ref;
    const Planner full = makePlanner(s, 1, 1);
    for (const FlatState& st : starts) {
      const CandidateSet set = lattice().expand(st);
      ref.push_back(full.select(
          full.mapView(*o.map),
          full.candidateViews(set, std::vector<std::uint8_t>(set.candidates.size(), 1))));
    }
    for (int vs : view_strides) {
      for (int bs : beam_strides) {
        const Planner p = makePlanner(s, vs, bs);
        int same = 0;
        double sum_ratio = 0.0, min_ratio = 1.0, ms = 0.0;
        for (std::size_t i = 0; i < starts.size(); ++i) {
          const CandidateSet set = lattice().expand(starts[i]);
          const std::vector<std::uint8_t> ok(set.candidates.size(), 1);
          const double t0 = omp_get_wtime();
          const Selection sel = p.select(p.mapView(*o.map), p.candidateViews(set, ok));
          ms += 1e3 * (omp_get_wtime() - t0);
          same += sel.chosen == ref[i].chosen;
          // Quality: the full-resolution rate of the strided choice over the best one.
          const double ratio =
              ref[i].candidates[static_cast<std::size_t>(sel.chosen)].rate / ref[i].rate;
          sum_ratio += ratio;
          min_ratio = std::min(min_ratio, ratio);
        }
        std::printf("%d %d %d %d/%zu %.4f %.4f %.1f\n", static_cast<int>(s), vs, bs, same,
                    starts.size(), sum_ratio / starts.size(), min_ratio, ms / starts.size());
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--stride_study") == 0) return strideStudy();
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--overlap_study") == 0) return overlapStudy();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
