#pragma once
// Triangle meshes with per-vertex temperature, and a builder of simple subdivided shapes
// (boxes, spheres, cylinders, people in three postures) used by the procedural office scene
// and by heat sources inserted into scanned meshes.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mmx/common/types.hpp"

namespace mmx {

/// Triangle soup with shared vertices. `temperature` is the ground truth (degC) at each
/// vertex; `rgb` is the vertex colour as loaded or generated (red encodes temperature in
/// the paper's convention, green/blue are free for visualisation). `source` names the
/// person or heat source a triangle belongs to (-1 = none).
struct TriangleMesh {
  std::vector<Vec3f> vertices;
  std::vector<float> temperature;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  std::vector<std::uint32_t> indices;  // 3 per triangle
  std::vector<int> source;             // 1 per triangle

  std::size_t numTriangles() const { return indices.size() / 3; }
  std::size_t numVertices() const { return vertices.size(); }
  /// Appends another mesh (indices shifted).
  void append(const TriangleMesh& other);
  /// Axis-aligned bounds of the vertices (min, max); zero box for an empty mesh.
  std::array<Vec3, 2> bounds() const;
};

/// Posture of an inserted person.
enum class Posture { kStanding, kSitting, kLying };

/// Temperature at a world point, degC.
using TemperatureField = std::function<float(const Vec3& p_world)>;

/// Builds meshes out of planar quads subdivided so that no edge exceeds `max_edge` (m), so
/// that a temperature field sampled at the vertices varies across every surface.
class MeshBuilder {
 public:
  explicit MeshBuilder(double max_edge = 0.05) : max_edge_(max_edge) {}

  /// Grey level written to green and blue of the following shapes (visualisation only).
  void setShade(std::uint8_t g, std::uint8_t b) { shade_ = {g, b}; }
  /// Source id given to the following triangles (-1 = none).
  void setSource(int id) { source_ = id; }

  /// Parallelogram origin + [0,1]·e1 + [0,1]·e2, normal along e1 × e2.
  void quad(const Vec3& origin, const Vec3& e1, const Vec3& e2, const TemperatureField& temp);
  /// Box of edge lengths `size` centred at T's origin, axes along T's rotation. `faces` masks
  /// the six faces (bit order -x, +x, -y, +y, -z, +z); inward=true flips the normals (rooms).
  void box(const Isometry3& T, const Vec3& size, const TemperatureField& temp,
           unsigned faces = 0x3F, bool inward = false);
  void sphere(const Vec3& center, double radius, const TemperatureField& temp);
  /// Closed cylinder along T's z axis, base at T's origin.
  void cylinder(const Isometry3& T, double radius, double height, const TemperatureField& temp);
  /// A person built from boxes and a sphere head. T: the base frame (feet/seat on the floor
  /// at its origin, facing +x). Exposed skin (head, hands) at `skin`, clothing at `clothed`.
  void person(Posture posture, const Isometry3& T, float skin, float clothed);

  const TriangleMesh& mesh() const { return mesh_; }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  std::uint32_t vertex(const Vec3& p, const TemperatureField& temp);
  int segments(double length) const;

  double max_edge_;
  std::array<std::uint8_t, 2> shade_{{160, 160}};
  int source_ = -1;
  TriangleMesh mesh_;
};

/// Constant temperature field.
inline TemperatureField constantTemperature(float t) {
  return [t](const Vec3&) { return t; };
}

/// Oriented boxes making up a person of the given posture in its base frame (centre, size),
/// the same boxes MeshBuilder::person draws (the head is the last, drawn as a sphere). Used
/// to paint or label existing geometry where a person stands.
struct PartBox {
  Vec3 center;
  Vec3 size;
  bool skin;
};
std::vector<PartBox> personParts(Posture posture);

}  // namespace mmx
