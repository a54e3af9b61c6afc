// Map update speed against OctoMap (the library a user would otherwise use): the same
// recorded ToF frames of the default office scene integrated into VoxelMap and into
// octomap::OcTree::insertPointCloud at the same resolution and max range. Both clear free
// space up to max range for beams without return (OctoMap: a point beyond maxrange is
// integrated as free space up to maxrange). Prints beams/s for both and the ratio.
//
//   build/tests/bench_map [--benchmark_min_time=2]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "mmx/map/ground_truth.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/scene/scene.hpp"
#include "mmx/sensors/simulator.hpp"

#ifdef MMX_HAVE_OCTOMAP
#include <octomap/OcTree.h>
#endif

namespace {

using namespace mmx;

// Recorded frames: a loop through the office at 1.2-1.8 m, turning, at the camera rate.
struct Recording {
  Vec3 bounds_min, bounds_max;
  std::vector<CameraFrame> tof, thermal;
  std::int64_t beams = 0;
  double max_range = 0.0;
  TriangleMesh mesh;  // the ground truth's input
};

const Recording& recording() {
  static const Recording rec = [] {
    Recording r;
    SceneConfig sc;
    sc.mesh = std::string(MMX_SOURCE_DIR) + "/scenes/office.ply";
    sc.heat_sources_file = std::string(MMX_SOURCE_DIR) + "/scenes/office.sources.yaml";
    const Scene scene = loadScene(sc);
    r.bounds_min = scene.boundsMin();
    r.bounds_max = scene.boundsMax();
    r.mesh = scene.mesh();
    const SensorsConfig sensors;
    const CameraSimulator tof(sensors.tof, SensorKind::kDepth);
    const CameraSimulator th(sensors.thermal, SensorKind::kThermal);
    r.max_range = sensors.tof.max_range;
    const Vec3 centre = 0.5 * (r.bounds_min + r.bounds_max);
    const Vec3 half = 0.5 * (r.bounds_max - r.bounds_min);
    const int n = 60;
    for (int k = 0, tries = 0; static_cast<int>(r.tof.size()) < n && tries < 10 * n; ++tries, ++k) {
      const double a = 2.0 * kPi * k / n;
      const Vec3 p(centre.x() + 0.55 * half.x() * std::cos(a),
                   centre.y() + 0.55 * half.y() * std::sin(a), 1.5 + 0.3 * std::sin(3 * a));
      if (scene.distanceToSurface(p, 1.0) < 0.4) continue;  // keep clear of furniture
      const Isometry3 T_world_body = poseFromXyzYaw(p, a + 0.5 * kPi + 0.6 * std::sin(5 * a));
      const std::int64_t idx = static_cast<std::int64_t>(r.tof.size());
      r.tof.push_back(tof.render(scene, T_world_body, idx, 0.2 * idx, 1));
      r.thermal.push_back(th.render(scene, T_world_body, idx, 0.2 * idx, 1));
      r.beams += r.tof.back().model.numPixels();
    }
    return r;
  }();
  return rec;
}

MapConfig mapConfig(double resolution) {
  MapConfig c;
  c.resolution = resolution;
  return c;
}

// The beams_per_s counter of every benchmark here: beams_per_iteration a rate, of CPU time or,
// with UseRealTime(), of wall time.
void countBeams(benchmark::State& state, double beams_per_iteration) {
  state.counters["beams_per_s"] = benchmark::Counter(
      beams_per_iteration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// VoxelMap: each iteration integrates the whole recording into a fresh map (construction
// not timed). range(0) = resolution in mm, range(1) = MapConfig::threads.
void BM_VoxelMap(benchmark::State& state, bool with_thermal) {
  const Recording& rec = recording();
  MapConfig config = mapConfig(state.range(0) * 1e-3);
  config.threads = static_cast<int>(state.range(1));
  double entropy = 0.0, map_bytes = 0.0, dense_bytes = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    VoxelMap map(config, rec.bounds_min, rec.bounds_max);
    state.ResumeTiming();
    for (std::size_t k = 0; k < rec.tof.size(); ++k)
      map.integrate(rec.tof[k], with_thermal ? &rec.thermal[k] : nullptr);
    entropy = map.spatialEntropy();
    map_bytes = static_cast<double>(map.memoryBytes());
    dense_bytes = static_cast<double>(map.numCells()) * 17.0;  // the first version's channels
    // The const overload: the mutable one of benchmark 1.7 may put a double in a
    // general-purpose register ("+m,r") and hand back garbage.
    benchmark::DoNotOptimize(static_cast<const double&>(entropy));
  }
  countBeams(state, static_cast<double>(rec.beams));
  state.counters["spatial_entropy_bits"] = entropy;
  // The map's storage after the recording (block table and allocated blocks) and what the
  // dense grid of the first version held for the same grid.
  state.counters["map_MiB"] = map_bytes / (1024.0 * 1024.0);
  state.counters["dense_grid_MiB"] = dense_bytes / (1024.0 * 1024.0);
}
// One thread: rates from CPU time, robust on a shared machine (OctoMap's the same way);
// several threads: wall-clock time.
BENCHMARK_CAPTURE(BM_VoxelMap, tof, false)->Args({100, 1})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VoxelMap, tof, false)
    ->Args({100, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_VoxelMap, tof_thermal, true)->Args({100, 1})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VoxelMap, tof_thermal, true)
    ->Args({100, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same recording into a map that has integrated it ten times before (construction and
// those passes not timed): the steady state of a long run, where most cells a beam crosses
// are free at the clamp (60 % of those crossed in a 600 s office run lie in blocks with
// every cell there). One thread, CPU time.
void BM_VoxelMapSteady(benchmark::State& state) {
  const Recording& rec = recording();
  MapConfig config = mapConfig(state.range(0) * 1e-3);
  config.threads = 1;
  VoxelMap map(config, rec.bounds_min, rec.bounds_max);
  for (int pass = 0; pass < 10; ++pass)
    for (const CameraFrame& f : rec.tof) map.integrate(f, nullptr);
  for (auto _ : state) {
    for (const CameraFrame& f : rec.tof) map.integrate(f, nullptr);
    benchmark::DoNotOptimize(map.spatialEntropy());
  }
  countBeams(state, static_cast<double>(rec.beams));
}
BENCHMARK(BM_VoxelMapSteady)->Arg(100)->Unit(benchmark::kMillisecond);

// The dense-grid reference: the map's ToF integration (hits, then misses once per cell and
// frame, a cell at the lower clamp skipped, class changes listed and sorted, entropy summed in
// the map's quanta) over flat arrays indexed by the traversal's flat index, the way the map
// stored its cells before the blocks. BM_VoxelMap/tof/100/1 against BM_DenseReference/100 in
// the same run is what the sparse storage costs (issue 10: within 15 %); its entropy equals
// the map's.
class DenseReference {
 public:
  DenseReference(const GridGeometry& g, const MapConfig& c)
      : g_(g),
        hit_(static_cast<float>(c.log_odds_hit - c.log_odds_prior)),
        miss_(static_cast<float>(c.log_odds_miss - c.log_odds_prior)),
        lmin_(static_cast<float>(c.log_odds_min)),
        lmax_(static_cast<float>(c.log_odds_max)),
        free_(logit(c.free_probability)),
        occ_(logit(c.occupied_probability)),
        log_odds_(static_cast<std::size_t>(g.numCells()), static_cast<float>(c.log_odds_prior)),
        flags_(static_cast<std::size_t>(g.numCells()), 0),
        stamp_(static_cast<std::size_t>(g.numCells()), 0),
        memo_(kMemoSize, ~std::uint64_t(0)) {
    entropy_q_ = g.numCells() * quanta(static_cast<float>(c.log_odds_prior));
  }

  void integrate(const CameraFrame& f) {
    // Hit tag even, miss tag = hit + 1 (odd), so that (stamp | 1) == miss tag is either.
    const std::uint16_t hit_tag = ++tag_, miss_tag = ++tag_;
    if (rays_.empty()) rays_ = pixelRays(f.model);
    const Mat3 R = f.T_world_cam.linear();
    const Vec3 o = f.T_world_cam.translation();
    ends_.clear();
    hits_.clear();
    changed_.clear();
    for (std::size_t k = 0; k < f.values.size(); ++k) {
      const float r = f.values[k];
      const bool is_return = r >= f.min_range && r <= f.max_range;
      if (!is_return && r < f.min_range) continue;  // NoReturn::kClear otherwise
      const Vec3 end = o + (is_return ? static_cast<double>(r) : f.max_range) * (R * rays_[k]);
      ends_.push_back(end);
      const Vec3i c = g_.cellOf(end);
      if (is_return && g_.inside(c)) hits_.push_back(g_.index(c));
    }
    for (const std::int64_t i : hits_) {
      const std::size_t ii = static_cast<std::size_t>(i);
      if (stamp_[ii] == hit_tag) continue;
      stamp_[ii] = hit_tag;
      update(i, hit_);
      flags_[ii] |= VoxelMap::kHit;
    }
    const float clamp_floor = lmin_;
    std::uint16_t* const st = stamp_.data();
    const float* const lo = log_odds_.data();
    claimed_.clear();
    for (const Vec3& end : ends_) {
      traverseSegment(g_, o, end, [&](std::int64_t i, double, double) {
        const std::uint16_t seen = st[i];
        if ((seen | 1u) == miss_tag) return true;
        st[i] = miss_tag;
        if (lo[i] != clamp_floor) claimed_.push_back(i);
        return true;
      });
    }
    for (const std::int64_t i : claimed_) update(i, miss_);
    std::sort(changed_.begin(), changed_.end());
    changed_.erase(std::unique(changed_.begin(), changed_.end()), changed_.end());
  }
  double spatialEntropy() const { return static_cast<double>(entropy_q_) / 1073741824.0; }

 private:
  static constexpr std::size_t kMemoSize = 1024;
  static float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }
  // Entropy quanta of log-odds l (2^-30 bit), through a direct-mapped memo as the map's.
  std::int64_t quanta(float l) {
    std::uint32_t bits;
    std::memcpy(&bits, &l, sizeof bits);
    std::uint64_t& e = memo_[(bits * 2654435761u) >> 22];
    if (static_cast<std::uint32_t>(e >> 32) != bits || e == ~std::uint64_t(0))
      e = std::uint64_t(bits) << 32 |
          static_cast<std::uint32_t>(std::llround(binaryEntropyBitsFromLogOdds(l) * 1073741824.0));
    return static_cast<std::int64_t>(e & 0xFFFFFFFFu);
  }
  void update(std::int64_t i, float step) {
    const std::size_t ii = static_cast<std::size_t>(i);
    const bool was_known = flags_[ii] & VoxelMap::kKnown;
    flags_[ii] |= VoxelMap::kKnown;
    const float before = log_odds_[ii];
    const float after = std::clamp(before + step, lmin_, lmax_);
    log_odds_[ii] = after;
    if (!was_known || (before < free_) != (after < free_) || (before > occ_) != (after > occ_))
      changed_.push_back(i);
    entropy_q_ += quanta(after) - quanta(before);
  }

  GridGeometry g_;
  float hit_, miss_, lmin_, lmax_, free_, occ_;
  std::vector<float> log_odds_;
  std::vector<std::uint8_t> flags_;
  std::vector<std::uint16_t> stamp_;
  std::vector<std::uint64_t> memo_;
  std::uint16_t tag_ = 1;  // no wrap-around in a recording of 60 frames
  std::int64_t entropy_q_ = 0;
  std::vector<Vec3> rays_, ends_;
  std::vector<std::int64_t> hits_, claimed_, changed_;
};

void BM_DenseReference(benchmark::State& state) {
  const Recording& rec = recording();
  const MapConfig config = mapConfig(state.range(0) * 1e-3);
  const GridGeometry g = VoxelMap(config, rec.bounds_min, rec.bounds_max).geometry();
  double entropy = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    DenseReference dense(g, config);
    state.ResumeTiming();
    for (const CameraFrame& f : rec.tof) dense.integrate(f);
    entropy = dense.spatialEntropy();
    benchmark::DoNotOptimize(static_cast<const double&>(entropy));
  }
  countBeams(state, static_cast<double>(rec.beams));
  state.counters["spatial_entropy_bits"] = entropy;
}
BENCHMARK(BM_DenseReference)->Arg(100)->Unit(benchmark::kMillisecond);

// The recording's ToF beams as segments, up to the return or max range.
struct Beams {
  std::vector<Vec3> origins, ends;
};

const Beams& recordedBeams() {
  static const Beams beams = [] {
    Beams b;
    for (const CameraFrame& f : recording().tof) {
      const Vec3 o = f.T_world_cam.translation();
      for (int v = 0; v < f.model.height; ++v) {
        for (int u = 0; u < f.model.width; ++u) {
          const float r = f.values[static_cast<std::size_t>(v * f.model.width + u)];
          const double range = std::isnan(r) ? f.max_range : static_cast<double>(r);
          b.origins.push_back(o);
          b.ends.push_back(o + range * (f.T_world_cam.linear() * f.model.ray(u, v)));
        }
      }
    }
    return b;
  }();
  return beams;
}

// The shared traversal alone over the same beams, up to the return or max range: what the
// gains and collision checks pay per beam, and the cells a beam crosses.
void BM_Traverse(benchmark::State& state) {
  const Recording& rec = recording();
  const VoxelMap map(mapConfig(state.range(0) * 1e-3), rec.bounds_min, rec.bounds_max);
  const GridGeometry& g = map.geometry();
  const Beams& segments = recordedBeams();
  const std::vector<Vec3>& origins = segments.origins;
  const std::vector<Vec3>& ends = segments.ends;
  std::int64_t cells = 0, index_sum = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < ends.size(); ++k) {
      traverseSegment(g, origins[k], ends[k], [&](std::int64_t i, double, double) {
        index_sum += i;  // keeps the loop from being folded away
        ++cells;
        return true;
      });
    }
    benchmark::DoNotOptimize(index_sum);
  }
  countBeams(state, static_cast<double>(ends.size()));
  state.counters["cells_per_s"] =
      benchmark::Counter(static_cast<double>(cells), benchmark::Counter::kIsRate);
  state.counters["cells_per_beam"] =
      static_cast<double>(cells) /
      (static_cast<double>(ends.size()) * static_cast<double>(state.iterations()));
}
BENCHMARK(BM_Traverse)->Arg(100)->Unit(benchmark::kMillisecond);

