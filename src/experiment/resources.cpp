#include "mmx/experiment/resources.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "mmx/map/voxel_map.hpp"
#include "mmx/scene/mesh.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {

namespace {

// Bytes per element of what the run allocates (estimates that round up).
constexpr double kBytesPerPixel = 64;       // ray, direction, range, temperature, frame values
constexpr double kBytesPerBeamCell = 64;    // ViewScratch: p, mu, sigma, var, range, flags, cells
constexpr double kBytesPerSample = 2 * 24;  // a Vec3 in the tree and in each plan's copy
constexpr double kBytesPerTriangle = 128;   // indices, source, ~1.5 vertices, Embree BVH

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

std::string bytesText(double b) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024.0 && u < 4) {
    b /= 1024.0;
    ++u;
  }
  std::ostringstream s;
  s.precision(u == 0 ? 6 : 3);
  s << b << " " << units[u];
  return s.str();
}

double segments(double length, double max_edge) {
  return std::max(1.0, std::ceil(length / max_edge - 1e-9));
}

// Triangles MeshBuilder makes for a box of these edges (6 subdivided faces).
double boxTriangles(const Vec3& size, double e) {
  const double a = segments(size.x(), e), b = segments(size.y(), e), c = segments(size.z(), e);
  return 4.0 * (a * b + b * c + a * c);
}

// Triangles MeshBuilder inserts for one heat source (0 for paint and label).
double sourceTriangles(const HeatSourceConfig& s, double e) {
  if (s.mode != HeatSourceConfig::Mode::kInsert) return 0.0;
  const double r = 0.5 * s.size.x();
  switch (s.shape) {
    case HeatSourceConfig::Shape::kBox:
      return boxTriangles(s.size, e);
    case HeatSourceConfig::Shape::kSphere:
      return 2.0 * std::max(4.0, segments(kPi * r, e)) * std::max(8.0, segments(2 * kPi * r, e));
    case HeatSourceConfig::Shape::kCylinder: {
      const double around = std::max(8.0, segments(2 * kPi * r, e));
      return 2.0 * around * segments(s.size.z(), e) + 2.0 * around * segments(r, e) * 2.0;
    }
    default: {
      Posture posture = Posture::kStanding;
      if (s.shape == HeatSourceConfig::Shape::kPersonSitting) posture = Posture::kSitting;
      if (s.shape == HeatSourceConfig::Shape::kPersonLying) posture = Posture::kLying;
      double n = 0.0;
      for (const PartBox& part : personParts(posture)) n += boxTriangles(part.size, e);
      return n;
    }
  }
}

int plannerThreads() { return std::max(1, omp_get_max_threads()); }

// Grid cells over the map's extent, as VoxelMap sizes them (around_start: one cell more per
// axis, wherever the start is).
double gridCells(const MapConfig& c, const Scene& scene) {
  const double margin = std::ceil(c.margin / c.resolution - 1e-9) * c.resolution;
  const Vec3 extent = c.extent == MapExtent::kScene
                          ? Vec3(scene.boundsMax() - scene.boundsMin() +
                                 Vec3::Constant(2.0 * margin + c.resolution))
                      : c.extent == MapExtent::kBox
                          ? Vec3(c.bounds_max - c.bounds_min + Vec3::Constant(c.resolution))
                          : Vec3(c.size + Vec3::Constant(c.resolution));
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::ceil(extent[a] / c.resolution - 1e-9));
  return cells;
}

