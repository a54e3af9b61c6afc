#include "mmx/scene/furniture.hpp"

#include <algorithm>
#include <cmath>

namespace mmx::furniture {

Isometry3 at(double x, double y, double z, double yaw_deg) {
  return poseFromXyzYaw(Vec3(x, y, z), yaw_deg * kDegToRad);
}

// Distance from p to an axis-aligned box given by its min and max corners.
double distanceToBox(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.cwiseMax(lo).cwiseMin(hi) - p).norm();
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

void aabb(MeshBuilder& b, const Vec3& lo, const Vec3& hi, const TemperatureField& temp,
          unsigned faces) {
  b.box(at(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.5 * (lo.z() + hi.z())), hi - lo,
        temp, faces);
}

void table(MeshBuilder& b, double x, double y, double yaw_deg, double length, double width,
           double height, float temp) {
  b.setShade(130, 90);
  const Isometry3 T = at(x, y, 0.0, yaw_deg);
  const TemperatureField t = constantTemperature(temp);
  partBox(b, T, Vec3(0, 0, height - 0.02), Vec3(length, width, 0.04), t);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      partBox(b, T,
              Vec3(sx * (0.5 * length - 0.06), sy * (0.5 * width - 0.06), 0.5 * height - 0.02),
              Vec3(0.05, 0.05, height - 0.04), t);
}

void sofa(MeshBuilder& b, double x, double y, double yaw_deg) {
  // Base and cushions, a backrest at -x and two armrests at the ends (+-y).
  b.setShade(90, 60);
  const Isometry3 T = at(x, y, 0.0, yaw_deg);
  const TemperatureField t = constantTemperature(21.0f);
  partBox(b, T, Vec3(0.05, 0, 0.21), Vec3(0.8, 1.8, 0.42), t);
  partBox(b, T, Vec3(-0.35, 0, 0.6), Vec3(0.2, 2.0, 0.36), t);
  partBox(b, T, Vec3(0.05, 0.95, 0.3), Vec3(0.8, 0.1, 0.6), t);
  partBox(b, T, Vec3(0.05, -0.95, 0.3), Vec3(0.8, 0.1, 0.6), t);
}

void cabinet(MeshBuilder& b, double x, double y, double yaw_deg, const Vec3& size,
             const TemperatureField& temp) {
  b.setShade(110, 110);
  partBox(b, at(x, y, 0.0, yaw_deg), Vec3(0, 0, 0.5 * size.z()), size, temp);
}

void wall(MeshBuilder& b, bool along_x, double s0, double s1, double c0, double c1, double height,
          const std::vector<Door>& doors, const TemperatureField& temp, unsigned sides) {
  // Box face bits (-x, +x, -y, +y, -z, +z): the ends along the wall, the long sides across it.
  const unsigned end_bits = along_x ? 0x3u : 0xCu;
  const unsigned side_bits =
      along_x ? ((sides & 1u) << 2 | (sides & 2u) << 2) : ((sides & 1u) | (sides & 2u));
  const auto piece = [&](double a0, double a1, double z0, double z1, unsigned faces) {
    if (a1 - a0 < 1e-9) return;
    const Vec3 lo = along_x ? Vec3(a0, c0, z0) : Vec3(c0, a0, z0);
    const Vec3 hi = along_x ? Vec3(a1, c1, z1) : Vec3(c1, a1, z1);
    aabb(b, lo, hi, temp, faces);
  };
  std::vector<Door> sorted = doors;
  std::sort(sorted.begin(), sorted.end(),
            [](const Door& l, const Door& r) { return l.center < r.center; });
  double s = s0;
  for (const Door& d : sorted) {
    const double d0 = d.center - 0.5 * d.width, d1 = d.center + 0.5 * d.width;
    piece(s, d0, 0.0, height, end_bits | side_bits);     // full height up to the jamb
    piece(d0, d1, d.height, height, side_bits | 0x10u);  // lintel, its underside drawn
    s = d1;
  }
  piece(s, s1, 0.0, height, end_bits | side_bits);
}

}  // namespace mmx::furniture
