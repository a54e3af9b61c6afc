#pragma once
// The ground-truth world: a triangle mesh with per-vertex temperature in an Embree BVH.
// Only the simulated sensors and the vehicle's contact check look at it; the planner sees
// the map alone.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"
#include "mmx/scene/mesh.hpp"

namespace mmx {

/// Any failure to turn a file into a scene (missing, unreadable, corrupt, unsupported,
/// no triangles). The message names the file.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How the mesh's coordinates map into the world (z up, metres): p_world = R_rpy * R_up *
/// (scale * p_file) + translation.
struct SceneTransformConfig {
  enum class UpAxis { kZ, kY, kX, kNegY, kNegZ, kNegX };
  double scale = 1.0;
  UpAxis up_axis = UpAxis::kZ;
  Vec3 rpy_deg = Vec3::Zero();
  Vec3 translation = Vec3::Zero();

  template <class V>
  void visit(V& v) {
    v.field("scale", scale, "uniform scale from file units to metres (0.01 for centimetres)",
            Range::positive());
    v.choice("up_axis", up_axis,
             {{"z", UpAxis::kZ},
              {"y", UpAxis::kY},
              {"x", UpAxis::kX},
              {"-y", UpAxis::kNegY},
              {"-z", UpAxis::kNegZ},
              {"-x", UpAxis::kNegX}},
             "the file's up axis, rotated onto the world's +z");
    v.field("rpy_deg", rpy_deg, "extra rotation [roll, pitch, yaw] (deg), after the up axis");
    v.field("translation", translation, "translation applied last [x, y, z] (m)");
  }
  /// The file-to-world transform (scale folded into the linear part).
  Eigen::Affine3d matrix() const;
};

/// Red-channel byte to degrees centigrade: T = scale * red + offset (paper: identity).
struct TemperatureEncodingConfig {
  double scale = 1.0;
  double offset = 0.0;
  double ambient = 20.0;   // degC given to a mesh without colour
  bool use_colour = true;  // false: ignore the colours (an RGB scan), ambient everywhere

  template <class V>
  void visit(V& v) {
    v.field("use_colour", use_colour,
            "read temperature from the red channel; false for RGB scans (ambient everywhere, "
            "then heat sources)");
    v.field("scale", scale, "degC per unit of the red byte (0-255)", Range::positive());
    v.field("offset", offset, "degC at red = 0");
    v.field("ambient", ambient, "temperature of a mesh without colour (degC)");
  }
};

/// A person or heat source added to the scene: a shape at a pose with a temperature, either
/// inserted as new geometry, painted onto the existing mesh inside its volume, or only
/// labelled (geometry and temperature already in the mesh, e.g. the bundled office).
struct HeatSourceConfig {
  enum class Shape { kBox, kSphere, kCylinder, kPersonStanding, kPersonSitting, kPersonLying };
  enum class Mode { kInsert, kPaint, kLabel };
  std::string name = "source";
  std::string kind = "person";  // free text: person, radiator, screen, ...
  Shape shape = Shape::kPersonStanding;
  Mode mode = Mode::kInsert;
  Vec3 position = Vec3::Zero();  // world frame; base centre on the floor for people/cylinders
  double yaw_deg = 0.0;
  Vec3 size = Vec3(0.5, 0.5, 0.5);    // box edges; sphere/cylinder: x = diameter, z = height
  double temperature = 37.0;          // skin / surface (degC)
  double clothed_temperature = 31.0;  // clothing of people (degC)
  double falloff = 0.05;              // paint: blend width outside the volume (m)

  template <class V>
  void visit(V& v) {
    v.field("name", name, "unique name, used in the metrics");
    v.field("kind", kind, "person, radiator, screen, ... (free text)");
    v.choice("shape", shape,
             {{"box", Shape::kBox},
              {"sphere", Shape::kSphere},
              {"cylinder", Shape::kCylinder},
              {"person_standing", Shape::kPersonStanding},
              {"person_sitting", Shape::kPersonSitting},
              {"person_lying", Shape::kPersonLying}},
             "shape of the source");
    v.choice("mode", mode,
             {{"insert", Mode::kInsert}, {"paint", Mode::kPaint}, {"label", Mode::kLabel}},
             "insert new geometry, paint the mesh inside the volume, or only label it");
    v.field("position", position, "world position [x, y, z] (m); people: feet/seat on floor");
    v.field("yaw_deg", yaw_deg, "heading about +z (deg)");
    v.field("size", size, "box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]");
    v.field("temperature", temperature, "surface or skin temperature (degC)",
            Range::closed(-273.15, 5000));
    v.field("clothed_temperature", clothed_temperature, "people: clothing temperature (degC)",
            Range::closed(-273.15, 5000));
    v.field("falloff", falloff, "paint: blend width outside the volume (m)", Range::nonNegative());
    v.check(size.minCoeff() > 0.0, "size", "every entry must be > 0");
  }
};

struct SceneConfig {
  std::string mesh = "scenes/office.ply";
  SceneTransformConfig transform;
  TemperatureEncodingConfig temperature;
  std::vector<HeatSourceConfig> heat_sources;
  std::string heat_sources_file;  // YAML list of more heat sources ("" = none)
  double max_edge = 0.05;         // subdivision of inserted geometry (m)

