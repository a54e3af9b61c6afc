// Per-beam cost of the information terms, one thread (figures are per core). Beams of n
// cells 0.1 m apart, random occupancy, the ToF noise model sigma = 0.005 + 0.005 r (m).
#include <benchmark/benchmark.h>

#include <vector>

#include "../info/synthetic_map.hpp"
#include "mmx/common/random.hpp"
#include "mmx/info/csqmi.hpp"
#include "mmx/info/thermal.hpp"
#include "mmx/info/view_gain.hpp"

namespace mmx {
namespace {

constexpr int kBeams = 256;  // distinct beams cycled through, so the data is not one hot line

struct Beams {
  std::vector<double> p, mu, sigma, var;
  std::vector<std::uint8_t> flags;
  int n;
  explicit Beams(int n_cells) : n(n_cells) {
    Rng rng(streamSeed(5, 1, static_cast<std::uint64_t>(n_cells)));
    for (int b = 0; b < kBeams; ++b) {
      for (int k = 0; k < n; ++k) {
        const double u = rng.uniform();
        // A mix like a partly explored map: free, unknown, occupied.
        p.push_back(u < 0.5 ? 0.12 : (u < 0.85 ? 0.5 : 0.9));
        mu.push_back(0.1 * (k + 1));
        sigma.push_back(0.005 + 0.005 * mu.back());
        var.push_back(rng.uniform() < 0.5 ? 1.0 : 0.1);
        flags.push_back(
            static_cast<std::uint8_t>((p.back() > 0.6 ? kCellKnownOccupied : 0) | kCellTofCovered));
      }
    }
  }
  CsqmiBeam csqmi(int b) const {
    const std::size_t o = static_cast<std::size_t>(b) * n;
    return CsqmiBeam{p.data() + o,     mu.data() + o,
                     sigma.data() + o, n,
                     0.1 * (n + 1),    0.005 + 0.005 * 0.1 * (n + 1)};
  }
  ThermalBeam thermal(int b) const {
    const std::size_t o = static_cast<std::size_t>(b) * n;
    return ThermalBeam{p.data() + o, var.data() + o, mu.data() + o, flags.data() + o, n};
  }
};

void BM_CsqmiBeam(benchmark::State& state) {
  const Beams beams(static_cast<int>(state.range(0)));
  const double trunc = static_cast<double>(state.range(1));
  CsqmiScratch scratch;
  int b = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(csqmiBeam(beams.csqmi(b), trunc, scratch));
    b = (b + 1) % kBeams;
  }
  state.SetItemsProcessed(state.iterations());  // items = beams
}
// truncation 4 sigma (the default) and 0 = the full O(n^2) double sums.
BENCHMARK(BM_CsqmiBeam)->ArgsProduct({{16, 48, 96}, {4, 0}});

void BM_CmiBeam(benchmark::State& state) {
  const Beams beams(static_cast<int>(state.range(0)));
  ThermalModel model;
  model.reading = state.range(1) ? CmiReading::kAsPrinted : CmiReading::kExact;
  int b = 0;
  for (auto _ : state) {
    const CmiTerms t = cmiBeam(beams.thermal(b), model);
    benchmark::DoNotOptimize(t);
    b = (b + 1) % kBeams;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CmiBeam)->ArgsProduct({{24}, {0, 1}});

void BM_ThermalMiBeam(benchmark::State& state) {
  const Beams beams(24);
  ThermalModel model;
  int b = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(thermalMiBeam(beams.thermal(b), model));
    b = (b + 1) % kBeams;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ThermalMiBeam);

// End to end per beam: a whole view (every pixel of both cameras, beam stride 1) cast
// through a 5 x 5 x 3 m room map with unknown pockets and walls at the clamps. items = ToF
// beams; the thermal beams ride along for mi_mi / cmi_mi.
void BM_ViewScore(benchmark::State& state) {
  using testing_maps::SyntheticMap;
  SyntheticMap m(Vec3(-2.5, -2.5, 0), 0.1, Vec3i(50, 50, 30));
  m.fill(Vec3(-9, -9, -9), Vec3(9, 9, 9), 0.97, 0.01);
  m.fill(Vec3(-2.2, -2.2, 0.2), Vec3(2.2, 2.2, 2.8), 0.3, 1.0);  // observed, not saturated
  m.fill(Vec3(0.5, -1.0, 0.5), Vec3(2.2, 1.0, 2.5), -1.0, 1.0);  // unknown block ahead
  ViewGainConfig cfg;
  cfg.strategy = static_cast<Strategy>(state.range(0));
  cfg.beam_stride = 1;
  const ViewGain gain(cfg, CameraConfig::tofDefaults(), CameraConfig::thermalDefaults());
  ViewScratch scratch;
  const MapView fast = m.view();
  int k = 0;
  for (auto _ : state) {
    const Isometry3 pose = poseFromXyzYaw(Vec3(-1.0, 0.0, 1.5), 0.05 * (k++ % 16));
    benchmark::DoNotOptimize(gain.score(fast, pose, scratch));
  }
  state.SetItemsProcessed(state.iterations() * gain.numTofBeams());
}
BENCHMARK(BM_ViewScore)->Arg(0)->Arg(1)->Arg(2)->ArgName("strategy");

}  // namespace
}  // namespace mmx

BENCHMARK_MAIN();