// The same traversal with the block stepper, looking up each cell's block, as the sparse map's
// miss pass does: the cost of the addressing alone.
void BM_TraverseBlocks(benchmark::State& state) {
  const Recording& rec = recording();
  VoxelMap map(mapConfig(state.range(0) * 1e-3), rec.bounds_min, rec.bounds_max);
  for (std::size_t k = 0; k < rec.tof.size(); ++k) map.integrate(rec.tof[k], nullptr);
  const GridGeometry& g = map.geometry();
  const CellBlocks& blocks = map.blocks();
  const Beams& segments = recordedBeams();
  const std::vector<Vec3>& origins = segments.origins;
  const std::vector<Vec3>& ends = segments.ends;
  std::int64_t cells = 0, sum = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < ends.size(); ++k) {
      traverseCursor(
          g, origins[k], ends[k],
          [&blocks](const Vec3i& c, const int unit[3]) { return blocks.stepper(c, unit); },
          [&](const BlockCell& c, double, double) {
            sum += blocks.block(c.block)->flags[c.offset()];
            ++cells;
            return true;
          });
    }
    benchmark::DoNotOptimize(sum);
  }
  countBeams(state, static_cast<double>(ends.size()));
}
BENCHMARK(BM_TraverseBlocks)->Arg(100)->Unit(benchmark::kMillisecond);

