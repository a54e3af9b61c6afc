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

namespace {

// The building's plan (m). Outer walls 0.15 thick inside [0, 20] x [0, 12]; the corridor's
// walls at y [5.0, 5.1] and [6.9, 7.0]; partitions 0.1 thick across the rooms.
constexpr double kBW = 20.0, kBD = 12.0, kBH = 2.8;
constexpr double kOuter = 0.15, kInner = 0.1;
constexpr double kCorridorY0 = 5.1, kCorridorY1 = 6.9;  // corridor interior

// Warm and cool boxes that shape the wall field: radiators, server racks, windows.
struct Influence {
  Vec3 lo, hi;
  double amplitude, decay;  // degC, m
};
const std::vector<Influence>& influences() {
  static const std::vector<Influence> list = {
      {Vec3(2.4, 0.15, 0.15), Vec3(3.6, 0.23, 0.75), 3.0, 0.6},     // radiator, S1
      {Vec3(6.9, 11.77, 0.15), Vec3(8.1, 11.85, 0.75), 3.0, 0.6},   // radiator, N2
      {Vec3(14.1, 9.0, 0.0), Vec3(14.7, 10.8, 2.0), 2.0, 0.8},      // server racks, N3
      {Vec3(2.0, 0.15, 1.0), Vec3(4.0, 0.18, 2.2), -3.0, 0.5},      // window, S1
      {Vec3(15.5, 0.15, 1.0), Vec3(17.5, 0.18, 2.2), -3.0, 0.5},    // window, S3
      {Vec3(6.5, 11.82, 1.0), Vec3(8.5, 11.85, 2.2), -3.0, 0.5},    // window, N2
      {Vec3(16.5, 11.82, 1.0), Vec3(18.5, 11.85, 2.2), -3.0, 0.5},  // window, N4
  };
  return list;
}

// Walls and ceiling: 19 degC at the floor, +1.5 at the ceiling, +0.6 from west to east, and
// the radiators, racks and windows above.
float buildingWallTemperature(const Vec3& p) {
  double t = 19.0 + 1.5 * p.z() / kBH + 0.6 * p.x() / kBW;
  for (const Influence& f : influences())
    t += f.amplitude * std::exp(-distanceToBox(p, f.lo, f.hi) / f.decay);
  return static_cast<float>(t);
}

// A window: cool glass on the inner face of an outer wall (9 degC at the bottom, 11 at the top).
void window(MeshBuilder& b, const Vec3& lo, const Vec3& hi) {
  b.setShade(220, 255);
  aabb(b, lo, hi, [lo, hi](const Vec3& p) {
    return static_cast<float>(9.0 + 2.0 * (p.z() - lo.z()) / (hi.z() - lo.z()));
  });
}

// A radiator against a wall: 45 degC at the bottom to 60 at the top.
void radiator(MeshBuilder& b, const Vec3& lo, const Vec3& hi) {
  b.setShade(230, 230);
  aabb(b, lo, hi, [lo, hi](const Vec3& p) {
    return static_cast<float>(45.0 + 15.0 * (p.z() - lo.z()) / (hi.z() - lo.z()));
  });
}

// A server rack 0.6 deep (x), 0.8 wide, 2.0 tall: cool front (-x of its frame, 26 degC), warm
// exhaust at the back and top (40 degC), the sides in between (32).
void serverRack(MeshBuilder& b, double x, double y, double yaw_deg) {
  b.setShade(30, 30);
  const Isometry3 T = at(x, y, 0.0, yaw_deg);
  partBox(b, T, Vec3(0, 0, 1.0), Vec3(0.6, 0.8, 2.0), [T](const Vec3& p) {
    const Vec3 local = T.inverse() * p;
    if (local.x() < -0.299) return 26.0f;
    if (local.x() > 0.299 || local.z() > 1.999) return 40.0f;
    return 32.0f;
  });
}

}  // namespace

