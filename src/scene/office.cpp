#include "mmx/scene/office.hpp"

#include <cmath>

namespace mmx {

namespace {

constexpr double kLengthX = 6.0;
constexpr double kLengthY = 5.0;
constexpr double kHeight = 2.8;

Isometry3 at(double x, double y, double z, double yaw_deg = 0.0) {
  return poseFromXyzYaw(Vec3(x, y, z), yaw_deg * kDegToRad);
}

// Distance from p to an axis-aligned box given by its min and max corners.
double distanceToBox(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.cwiseMax(lo).cwiseMin(hi) - p).norm();
}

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

// A box of the given size centred at c in the frame T (axes along T's).
void partBox(MeshBuilder& b, const Isometry3& T, const Vec3& c, const Vec3& size,
             const TemperatureField& temp) {
  Isometry3 P = T;
  P.translation() = T * c;
  b.box(P, size, temp);
}

void desk(MeshBuilder& b, double x, double y, double yaw_deg) {
  b.setShade(120, 80);
  const Isometry3 T = at(x, y, 0.0, yaw_deg);
  const TemperatureField t = constantTemperature(21.0f);
  partBox(b, T, Vec3(0, 0, 0.74), Vec3(1.4, 0.7, 0.04), t);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      partBox(b, T, Vec3(sx * 0.65, sy * 0.3, 0.36), Vec3(0.05, 0.05, 0.72), t);
}

void screen(MeshBuilder& b, double x, double y, double yaw_deg) {
  // A monitor facing -x of its frame: warm panel, warmer electronics at the back.
  b.setShade(40, 40);
  const Isometry3 T = at(x, y, 0.0, yaw_deg);
  partBox(b, T, Vec3(0, 0, 1.03), Vec3(0.04, 0.56, 0.34), [&](const Vec3& p) {
    const Vec3 local = T.inverse() * p;
    return static_cast<float>(local.x() < 0.0 ? 34.0 : 38.0);
  });
  partBox(b, T, Vec3(0.02, 0, 0.82), Vec3(0.03, 0.06, 0.12), constantTemperature(27.0f));
}

void chair(MeshBuilder& b, double x, double y, double yaw_deg) {
  // Seat at 0.45 m, backrest behind (-x of the chair frame), one column and a star base.
  b.setShade(60, 60);
  const Isometry3 T = at(x, y, 0.0, yaw_deg);
  const TemperatureField t = constantTemperature(21.0f);
  partBox(b, T, Vec3(0, 0, 0.45), Vec3(0.46, 0.46, 0.06), t);
  partBox(b, T, Vec3(-0.23, 0, 0.75), Vec3(0.05, 0.44, 0.5), t);
  Isometry3 column = T;
  column.translation() = T * Vec3(0, 0, 0.06);
  b.cylinder(column, 0.03, 0.36, t);
  for (int k = 0; k < 5; ++k) {
    Isometry3 spoke = T * Eigen::AngleAxisd(2.0 * kPi * k / 5, Vec3::UnitZ());
    spoke.translation() =
        T * (Eigen::AngleAxisd(2.0 * kPi * k / 5, Vec3::UnitZ()) * Vec3(0.15, 0, 0.04));
    b.box(spoke, Vec3(0.30, 0.04, 0.04), t);
  }
}

void shelf(MeshBuilder& b, double x, double y, double yaw_deg) {
  // A bookshelf 1.0 wide, 0.35 deep, 1.9 tall, open at the front (+x of its frame).
  b.setShade(150, 110);
  const Isometry3 T = at(x, y, 0.0, yaw_deg);
  const TemperatureField t = constantTemperature(20.0f);
  const auto part = [&](const Vec3& c, const Vec3& size, const TemperatureField& temp) {
    partBox(b, T, c, size, temp);
  };
  part(Vec3(-0.165, 0, 0.95), Vec3(0.02, 1.0, 1.9), t);  // back panel
  part(Vec3(0, 0.49, 0.95), Vec3(0.35, 0.02, 1.9), t);   // sides
  part(Vec3(0, -0.49, 0.95), Vec3(0.35, 0.02, 1.9), t);
  for (int k = 0; k < 5; ++k) part(Vec3(0, 0, 0.02 + k * 0.46), Vec3(0.35, 0.96, 0.03), t);
  // Rows of books, a little warmer on the upper shelves (stratification).
  for (int k = 0; k < 4; ++k) {
    const double z = 0.035 + k * 0.46;
    for (int j = 0; j < 6; ++j) {
      const double h = 0.22 + 0.03 * ((j * 7 + k * 3) % 4);
      part(Vec3(-0.02, -0.38 + j * 0.15, z + 0.5 * h), Vec3(0.24, 0.12, h),
           constantTemperature(static_cast<float>(20.0 + 0.4 * k)));
    }
  }
}

HeatSourceConfig label(const std::string& name, const std::string& kind,
                       HeatSourceConfig::Shape shape, const Vec3& position, double yaw_deg,
                       const Vec3& size, double temperature, double clothed) {
  HeatSourceConfig s;
  s.name = name;
  s.kind = kind;
  s.shape = shape;
  s.mode = HeatSourceConfig::Mode::kLabel;
  s.position = position;
  s.yaw_deg = yaw_deg;
  s.size = size;
  s.temperature = temperature;
  s.clothed_temperature = clothed;
  s.falloff = 0.03;
  return s;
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