// Problems that are not memory: counts that would overflow the run's integer counters.
void checkCounts(const ExperimentConfig& c, std::vector<std::string>& problems) {
  const double rate = c.vehicle.physics_rate_hz;
  const double steps = c.run.duration * rate;
  if (!(steps <= kMaxPhysicsSteps)) {
    problems.push_back("key 'run.duration': " + num(c.run.duration) +
                       " s at vehicle.physics_rate_hz " + num(rate) + " Hz is " + num(steps) +
                       " physics steps, more than the " + num(kMaxPhysicsSteps) +
                       " a run may have");
  }
  const auto per = [&](const char* key, double hz, const char* what) {
    const double n = rate / hz;
    if (!(n <= kMaxPhysicsSteps)) {
      problems.push_back(std::string("key '") + key + "': " + num(hz) + " Hz is one " + what +
                         " every " + num(n) + " physics steps; expected at least " +
                         num(rate / kMaxPhysicsSteps) + " Hz");
    }
  };
  per("sensors.tof.rate_hz", c.sensors.tof.rate_hz, "frame");
  per("sensors.thermal.rate_hz", c.sensors.thermal.rate_hz, "frame");
  per("run.trajectory_rate_hz", c.run.trajectory_rate_hz, "trajectory row");
  if (c.run.trajectory_rate_hz > rate) {
    problems.push_back("key 'run.trajectory_rate_hz': " + num(c.run.trajectory_rate_hz) +
                       " Hz, expected at most vehicle.physics_rate_hz (" + num(rate) +
                       " Hz, one row per physics step)");
  }
  for (const auto& [key, cam] :
       {std::pair<const char*, const CameraConfig*>{"sensors.tof", &c.sensors.tof},
        {"sensors.thermal", &c.sensors.thermal}}) {
    const double pixels = static_cast<double>(cam->width) * cam->height;
    if (pixels > kMaxCameraPixels) {
      problems.push_back(std::string("key '") + key + ".width': " + std::to_string(cam->width) +
                         " x " + std::to_string(cam->height) + " = " + num(pixels) +
                         " pixels, more than the " + num(kMaxCameraPixels) + " a camera may have");
    }
  }
}

void checkBudget(const ExperimentConfig& c, const std::vector<ResourceItem>& items,
                 std::vector<std::string>& problems) {
  const double budget = c.map.memory_budget_mb * 1024.0 * 1024.0;
  double total = 0.0;
  const ResourceItem* largest = nullptr;
  for (const ResourceItem& item : items) {
    total += item.bytes;
    if (!largest || item.bytes > largest->bytes) largest = &item;
  }
  if (!largest || total <= budget) return;
  std::string parts;
  for (const ResourceItem& item : items) {
    if (item.bytes < 0.01 * total) continue;
    parts += (parts.empty() ? "" : ", ") + item.what + " " + bytesText(item.bytes);
  }
  problems.push_back("key '" + largest->key + "': the run would allocate about " +
                     bytesText(total) + " (" + parts +
                     "), over map.memory_budget_mb = " + num(c.map.memory_budget_mb) +
                     " MiB; change " + largest->key + " or raise the budget");
}

}  // namespace

