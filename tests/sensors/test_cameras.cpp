// Simulated cameras against analytic answers (Table II intrinsics and extrinsics).
#include <gtest/gtest.h>

#include <cmath>

#include "mmx/scene/scene.hpp"
#include "mmx/sensors/simulator.hpp"

namespace mmx {
namespace {

constexpr double kLo[3] = {0.0, 0.0, 0.0};
constexpr double kHi[3] = {4.0, 3.0, 2.5};

// The closed room [0,4] x [0,3] x [0,2.5]; a hot patch painted at 42 degC on the wall x = 4.
Scene boxRoom() {
  MeshBuilder b(0.1);
  b.box(
      poseFromXyzYaw(Vec3(2.0, 1.5, 1.25), 0.0), Vec3(4.0, 3.0, 2.5),
      [](const Vec3& p) {
        const bool patch =
            p.x() > 3.99 && std::abs(p.y() - 1.5) <= 0.5 && std::abs(p.z() - 1.2) <= 0.5;
        return patch ? 42.0f : 20.0f;
      },
      0x3F, true);
  return Scene(b.take());
}

// Distance from o along unit d to the inside of the room's walls.
double exitDistance(const Vec3& o, const Vec3& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0) t = std::min(t, (kHi[i] - o[i]) / d[i]);
    if (d[i] < 0) t = std::min(t, (kLo[i] - o[i]) / d[i]);
  }
  return t;
}

// The table's rotation written out by hand: R = Rz(yaw) Ry(pitch) Rx(roll).
Mat3 tableRotation(double roll, double pitch, double yaw) {
  Mat3 rx, ry, rz;
  rx << 1, 0, 0, 0, std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll);
  ry << std::cos(pitch), 0, std::sin(pitch), 0, 1, 0, -std::sin(pitch), 0, std::cos(pitch);
  rz << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
  return rz * ry * rx;
}

class CameraInRoom : public ::testing::TestWithParam<double> {};

TEST_P(CameraInRoom, EveryToFPixelMatchesTheAnalyticRange) {
  const Scene scene = boxRoom();
  const CameraSimulator tof(CameraConfig::tofDefaults(), SensorKind::kDepth);
  const Isometry3 T_world_body = poseFromXyzYaw(Vec3(1.7, 1.4, 1.1), GetParam() * kDegToRad);
  const CameraFrame f = tof.render(scene, T_world_body, 0, 0.0, 7, /*add_noise=*/false);
  ASSERT_EQ(f.values.size(), 80u * 64u);
  const Vec3 o = f.T_world_cam.translation();
  int returns = 0;
  for (int v = 0; v < 64; ++v) {
    for (int u = 0; u < 80; ++u) {
      const Vec3 d = f.T_world_cam.linear() * f.model.ray(u, v);
      const double expected = exitDistance(o, d);
      const float got = f.values[static_cast<std::size_t>(v * 80 + u)];
      if (expected > 5.0) {
        EXPECT_TRUE(std::isnan(got)) << u << "," << v;  // beyond range: no return
      } else {
        ++returns;
        EXPECT_NEAR(got, expected, 1e-4) << "pixel " << u << "," << v;
      }
    }
  }
  EXPECT_GT(returns, 1000);
}

INSTANTIATE_TEST_SUITE_P(Headings, CameraInRoom, ::testing::Values(0.0, 37.0, 90.0, 200.0));

TEST(Cameras, ThermalPixelOfAPaintedPatchReturnsItsTemperature) {
  const Scene scene = boxRoom();
  const CameraSimulator thermal(CameraConfig::thermalDefaults(), SensorKind::kThermal);
  // 2 m from the hot wall, facing it: the central pixels see the patch (42), the corners the
  // wall around it (20); pixels beyond 2.5 m give no return.
  const CameraFrame f =
      thermal.render(scene, poseFromXyzYaw(Vec3(2.0, 1.6, 1.16), 0.0), 0, 0.0, 1, false);
  const Vec3 p = f.T_world_cam.translation();
  EXPECT_NEAR(f.values[15 * 40 + 20], 42.0f, 1e-4);
  EXPECT_NEAR(f.values[15 * 40 + 19], 42.0f, 1e-4);
  EXPECT_NEAR(f.values[0], 20.0f, 1e-4);
  for (int i = 0; i < 1200; ++i) {
    const Vec3 d = f.T_world_cam.linear() * f.model.ray(i % 40, i / 40);
    if (exitDistance(p, d) > 2.5) {
      EXPECT_TRUE(std::isnan(f.values[static_cast<std::size_t>(i)]));
    }
  }
}

