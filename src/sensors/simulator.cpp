#include "mmx/sensors/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mmx/common/random.hpp"

namespace mmx {

namespace {

// Per-thread buffers of render(), kept across frames: no allocation per frame.
struct RenderScratch {
  std::vector<Vec3> dirs;
  std::vector<float> distance, temperature;
  std::vector<double> uniforms;  // two per pixel, for the noise
};

RenderScratch& renderScratch() {
  thread_local RenderScratch scratch;
  return scratch;
}

}  // namespace

CameraSimulator::CameraSimulator(const CameraConfig& config, SensorKind kind)
    : config_(config),
      kind_(kind),
      model_(pinholeFromConfig(config)),
      T_body_cam_(bodyToCamera(config)),
      rays_cam_(pixelRays(model_)) {}

CameraFrame CameraSimulator::render(const Scene& scene, const Isometry3& T_world_body,
                                    std::int64_t frame_index, double t, std::uint64_t seed,
                                    bool add_noise) const {
  CameraFrame frame;
  frame.index = frame_index;
  frame.t = t;
  frame.T_world_cam = T_world_body * T_body_cam_;
  frame.model = model_;
  frame.min_range = config_.min_range;
  frame.max_range = config_.max_range;
  const int n = model_.numPixels();
  const auto nn = static_cast<std::size_t>(n);
  frame.values.resize(nn);

  // Rays into the world; cast from t = 0 so that a surface closer than min_range occludes
  // (and gives no return) instead of being seen through.
  const Mat3 R = frame.T_world_cam.linear();
  const Vec3 origin = frame.T_world_cam.translation();
  RenderScratch& sc = renderScratch();
  sc.dirs.resize(nn);
  sc.distance.resize(nn);
  sc.temperature.resize(nn);
  for (std::size_t i = 0; i < nn; ++i) sc.dirs[i] = R * rays_cam_[i];
  scene.intersectMany(origin, sc.dirs.data(), n, 0.0, config_.max_range, sc.distance.data(),
                      kind_ == SensorKind::kThermal ? sc.temperature.data() : nullptr);
  const std::vector<float>& distance = sc.distance;
  const std::vector<float>& temperature = sc.temperature;

  // Noise in pixel order from the frame's own stream: the same numbers for any thread count.
  // The uniforms are drawn in order, one pair for every pixel (so pixels keep their numbers);
  // the transform to a normal deviate (a log, a root and a cosine) runs in parallel.
  Rng rng(
      streamSeed(seed, static_cast<std::uint64_t>(kind_), static_cast<std::uint64_t>(frame_index)));
  sc.uniforms.resize(2 * nn);
  for (std::size_t i = 0; i < nn; ++i) rng.normalUniforms(&sc.uniforms[2 * i]);
  const double* const u = sc.uniforms.data();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int n_px = static_cast<int>(nn);
#pragma omp parallel for schedule(dynamic, 512) if (n_px >= 4096)
  for (int px = 0; px < n_px; ++px) {
    const std::size_t i = static_cast<std::size_t>(px);
    const float d = distance[i];
    const double noise = Rng::boxMuller(u[2 * i], u[2 * i + 1]);
    if (std::isnan(d) || d < config_.min_range) {
      frame.values[i] = nan;
      continue;
    }
    const double s = add_noise ? sigma(d) * noise : 0.0;
    if (kind_ == SensorKind::kDepth) {
      // Depth noise cannot push a return outside the sensor's range.
      frame.values[i] = static_cast<float>(std::clamp(d + s, config_.min_range, config_.max_range));
    } else {
      frame.values[i] = static_cast<float>(temperature[i] + s);
    }
  }
  return frame;
}

}  // namespace mmx
