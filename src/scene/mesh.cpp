#include "mmx/scene/mesh.hpp"

#include <algorithm>
#include <cmath>

namespace mmx {

void TriangleMesh::append(const TriangleMesh& other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  temperature.insert(temperature.end(), other.temperature.begin(), other.temperature.end());
  rgb.insert(rgb.end(), other.rgb.begin(), other.rgb.end());
  for (std::uint32_t i : other.indices) indices.push_back(i + offset);
  source.insert(source.end(), other.source.begin(), other.source.end());
}

std::array<Vec3, 2> TriangleMesh::bounds() const {
  if (vertices.empty()) return {Vec3::Zero(), Vec3::Zero()};
  Vec3f lo = vertices.front(), hi = vertices.front();
  for (const Vec3f& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo.cast<double>(), hi.cast<double>()};
}

int MeshBuilder::segments(double length) const {
  return std::max(1, static_cast<int>(std::ceil(length / max_edge_ - 1e-9)));
}

std::uint32_t MeshBuilder::vertex(const Vec3& p, const TemperatureField& temp) {
  const float t = temp(p);
  mesh_.vertices.push_back(p.cast<float>());
  mesh_.temperature.push_back(t);
  const long red = std::lround(std::clamp(t, 0.0f, 255.0f));
  mesh_.rgb.push_back({static_cast<std::uint8_t>(red), shade_[0], shade_[1]});
  return static_cast<std::uint32_t>(mesh_.vertices.size() - 1);
}

void MeshBuilder::quad(const Vec3& origin, const Vec3& e1, const Vec3& e2,
                       const TemperatureField& temp) {
  const int n1 = segments(e1.norm());
  const int n2 = segments(e2.norm());
  const std::uint32_t base = static_cast<std::uint32_t>(mesh_.vertices.size());
  for (int j = 0; j <= n2; ++j)
    for (int i = 0; i <= n1; ++i)
      vertex(origin + e1 * (static_cast<double>(i) / n1) + e2 * (static_cast<double>(j) / n2),
             temp);
  const auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n1 + 1) + i); };
  for (int j = 0; j < n2; ++j) {
    for (int i = 0; i < n1; ++i) {
      // Two counter-clockwise triangles (seen from the e1 x e2 side).
      mesh_.indices.insert(mesh_.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh_.indices.insert(mesh_.indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      mesh_.source.push_back(source_);
      mesh_.source.push_back(source_);
    }
  }
}

void MeshBuilder::box(const Isometry3& T, const Vec3& size, const TemperatureField& temp,
                      unsigned faces, bool inward) {
  const Mat3 R = T.linear();
  const Vec3 c = T.translation();
  const Vec3 ax = R.col(0) * size.x(), ay = R.col(1) * size.y(), az = R.col(2) * size.z();
  const Vec3 lo = c - 0.5 * (ax + ay + az);
  const Vec3 hi = c + 0.5 * (ax + ay + az);
  // Each face as (origin, e1, e2) with e1 x e2 pointing outward.
  struct Face {
    Vec3 o, e1, e2;
  };
  const Face f[6] = {
      {lo, az, ay},    // -x
      {hi, -ay, -az},  // +x
      {lo, ax, az},    // -y
      {hi, -az, -ax},  // +y
      {lo, ay, ax},    // -z
      {hi, -ax, -ay},  // +z
  };
  for (int k = 0; k < 6; ++k) {
    if (!(faces & (1u << k))) continue;
    if (inward) {
      quad(f[k].o, f[k].e2, f[k].e1, temp);
    } else {
      quad(f[k].o, f[k].e1, f[k].e2, temp);
    }
  }
}

void MeshBuilder::sphere(const Vec3& center, double radius, const TemperatureField& temp) {
  const int n_lat = std::max(4, segments(kPi * radius));
  const int n_lon = std::max(8, segments(2.0 * kPi * radius));
  const std::uint32_t base = static_cast<std::uint32_t>(mesh_.vertices.size());
  for (int i = 0; i <= n_lat; ++i) {
    const double theta = kPi * i / n_lat;
    for (int j = 0; j < n_lon; ++j) {
      const double phi = 2.0 * kPi * j / n_lon;
      const Vec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                   std::cos(theta));
      vertex(center + radius * d, temp);
    }
  }
  const auto at = [&](int i, int j) {
    return base + static_cast<std::uint32_t>(i * n_lon + (j % n_lon));
  };
  for (int i = 0; i < n_lat; ++i) {
    for (int j = 0; j < n_lon; ++j) {
      mesh_.indices.insert(mesh_.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh_.indices.insert(mesh_.indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      mesh_.source.push_back(source_);
      mesh_.source.push_back(source_);
    }
  }
}

void MeshBuilder::cylinder(const Isometry3& T, double radius, double height,
                           const TemperatureField& temp) {
  const int n_around = std::max(8, segments(2.0 * kPi * radius));
  const int n_up = segments(height);
  const Mat3 R = T.linear();
  const Vec3 c = T.translation();
  const std::uint32_t base = static_cast<std::uint32_t>(mesh_.vertices.size());
  for (int i = 0; i <= n_up; ++i) {
    for (int j = 0; j < n_around; ++j) {
      const double phi = 2.0 * kPi * j / n_around;
      vertex(c + R * Vec3(radius * std::cos(phi), radius * std::sin(phi), height * i / n_up), temp);
    }
  }
  const auto at = [&](int i, int j) {
    return base + static_cast<std::uint32_t>(i * n_around + (j % n_around));
  };
  for (int i = 0; i < n_up; ++i) {
    for (int j = 0; j < n_around; ++j) {
      mesh_.indices.insert(mesh_.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      mesh_.indices.insert(mesh_.indices.end(), {at(i, j), at(i + 1, j + 1), at(i + 1, j)});
      mesh_.source.push_back(source_);
      mesh_.source.push_back(source_);
    }
  }
  // Caps as fans around a centre vertex.
  for (int cap = 0; cap < 2; ++cap) {
    const double z = cap == 0 ? 0.0 : height;
    const std::uint32_t centre = vertex(c + R * Vec3(0, 0, z), temp);
    const int ring = cap == 0 ? 0 : n_up;
    for (int j = 0; j < n_around; ++j) {
      if (cap == 0) {
        mesh_.indices.insert(mesh_.indices.end(), {centre, at(ring, j + 1), at(ring, j)});
      } else {
        mesh_.indices.insert(mesh_.indices.end(), {centre, at(ring, j), at(ring, j + 1)});
      }
      mesh_.source.push_back(source_);
    }
  }
}

std::vector<PartBox> personParts(Posture posture) {
  // Adult of about 1.75 m, facing +x, base frame at floor level (m).
  switch (posture) {
    case Posture::kStanding:
      return {
          {Vec3(0, 0.10, 0.43), Vec3(0.16, 0.14, 0.86), false},   // left leg
          {Vec3(0, -0.10, 0.43), Vec3(0.16, 0.14, 0.86), false},  // right leg
          {Vec3(0, 0, 1.16), Vec3(0.24, 0.40, 0.60), false},      // torso
          {Vec3(0, 0.25, 1.15), Vec3(0.10, 0.09, 0.62), false},   // left arm
          {Vec3(0, -0.25, 1.15), Vec3(0.10, 0.09, 0.62), false},  // right arm
          {Vec3(0, 0.25, 0.79), Vec3(0.09, 0.08, 0.12), true},    // left hand
          {Vec3(0, -0.25, 0.79), Vec3(0.09, 0.08, 0.12), true},   // right hand
          {Vec3(0, 0, 1.50), Vec3(0.10, 0.10, 0.08), true},       // neck
          {Vec3(0, 0, 1.64), Vec3(0.22, 0.22, 0.22), true},       // head
      };
    case Posture::kSitting:
      return {
          {Vec3(0.45, 0.10, 0.23), Vec3(0.12, 0.14, 0.46), false},   // left shin
          {Vec3(0.45, -0.10, 0.23), Vec3(0.12, 0.14, 0.46), false},  // right shin
          {Vec3(0.22, 0.10, 0.52), Vec3(0.50, 0.16, 0.14), false},   // left thigh
          {Vec3(0.22, -0.10, 0.52), Vec3(0.50, 0.16, 0.14), false},  // right thigh
          {Vec3(-0.02, 0, 0.89), Vec3(0.24, 0.40, 0.60), false},     // torso
          {Vec3(0.10, 0.25, 0.78), Vec3(0.34, 0.09, 0.10), false},   // left forearm
          {Vec3(0.10, -0.25, 0.78), Vec3(0.34, 0.09, 0.10), false},  // right forearm
          {Vec3(0.32, 0.25, 0.78), Vec3(0.10, 0.08, 0.09), true},    // left hand
          {Vec3(0.32, -0.25, 0.78), Vec3(0.10, 0.08, 0.09), true},   // right hand
          {Vec3(-0.02, 0, 1.23), Vec3(0.10, 0.10, 0.08), true},      // neck
          {Vec3(-0.02, 0, 1.37), Vec3(0.22, 0.22, 0.22), true},      // head
      };
    case Posture::kLying:
      return {
          {Vec3(0.43, 0.10, 0.08), Vec3(0.86, 0.16, 0.14), false},   // left leg
          {Vec3(0.43, -0.10, 0.08), Vec3(0.86, 0.16, 0.14), false},  // right leg
          {Vec3(1.16, 0, 0.12), Vec3(0.60, 0.40, 0.24), false},      // torso
          {Vec3(1.15, 0.25, 0.06), Vec3(0.62, 0.09, 0.10), false},   // left arm
          {Vec3(1.15, -0.25, 0.06), Vec3(0.62, 0.09, 0.10), false},  // right arm
          {Vec3(0.79, 0.25, 0.05), Vec3(0.12, 0.08, 0.09), true},    // left hand
          {Vec3(0.79, -0.25, 0.05), Vec3(0.12, 0.08, 0.09), true},   // right hand
          {Vec3(1.50, 0, 0.11), Vec3(0.08, 0.10, 0.10), true},       // neck
          {Vec3(1.64, 0, 0.11), Vec3(0.22, 0.22, 0.22), true},       // head
      };
  }
  return {};
}

void MeshBuilder::person(Posture posture, const Isometry3& T, float skin, float clothed) {
  const std::vector<PartBox> parts = personParts(posture);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const PartBox& part = parts[k];
    const TemperatureField temp = constantTemperature(part.skin ? skin : clothed);
    if (k + 1 == parts.size()) {
      sphere(T * part.center, 0.5 * part.size.x(), temp);  // the head
    } else {
      Isometry3 T_part = T;
      T_part.translation() = T * part.center;
      box(T_part, part.size, temp);
    }
  }
}

}  // namespace mmx
