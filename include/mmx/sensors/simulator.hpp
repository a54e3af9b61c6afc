#pragma once
// Simulated ToF and thermal cameras (Sect. II-A, IV-A): beams cast against the ground-truth
// mesh with Embree from the true pose. Depth: distance to the first hit plus Gaussian noise
// whose sigma grows with range. Thermal: the temperature at the first hit plus Gaussian noise
// that grows with distance. Nothing within [min_range, max_range]: no return (NaN).
#include <cstdint>
#include <vector>

#include "mmx/scene/scene.hpp"
#include "mmx/sensors/camera.hpp"

namespace mmx {

enum class SensorKind { kDepth = 1, kThermal = 2 };

/// Config section `sensors`: both cameras (defaults from Table II) and noise on/off.
struct SensorsConfig {
  CameraConfig tof = CameraConfig::tofDefaults();
  CameraConfig thermal = CameraConfig::thermalDefaults();
  bool noise = true;

  template <class V>
  void visit(V& v) {
    v.section("tof", tof, "time-of-flight depth camera (Table II)");
    v.section("thermal", thermal, "thermal camera (Table II)");
    v.field("noise", noise, "add measurement noise (false: exact ranges and temperatures)");
  }
};

/// One simulated camera. Thread safe: render() is const; its buffers are per thread.
class CameraSimulator {
 public:
  CameraSimulator(const CameraConfig& config, SensorKind kind);

  /// The frame seen from the body pose T_world_body. Noise comes from a stream seeded by
  /// (seed, sensor kind, frame_index) alone, so any frame can be reproduced on its own.
  CameraFrame render(const Scene& scene, const Isometry3& T_world_body, std::int64_t frame_index,
                     double t, std::uint64_t seed, bool add_noise = true) const;

  const CameraConfig& config() const { return config_; }
  const PinholeModel& model() const { return model_; }
  const Isometry3& T_body_cam() const { return T_body_cam_; }
  SensorKind kind() const { return kind_; }
  /// Noise sigma at range r (m for depth, degC for thermal).
  double sigma(double range) const {
    return config_.noise_sigma0 + config_.noise_sigma_per_m * range;
  }

 private:
  CameraConfig config_;
  SensorKind kind_;
  PinholeModel model_;
  Isometry3 T_body_cam_;
  std::vector<Vec3> rays_cam_;
};

}  // namespace mmx