OfficeScene makeBuilding(double max_edge) {
  MeshBuilder b(max_edge);
  OfficeScene out;
  const TemperatureField wall_temp = buildingWallTemperature;
  const double o = kOuter;

  // Shell: one floor and one ceiling over the whole plan, the four outer walls (their outer
  // faces left out: nothing looks at them).
  b.setShade(200, 200);
  floorAndCeiling(b, 0.0, kBW, 0.0, kBD, kBH, wall_temp);
  wall(b, true, 0.0, kBW, 0.0, o, kBH, {}, wall_temp, kHighSide);          // south
  wall(b, true, 0.0, kBW, kBD - o, kBD, kBH, {}, wall_temp, kLowSide);     // north
  wall(b, false, o, kBD - o, 0.0, o, kBH, {}, wall_temp, kHighSide);       // west
  wall(b, false, o, kBD - o, kBW - o, kBW, kBH, {}, wall_temp, kLowSide);  // east

  // Corridor walls with one door per room (door centres along x).
  b.setShade(190, 190);
  wall(b, true, o, kBW - o, kCorridorY0 - kInner, kCorridorY0, kBH,
       {Door{6.0}, Door{8.0}, Door{14.0}}, wall_temp, kBothSides);
  wall(b, true, o, kBW - o, kCorridorY1, kCorridorY1 + kInner, kBH,
       {Door{4.0}, Door{6.0}, Door{11.0}, Door{16.0}}, wall_temp, kBothSides);
  // Partitions: south rooms at x = 7.0 and 13.0 (a door between S2 and S3), north rooms at
  // x = 5.0, 10.0, 15.0.
  const double s_y0 = o, s_y1 = kCorridorY0 - kInner, n_y0 = kCorridorY1 + kInner, n_y1 = kBD - o;
  wall(b, false, s_y0, s_y1, 7.0, 7.1, kBH, {}, wall_temp, kBothSides);
  wall(b, false, s_y0, s_y1, 13.0, 13.1, kBH, {Door{1.2}}, wall_temp, kBothSides);
  for (double x : {5.0, 10.0, 15.0})
    wall(b, false, n_y0, n_y1, x, x + kInner, kBH, {}, wall_temp, kBothSides);

  // Windows and radiators (the wall field above is shaped by the same boxes).
  window(b, Vec3(2.0, 0.15, 1.0), Vec3(4.0, 0.18, 2.2));
  window(b, Vec3(15.5, 0.15, 1.0), Vec3(17.5, 0.18, 2.2));
  window(b, Vec3(6.5, 11.82, 1.0), Vec3(8.5, 11.85, 2.2));
  window(b, Vec3(16.5, 11.82, 1.0), Vec3(18.5, 11.85, 2.2));

  // Sources in the order of their labels below (setSource ids).
  int id = 0;
  b.setSource(id++);
  radiator(b, Vec3(2.4, 0.15, 0.15), Vec3(3.6, 0.23, 0.75));  // S1
  b.setSource(id++);
  radiator(b, Vec3(6.9, 11.77, 0.15), Vec3(8.1, 11.85, 0.75));  // N2
  b.setSource(id++);
  serverRack(b, 14.4, 10.4, 0.0);  // N3, exhaust towards the east wall
  serverRack(b, 14.4, 9.4, 0.0);
  b.setSource(-1);

  // S1 office (x 0.15-7.0, y 0.15-5.0): two desks with screens and chairs, a shelf.
  desk(b, 1.6, 1.0, 0.0);
  screen(b, 1.6, 0.8, -90.0);
  chair(b, 1.6, 1.7, -90.0);
  desk(b, 4.6, 1.0, 0.0);
  screen(b, 4.6, 0.8, -90.0);
  chair(b, 4.9, 1.8, -60.0);
  shelf(b, 0.33, 3.6, 0.0);
  // S2 meeting room (x 7.1-13.0): a long table with four chairs, a shelf.
  table(b, 10.0, 2.6, 0.0, 2.4, 1.0, 0.75, 21.0f);
  chair(b, 9.4, 1.75, 90.0);
  chair(b, 10.6, 1.75, 90.0);
  chair(b, 9.4, 3.45, -90.0);
  chair(b, 10.6, 3.45, -90.0);
  shelf(b, 7.28, 1.5, 0.0);
  // S3 lounge (x 13.1-19.85): a sofa facing west with a low cabinet at its end, a coffee
  // table.
  sofa(b, 17.6, 2.6, 180.0);
  cabinet(b, 17.6, 4.0, 0.0, Vec3(0.9, 0.6, 1.0), constantTemperature(20.5f));
  table(b, 16.3, 2.6, 0.0, 0.6, 1.2, 0.45, 21.0f);
  // N1 storage (x 0.15-5.0, y 7.0-11.85): a row of tall cabinets across the room, a shelf.
  for (double x : {0.55, 1.35, 2.15, 2.95})
    cabinet(b, x, 9.2, 0.0, Vec3(0.8, 0.6, 2.2), constantTemperature(20.0f));
  shelf(b, 4.82, 10.8, 180.0);
  // N2 lab (x 5.1-10.0): a workbench, a stool-like chair, a shelf.
  table(b, 7.5, 9.6, 0.0, 2.0, 0.8, 0.9, 21.0f);
  chair(b, 7.5, 8.8, 90.0);
  shelf(b, 5.28, 8.2, 0.0);
  // N3 server room (x 10.1-15.0): the racks above, a desk with a screen and a chair.
  desk(b, 11.2, 11.3, 0.0);
  screen(b, 11.2, 11.5, 90.0);
  chair(b, 11.2, 10.6, 90.0);
  // N4 rest room (x 15.1-19.85): a bed (a closed box), a wardrobe, a small table.
  cabinet(b, 18.8, 10.7, 0.0, Vec3(2.0, 1.0, 0.5), constantTemperature(21.0f));
  cabinet(b, 15.5, 10.4, 0.0, Vec3(0.6, 1.6, 2.1), constantTemperature(20.0f));
  table(b, 18.8, 8.0, 0.0, 0.8, 0.8, 0.7, 21.0f);

  // People: skin 35-36, clothing 30-31 degC.
  struct Person {
    const char* name;
    Posture posture;
    HeatSourceConfig::Shape shape;
    Vec3 pos;
    double yaw_deg;
    float skin, clothed;
  };
  const std::vector<Person> people = {
      // S1: at the first desk, facing it.
      {"seated_person_office", Posture::kSitting, HeatSourceConfig::Shape::kPersonSitting,
       Vec3(1.6, 1.74, 0.0), -90.0, 36.0f, 31.0f},
      // S2: standing by the window end of the table.
      {"standing_person_meeting", Posture::kStanding, HeatSourceConfig::Shape::kPersonStanding,
       Vec3(12.3, 1.0, 0.0), 150.0, 36.0f, 31.0f},
      // S3: the victim, lying on the floor behind the sofa.
      {"lying_person_lounge", Posture::kLying, HeatSourceConfig::Shape::kPersonLying,
       Vec3(18.6, 1.7, 0.0), 90.0, 35.0f, 30.0f},
      // N1: standing behind the row of cabinets.
      {"standing_person_storage", Posture::kStanding, HeatSourceConfig::Shape::kPersonStanding,
       Vec3(1.2, 11.0, 0.0), -90.0, 36.0f, 31.0f},
      // N4: lying on the bed.
      {"lying_person_rest_room", Posture::kLying, HeatSourceConfig::Shape::kPersonLying,
       Vec3(17.9, 10.7, 0.5), 0.0, 35.0f, 30.0f},
  };
  b.setShade(255, 180);
  for (const Person& p : people) {
    b.setSource(id++);
    b.person(p.posture, at(p.pos.x(), p.pos.y(), p.pos.z(), p.yaw_deg), p.skin, p.clothed);
  }
  b.setSource(-1);

  out.mesh = b.take();
  using Shape = HeatSourceConfig::Shape;
  out.sources.push_back(label("radiator_office", "radiator", Shape::kBox, Vec3(3.0, 0.19, 0.45),
                              0.0, Vec3(1.2, 0.08, 0.6), 52.0, 52.0));
  out.sources.push_back(label("radiator_lab", "radiator", Shape::kBox, Vec3(7.5, 11.81, 0.45), 0.0,
                              Vec3(1.2, 0.08, 0.6), 52.0, 52.0));
  out.sources.push_back(label("server_racks", "machine", Shape::kBox, Vec3(14.4, 9.9, 1.0), 0.0,
                              Vec3(0.6, 1.8, 2.0), 40.0, 40.0));
  for (const Person& p : people)
    out.sources.push_back(
        label(p.name, "person", p.shape, p.pos, p.yaw_deg, Vec3(0.5, 0.5, 0.5), p.skin, p.clothed));
  return out;
}

}  // namespace mmx
