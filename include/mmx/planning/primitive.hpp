#pragma once
// Motion primitives (Sect. III-C, after [18-20]): the smooth polynomial that joins two
// states of the state-space lattice in the shortest duration that keeps speed,
// acceleration and yaw rate within their limits.
//
// Each axis (x, y, z, yaw) is a degree-7 polynomial fixed by position, velocity,
// acceleration and jerk at both ends (8 conditions, 8 coefficients). Lattice states have
// zero acceleration and jerk, so concatenated primitives are C3: the jerk, and with it the
// controller's feed-forward body rate, is continuous at every junction.
//
// Thread-safety: free functions without shared state.
#include "mmx/common/fields.hpp"
#include "mmx/planning/trajectory.hpp"

namespace mmx {

/// Kinematic limits every primitive respects along its whole duration.
struct MotionLimits {
  double max_speed = 1.0;     // |v| (m/s)
  double max_accel = 1.5;     // |a| (m/s^2)
  double max_yaw_rate = 1.0;  // |yaw rate| (rad/s)
  double max_yaw_acc = 0.0;   // |yaw acceleration| (rad/s^2); 0: no limit

  template <class V>
  void visit(V& v) {
    v.field("max_speed", max_speed, "speed limit along every primitive (m/s)", Range::positive());
    v.field("max_accel", max_accel, "acceleration limit along every primitive (m/s^2)",
            Range::positive());
    v.field("max_yaw_rate", max_yaw_rate, "yaw-rate limit along every primitive (rad/s)",
            Range::positive());
    v.field("max_yaw_acc", max_yaw_acc,
            "yaw-acceleration limit along every primitive (rad/s^2); 0: none. The yaw torque "
            "costs thrust: fast yaw reversals lift the vehicle off its reference",
            Range::nonNegative());
  }
};

/// Endpoint constraints of one primitive: flat states at its start and end.
struct BoundaryConditions {
  FlatState start;
  FlatState end;
};

/// Degree-7 piece of the given duration meeting `bc` exactly (p, v, a, j; yaw, yaw rate,
/// yaw acceleration, and zero yaw jerk at both ends). duration > 0.
PolyPiece solvePiece(const BoundaryConditions& bc, double duration);

/// Stop to rest in `duration` s with the end position and yaw free: the least-snap piece
/// from `start` (p, v, a, j; yaw, yaw rate, yaw acceleration) to zero velocity,
/// acceleration and jerk (and zero yaw rate and yaw acceleration). A free end adds the
/// natural condition that the 7th derivative vanishes there, so the piece is of degree 6.
PolyPiece solveFreeEndStop(const FlatState& start, double duration);

/// Largest ratio of |v|/max_speed, |a|/max_accel, |yaw rate|/max_yaw_rate over `n` uniform
/// samples of the piece (endpoints included).
double limitRatio(const PolyPiece& piece, const MotionLimits& limits, int n);

/// limitRatio(piece, limits, n) <= ok_ratio, decided from the same samples with the same
/// arithmetic (so always the same answer), but stopping at the first sample above ok_ratio
/// and visiting every 8th sample first: a duration too short exceeds the limits over a wide
/// stretch, which the coarse pass finds after a few samples.
bool withinLimits(const PolyPiece& piece, const MotionLimits& limits, int n, double ok_ratio);

/// Shortest-duration piece meeting `bc` within `limits`. Durations are searched by growing
/// a bracket and bisecting to `time_tolerance`; limits are checked at `check_samples`
/// points with a relative design margin `margin`, so that the limits also hold between
/// the samples (a test samples densely). Returns false if no duration up to max_duration
/// works (the piece is then left unchanged).
struct DurationSearch {
  int check_samples = 256;
  double margin = 2e-3;
  double min_duration = 0.02;    // s
  double max_duration = 60.0;    // s
  double time_tolerance = 1e-5;  // s
};
bool solveMinimumDuration(const BoundaryConditions& bc, const MotionLimits& limits,
                          PolyPiece& piece, const DurationSearch& search = DurationSearch{});

/// Energy to fly a piece (J): ideal induced rotor power from momentum theory,
/// P = T^{3/2} / sqrt(2 rho A) with T = m |a + g e_z|, integrated over the piece
/// (Simpson, `intervals` even). Hovering dominates, accelerations add.
struct EnergyModel {
  double mass = 1.04;          // kg (AscTec Pelican, RotorS model incl. rotors)
  double disk_area = 0.2059;   // total rotor disk area (m^2): 4 pi 0.128^2
  double air_density = 1.225;  // kg/m^3
  double gravity = 9.81;       // m/s^2

  template <class V>
  void visit(V& v) {
    v.field("mass", mass, "vehicle mass used by the energy cost (kg)", Range::positive());
    v.field("disk_area", disk_area, "total rotor disk area (m^2)", Range::positive());
    v.field("air_density", air_density, "air density (kg/m^3)", Range::positive());
    v.field("gravity", gravity, "gravitational acceleration (m/s^2)", Range::positive());
  }
};
double pieceEnergy(const PolyPiece& piece, const EnergyModel& model, int intervals = 64);

/// Arc length of the position curve (m), Simpson with `intervals` (even) intervals.
double pieceLength(const PolyPiece& piece, int intervals = 64);

}  // namespace mmx