  template <class V>
  void visit(V& v) {
    v.field("mesh", mesh, "mesh file (PLY, OBJ, glTF, COLLADA, ...), relative to the config");
    v.section("transform", transform, "file-to-world transform");
    v.section("temperature", temperature, "red channel to degC");
    v.list("heat_sources", heat_sources, "people and heat sources added to the mesh");
    v.field("heat_sources_file", heat_sources_file,
            "YAML file with a list of further heat sources, relative to the config (\"\" = none)");
    v.field("max_edge", max_edge, "max edge of inserted geometry (m)", Range::positive());
  }
};

/// Summary of one labelled source, for the ground-truth metrics.
struct SourceInfo {
  std::string name;
  std::string kind;
  Vec3 position;
  std::size_t triangles = 0;
};

/// First intersection of a ray with the mesh.
struct RayHit {
  bool hit = false;
  double distance = 0.0;  // along the unit ray (m)
  Vec3 point = Vec3::Zero();
  float temperature = 0.0f;  // barycentric interpolation of the vertex temperatures
  std::uint32_t triangle = 0;
};

/// Mesh + Embree BVH. Thread safe: all const methods may be called concurrently.
class Scene {
 public:
  explicit Scene(TriangleMesh mesh, std::vector<SourceInfo> sources = {});
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  const TriangleMesh& mesh() const { return mesh_; }
  const std::vector<SourceInfo>& sources() const { return sources_; }
  Vec3 boundsMin() const { return bounds_[0]; }
  Vec3 boundsMax() const { return bounds_[1]; }

  /// First hit of origin + t * dir for t in [t_min, t_max]; dir must be unit length.
  RayHit intersect(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const;
  /// n rays from one origin (Embree's coherent stream): distance (NaN = no hit in
  /// [t_min, t_max]) and interpolated temperature per ray. Serial; call from any thread.
  void intersectMany(const Vec3& origin, const Vec3* dirs, int n, double t_min, double t_max,
                     float* distance, float* temperature) const;
  /// Distance from p to the nearest surface, or max_distance if none is closer.
  double distanceToSurface(const Vec3& p, double max_distance) const;
  /// Whether any triangle meets the axis-aligned ellipsoid with this centre and semi-axes
  /// (the vehicle's contact volume), exactly: a sphere test in the ellipsoid's unit space.
  bool touchesEllipsoid(const Vec3& center, const Vec3& semi_axes) const;
  /// Clearance of that ellipsoid: the largest s in [0, cap] such that the ellipsoid with
  /// semi-axes + s (on every axis) touches no triangle, to within tol (bisection on
  /// touchesEllipsoid). 0 when the ellipsoid itself touches; cap when nothing is that near.
  /// Along each axis it is the Euclidean gap; elsewhere it is at least the Euclidean gap.
  double ellipsoidClearance(const Vec3& center, const Vec3& semi_axes, double cap,
                            double tol = 5e-4) const;

 private:
  struct Embree;
  TriangleMesh mesh_;
  std::vector<SourceInfo> sources_;
  std::array<Vec3, 2> bounds_;
  std::unique_ptr<Embree> embree_;
};

/// Loads `config.mesh` with assimp (relative paths against base_dir), applies the
/// transform and the temperature encoding, adds the heat sources. Throws SceneError.
/// Warnings (e.g. a mesh without colour) are appended to `warnings` if given.
Scene loadScene(const SceneConfig& config, const std::string& base_dir = ".",
                std::vector<std::string>* warnings = nullptr);

/// The mesh part of loadScene (no BVH), for tools and tests.
TriangleMesh loadMesh(const SceneConfig& config, const std::string& base_dir,
                      std::vector<std::string>* warnings, std::vector<SourceInfo>* sources);

/// Applies heat sources to a mesh in place (insert / paint / label) and describes them.
std::vector<SourceInfo> applyHeatSources(const std::vector<HeatSourceConfig>& sources,
                                         double max_edge, TriangleMesh& mesh);

}  // namespace mmx