// Ground truth of the office: voxelising the mesh once per run, and the per-frame metrics
// on the map after the whole recording.
void BM_GroundTruthVoxelize(benchmark::State& state) {
  const Recording& rec = recording();
  const VoxelMap map(mapConfig(0.1), rec.bounds_min, rec.bounds_max);
  std::size_t cells = 0;
  for (auto _ : state) {
    const GroundTruth gt = voxelizeSurface(map.geometry(), rec.mesh.vertices, rec.mesh.indices,
                                           rec.mesh.temperature, rec.mesh.source);
    cells = gt.cells.size();
    benchmark::DoNotOptimize(cells);
  }
  state.counters["triangles"] = static_cast<double>(rec.mesh.numTriangles());
  state.counters["surface_cells"] = static_cast<double>(cells);
}
BENCHMARK(BM_GroundTruthVoxelize)->Unit(benchmark::kMillisecond);

// The metrics by a full pass over the surface cells (a tracker meeting a map for the first
// time), on the map after the whole recording.
void BM_GroundTruthMetricsFullPass(benchmark::State& state) {
  const Recording& rec = recording();
  VoxelMap map(mapConfig(0.1), rec.bounds_min, rec.bounds_max);
  for (std::size_t k = 0; k < rec.tof.size(); ++k) map.integrate(rec.tof[k], &rec.thermal[k]);
  const GroundTruth gt = voxelizeSurface(map.geometry(), rec.mesh.vertices, rec.mesh.indices,
                                         rec.mesh.temperature, rec.mesh.source);
  double coverage = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    GroundTruthTracker tracker(gt, MetricsConfig{});
    state.ResumeTiming();
    coverage = tracker.update(map, 0.0).surface_coverage;
    benchmark::DoNotOptimize(static_cast<const double&>(coverage));
  }
  state.counters["surface_cells"] = static_cast<double>(gt.cells.size());
  state.counters["surface_coverage"] = coverage;
}
BENCHMARK(BM_GroundTruthMetricsFullPass)->Unit(benchmark::kMicrosecond);

