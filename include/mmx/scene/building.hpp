#pragma once
// Bundled multi-room scenes, generated deterministically like the office (same mesh on every
// machine): two rooms joined by a corridor (a CI-sized test of leaving a room) and a
// one-floor building of seven rooms on a central corridor. Floor at z = 0, z up, metres,
// everything in x, y >= 0. Walls are boxes of thickness (both faces exist); door openings
// are 1.0 m wide and 2.1 m tall and stay open.
#include "mmx/scene/office.hpp"

namespace mmx {

/// Two rooms joined by a corridor, 2.6 m high, walls 0.1 m thick, bounds [0, 12.4] x [0, 4.2]
/// x [0, 2.6]. Interiors (free space):
///   room 1    x [0.1, 4.1]   y [0.1, 4.1]   (a desk with a chair, a shelf)
///   corridor  x [4.2, 8.2]   y [1.4, 2.8]   (4.0 m long, 1.4 m wide)
///   room 2    x [8.3, 12.3]  y [0.1, 4.1]   (a table, a shelf, one standing person)
/// Doors (1.0 x 2.1 m, centred at y = 2.1): door 1 in the wall x [4.1, 4.2], door 2 in the
/// wall x [8.2, 8.3], both y [1.6, 2.6]. The person (`standing_person`, skin 36, clothing
/// 31 degC, source 0) stands at (9.0, 3.5) facing -y, beside door 2 and out of every line of
/// sight through both doors, so it cannot be seen from room 1. Suggested start: the centre of
/// room 1, (2.1, 2.1, 1.2), yaw 0 (facing door 1). Walls 19-20.5 degC (warmer up high).
OfficeScene makeTwoRooms(double max_edge = 0.1);

/// One floor of 20 x 12 x 2.8 m: a corridor along x, rooms on both sides, outer walls 0.15 m
/// and inner walls 0.1 m thick. The exact layout (rooms, doors, people, temperatures) is in
/// scenes/README.md and in the constants of building.cpp. Suggested start: the corridor at
/// (10.0, 6.0, 1.2), yaw 0.
OfficeScene makeBuilding(double max_edge = 0.1);

}  // namespace mmx