TEST(Cameras, ExtrinsicOffsetsMoveTheHitPointsAsTheTableSays) {
  const Scene scene = boxRoom();
  const CameraConfig tof_cfg = CameraConfig::tofDefaults();
  const CameraConfig th_cfg = CameraConfig::thermalDefaults();
  EXPECT_EQ(tof_cfg.offset, Vec3(0.14, 0.1, 0.04));
  EXPECT_EQ(th_cfg.offset, Vec3(0.14, -0.1, 0.04));
  EXPECT_EQ(tof_cfg.rpy, Vec3(-1.57, 0.0, -1.57));
  const CameraSimulator tof(tof_cfg, SensorKind::kDepth);
  const CameraSimulator thermal(th_cfg, SensorKind::kThermal);
  const Isometry3 T_world_body = poseFromXyzYaw(Vec3(2.0, 1.5, 1.2), 0.0);
  const Mat3 R = tableRotation(-1.57, 0.0, -1.57);
  // The optical axis (z) of both cameras points nearly along the body's x axis.
  EXPECT_NEAR((R * Vec3::UnitZ() - Vec3::UnitX()).norm(), 0.0, 2e-3);
  EXPECT_NEAR((tof.T_body_cam().linear() - R).norm(), 0.0, 1e-12);
  for (const CameraSimulator* cam : {&tof, &thermal}) {
    const CameraFrame f = cam->render(scene, T_world_body, 0, 0.0, 1, false);
    EXPECT_NEAR((f.T_world_cam.translation() - T_world_body * cam->config().offset).norm(), 0.0,
                1e-12);
    EXPECT_NEAR((f.T_world_cam.linear() - T_world_body.linear() * R).norm(), 0.0, 1e-12);
  }
  // ToF returns: offset + range * ray lands on the wall x = 4 (2 m ahead of the body).
  const CameraFrame f = tof.render(scene, T_world_body, 0, 0.0, 1, false);
  for (int px : {0, 79, 32 * 80 + 40, 63 * 80}) {
    const Vec3 d_body = R * tof.model().ray(px % 80, px / 80);
    const Vec3 o_body = tof_cfg.offset;
    const double t = (2.0 - o_body.x()) / d_body.x();
    const Vec3 expected = T_world_body * (o_body + t * d_body);
    const float range = f.values[static_cast<std::size_t>(px)];
    const Vec3 got = f.T_world_cam * (tof.model().ray(px % 80, px / 80) * range);
    EXPECT_NEAR((got - expected).norm(), 0.0, 2e-4) << "pixel " << px;
    EXPECT_NEAR(got.x(), 4.0, 2e-4);
  }
  // The two cameras' parallel central rays hit the wall 0.2 m apart in y, as the offsets.
  const RayHit a = scene.intersect(T_world_body * tof_cfg.offset, R * Vec3::UnitZ(), 0, 10);
  const RayHit b = scene.intersect(T_world_body * th_cfg.offset, R * Vec3::UnitZ(), 0, 10);
  EXPECT_NEAR((a.point - b.point - Vec3(0, 0.2, 0)).norm(), 0.0, 1e-5);
}

TEST(Cameras, FieldOfViewCornerRaysPointWhereTheIntrinsicsSay) {
  for (const CameraConfig& c : {CameraConfig::tofDefaults(), CameraConfig::thermalDefaults()}) {
    const PinholeModel m = pinholeFromConfig(c);
    // The outer edges of the image plane lie at +-fov/2.
    EXPECT_NEAR(std::atan((0.0 - m.cx) / m.fx), -0.5 * c.fov_x_deg * kDegToRad, 1e-12);
    EXPECT_NEAR(std::atan((m.width - m.cx) / m.fx), 0.5 * c.fov_x_deg * kDegToRad, 1e-12);
    EXPECT_NEAR(std::atan((m.height - m.cy) / m.fy), 0.5 * c.fov_y_deg * kDegToRad, 1e-12);
    // Corner pixel centres: half a pixel inside the corners.
    const Vec3 r = m.ray(0, 0);
    EXPECT_NEAR(r.x() / r.z(), -std::tan(0.5 * c.fov_x_deg * kDegToRad) * (1.0 - 1.0 / m.width),
                1e-12);
    EXPECT_NEAR(r.y() / r.z(), -std::tan(0.5 * c.fov_y_deg * kDegToRad) * (1.0 - 1.0 / m.height),
                1e-12);
    // Projection inverts the rays exactly.
    for (int v = 0; v < m.height; ++v) {
      for (int u = 0; u < m.width; ++u) {
        int pu = -1, pv = -1;
        ASSERT_TRUE(m.project(m.ray(u, v) * 2.0, pu, pv));
        EXPECT_EQ(pu, u);
        EXPECT_EQ(pv, v);
      }
    }
  }
}

TEST(Cameras, NoiseIsReproduciblePerFrameAndHasTheConfiguredSigma) {
  const Scene scene = boxRoom();
  CameraConfig cfg = CameraConfig::tofDefaults();
  cfg.noise_sigma0 = 0.01;
  cfg.noise_sigma_per_m = 0.02;
  const CameraSimulator tof(cfg, SensorKind::kDepth);
  const Isometry3 T = poseFromXyzYaw(Vec3(1.0, 1.5, 1.2), 0.0);
  const CameraFrame exact = tof.render(scene, T, 5, 1.0, 42, false);
  const CameraFrame a = tof.render(scene, T, 5, 1.0, 42, true);
  const CameraFrame b = tof.render(scene, T, 5, 1.0, 42, true);
  const CameraFrame c = tof.render(scene, T, 6, 1.2, 42, true);
  EXPECT_EQ(a.values, b.values);  // same seed and frame: identical
  EXPECT_NE(a.values, c.values);  // another frame: other noise
  // Normalised residuals are standard normal: mean ~ 0, variance ~ 1.
  double sum = 0, sum2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (std::isnan(exact.values[i]) || exact.values[i] > 4.5) continue;
    const double z = (a.values[i] - exact.values[i]) / tof.sigma(exact.values[i]);
    sum += z;
    sum2 += z * z;
    ++n;
  }
  ASSERT_GT(n, 3000);
  EXPECT_NEAR(sum / n, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 0.08);
}

}  // namespace
}  // namespace mmx