// The metrics as a run keeps them: after each frame of the recording, the frame's changed
// cells taken in and the metrics updated (the time per frame; integration not timed).
void BM_GroundTruthMetricsPerFrame(benchmark::State& state) {
  const Recording& rec = recording();
  const VoxelMap geometry_only(mapConfig(0.1), rec.bounds_min, rec.bounds_max);
  const GroundTruth gt = voxelizeSurface(geometry_only.geometry(), rec.mesh.vertices,
                                         rec.mesh.indices, rec.mesh.temperature, rec.mesh.source);
  double coverage = 0.0;
  for (auto _ : state) {
    VoxelMap map(mapConfig(0.1), rec.bounds_min, rec.bounds_max);
    GroundTruthTracker tracker(gt, MetricsConfig{});
    tracker.update(map, 0.0);
    double seconds = 0.0;
    for (std::size_t k = 0; k < rec.tof.size(); ++k) {
      map.integrate(rec.tof[k], &rec.thermal[k]);
      const auto t0 = std::chrono::steady_clock::now();
      coverage = tracker.update(map, 0.2 * static_cast<double>(k)).surface_coverage;
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      benchmark::DoNotOptimize(static_cast<const double&>(coverage));
    }
    state.SetIterationTime(seconds / static_cast<double>(rec.tof.size()));
  }
  state.counters["surface_cells"] = static_cast<double>(gt.cells.size());
  state.counters["surface_coverage"] = coverage;
}
BENCHMARK(BM_GroundTruthMetricsPerFrame)
    ->UseManualTime()
    ->Iterations(3)
    ->Unit(benchmark::kMicrosecond);

