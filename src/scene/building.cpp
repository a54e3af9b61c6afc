#include "mmx/scene/building.hpp"

#include <cmath>

#include "mmx/scene/furniture.hpp"

namespace mmx {

using namespace furniture;

namespace {

// Floor (normal up) and ceiling (normal down) over [x0, x1] x [y0, y1]; the floor is 1 degC
// cooler than the walls' field.
void floorAndCeiling(MeshBuilder& b, double x0, double x1, double y0, double y1, double height,
                     const TemperatureField& wall_temp) {
  const TemperatureField floor_temp = [&wall_temp](const Vec3& p) { return wall_temp(p) - 1.0f; };
  b.quad(Vec3(x0, y0, 0.0), Vec3(x1 - x0, 0, 0), Vec3(0, y1 - y0, 0), floor_temp);
  b.quad(Vec3(x0, y0, height), Vec3(0, y1 - y0, 0), Vec3(x1 - x0, 0, 0), wall_temp);
}

// The long sides of a wall() to draw: bit 0 the low-coordinate side, bit 1 the high one.
constexpr unsigned kLowSide = 0x1, kHighSide = 0x2, kBothSides = 0x3;

}  // namespace

OfficeScene makeTwoRooms(double max_edge) {
  constexpr double kH = 2.6, kT = 0.1;  // height, wall thickness
  MeshBuilder b(max_edge);
  OfficeScene out;
  const TemperatureField wall_temp = [](const Vec3& p) {
    return static_cast<float>(19.0 + 1.5 * p.z() / kH + 0.5 * p.x() / 12.4);
  };
  const std::vector<Door> door = {Door{2.1}};

  b.setShade(200, 200);
  floorAndCeiling(b, 0.0, 4.2, 0.0, 4.2, kH, wall_temp);   // room 1
  floorAndCeiling(b, 4.2, 8.2, 1.3, 2.9, kH, wall_temp);   // corridor
  floorAndCeiling(b, 8.2, 12.4, 0.0, 4.2, kH, wall_temp);  // room 2
  // Room 1: outer walls drawn on their inner side only, the east wall (door 1) on both.
  wall(b, true, 0.0, 4.2, 0.0, kT, kH, {}, wall_temp, kHighSide);
  wall(b, true, 0.0, 4.2, 4.2 - kT, 4.2, kH, {}, wall_temp, kLowSide);
  wall(b, false, kT, 4.2 - kT, 0.0, kT, kH, {}, wall_temp, kHighSide);
  wall(b, false, kT, 4.2 - kT, 4.1, 4.2, kH, door, wall_temp, kBothSides);
  // Corridor.
  wall(b, true, 4.2, 8.2, 1.3, 1.4, kH, {}, wall_temp, kHighSide);
  wall(b, true, 4.2, 8.2, 2.8, 2.9, kH, {}, wall_temp, kLowSide);
  // Room 2: the west wall (door 2) on both sides.
  wall(b, false, kT, 4.2 - kT, 8.2, 8.3, kH, door, wall_temp, kBothSides);
  wall(b, true, 8.2, 12.4, 0.0, kT, kH, {}, wall_temp, kHighSide);
  wall(b, true, 8.2, 12.4, 4.2 - kT, 4.2, kH, {}, wall_temp, kLowSide);
  wall(b, false, kT, 4.2 - kT, 12.3, 12.4, kH, {}, wall_temp, kLowSide);

  // A little furniture: a desk, a chair and a shelf in room 1; a table and a shelf in room 2.
  desk(b, 1.2, 3.6, 0.0);
  chair(b, 1.2, 2.95, 90.0);
  shelf(b, 0.3, 1.0, 0.0);
  table(b, 10.8, 1.2, 0.0, 1.2, 0.8, 0.75, 21.0f);
  shelf(b, 12.12, 3.0, 180.0);

  // The person, beside door 2 where no line through both doors reaches.
  const Vec3 person_pos(9.0, 3.5, 0.0);
  const double person_yaw = -90.0;
  b.setShade(255, 180);
  b.setSource(0);
  b.person(Posture::kStanding, at(person_pos.x(), person_pos.y(), 0.0, person_yaw), 36.0f, 31.0f);
  b.setSource(-1);

  out.mesh = b.take();
  out.sources.push_back(label("standing_person", "person", HeatSourceConfig::Shape::kPersonStanding,
                              person_pos, person_yaw, Vec3(0.5, 0.5, 0.5), 36.0, 31.0));
  return out;
}

}  // namespace mmx
