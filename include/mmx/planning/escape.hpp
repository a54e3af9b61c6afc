#pragma once
// Escape: the last step of a recovery, when no lattice candidate is feasible and turning in
// place has not helped (e.g. after an emergency stop left the inflated vehicle overlapping
// cells that are not known free). A breadth-first search over the map's cells from the
// vehicle's cell, through cells that are known free and where the vehicle's true ellipsoid
// plus the tracking bound (FeasibilityChecker::restAxes) clears every occupied cell, to the
// nearest cell where the fully inflated vehicle, grown by one more cell, is clear by the
// strict rule (feasibility.hpp), so that it can set off from there. The path is shortened by line
// of sight and flown from rest to rest.
//
// The escape path is checked by the relaxed rule (escapeClear): occupied cells only, with the
// rest axes, depth never decreasing while in contact; every sample's cell known free
// (the vehicle's own cell at the start excepted). It is meant for short, slow moves out of
// a tight spot; the strict rule takes over as soon as the vehicle is clear.
//
// Thread-safety: pure functions of their arguments.
#include <vector>

#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/primitive.hpp"
#include "mmx/planning/trajectory.hpp"

namespace mmx {

/// Waypoints from `start` (first) to the nearest clear pose (last); empty if none within
/// `radius`. Deterministic (fixed neighbour order).
template <class Map>
std::vector<Vec3> escapeWaypoints(const Map& map, const FeasibilityChecker& checker,
                                  const Vec3& start, double radius);

/// Rest-to-rest pieces through the waypoints at a fixed yaw, each of minimum duration within
/// `limits`, then a hold of `hold` seconds at the end.
Trajectory restToRestPath(const std::vector<Vec3>& waypoints, double yaw,
                          const MotionLimits& limits, double hold);

/// Samples of a path at most `spacing` apart along each piece (positions).
std::vector<Vec3> pathSamples(const Trajectory& path, double from, double spacing,
                              double max_speed);

}  // namespace mmx

#include "mmx/planning/escape_inl.hpp"