#ifdef MMX_HAVE_OCTOMAP
// The same frames as world-frame point clouds (converted once, not timed: OctoMap's input).
// Beams without return become points at twice max range, which insertPointCloud integrates
// as free space up to maxrange, like NoReturn::kClear.
struct Clouds {
  std::vector<octomap::Pointcloud> clouds;
  std::vector<octomap::point3d> origins;
};

const Clouds& clouds() {
  static const Clouds c = [] {
    const Recording& rec = recording();
    Clouds out;
    for (const CameraFrame& f : rec.tof) {
      octomap::Pointcloud pc;
      pc.reserve(f.values.size());
      const Vec3 o = f.T_world_cam.translation();
      for (int v = 0; v < f.model.height; ++v) {
        for (int u = 0; u < f.model.width; ++u) {
          const float r = f.values[static_cast<std::size_t>(v * f.model.width + u)];
          const double range = std::isnan(r) ? 2.0 * f.max_range : static_cast<double>(r);
          if (!(range >= f.min_range)) continue;
          const Vec3 p = o + range * (f.T_world_cam.linear() * f.model.ray(u, v));
          pc.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()));
        }
      }
      out.clouds.push_back(pc);
      out.origins.emplace_back(static_cast<float>(o.x()), static_cast<float>(o.y()),
                               static_cast<float>(o.z()));
    }
    return out;
  }();
  return c;
}

