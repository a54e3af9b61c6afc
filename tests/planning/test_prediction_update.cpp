// Prediction equals update: the thermal gain the planner predicts for a view is the drop of
// the map's thermal entropy when that view's thermal frame is integrated. The map fuses all
// pixels landing on one cell in a frame into one update (voxel_map.cpp, updateThermal), so
// the planner must credit one observation per cell (planner.thermal_pixels: per_cell).
//
// World: a flat wall facing the vehicle at distance d in an analytic room, its cells made known
// occupied by ToF frames first (no thermal yet), then one thermal frame at the same pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "map/analytic_world.hpp"
#include "mmx/map/voxel_map.hpp"
#include "mmx/planning/planner.hpp"

namespace mmx {
namespace {

using testing_world::Box;
using testing_world::Camera;
using testing_world::render;
using testing_world::World;

struct Outcome {
  double predicted = 0.0;  // planner, mi_mi thermal term of the view (bits)
  double realised = 0.0;   // map, thermal entropy drop of integrating the view (bits)
};

Outcome predictAndIntegrate(double distance, ThermalPixels pixels) {
  // A room whose +x wall stands `distance` in front of the thermal camera.
  World w;
  const Vec3 body(1.0, 3.0, 1.5);
  const CameraConfig tof_cfg = CameraConfig::tofDefaults();
  const CameraConfig th_cfg = CameraConfig::thermalDefaults();
  const double cam_x = body.x() + th_cfg.offset.x();
  w.room = {Vec3(0, 0, 0), Vec3(cam_x + distance, 6, 3)};
  w.temperature = [](const Vec3& p) { return static_cast<float>(20.0 + p.y()); };

  MapConfig mc;
  mc.thermal_association = ThermalAssociation::kFirstOccupied;  // what mi_mi predicts
  mc.no_return = NoReturn::kIgnore;
  VoxelMap map(mc, w.room.lo, w.room.hi);
  const Isometry3 T_world_body = poseFromXyzYaw(body, 0.0);
  const Camera tof(tof_cfg), th(th_cfg);
  const Isometry3 T_tof = T_world_body * bodyToCamera(tof_cfg);
  const Isometry3 T_th = T_world_body * bodyToCamera(th_cfg);
  // Depth only, until the wall's cells are near-certainly occupied.
  for (int k = 0; k < 4; ++k) map.integrate(render(w, tof, T_tof, false), nullptr);

  PlannerConfig pc;
  pc.strategy = Strategy::kMiMi;
  pc.thermal_pixels = pixels;
  const Planner planner(pc, tof_cfg, th_cfg, mc);
  ViewScratch scratch;
  Outcome out;
  out.predicted = planner.viewGain().score(planner.mapView(map), T_world_body, scratch).thermal_mi;

  // The same view's thermal frame, with an empty depth frame (nothing else changes).
  CameraFrame no_depth = render(w, tof, T_tof, false);
  std::fill(no_depth.values.begin(), no_depth.values.end(),
            std::numeric_limits<float>::quiet_NaN());
  const CameraFrame heat = render(w, th, T_th, true);
  const double before = map.thermalEntropy();
  map.integrate(no_depth, &heat);
  out.realised = before - map.thermalEntropy();
  return out;
}

class PredictionEqualsUpdate : public ::testing::TestWithParam<double> {};

TEST_P(PredictionEqualsUpdate, PerCellCreditMatchesTheMapsThermalEntropyDrop) {
  const double d = GetParam();
  const Outcome per_cell = predictAndIntegrate(d, ThermalPixels::kPerCell);
  ASSERT_GT(per_cell.realised, 0.0);
  // The planner samples every 8th pixel per axis and estimates the distinct cells from the
  // pixel footprint, so agreement is to the sampling, not exact.
  EXPECT_GT(per_cell.predicted / per_cell.realised, 0.8) << "d = " << d;
  EXPECT_LT(per_cell.predicted / per_cell.realised, 1.25) << "d = " << d;
}

TEST_P(PredictionEqualsUpdate, PerPixelCreditOvercountsAtShortRange) {
  const double d = GetParam();
  const Outcome per_pixel = predictAndIntegrate(d, ThermalPixels::kPerPixel);
  ASSERT_GT(per_pixel.realised, 0.0);
  // Pixels per cell face: res^2 / (d^2 omega), about 26 at 1 m and 4 at 2.5 m.
  if (d <= 1.5) {
    EXPECT_GT(per_pixel.predicted / per_pixel.realised, 5.0) << "d = " << d;
  }
  EXPECT_GT(per_pixel.predicted / per_pixel.realised, 2.0) << "d = " << d;
}

INSTANTIATE_TEST_SUITE_P(Distances, PredictionEqualsUpdate, ::testing::Values(0.8, 1.2, 1.8, 2.3));

}  // namespace
}  // namespace mmx
