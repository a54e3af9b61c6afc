#pragma once
// A procedural cave: a network of rock tunnels over a large footprint (a stand-in for the
// scanned subterranean tiles, caves and mines that exploration planners are flown in),
// generated deterministically from a seed (the same mesh on every x86-64 machine with glibc:
// no std distributions, only integer hashing; a test pins the default cave's bytes).
//
// The tunnels follow the edges of a random spanning tree over a jittered grid of junctions,
// plus a few loops; each edge bends once (a displaced midpoint) and has its own half-width.
// The rock is the zero set of F(x, y, z) = max(f - z, z - f - h w(u)), free space F < 0,
// with f(x, y) the floor (gently uneven around z = 0), h(x, y) the height of the tunnel
// crown, u(x, y) the distance to the nearest tunnel axis over its half-width (plus wall
// roughness) and w(u) = 1 - u^6 an arched cross-section (walls nearly vertical at the
// floor). Meshed by marching tetrahedra on a regular grid (vertices shared, normals into
// the free space). Rock 10-14 degC (a slow field over the plane, cooler low); people and a
// warm machine are placed at tunnel bends, on the floor, as labelled sources.
#include <cstdint>

#include "mmx/scene/office.hpp"

namespace mmx {

struct CaveParams {
  std::uint64_t seed = 1;
  int junctions_x = 5, junctions_y = 5;  // grid of tunnel junctions
  double spacing = 16.0;                 // between junctions (m): the footprint is ~80 x 80 m
  double jitter = 3.5;                   // junction displacement (m)
  int extra_loops = 3;                   // edges added to the spanning tree
  double half_width_min = 1.4, half_width_max = 2.2;  // tunnel half-width (m)
  double crown_min = 2.7, crown_max = 3.5;            // crown height above the floor (m)
  double cell = 0.2;                                  // marching-tetrahedra grid (m)
};

/// Builds the cave. Suggested start: junction (0, 0) at 1.2 m, `caveStart(params)`.
OfficeScene makeCave(const CaveParams& params = CaveParams());

/// A clear start on the floor plan: the first junction, 1.2 m up.
Vec3 caveStart(const CaveParams& params = CaveParams());

}  // namespace mmx