// range(0) = resolution in mm, range(1) = lazy_eval (1: inner nodes updated once at the end).
void BM_OctoMap(benchmark::State& state) {
  const Recording& rec = recording();
  const Clouds& c = clouds();
  const double res = state.range(0) * 1e-3;
  const bool lazy = state.range(1) != 0;
  std::size_t leaves = 0;
  for (auto _ : state) {
    state.PauseTiming();
    octomap::OcTree tree(res);
    state.ResumeTiming();
    for (std::size_t k = 0; k < c.clouds.size(); ++k)
      tree.insertPointCloud(c.clouds[k], c.origins[k], rec.max_range, lazy);
    if (lazy) tree.updateInnerOccupancy();
    leaves = tree.getNumLeafNodes();
    benchmark::DoNotOptimize(leaves);
  }
  countBeams(state, static_cast<double>(rec.beams));
  state.counters["leaves"] = static_cast<double>(leaves);
}
BENCHMARK(BM_OctoMap)->ArgsProduct({{100}, {0, 1}})->Unit(benchmark::kMillisecond);
#endif

// Console output plus the ratio of beams/s, from the runs of this process.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // One rate per benchmark: the median over --benchmark_repetitions if there are several,
    // else the single run's.
    for (const Run& r : runs) {
      const auto it = r.counters.find("beams_per_s");
      if (it == r.counters.end()) continue;
      const std::string name = r.run_name.str();
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        rates_[name] = it->second.value;
        medians_.insert(name);
      } else if (r.run_type == Run::RT_Iteration && !medians_.count(name)) {
        rates_[name] = it->second.value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const Recording& rec = recording();
    std::printf(
        "\nrecording: %zu ToF frames of the default office scene, %lld beams, "
        "max range %.1f m, resolution 0.1 m\n",
        rec.tof.size(), static_cast<long long>(rec.beams), rec.max_range);
    for (const auto& kv : rates_)
      std::printf("  %-42s %12.0f beams/s\n", kv.first.c_str(), kv.second);
    const auto dense = rates_.find("BM_DenseReference/100");
    const auto dda = rates_.find("BM_Traverse/100");
    const auto sparse = rates_.find("BM_VoxelMap/tof/100/1");
    if (sparse != rates_.end() && dense != rates_.end())
      std::printf("  ratio %-36s / dense reference:            %6.2fx\n", sparse->first.c_str(),
                  sparse->second / dense->second);
    if (sparse != rates_.end() && dda != rates_.end())
      std::printf("  ratio %-36s / bare traversal:             %6.2fx\n", sparse->first.c_str(),
                  sparse->second / dda->second);
    const char* octo = "BM_OctoMap/100/0";
    const auto o = rates_.find(octo);
    if (o == rates_.end()) return;
    for (const auto& kv : rates_) {
      if (kv.first.rfind("BM_VoxelMap", 0) != 0) continue;
      std::printf("  ratio %-36s / OctoMap insertPointCloud: %6.1fx\n", kv.first.c_str(),
                  kv.second / o->second);
    }
    const auto lazy = rates_.find("BM_OctoMap/100/1");
    if (lazy != rates_.end() && sparse != rates_.end())
      std::printf("  ratio %-36s / OctoMap (lazy_eval):        %6.1fx\n", sparse->first.c_str(),
                  sparse->second / lazy->second);
  }

 private:
  std::map<std::string, double> rates_;
  std::set<std::string> medians_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
