#pragma once
// The bundled default scene: a 6 x 5 x 2.8 m office with desks, chairs, a shelf, screens, a
// radiator (warm), a window (cool), walls with mild temperature gradients, and two people at
// body temperature, one seated and one lying on the floor (the victim a search-and-rescue
// run must find). Deterministic: the same mesh on every machine.
#include <vector>

#include "mmx/scene/mesh.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {

struct OfficeScene {
  TriangleMesh mesh;
  /// The people and heat sources in the mesh, as `label` heat sources (their geometry and
  /// temperature are already in the mesh) for the ground-truth metrics.
  std::vector<HeatSourceConfig> sources;
};

/// Builds the office with surfaces subdivided to at most `max_edge` (m).
OfficeScene makeOffice(double max_edge = 0.05);

}  // namespace mmx
