#include "mmx/scene/office.hpp"

#include <cmath>

#include "mmx/scene/furniture.hpp"

namespace mmx {

using namespace furniture;

namespace {

constexpr double kLengthX = 6.0;
constexpr double kLengthY = 5.0;
constexpr double kHeight = 2.8;

// Wall surfaces: mild stratification (warmer up high), warmed near the radiator, cooled near
// the window, so that the thermal map has structure everywhere and not just at the sources.
float wallTemperature(const Vec3& p) {
  const Vec3 radiator_lo(2.0, 4.9, 0.15), radiator_hi(3.2, 5.0, 0.75);
  const Vec3 window_lo(5.95, 1.5, 1.0), window_hi(6.0, 3.5, 2.2);
  const double strat = 1.5 * p.z() / kHeight;
  const double warm = 3.0 * std::exp(-distanceToBox(p, radiator_lo, radiator_hi) / 0.6);
  const double cool = 3.5 * std::exp(-distanceToBox(p, window_lo, window_hi) / 0.5);
  return static_cast<float>(19.0 + strat + warm - cool);
}

}  // namespace

OfficeScene makeOffice(double max_edge) {
  MeshBuilder b(max_edge);
  OfficeScene out;

  // Room shell: floor, ceiling and walls, normals inward.
  b.setShade(200, 200);
  b.box(
      at(0.5 * kLengthX, 0.5 * kLengthY, 0.5 * kHeight), Vec3(kLengthX, kLengthY, kHeight),
      [](const Vec3& p) {
        if (p.z() < 1e-6) return static_cast<float>(wallTemperature(p) - 1.0);  // floor
        return wallTemperature(p);
      },
      0x3F, true);

  // Window in the east wall (cool glass, colder at the bottom), radiator on the north wall.
  b.setShade(220, 255);
  b.box(at(5.985, 2.5, 1.6), Vec3(0.03, 2.0, 1.2),
        [](const Vec3& p) { return static_cast<float>(9.0 + 2.0 * (p.z() - 1.0) / 1.2); });
  b.setShade(230, 230);
  b.box(at(2.6, 4.94, 0.45), Vec3(1.2, 0.08, 0.6),
        [](const Vec3& p) { return static_cast<float>(45.0 + 15.0 * (p.z() - 0.15) / 0.6); });

  // Two desks with screens and chairs, a shelf on the west wall.
  desk(b, 1.6, 0.55, 0.0);
  screen(b, 1.6, 0.35, -90.0);
  desk(b, 4.2, 4.0, 0.0);
  screen(b, 4.2, 4.25, 90.0);
  chair(b, 1.6, 1.25, -90.0);
  chair(b, 4.6, 3.2, 60.0);
  shelf(b, 0.2, 3.2, 0.0);

  // People: one seated at the first desk, facing it (-y), one lying on the floor.
  const Vec3 seated_pos(1.6, 1.29, 0.0);
  const double seated_yaw = -90.0;
  b.setShade(255, 180);
  b.setSource(0);
  b.person(Posture::kSitting, at(seated_pos.x(), seated_pos.y(), 0.0, seated_yaw), 36.0f, 31.0f);
  const Vec3 lying_pos(2.6, 2.4, 0.0);
  const double lying_yaw = 25.0;
  b.setSource(1);
  b.person(Posture::kLying, at(lying_pos.x(), lying_pos.y(), 0.0, lying_yaw), 35.0f, 30.0f);
  b.setSource(-1);

  out.mesh = b.take();
  // Labels for the metrics (the geometry above is already in the mesh). Sources 0 and 1
  // match the triangles' ids set with setSource; the others are found by volume.
  out.sources.push_back(label("seated_person", "person", HeatSourceConfig::Shape::kPersonSitting,
                              seated_pos, seated_yaw, Vec3(0.5, 0.5, 0.5), 36.0, 31.0));
  out.sources.push_back(label("lying_person", "person", HeatSourceConfig::Shape::kPersonLying,
                              lying_pos, lying_yaw, Vec3(0.5, 0.5, 0.5), 35.0, 30.0));
  out.sources.push_back(label("radiator", "radiator", HeatSourceConfig::Shape::kBox,
                              Vec3(2.6, 4.94, 0.45), 0.0, Vec3(1.2, 0.08, 0.6), 52.0, 52.0));
  out.sources.push_back(label("screen_1", "screen", HeatSourceConfig::Shape::kBox,
                              Vec3(1.6, 0.35, 1.03), -90.0, Vec3(0.04, 0.56, 0.34), 34.0, 34.0));
  out.sources.push_back(label("screen_2", "screen", HeatSourceConfig::Shape::kBox,
                              Vec3(4.2, 4.25, 1.03), 90.0, Vec3(0.04, 0.56, 0.34), 34.0, 34.0));
  return out;
}

}  // namespace mmx
