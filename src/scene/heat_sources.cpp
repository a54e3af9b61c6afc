// People and heat sources on any mesh: inserted geometry, paint inside a volume, or a label
// on geometry already there. The same volume test serves painting and labelling.
#include <algorithm>
#include <cmath>

#include "mmx/scene/scene.hpp"

namespace mmx {

namespace {

// Signed distance to an axis-aligned box of half-extents h centred at the origin.
double boxSdf(const Vec3& p, const Vec3& h) {
  const Vec3 q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

Posture postureOf(HeatSourceConfig::Shape s) {
  switch (s) {
    case HeatSourceConfig::Shape::kPersonSitting:
      return Posture::kSitting;
    case HeatSourceConfig::Shape::kPersonLying:
      return Posture::kLying;
    default:
      return Posture::kStanding;
  }
}

bool isPerson(HeatSourceConfig::Shape s) {
  return s == HeatSourceConfig::Shape::kPersonStanding ||
         s == HeatSourceConfig::Shape::kPersonSitting || s == HeatSourceConfig::Shape::kPersonLying;
}

/// The source's volume: signed distance (m) of a world point and the temperature that a
/// point inside takes (people: skin or clothing by body part).
struct Volume {
  const HeatSourceConfig& c;
  Isometry3 T_world_src;
  std::vector<PartBox> parts;

  explicit Volume(const HeatSourceConfig& cfg) : c(cfg) {
    T_world_src = poseFromXyzYaw(cfg.position, cfg.yaw_deg * kDegToRad);
    if (isPerson(cfg.shape)) parts = personParts(postureOf(cfg.shape));
  }

  double distance(const Vec3& p_world, float* temperature) const {
    const Vec3 p = T_world_src.inverse() * p_world;
    if (isPerson(c.shape)) {
      double best = std::numeric_limits<double>::infinity();
      for (const PartBox& part : parts) {
        const double d = boxSdf(p - part.center, 0.5 * part.size);
        if (d < best) {
          best = d;
          if (temperature)
            *temperature = static_cast<float>(part.skin ? c.temperature : c.clothed_temperature);
        }
      }
      return best;
    }
    if (temperature) *temperature = static_cast<float>(c.temperature);
    switch (c.shape) {
      case HeatSourceConfig::Shape::kSphere:
        return p.norm() - 0.5 * c.size.x();
      case HeatSourceConfig::Shape::kCylinder: {
        const double radial = std::hypot(p.x(), p.y()) - 0.5 * c.size.x();
        const double axial = std::abs(p.z() - 0.5 * c.size.z()) - 0.5 * c.size.z();
        return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0)) +
               std::min(std::max(radial, axial), 0.0);
      }
      default:  // box centred at position
        return boxSdf(p, 0.5 * c.size);
    }
  }
};

void insertGeometry(const HeatSourceConfig& c, int id, double max_edge, TriangleMesh& mesh) {
  MeshBuilder b(max_edge);
  b.setSource(id);
  b.setShade(200, 60);
  const Isometry3 T = poseFromXyzYaw(c.position, c.yaw_deg * kDegToRad);
  const TemperatureField temp = constantTemperature(static_cast<float>(c.temperature));
  switch (c.shape) {
    case HeatSourceConfig::Shape::kBox:
      b.box(T, c.size, temp);
      break;
    case HeatSourceConfig::Shape::kSphere:
      b.sphere(c.position, 0.5 * c.size.x(), temp);
      break;
    case HeatSourceConfig::Shape::kCylinder:
      b.cylinder(T, 0.5 * c.size.x(), c.size.z(), temp);
      break;
    default:
      b.person(postureOf(c.shape), T, static_cast<float>(c.temperature),
               static_cast<float>(c.clothed_temperature));
      break;
  }
  mesh.append(b.mesh());
}

}  // namespace

std::vector<SourceInfo> applyHeatSources(const std::vector<HeatSourceConfig>& sources,
                                         double max_edge, TriangleMesh& mesh) {
  std::vector<SourceInfo> info;
  if (mesh.source.size() != mesh.numTriangles()) mesh.source.assign(mesh.numTriangles(), -1);
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const HeatSourceConfig& c = sources[k];
    const int id = static_cast<int>(k);
    const Volume vol(c);
    const std::size_t first_new_triangle = mesh.numTriangles();
    if (c.mode == HeatSourceConfig::Mode::kInsert) {
      insertGeometry(c, id, max_edge, mesh);
    } else {
      if (c.mode == HeatSourceConfig::Mode::kPaint) {
        // Blend linearly from the source temperature inside to the mesh's own at `falloff`.
        for (std::size_t i = 0; i < mesh.numVertices(); ++i) {
          float t_src = 0.0f;
          const double d = vol.distance(mesh.vertices[i].cast<double>(), &t_src);
          if (d > c.falloff) continue;
          const double w = d <= 0.0 ? 1.0 : 1.0 - d / std::max(c.falloff, 1e-9);
          mesh.temperature[i] = static_cast<float>((1.0 - w) * mesh.temperature[i] + w * t_src);
        }
      }
      // Label the triangles whose centroid lies in the volume (within the falloff).
      for (std::size_t t = 0; t < first_new_triangle; ++t) {
        const std::uint32_t* tri = &mesh.indices[3 * t];
        const Vec3 centroid =
            ((mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0f)
                .cast<double>();
        if (vol.distance(centroid, nullptr) <= c.falloff) mesh.source[t] = id;
      }
    }
    SourceInfo s;
    s.name = c.name;
    s.kind = c.kind;
    s.position = c.position;
    for (int src : mesh.source) s.triangles += (src == id);
    info.push_back(s);
  }
  return info;
}

}  // namespace mmx