std::vector<ResourceItem> estimateResources(const ExperimentConfig& c, const Scene* scene) {
  std::vector<ResourceItem> items;
  const int threads = plannerThreads();

  // Cameras: per-pixel buffers of the simulator and the map update.
  items.push_back(
      {"sensors.tof.width", "ToF image buffers",
       static_cast<double>(c.sensors.tof.width) * c.sensors.tof.height * kBytesPerPixel});
  items.push_back(
      {"sensors.thermal.width", "thermal image buffers",
       static_cast<double>(c.sensors.thermal.width) * c.sensors.thermal.height * kBytesPerPixel});

  // Per-beam scratch of the gain prediction: at most 3 + sqrt(3) L / resolution cells on a
  // beam of length L (ViewGain), per planner thread.
  const auto beamScratch = [&](const CameraConfig& cam) {
    return (5.0 + std::sqrt(3.0) * cam.max_range / c.map.resolution) * kBytesPerBeamCell * threads;
  };
  items.push_back({"sensors.tof.max_range", "ToF per-beam scratch", beamScratch(c.sensors.tof)});
  items.push_back(
      {"sensors.thermal.max_range", "thermal per-beam scratch", beamScratch(c.sensors.thermal)});

  // Lattice feasibility samples: one per sample_spacing along each edge of each start
  // speed's tree (and each plan's copy). An edge's length is estimated from its end state:
  // pi/2 times the largest displacement plus the braking distance.
  const LatticeConfig& l = c.lattice;
  double disp = 0.0;
  for (double x : l.x_values)
    for (double y : l.y_values)
      for (double z : l.z_values) disp = std::max(disp, std::sqrt(x * x + y * y + z * z));
  const double v = l.limits.max_speed;
  const double edge_length = 0.5 * kPi * disp + v * v / l.limits.max_accel;
  const double speeds = static_cast<double>(l.speed_values.size());
  const double end_states = static_cast<double>(l.x_values.size()) * l.y_values.size() *
                            l.z_values.size() * l.yaw_values.size() * speeds;
  double edges = 0.0, layer = 1.0;
  for (int k = 0; k < l.depth; ++k) edges += (layer *= end_states);
  edges = std::min(edges, end_states * l.depth * 64.0) * speeds;  // layers share states
  double max_speed_value = 0.0;
  for (double s : l.speed_values) max_speed_value = std::max(max_speed_value, s);
  const double hover_samples =
      std::ceil(max_speed_value * (l.hover_duration + v / l.limits.max_accel) / l.sample_spacing) +
      1;
  const double samples = edges * (std::ceil(edge_length / l.sample_spacing) + 1) + hover_samples;
  items.push_back(
      {"lattice.sample_spacing", "lattice feasibility samples", samples * kBytesPerSample});

  // Inserted heat-source geometry, subdivided to scene.max_edge. Blamed on the largest
  // source's size if it is bigger than any room, else on the edge length.
  double triangles = 0.0, largest = 0.0;
  std::size_t largest_index = 0;
  for (std::size_t i = 0; i < c.scene.heat_sources.size(); ++i) {
    const double n = sourceTriangles(c.scene.heat_sources[i], c.scene.max_edge);
    triangles += n;
    if (n > largest) largest = n, largest_index = i;
  }
  const bool huge = largest > 0 && c.scene.heat_sources[largest_index].size.maxCoeff() > 100.0;
  items.push_back({huge ? "scene.heat_sources[" + std::to_string(largest_index) + "].size"
                        : std::string("scene.max_edge"),
                   "inserted heat-source triangles", triangles * kBytesPerTriangle});

  if (scene) {
    // The map's storage is allocated as cells are observed (bounded by the budget during
    // the run, VoxelMap); what is known up front is the block table over the whole grid.
    const double cells = gridCells(c.map, *scene);
    items.push_back(
        {"map.resolution", "map grid block table",
         cells / CellBlock::kCells * static_cast<double>(CellBlocks::kTableEntryBytes)});
  }
  return items;
}

void checkConfigResources(const ExperimentConfig& config) {
  std::vector<std::string> problems;
  checkCounts(config, problems);
  if (problems.empty()) checkBudget(config, estimateResources(config, nullptr), problems);
  if (!problems.empty()) throw ConfigError(problems);
}

void checkRunResources(const ExperimentConfig& config, const Scene& scene) {
  std::vector<std::string> problems;
  checkCounts(config, problems);
  if (problems.empty()) checkBudget(config, estimateResources(config, &scene), problems);
  const Vec3& p = config.run.start_position;
  const Vec3 lo = scene.boundsMin(), hi = scene.boundsMax();
  const auto vec = [](const Vec3& x) {
    return "[" + num(x.x()) + ", " + num(x.y()) + ", " + num(x.z()) + "]";
  };
  if (!((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())) {
    problems.push_back("key 'run.start_position': " + vec(p) + " is outside the scene bounds " +
                       vec(lo) + " .. " + vec(hi));
  } else if (!(p.z() >= config.feasibility.z_min && p.z() <= config.feasibility.z_max)) {
    problems.push_back("key 'run.start_position': z = " + num(p.z()) +
                       " m is outside the altitude band feasibility.z_min .. z_max = " +
                       num(config.feasibility.z_min) + " .. " + num(config.feasibility.z_max) +
                       " m");
  }
  if (!problems.empty()) throw ConfigError(problems);
}

}  // namespace mmx
