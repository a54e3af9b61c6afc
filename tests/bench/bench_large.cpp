// Cost on a large scene: a 70 m corridor (with warm boxes on its walls) inside an
// 80 x 80 x 10 m map at 0.1 m (6.5e7 cells, 1.1 GB as the dense grid of the first version).
// Frames of both cameras are integrated along the corridor; then one planning step (lattice
// expansion, feasibility, gains, selection; cmi_mi, default config) is timed on that map, on
// a map of the same frames sized to the corridor alone, and on the explored office of
// bench_planner. Prints the peak RSS, the map's storage against the dense grid's, and the
// planning ratios big / small and big / office (medians of the repetitions). Both corridor
// maps hold the same cells (block-aligned grids) and choose the same candidate; the big map's
// beams still go on behind walls not yet saturated, through unknown space up to max range,
// where the small map's grid ends 0.5 m behind the wall: its steps cost more for that.
//
//   build/tests/bench_large
#include <benchmark/benchmark.h>
#include <omp.h>
#include <sys/resource.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "../info/explored_office.hpp"
#include "mmx/dynamics/quadrotor.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"
#include "mmx/planning/planner.hpp"
#include "mmx/scene/mesh.hpp"
#include "mmx/scene/scene.hpp"
#include "mmx/sensors/simulator.hpp"

namespace {

using namespace mmx;

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

struct Corridor {
  std::unique_ptr<Scene> scene;
  std::unique_ptr<VoxelMap> big, small;
  SensorsConfig sensors;
  FlatState start;
  double rss_before_mb = 0.0, rss_after_big_mb = 0.0;
  int frames = 0;
};

Corridor& corridor() {
  static Corridor c = [] {
    Corridor o;
    MeshBuilder b(0.5);
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(40.0, 40.0, 1.5);
    b.box(T, Vec3(70.0, 3.0, 3.0), constantTemperature(20.0f), 0x3F, true);
    for (int k = 0; k < 7; ++k) {  // warm boxes on alternate walls every 10 m
      Isometry3 Tb = Isometry3::Identity();
      Tb.translation() = Vec3(10.0 + 10.0 * k, k % 2 ? 39.0 : 41.0, 0.5);
      b.box(Tb, Vec3(0.6, 0.6, 1.0), constantTemperature(36.0f), 0x3F, false);
    }
    o.scene = std::make_unique<Scene>(b.take());
    o.rss_before_mb = peakRssMb();
    const MapConfig mc;
    o.big = std::make_unique<VoxelMap>(mc, Vec3(0, 0, 0), Vec3(79, 79, 9));
    o.small = std::make_unique<VoxelMap>(mc, o.scene->boundsMin(), o.scene->boundsMax());
    const CameraSimulator tof(o.sensors.tof, SensorKind::kDepth);
    const CameraSimulator th(o.sensors.thermal, SensorKind::kThermal);
    std::int64_t idx = 0;
    for (double x = 8.0; x <= 60.0; x += 0.2, ++idx) {
      const Isometry3 pose = poseFromXyzYaw(Vec3(x, 40.0, 1.5), 0.8 * std::sin(0.7 * x));
      const CameraFrame ft = tof.render(*o.scene, pose, idx, 0.2 * idx, 3);
      const CameraFrame fh = th.render(*o.scene, pose, idx, 0.2 * idx, 3);
      o.big->integrate(ft, &fh);
      o.small->integrate(ft, &fh);
    }
    o.frames = static_cast<int>(idx);
    o.rss_after_big_mb = peakRssMb();
    o.start.p = Vec3(60.0, 40.0, 1.5);
    o.start.yaw = 0.8 * std::sin(0.7 * 60.0);
    return o;
  }();
  return c;
}

const testing_maps::ExploredOffice& office() {
  static const testing_maps::ExploredOffice o = testing_maps::exploredOffice(8, 1.5 * kPi, 0.05);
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

// One planning step as the runner makes it, on one thread.
void planOn(benchmark::State& state, const VoxelMap& map, const SensorsConfig& sensors,
            const FlatState& start) {
  const Planner planner(PlannerConfig{}, sensors.tof, sensors.thermal, map.config());
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  int chosen = -1;
  for (auto _ : state) {
    const CandidateSet set = lattice().expand(start);
    const FeasibilityResult f = checker().check(map, set);
    const PlanResult r = planner.plan(map, set, f.candidate_ok);
    chosen = r.selection.chosen;
    benchmark::DoNotOptimize(chosen);
  }
  omp_set_num_threads(saved);
  state.counters["chosen"] = chosen;
}

void BM_PlanLargeMap(benchmark::State& state) {
  Corridor& c = corridor();
  planOn(state, *c.big, c.sensors, c.start);
}
void BM_PlanCorridorMap(benchmark::State& state) {
  Corridor& c = corridor();
  planOn(state, *c.small, c.sensors, c.start);
}
void BM_PlanOffice(benchmark::State& state) {
  const testing_maps::ExploredOffice& o = office();
  planOn(state, *o.map, o.sensors, o.start);
}
BENCHMARK(BM_PlanLargeMap)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_PlanCorridorMap)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_PlanOffice)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// Console output plus the medians, for the ratios.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.aggregate_name == "median") median[r.run_name.function_name] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> median;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Corridor& c = corridor();
  constexpr double kDenseBytesPerCell = 17;  // the first version's channels
  const double dense_mb =
      static_cast<double>(c.big->numCells()) * kDenseBytesPerCell / (1024.0 * 1024.0);
  std::printf("large_map_cells: %lld\n", static_cast<long long>(c.big->numCells()));
  std::printf("large_map_frames: %d\n", c.frames);
  std::printf("large_map_dense_grid_mb: %.1f\n", dense_mb);
  std::printf("large_map_storage_mb: %.1f\n", c.big->memoryBytes() / (1024.0 * 1024.0));
  std::printf("large_map_blocks: %lld of %lld\n",
              static_cast<long long>(c.big->blocks().allocatedBlocks()),
              static_cast<long long>(c.big->blocks().numBlocks()));
  std::printf("corridor_map_storage_mb: %.1f\n", c.small->memoryBytes() / (1024.0 * 1024.0));
  std::printf("peak_rss_mb_before_maps: %.1f\n", c.rss_before_mb);
  std::printf("peak_rss_mb_after_maps: %.1f\n", c.rss_after_big_mb);
  std::fflush(stdout);
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& m = reporter.median;
  if (m.count("BM_PlanLargeMap") && m.count("BM_PlanCorridorMap") && m.count("BM_PlanOffice")) {
    std::printf("plan_ms_large_map: %.3f\n", m.at("BM_PlanLargeMap"));
    std::printf("plan_ms_corridor_map: %.3f\n", m.at("BM_PlanCorridorMap"));
    std::printf("plan_ms_office: %.3f\n", m.at("BM_PlanOffice"));
    std::printf("plan_ratio_large_vs_corridor: %.3f\n",
                m.at("BM_PlanLargeMap") / m.at("BM_PlanCorridorMap"));
    std::printf("plan_ratio_large_vs_office: %.3f\n",
                m.at("BM_PlanLargeMap") / m.at("BM_PlanOffice"));
  }
  std::printf("peak_rss_mb: %.1f\n", peakRssMb());
  benchmark::Shutdown();
  return 0;
}
