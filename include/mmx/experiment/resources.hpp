#pragma once
// Up-front bounds of a run: every large allocation the run will make, computed from the
// resolved config (and the loaded scene), checked before anything is allocated, so that a
// config asking for too much is refused with the key named (exit 2) instead of ending in
// bad_alloc, an out-of-memory kill or a run that does nothing and says "complete".
#include <cstdint>
#include <string>
#include <vector>

#include "mmx/experiment/config.hpp"

namespace mmx {

/// Limits that are not config keys (README "Exit codes and limits").
constexpr double kMaxPhysicsSteps = 1e10;                // run.duration x vehicle.physics_rate_hz
constexpr double kMaxCameraPixels = 16.0 * 1024 * 1024;  // width x height of one camera

/// One large allocation of a run and the key that sizes it.
struct ResourceItem {
  std::string key;   // dotted config key that drives it, e.g. "lattice.sample_spacing"
  std::string what;  // e.g. "lattice feasibility samples"
  double bytes = 0;  // estimate (upper bound where the exact size needs the run itself)
};

/// The large allocations of a run from its config; with a scene also the map grid and what
/// is sized per cell. Sizes are computed in double, so that no request overflows.
std::vector<ResourceItem> estimateResources(const ExperimentConfig& config,
                                            const class Scene* scene = nullptr);

/// Checks what the config alone decides (before the scene loads): step counts, camera pixel
/// counts, per-beam scratch, lattice samples, inserted heat-source triangles, and their sum
/// against map.memory_budget_mb. Throws ConfigError, one problem per line, the key named.
void checkConfigResources(const ExperimentConfig& config);

/// checkConfigResources plus what needs the scene: the map grid within the budget, the
/// start position inside the scene bounds and within feasibility.z_min..z_max.
void checkRunResources(const ExperimentConfig& config, const class Scene& scene);

}  // namespace mmx
