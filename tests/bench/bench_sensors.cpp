// Rays per second of the simulated ToF camera on the bundled office scene: one frame per
// iteration from poses spread over the room, single thread and all threads.
#include <benchmark/benchmark.h>
#include <omp.h>

#include "mmx/scene/scene.hpp"
#include "mmx/sensors/simulator.hpp"

namespace {

const mmx::Scene& office() {
  static const mmx::Scene scene = [] {
    mmx::SceneConfig c;
    c.mesh = std::string(MMX_SOURCE_DIR) + "/scenes/office.ply";
    return mmx::loadScene(c);
  }();
  return scene;
}

std::vector<mmx::Isometry3> poses() {
  std::vector<mmx::Isometry3> out;
  for (int i = 0; i < 64; ++i) {
    const double a = 0.37 * i;
    out.push_back(mmx::poseFromXyzYaw(
        mmx::Vec3(1.0 + 4.0 * (i % 8) / 7.0, 1.0 + 3.0 * (i / 8) / 7.0, 0.8 + 0.1 * (i % 5)), a));
  }
  return out;
}

// One ToF frame (80 x 64 rays, noise included) per pose; frames in parallel over poses.
void BM_ToFFrames(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const mmx::Scene& scene = office();
  const mmx::CameraSimulator tof(mmx::CameraConfig::tofDefaults(), mmx::SensorKind::kDepth);
  const auto ps = poses();
  const int n = static_cast<int>(ps.size());
  std::int64_t rays = 0;
  for (auto _ : state) {
    std::int64_t returns = 0;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) reduction(+ : returns)
    for (int i = 0; i < n; ++i) {
      const mmx::CameraFrame f = tof.render(scene, ps[static_cast<std::size_t>(i)], i, 0.0, 1);
      for (float v : f.values) returns += !std::isnan(v);
    }
    benchmark::DoNotOptimize(returns);
    rays += static_cast<std::int64_t>(n) * tof.model().numPixels();
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_s_per_thread"] =
      benchmark::Counter(static_cast<double>(rays) / threads, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ToFFrames)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Single rays through Scene::intersect (no stream), for comparison with the stream path.
void BM_SingleRays(benchmark::State& state) {
  const mmx::Scene& scene = office();
  const mmx::CameraSimulator tof(mmx::CameraConfig::tofDefaults(), mmx::SensorKind::kDepth);
  const auto rays_cam = mmx::pixelRays(tof.model());
  const auto ps = poses();
  std::int64_t rays = 0;
  for (auto _ : state) {
    for (const auto& T : ps) {
      const mmx::Isometry3 Tc = T * tof.T_body_cam();
      for (const auto& r : rays_cam) {
        benchmark::DoNotOptimize(scene.intersect(Tc.translation(), Tc.linear() * r, 0.0, 5.0));
      }
      rays += static_cast<std::int64_t>(rays_cam.size());
    }
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SingleRays)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
