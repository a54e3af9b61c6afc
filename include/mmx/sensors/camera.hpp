#pragma once
// Pinhole camera models of the paper's two sensors (Table II) and the frames they produce.
// Camera frame is the optical frame: z forward, x right, y down. With the table's rpy
// offset (-1.57, 0, -1.57) it looks along the body's x axis.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"

namespace mmx {

/// One camera's intrinsics, range, mounting and noise (config section `sensors.tof` or
/// `sensors.thermal`).
struct CameraConfig {
  int width = 80;
  int height = 64;
  double fov_x_deg = 69.0;
  double fov_y_deg = 53.0;
  double min_range = 0.04;              // m
  double max_range = 5.0;               // m
  Vec3 offset = Vec3(0.14, 0.1, 0.04);  // body-frame position of the camera (m)
  Vec3 rpy = Vec3(-1.57, 0.0, -1.57);   // body-to-camera rotation (rad), Table II
  double rate_hz = 5.0;
  // Noise: sigma(r) = noise_sigma0 + noise_sigma_per_m * r (depth in m, thermal in degC).
  double noise_sigma0 = 0.005;
  double noise_sigma_per_m = 0.005;

  static CameraConfig tofDefaults() { return CameraConfig{}; }
  static CameraConfig thermalDefaults() {
    CameraConfig c;
    c.width = 40;
    c.height = 30;
    c.fov_x_deg = 43.6;
    c.fov_y_deg = 34.6;
    c.max_range = 2.5;
    c.offset = Vec3(0.14, -0.1, 0.04);
    c.noise_sigma0 = 0.2;
    c.noise_sigma_per_m = 0.2;
    return c;
  }

  template <class V>
  void visit(V& v) {
    v.field("width", width, "image width (pixels)", Range::atLeast(1));
    v.field("height", height, "image height (pixels)", Range::atLeast(1));
    v.field("fov_x_deg", fov_x_deg, "horizontal field of view (deg)", Range::open(0, 180));
    v.field("fov_y_deg", fov_y_deg, "vertical field of view (deg)", Range::open(0, 180));
    v.field("min_range", min_range, "minimum range (m)", Range::nonNegative());
    v.field("max_range", max_range, "maximum range (m)", Range::positive());
    v.field("offset", offset, "camera position in the body frame [x, y, z] (m)");
    v.field("rpy", rpy, "body-to-camera rotation [roll, pitch, yaw] (rad), R = Rz Ry Rx");
    v.field("rate_hz", rate_hz, "frame rate (Hz)", Range::positive());
    v.field("noise_sigma0", noise_sigma0,
            "noise sigma at zero range (m for depth, degC for thermal)", Range::nonNegative());
    v.field("noise_sigma_per_m", noise_sigma_per_m, "growth of the noise sigma per metre of range",
            Range::nonNegative());
    v.check(max_range > min_range, "max_range", "must be greater than min_range");
  }
};

/// Pinhole intrinsics from a field of view: focal lengths fx = (w/2) / tan(fov_x/2), principal
/// point at the image centre. Pixel (u, v) is the square [u, u+1) x [v, v+1); its ray goes
/// through the pixel centre.
struct PinholeModel {
  int width = 0;
  int height = 0;
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;

  PinholeModel() = default;
  PinholeModel(int w, int h, double fov_x_rad, double fov_y_rad)
      : width(w),
        height(h),
        fx(0.5 * w / std::tan(0.5 * fov_x_rad)),
        fy(0.5 * h / std::tan(0.5 * fov_y_rad)),
        cx(0.5 * w),
        cy(0.5 * h) {}

  int numPixels() const { return width * height; }
  /// Unit ray in the camera frame through the centre of pixel (u, v).
  Vec3 ray(int u, int v) const {
    return Vec3((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1.0).normalized();
  }
  /// Pixel hit by a camera-frame point, false if behind the camera or outside the image.
  bool project(const Vec3& p_cam, int& u, int& v) const {
    if (!(p_cam.z() > 0.0)) return false;
    const double uf = fx * p_cam.x() / p_cam.z() + cx;
    const double vf = fy * p_cam.y() / p_cam.z() + cy;
    if (!(uf >= 0.0 && vf >= 0.0 && uf < width && vf < height)) return false;
    u = static_cast<int>(uf);
    v = static_cast<int>(vf);
    return true;
  }
};

/// Camera-frame unit rays of every pixel, row-major (index v * width + u).
inline std::vector<Vec3> pixelRays(const PinholeModel& m) {
  std::vector<Vec3> rays(static_cast<size_t>(m.numPixels()));
  for (int v = 0; v < m.height; ++v)
    for (int u = 0; u < m.width; ++u) rays[static_cast<size_t>(v * m.width + u)] = m.ray(u, v);
  return rays;
}

/// Mounting of a camera on the body.
inline Isometry3 bodyToCamera(const CameraConfig& c) { return poseFromXyzRpy(c.offset, c.rpy); }

inline PinholeModel pinholeFromConfig(const CameraConfig& c) {
  return PinholeModel(c.width, c.height, c.fov_x_deg * kDegToRad, c.fov_y_deg * kDegToRad);
}

/// One image. values[v * width + u]: for the ToF camera the measured range along the pixel's
/// unit ray (m), for the thermal camera the measured temperature (degC); NaN = no return
/// (nothing within [min_range, max_range]).
struct CameraFrame {
  std::int64_t index = 0;  // frame number since the start of the run
  double t = 0.0;          // simulated time (s)
  Isometry3 T_world_cam = Isometry3::Identity();
  PinholeModel model;
  double min_range = 0.0;
  double max_range = 0.0;
  std::vector<float> values;

  static bool isReturn(float v) { return !std::isnan(v); }
};

}  // namespace mmx
