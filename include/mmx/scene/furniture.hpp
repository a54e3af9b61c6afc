#pragma once
// Furniture and helpers shared by the procedural scenes (the office, the two rooms, the
// building): desks, chairs, screens, shelves, tables, sofas, cabinets, walls with door
// openings, and the `label` heat sources that name the people and warm objects in a mesh.
#include <string>
#include <vector>

#include "mmx/scene/mesh.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx::furniture {

/// Pose on the floor plan: position (m) and yaw about +z (deg).
Isometry3 at(double x, double y, double z, double yaw_deg = 0.0);

/// Distance from p to an axis-aligned box given by its min and max corners.
double distanceToBox(const Vec3& p, const Vec3& lo, const Vec3& hi);

/// A box of the given size centred at c in the frame T (axes along T's).
void partBox(MeshBuilder& b, const Isometry3& T, const Vec3& c, const Vec3& size,
             const TemperatureField& temp);

/// Axis-aligned box from its min and max corners; `faces` as in MeshBuilder::box.
void aabb(MeshBuilder& b, const Vec3& lo, const Vec3& hi, const TemperatureField& temp,
          unsigned faces = 0x3F);

/// Desk 1.4 x 0.7 m, top at 0.76 m, centred at (x, y), long side along its frame's x.
void desk(MeshBuilder& b, double x, double y, double yaw_deg);
/// Monitor on a desk, screen facing -x of its frame: 34 degC panel, 38 degC back.
void screen(MeshBuilder& b, double x, double y, double yaw_deg);
/// Office chair, seat at 0.45 m, backrest at -x of its frame.
void chair(MeshBuilder& b, double x, double y, double yaw_deg);
/// Bookshelf 1.0 wide (frame y), 0.35 deep, 1.9 tall, open towards +x of its frame.
void shelf(MeshBuilder& b, double x, double y, double yaw_deg);
/// Table of the given top size (frame x, y) and height, four legs, at `temp` degC.
void table(MeshBuilder& b, double x, double y, double yaw_deg, double length, double width,
           double height, float temp);
/// Sofa 2.0 long (frame y), 0.9 deep, seat at 0.42 m, backrest at -x of its frame.
void sofa(MeshBuilder& b, double x, double y, double yaw_deg);
/// Closed box of `size` along its frame's axes (a cabinet, a bed), base on the floor.
void cabinet(MeshBuilder& b, double x, double y, double yaw_deg, const Vec3& size,
             const TemperatureField& temp);

/// A door opening in a wall: `center` is the coordinate of its middle along the wall.
struct Door {
  double center;
  double width = 1.0;
  double height = 2.1;
};

/// A straight wall of thickness, floor to `height`, as boxes with the doors cut out (a lintel
/// above each). along_x: the wall runs along x over [s0, s1] and spans [c0, c1] in y
/// (otherwise the reverse). Faces on the floor and under the ceiling are left out; so are
/// the wall's long faces masked off by `sides` (bit 0: the c0 side, bit 1: the c1 side).
void wall(MeshBuilder& b, bool along_x, double s0, double s1, double c0, double c1, double height,
          const std::vector<Door>& doors, const TemperatureField& temp, unsigned sides = 0x3);

/// A `label` heat source (geometry and temperature already in the mesh) for the metrics.
HeatSourceConfig label(const std::string& name, const std::string& kind,
                       HeatSourceConfig::Shape shape, const Vec3& position, double yaw_deg,
                       const Vec3& size, double temperature, double clothed);

}  // namespace mmx::furniture
