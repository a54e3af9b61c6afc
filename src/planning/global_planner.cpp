#include "mmx/planning/global_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <queue>

#include "mmx/planning/escape.hpp"
#include "mmx/planning/inspection.hpp"
#include "mmx/planning/primitive.hpp"

namespace mmx {
namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * kPi); }

// Share of the speed limit a global path cruises at: a margin below the limit, so that an
// emergency stop from a cruise still has room within the limits (lattice.cpp).
constexpr double kCruiseShare = 0.9;

// Largest yaw acceleration (rad/s^2) and jerk (m/s^3) a global piece may have: the lattice's
// primitives stay within 2.0 and 9.4, which the controller tracks within the tracking bound.
// The duration search bounds speed, acceleration and yaw rate only: a short turn at its
// yaw-rate limit (0.1 rad in 0.3 s: ~10 rad/s^2) takes rotor-speed differences that cost
// thrust (the vehicle rose 0.11 m off its reference), and a short segment at its acceleration
// limit jerks the attitude.
constexpr double kMaxYawAcc = 2.0;
constexpr double kMaxJerk = 10.0;

// The shortest piece meeting `bc` within `limits` whose yaw acceleration and jerk are at
// most kMaxYawAcc and kMaxJerk: the duration search's piece, lengthened by 5 % steps while
// they (or, with the longer duration, another limit) are exceeded.
bool solveTracked(const BoundaryConditions& bc, const MotionLimits& limits, PolyPiece& piece) {
  if (!solveMinimumDuration(bc, limits, piece)) return false;
  constexpr int kSamples = 256;
  auto smooth = [&](const PolyPiece& q) {
    for (int k = 0; k <= kSamples; ++k) {
      const double tau = q.duration * k / kSamples;
      double o[4], jerk2 = 0.0;
      for (int axis = 0; axis < 3; ++axis) {
        q.evalAxis(axis, tau, o);
        jerk2 += o[3] * o[3];
      }
      q.evalAxis(3, tau, o);
      if (std::abs(o[2]) > kMaxYawAcc || jerk2 > kMaxJerk * kMaxJerk) return false;
    }
    return true;
  };
  for (int step = 0; step < 200; ++step) {
    if (smooth(piece) && (step == 0 || withinLimits(piece, limits, kSamples, 1.0))) return true;
    piece = solvePiece(bc, piece.duration * 1.05);
  }
  return false;
}

// From state a to state b (zero acceleration and jerk at both; positions the ends of a
// straight segment, velocities along or near it; yaw changing at a constant rate per metre
// along the path) as fast as `limits` allow: the single piece, or, where it is faster, a
// speed-up piece to kCruiseShare of the speed limit along the segment, a constant-velocity
// cruise (its yaw at the same rate per metre) and a slow-down piece. A smooth piece's speed
// peaks at 35/16 of its mean, so a single rest-to-rest piece averages less than half the
// limit: on a 10 m path the cruise halves the time. The junctions have zero acceleration and
// jerk, so the trajectory stays C3. False if no piece is within the limits.
bool segmentRun(const FlatState& a, const FlatState& b, const MotionLimits& limits,
                Trajectory& out) {
  PolyPiece single;
  if (!solveTracked({a, b}, limits, single)) return false;
  out = Trajectory({single});
  const Vec3 d = b.p - a.p;
  const double length = d.norm();
  const double v_c = kCruiseShare * limits.max_speed;
  if (a.v.norm() > v_c || b.v.norm() > v_c || length < 1e-9) return true;
  // The distance to change speed from v0 to v_c: mean acceleration (v_c - v0) / T with a peak
  // of 35/16 of it over T, covering (v0 + v_c) T / 2; 10 % more leaves the search room.
  auto distance = [&](double v0) {
    return 1.1 * (35.0 / 32.0) * (v_c * v_c - v0 * v0) / limits.max_accel;
  };
  const double d_up = distance(a.v.norm()), d_down = distance(b.v.norm());
  const double yaw_per_m = (b.yaw - a.yaw) / length;
  if (length <= d_up + d_down || std::abs(yaw_per_m * v_c) > kCruiseShare * limits.max_yaw_rate)
    return true;
  const Vec3 u = d / length;
  FlatState cruise_start, cruise_end;
  cruise_start.p = a.p + d_up * u;
  cruise_start.v = v_c * u;
  cruise_start.yaw = a.yaw + yaw_per_m * d_up;
  cruise_start.yaw_rate = yaw_per_m * v_c;
  cruise_end = cruise_start;
  cruise_end.p = b.p - d_down * u;
  cruise_end.yaw = b.yaw - yaw_per_m * d_down;
  PolyPiece up, down;
  if (!solveTracked({a, cruise_start}, limits, up) || !solveTracked({cruise_end, b}, limits, down))
    return true;
  const PolyPiece cruise = solvePiece({cruise_start, cruise_end}, (length - d_up - d_down) / v_c);
  if (up.duration + cruise.duration + down.duration < single.duration)
    out = Trajectory({up, cruise, down});
  return true;
}

// A turn at rest from yaw a to yaw b (continuous values) at p, as fast as the yaw-rate limit
// and kMaxYawAcc allow: the single piece, or, where it is faster (turns beyond ~50 deg), a
// speed-up to kCruiseShare of the yaw-rate limit, a constant rate and a slow-down. A single
// rest-to-rest piece peaks at 35/16 of its mean rate: a half turn takes 6.9 s, with the
// cruise 4.5 s. Nothing when a = b.
// The yaw cruise of a turn at rest: its rate (kCruiseShare of the yaw-rate limit) and the
// duration of each ramp to it from rest. A ramp is a smoothstep of the rate: its yaw
// acceleration peaks at 35/16 rate / T and it turns by rate T / 2 (2 % of kMaxYawAcc to spare).
struct YawCruise {
  double rate, t_ramp;
  explicit YawCruise(const MotionLimits& limits)
      : rate(kCruiseShare * limits.max_yaw_rate),
        t_ramp(1.02 * (35.0 / 16.0) * rate / kMaxYawAcc) {}
};

bool turnInPlace(const Vec3& p, double a, double b, const MotionLimits& limits, Trajectory& out) {
  if (std::abs(b - a) < 1e-9) return true;
  auto at = [&](double yaw, double rate) {
    FlatState s;
    s.p = p;
    s.yaw = yaw;
    s.yaw_rate = rate;
    return s;
  };
  PolyPiece single;
  if (!solveTracked({at(a, 0.0), at(b, 0.0)}, limits, single)) return false;
  const YawCruise cruise(limits);
  const double w = std::copysign(cruise.rate, b - a), t_ramp = cruise.t_ramp;
  const double ramp = 0.5 * w * t_ramp;
  const double t_cruise = (std::abs(b - a) - 2.0 * std::abs(ramp)) / std::abs(w);
  if (t_cruise > 0.0 && 2.0 * t_ramp + t_cruise < single.duration) {
    out.append(solvePiece({at(a, 0.0), at(a + ramp, w)}, t_ramp));
    out.append(solvePiece({at(a + ramp, w), at(b - ramp, w)}, t_cruise));
    out.append(solvePiece({at(b - ramp, w), at(b, 0.0)}, t_ramp));
  } else {
    out.append(single);
  }
  return true;
}

// Seconds turnInPlace takes for a turn by `angle` (the cruise exactly, the single piece to a
// few per cent): for the estimate that preselects global targets.
double turnSeconds(double angle, const MotionLimits& limits) {
  angle = std::abs(angle);
  if (angle < 1e-9) return 0.0;
  const YawCruise cruise(limits);
  const double w = cruise.rate, t_ramp = cruise.t_ramp;
  if (angle > w * t_ramp) return 2.0 * t_ramp + (angle - w * t_ramp) / w;
  // A rest-to-rest piece: its rate peaks at 35/16 of the mean, its acceleration at ~7.5
  // angle / T^2.
  return std::max(35.0 / 16.0 * angle / limits.max_yaw_rate, std::sqrt(7.5 * angle / kMaxYawAcc));
}

// The trajectory along the waypoints from rest at way[0] (yaw yaw0) to rest at the last one,
// turned to view_yaw, flown so that the ToF camera sees where the vehicle goes (FUEL and
// GBPlanner also look along the path): on every segment the heading stays within
// `tolerance` of the segment's horizontal direction, turning by at most that much while it
// flies; a larger change of heading (at the start, at a waypoint, to the view at the end) is
// made at rest. A segment the ToF camera does not see from that heading (`seen`: steep
// climbs and descents) is flown at `blind_speed` at most. `through` > 0: the vehicle passes
// interior waypoints whose turn is at most 2 x tolerance (the heading there is the turn's
// bisector, the direction of travel) without stopping, at `through` x kCruiseShare of the
// speed limit times the cosine of the turn, along the bisector; the speeds are lowered where
// the segments are too short to reach them at 40 % of the acceleration limit. Such pieces
// leave the straight segments, so the caller checks the trajectory; otherwise the vehicle
// stops at every waypoint and keeps to the segments.
bool pathTrajectory(const std::vector<Vec3>& way, double yaw0, double view_yaw,
                    const MotionLimits& limits, double tolerance, double blind_speed,
                    const std::function<bool(const Vec3&, double, const Vec3&)>& seen,
                    double through, Trajectory& out) {
  const size_t n = way.size();
  std::vector<Vec3> u(n - 1);
  std::vector<double> length(n - 1), heading(n - 1);
  std::vector<MotionLimits> seg_limits(n - 1, limits);
  for (size_t i = 0; i + 1 < n; ++i) {
    const Vec3 d = way[i + 1] - way[i];
    length[i] = d.norm();
    u[i] = length[i] > 1e-9 ? Vec3(d / length[i]) : Vec3::Zero();
    // A (near) vertical segment has no direction to look along: it keeps the heading before.
    const double prev = i == 0 ? yaw0 : heading[i - 1];
    heading[i] = std::hypot(u[i].x(), u[i].y()) > 1e-3
                     ? prev + wrapAngle(std::atan2(u[i].y(), u[i].x()) - prev)
                     : prev;
    if (!seen(way[i], heading[i], u[i]))
      seg_limits[i].max_speed = std::min(limits.max_speed, blind_speed);
  }
  // The heading where each segment starts and ends (continuous values), within `tolerance`
  // of the segment's own: at a waypoint whose change of heading is at most 2 x tolerance the
  // segments meet halfway, at a larger one each turns by `tolerance` towards the other and
  // the rest is turned at rest; the first segment starts from yaw0 and the last ends at
  // view_yaw the same way.
  auto toward = [&](double from, double to) {
    return from + std::clamp(to - from, -tolerance, tolerance);
  };
  std::vector<double> depart(n - 1), arrive(n - 1);
  depart[0] = toward(heading[0], yaw0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const double change = heading[i] - heading[i - 1];
    if (std::abs(change) <= 2.0 * tolerance) {
      arrive[i - 1] = depart[i] = heading[i - 1] + 0.5 * change;
    } else {
      arrive[i - 1] = toward(heading[i - 1], heading[i]);
      depart[i] = toward(heading[i], heading[i - 1]);
    }
  }
  arrive[n - 2] = toward(heading[n - 2], heading[n - 2] + wrapAngle(view_yaw - heading[n - 2]));
  std::vector<double> speed(n, 0.0);
  std::vector<Vec3> dir(n, Vec3::Zero());
  if (through > 0.0) {
    const double a_eff = 0.4 * limits.max_accel;
    for (size_t i = 1; i + 1 < n; ++i) {
      const double c = u[i - 1].dot(u[i]);
      const Vec3 bisector = u[i - 1] + u[i];
      // Passed without a stop only where the heading needs no turn at rest: the segments
      // meet at the bisector's heading.
      if (c <= 0.0 || bisector.norm() < 1e-9 || std::abs(arrive[i - 1] - depart[i]) > 1e-9)
        continue;
      dir[i] = bisector.normalized();
      speed[i] = through * kCruiseShare * c *
                 std::min(seg_limits[i - 1].max_speed, seg_limits[i].max_speed);
    }
    for (size_t i = 1; i < n; ++i)
      speed[i] =
          std::min(speed[i], std::sqrt(speed[i - 1] * speed[i - 1] + 2 * a_eff * length[i - 1]));
    for (size_t i = n - 1; i-- > 0;)
      speed[i] = std::min(speed[i], std::sqrt(speed[i + 1] * speed[i + 1] + 2 * a_eff * length[i]));
  }
  out = Trajectory();
  FlatState at;
  at.p = way[0];
  at.yaw = yaw0;
  for (size_t i = 0; i + 1 < n; ++i) {
    if (speed[i] == 0.0) {
      if (!turnInPlace(at.p, at.yaw, depart[i], limits, out)) return false;
      at.yaw = depart[i];
    }
    const double yaw_per_m = length[i] > 1e-9 ? (arrive[i] - depart[i]) / length[i] : 0.0;
    const double yaw_per_m_next =
        i + 2 < n && length[i + 1] > 1e-9 ? (arrive[i + 1] - depart[i + 1]) / length[i + 1] : 0.0;
    FlatState next;
    next.p = way[i + 1];
    next.v = speed[i + 1] * dir[i + 1];
    next.yaw = arrive[i];
    next.yaw_rate = 0.5 * (yaw_per_m + yaw_per_m_next) * speed[i + 1];
    Trajectory run;
    if (!segmentRun(at, next, seg_limits[i], run)) return false;
    for (const PolyPiece& piece : run.pieces()) out.append(piece);
    at = next;
  }
  return turnInPlace(at.p, at.yaw, at.yaw + wrapAngle(view_yaw - at.yaw), limits, out);
}

}  // namespace

const char* GlobalPlan::outcomeName(Outcome o) {
  switch (o) {
    case kFound:
      return "found";
    case kNoTargets:
      return "no_targets";
    case kStartBlocked:
      return "start_blocked";
    case kNoViewpoint:
      return "no_viewpoint";
    case kBelowMinGain:
      return "below_min_gain";
    case kNoClearPath:
      return "no_clear_path";
  }
  return "unknown";
}

std::vector<const TargetCluster*> consideredTargets(const std::vector<TargetCluster>& clusters,
                                                    const std::set<std::int64_t>& given_up,
                                                    const Vec3& from, const GlobalConfig& config) {
  std::vector<const TargetCluster*> targets;
  for (const TargetCluster& c : clusters)
    if (!given_up.count(c.key()) &&
        (c.centroid - from).cwiseAbs().maxCoeff() < config.search_radius - config.view_distance_max)
      targets.push_back(&c);
  std::stable_sort(targets.begin(), targets.end(),
                   [&](const TargetCluster* a, const TargetCluster* b) {
                     return (a->centroid - from).squaredNorm() < (b->centroid - from).squaredNorm();
                   });
  const size_t cap = static_cast<size_t>(config.max_targets);
  if (targets.size() <= cap) return targets;
  size_t of_kind[2] = {0, 0};
  for (const TargetCluster* c : targets) ++of_kind[c->kind];
  size_t quota[2] = {std::min(of_kind[0], cap / 2), std::min(of_kind[1], cap / 2)};
  const int spare = quota[0] < cap / 2 ? 1 : 0;  // the kind that takes the spare places
  quota[spare] = std::min(of_kind[spare], cap - quota[1 - spare]);
  std::vector<const TargetCluster*> kept;
  for (const TargetCluster* c : targets)
    if (quota[c->kind] > 0) {
      --quota[c->kind];
      kept.push_back(c);
    }
  return kept;
}

GlobalPlanner::GlobalPlanner(const GlobalConfig& config, const FeasibilityChecker& checker,
                             const LatticeConfig& lattice, const Planner& planner)
    : config_(config), checker_(checker), lattice_(lattice), planner_(planner) {}

GlobalPlan GlobalPlanner::plan(const VoxelMap& map, const std::vector<TargetCluster>& clusters,
                               const std::set<std::int64_t>& given_up,
                               const FlatState& start) const {
  GlobalPlan out;
  MotionLimits limits = lattice_.limits;
  limits.max_speed = std::min(limits.max_speed, config_.max_speed);
  const GridGeometry& mg = map.geometry();
  const double res = mg.resolution;
  const Vec3& axes = checker_.semiAxes();
  const FeasibilityConfig& fc = checker_.config();

  // 1. Come to rest first (the lattice's gentle stop) unless at rest already.
  Trajectory traj;
  // At rest means no motion of any order, yaw included: a rest-to-rest piece from a state
  // still turning would jump the yaw rate, which the controller pays for in position (5 cm
  // in the building, beyond the tracking bound the checks assume).
  const bool at_rest = start.v.norm() < 1e-9 && start.a.norm() < 1e-9 && start.j.norm() < 1e-9 &&
                       std::abs(start.yaw_rate) < 1e-9 && std::abs(start.yaw_acc) < 1e-9;
  Vec3 p_rest = start.p;
  double yaw = start.yaw;
  if (!at_rest) {
    const PolyPiece stop = stopAndHoverPiece(start, lattice_.limits, lattice_.hover_duration);
    traj.append(stop);
    const FlatState end = stop.sample(stop.duration);
    p_rest = end.p;
    yaw = end.yaw;
  }

  std::vector<const TargetCluster*> targets =
      consideredTargets(clusters, given_up, p_rest, config_);
  out.outcome = GlobalPlan::kNoTargets;
  if (targets.empty()) return out;

  // 2. The box: start and the targets with their viewpoints, in the altitude band; targets
  // are added nearest first while the box stays within kMaxCells (its state, distances and
  // parents take 13 bytes a cell: 52 MB at most, whatever the scene's size).
  constexpr double kMaxCells = 4.0e6;
  const bool any_inspect = std::any_of(targets.begin(), targets.end(),
                                       [](const TargetCluster* c) { return c->inspect; });
  const double view_max = any_inspect
                              ? std::max(config_.view_distance_max, config_.inspect_distance[1])
                              : config_.view_distance_max;
  const Vec3 reach = Vec3::Constant(view_max) + axes + Vec3::Constant(2 * res);
  const double z_band_lo = std::min(fc.z_min, p_rest.z()) - axes.z() - 2 * res;
  const double z_band_hi = std::max(fc.z_max, p_rest.z()) + axes.z() + 2 * res;
  auto cellsOf = [&](Vec3 a, Vec3 b, Vec3i& c_a, Vec3i& c_b) {
    a.z() = std::max(a.z(), z_band_lo);
    b.z() = std::min(b.z(), z_band_hi);
    c_a = mg.cellOf(a).cwiseMax(Vec3i::Zero());
    c_b = mg.cellOf(b).cwiseMin(mg.dims - Vec3i::Ones());
    const Vec3i n = (c_b - c_a + Vec3i::Ones()).cwiseMax(Vec3i::Zero());
    return static_cast<double>(n.x()) * n.y() * n.z();
  };
  Vec3 lo = p_rest - axes - Vec3::Constant(2 * res), hi = p_rest + axes + Vec3::Constant(2 * res);
  Vec3i c_lo, c_hi;
  size_t kept = 0;
  for (; kept < targets.size(); ++kept) {
    const Vec3 a = lo.cwiseMin(targets[kept]->centroid - reach);
    const Vec3 b = hi.cwiseMax(targets[kept]->centroid + reach);
    if (cellsOf(a, b, c_lo, c_hi) > kMaxCells) break;
    lo = a;
    hi = b;
  }
  targets.resize(kept);
  out.targets = static_cast<int>(targets.size());
  if (targets.empty() || cellsOf(lo, hi, c_lo, c_hi) <= 0.0) return out;
  out.outcome = GlobalPlan::kStartBlocked;
  LocalBlockedGrid local;
  local.map_offset = c_lo;
  local.geometry =
      GridGeometry(mg.origin + c_lo.cast<double>() * res, res, c_hi - c_lo + Vec3i::Ones());
  local.blocked.assign(static_cast<size_t>(local.geometry.numCells()), kCellClear);
  FeasibilityChecker::fill(map, local);
  const ClearanceMasks masks = FeasibilityChecker::masks(local, axes);
  // FeasibilityConfig::hit_keep: the cells that have held a return, for the blind samples of
  // the trajectories (step 6).
  const LocalBlockedGrid hits =
      fc.hit_keep ? FeasibilityChecker::hitCells(map, local) : LocalBlockedGrid();
  const GridGeometry& g = local.geometry;
  // Global moves keep to view_z_min and above (down to the start's altitude if it is lower):
  // low flight among furniture is the local planner's, which looks where it goes.
  const double z_lo = std::min(std::max(fc.z_min, config_.view_z_min), p_rest.z());
  const double z_hi = std::max(fc.z_max, p_rest.z());
  std::int64_t n_exact = 0;
  auto clearAt = [&](const Vec3& p) {
    return p.z() >= z_lo && p.z() <= z_hi &&
           FeasibilityChecker::depthMasked(local, masks, p, axes, false, n_exact) >= 1.0;
  };
  auto segmentClear = [&](const Vec3& a, const Vec3& b) {
    const int n =
        std::max(1, static_cast<int>(std::ceil((b - a).norm() / lattice_.sample_spacing)));
    for (int k = 0; k <= n; ++k)
      if (!clearAt(a + (b - a) * (static_cast<double>(k) / n))) return false;
    return true;
  };

  // 3. Dijkstra over traversable cell centres from the rest point. A cell is classified when
  // the search first reaches it (most of a large box is never reached: unknown space, rooms
  // behind closed doors).
  const std::int64_t n_cells = g.numCells();
  constexpr std::uint8_t kUnclassified = 2;
  std::vector<std::uint8_t> trav(static_cast<size_t>(n_cells), kUnclassified);
  auto traversable = [&](std::int64_t i) {
    std::uint8_t& t = trav[static_cast<size_t>(i)];
    if (t == kUnclassified) t = clearAt(g.center(g.coords(i)));
    return t == 1;
  };
  // The sources: the rest point's own cell, or, where its centre is not clear (the vehicle
  // rests a few centimetres from where the inflated vehicle would touch, as under a door's
  // lintel), the cells within kStartReach cells whose centres are clear and reached from the
  // rest point by a clear segment. Before, such a start found no path at all, and the vehicle
  // waited where it was (up to 54 s pinned in a door of the building).
  const Vec3i s_c = g.cellOf(p_rest);
  if (!g.inside(s_c)) return out;
  std::vector<std::int64_t> sources;
  if (traversable(g.index(s_c)) && segmentClear(p_rest, g.center(s_c))) {
    sources.push_back(g.index(s_c));
  } else {
    constexpr int kStartReach = 2;
    for (int dz = -kStartReach; dz <= kStartReach; ++dz)
      for (int dy = -kStartReach; dy <= kStartReach; ++dy)
        for (int dx = -kStartReach; dx <= kStartReach; ++dx) {
          const Vec3i c = s_c + Vec3i(dx, dy, dz);
          if ((dx || dy || dz) && g.inside(c) && traversable(g.index(c)) &&
              segmentClear(p_rest, g.center(c)))
            sources.push_back(g.index(c));
        }
  }
  if (sources.empty()) return out;
  out.outcome = GlobalPlan::kNoViewpoint;
  // The 26 neighbours: flat offset and step length, in (dz, dy, dx) order.
  struct Step {
    int dx, dy, dz;
    std::int64_t offset;
    float length;
  };
  std::vector<Step> steps;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dx || dy || dz)
          steps.push_back(
              {dx, dy, dz, (static_cast<std::int64_t>(dz) * g.dims.y() + dy) * g.dims.x() + dx,
               static_cast<float>(res * std::sqrt(double(dx * dx + dy * dy + dz * dz)))});
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> dist(static_cast<size_t>(n_cells), inf);
  std::vector<std::int64_t> parent(static_cast<size_t>(n_cells), -1);
  // A queue item is the distance's bits above the cell index in one word: distances are
  // finite and >= 0, whose float bits order as the values do, and the box has fewer than
  // 2^32 cells (kMaxCells), so items order by distance, ties by the lower index, as pairs
  // would, at half the size and one comparison.
  static_assert(kMaxCells < 4294967296.0, "cell indices of the box must fit in 32 bits");
  auto item = [](float d, std::int64_t i) {
    std::uint32_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    return static_cast<std::uint64_t>(bits) << 32 | static_cast<std::uint64_t>(i);
  };
  std::priority_queue<std::uint64_t, std::vector<std::uint64_t>, std::greater<std::uint64_t>> queue;
  for (const std::int64_t s : sources) {
    dist[static_cast<size_t>(s)] = static_cast<float>((g.center(g.coords(s)) - p_rest).norm());
    queue.push(item(dist[static_cast<size_t>(s)], s));
  }
  while (!queue.empty()) {
    const std::uint64_t top = queue.top();
    queue.pop();
    const std::int64_t i = static_cast<std::int64_t>(top & 0xFFFFFFFFu);
    const std::uint32_t bits = static_cast<std::uint32_t>(top >> 32);
    float d;
    std::memcpy(&d, &bits, sizeof d);
    if (d > dist[static_cast<size_t>(i)]) continue;
    const Vec3i c = g.coords(i);
    // Away from the box's faces every neighbour is inside: no test per neighbour.
    const bool interior = (c.array() > 0).all() && (c.array() < g.dims.array() - 1).all();
    for (const Step& st : steps) {
      if (!interior && !g.inside(c + Vec3i(st.dx, st.dy, st.dz))) continue;
      const std::int64_t j = i + st.offset;
      if (!traversable(j)) continue;
      const float nd = d + st.length;
      if (nd < dist[static_cast<size_t>(j)]) {
        dist[static_cast<size_t>(j)] = nd;
        parent[static_cast<size_t>(j)] = i;
        queue.push(item(nd, j));
      }
    }
  }

  // 4. Viewpoints: reachable cells around each target with a line of sight to it.
  struct Viewpoint {
    int target;
    std::int64_t cell;
    double yaw;
    double travel;
  };
  // Each target's viewpoints on their own (in parallel), then listed in target order: the
  // same list for any thread count.
  std::vector<std::vector<Viewpoint>> per_target(targets.size());
  const int n_targets = static_cast<int>(targets.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (int ti = 0; ti < n_targets; ++ti) {
    const size_t t = static_cast<size_t>(ti);
    std::vector<Viewpoint>& mine = per_target[t];
    const Vec3& c = targets[t]->centroid;
    const bool inspect = targets[t]->inspect;
    const double r_min = inspect ? config_.inspect_distance[0] : config_.view_distance_min;
    const double r_max = inspect ? config_.inspect_distance[1] : config_.view_distance_max;
    const int wanted = inspect ? config_.inspect_viewpoints : config_.viewpoints_per_target;
    const Vec3i a = g.cellOf(c - Vec3::Constant(r_max)).cwiseMax(Vec3i::Zero());
    const Vec3i b = g.cellOf(c + Vec3::Constant(r_max)).cwiseMin(g.dims - Vec3i::Ones());
    std::vector<std::pair<float, std::int64_t>> near;
    for (int z = a.z(); z <= b.z(); z += 2)
      for (int y = a.y(); y <= b.y(); y += 2)
        for (int x = a.x(); x <= b.x(); x += 2) {
          const std::int64_t i = g.index(x, y, z);
          // A candidate to inspect may be close (its unseen side is what counts), in the
          // sectors not yet seen only.
          if (dist[static_cast<size_t>(i)] == inf ||
              (!inspect && dist[static_cast<size_t>(i)] < config_.min_travel))
            continue;
          const Vec3 d = g.center(Vec3i(x, y, z)) - c;
          const double r = d.norm();
          if (r < r_min || r > r_max) continue;
          if (inspect && !((targets[t]->allowed_sectors >> bearingSector(d)) & 1)) continue;
          near.push_back({dist[static_cast<size_t>(i)], i});
        }
    // Nearest first (by path length, then index: a total order); most targets take their
    // viewpoints among the first few, so a heap, not a full sort.
    std::make_heap(near.begin(), near.end(), std::greater<>());
    int taken = 0;
    while (!near.empty() && taken < wanted) {
      std::pop_heap(near.begin(), near.end(), std::greater<>());
      const auto [d, i] = near.back();
      near.pop_back();
      const Vec3 p = g.center(g.coords(i));
      const Vec3 to = c - p;
      const double view_yaw = std::atan2(to.y(), to.x());
      // The camera the target is for (thermal targets: the thermal camera, frontiers: the ToF
      // camera) must have its centroid in the image, facing it: a level camera sees a person
      // on the floor only from low or far. Tested first: a projection costs less than the
      // line of sight.
      if (!planner_.viewGain().inView(poseFromXyzYaw(p, view_yaw), c,
                                      targets[t]->kind == TargetCluster::kThermal))
        continue;
      // Line of sight: no occupied cell between, the target's own cells excepted (a
      // candidate to inspect: its cells within its radius, as InspectionTracker sees it).
      const bool sight = lineOfSight(
          g, p, c,
          [&](std::int64_t k) { return local.blocked[static_cast<size_t>(k)] == kCellOccupied; },
          [&](const Vec3& e) {
            return inspect ? std::hypot(e.x(), e.y()) <= targets[t]->radius : e.norm() <= 1.5 * res;
          });
      if (!sight) continue;
      if (inspect && config_.inspect_margin > 0.0 &&
          FeasibilityChecker::depthNear(local, p, axes + Vec3::Constant(config_.inspect_margin)) <
              1.0)
        continue;
      mine.push_back({static_cast<int>(t), i, view_yaw, d});
      ++taken;
    }
  }
  std::vector<Viewpoint> viewpoints;
  for (const std::vector<Viewpoint>& v : per_target)
    viewpoints.insert(viewpoints.end(), v.begin(), v.end());
  if (viewpoints.empty()) return out;

  // The ToF camera sees a segment flown at a heading when a point 1 m along it is in its
  // image (within its range).
  const double tolerance = config_.heading_tolerance_deg * kPi / 180.0;
  auto seen = [&](const Vec3& p, double heading, const Vec3& u) {
    return planner_.viewGain().inView(poseFromXyzYaw(p, heading), p + u, false);
  };
  const SeenDirection tofSees = [&](const Vec3& d) { return planner_.viewGain().tofSees(d); };

  // 5. Score: three views per viewpoint by the strategy's own terms, per second of travel.
  CandidateViews cv;
  for (size_t v = 0; v < viewpoints.size(); ++v) {
    const Viewpoint& vp = viewpoints[v];
    cv.edge_parent.push_back(-1);
    cv.view_begin.push_back(static_cast<int>(cv.views.size()));
    const Vec3 p = g.center(g.coords(vp.cell));
    for (const double dyaw : {-0.5, 0.0, 0.5}) cv.views.push_back(poseFromXyzYaw(p, vp.yaw + dyaw));
    cv.candidate_end_edge.push_back(static_cast<int>(v));
    // The turns at rest as if the path were straight: from the heading to the bearing of the
    // viewpoint, from there to the view (each less the tolerance flown).
    const Vec3 to = p - p_rest;
    const double bearing = std::hypot(to.x(), to.y()) > 1e-3 ? std::atan2(to.y(), to.x()) : yaw;
    auto atRest = [&](double from, double to_yaw) {
      return turnSeconds(std::max(0.0, std::abs(wrapAngle(to_yaw - from)) - tolerance), limits);
    };
    cv.candidate_duration.push_back(1.5 * vp.travel / limits.max_speed + atRest(yaw, bearing) +
                                    atRest(bearing, vp.yaw) + lattice_.hover_duration);
    cv.feasible.push_back(1);
  }
  cv.view_begin.push_back(static_cast<int>(cv.views.size()));
  const Selection sel = planner_.select(planner_.mapView(map), cv);
  const Strategy strategy = planner_.config().strategy;
  std::vector<int> order;
  for (size_t v = 0; v < viewpoints.size(); ++v)
    if (sel.candidates[v].gain.total(strategy) >= config_.min_gain)
      order.push_back(static_cast<int>(v));
  // Person search: a warm target's rate counts warm_weight times.
  auto weight = [&](size_t v) {
    return targets[static_cast<size_t>(viewpoints[v].target)]->warm ? config_.warm_weight : 1.0;
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return sel.candidates[static_cast<size_t>(a)].rate * weight(static_cast<size_t>(a)) >
           sel.candidates[static_cast<size_t>(b)].rate * weight(static_cast<size_t>(b));
  });
  out.reachable = static_cast<int>(order.size());
  out.outcome = order.empty() ? GlobalPlan::kBelowMinGain : GlobalPlan::kNoClearPath;

  // 6. The paths to the best few viewpoints by that estimate, each shortened, turned into a
  // trajectory and checked by the strict rule; the best by gain per second of the actual
  // trajectory wins (the estimate only preselects).
  constexpr size_t kPaths = 6;
  double best_rate = -1.0;
  for (size_t k = 0; k < order.size() && k < kPaths; ++k) {
    const Viewpoint& vp = viewpoints[static_cast<size_t>(order[k])];
    std::vector<Vec3> cells;
    for (std::int64_t i = vp.cell; i >= 0; i = parent[static_cast<size_t>(i)])
      cells.push_back(g.center(g.coords(i)));
    cells.push_back(p_rest);
    std::reverse(cells.begin(), cells.end());
    // Line of sight shortening; a step between neighbouring cells is checked as well.
    std::vector<Vec3> way = {cells.front()};
    bool ok = true;
    for (size_t at = 0; at + 1 < cells.size() && ok;) {
      size_t next = 0;
      for (size_t j = cells.size() - 1; j > at; --j)
        if (segmentClear(cells[at], cells[j])) {
          next = j;
          break;
        }
      if (next == 0) ok = false;
      way.push_back(cells[next]);
      at = next;
    }
    if (!ok) continue;
    double length = 0.0;
    for (size_t w = 1; w < way.size(); ++w) length += (way[w] - way[w - 1]).norm();
    // The heading to stop at: the view's, or up to kViewSlack short of it towards the
    // arrival heading (the scored views span +-0.5 rad) where the target would still be in
    // its camera's image at twice the difference, so in the middle of it: a shorter turn.
    double view_yaw = vp.yaw;
    const Vec3 last = way.back() - way[way.size() - 2];
    if (std::hypot(last.x(), last.y()) > 1e-3) {
      constexpr double kViewSlack = 0.5;
      double offset =
          std::clamp(wrapAngle(std::atan2(last.y(), last.x()) - vp.yaw), -kViewSlack, kViewSlack);
      const TargetCluster& target = *targets[static_cast<size_t>(vp.target)];
      auto inMiddle = [&](double off) {
        return planner_.viewGain().inView(poseFromXyzYaw(way.back(), vp.yaw + 2.0 * off),
                                          target.centroid, target.kind == TargetCluster::kThermal);
      };
      int halvings = 0;
      while (offset != 0.0 && !inMiddle(offset)) offset = ++halvings < 4 ? 0.5 * offset : 0.0;
      view_yaw = vp.yaw + offset;
    }
    // Through the waypoints at full or half speed, or stopping at each (on the checked
    // straight segments): the fastest of them that is clear. Doors leave the inflated vehicle
    // a few centimetres of play, so a fast pass is often not.
    Trajectory t;
    bool clear = false;
    for (const double through : {1.0, 0.5, 0.0}) {
      // Without an interior waypoint the three are the same trajectory: build and check it once.
      if (through < 1.0 && way.size() <= 2) break;
      Trajectory path;
      if (!pathTrajectory(way, yaw, view_yaw, limits, tolerance, config_.blind_speed, seen, through,
                          path))
        continue;
      Trajectory whole = traj;
      for (const PolyPiece& piece : path.pieces()) whole.append(piece);
      const bool inspect = targets[static_cast<size_t>(vp.target)]->inspect;
      whole.append(
          PolyPiece::constant(way.back(), whole.sample(whole.duration()).yaw,
                              inspect ? std::max(lattice_.hover_duration, config_.inspect_dwell)
                                      : lattice_.hover_duration));
      if (clear && whole.duration() >= t.duration()) continue;
      const std::vector<Vec3> samples =
          pathSamples(whole, 0.0, lattice_.sample_spacing, lattice_.limits.max_speed);
      if (!checker_.pathClearLocal(local, samples, at_rest)) continue;
      if (fc.hit_keep && !checker_.blindClearLocal(
                             hits, samples,
                             blindSamples(whole, 0.0, lattice_.sample_spacing,
                                          lattice_.limits.max_speed, kHitKeepBlindSpeed, tofSees)))
        continue;
      t = whole;
      clear = true;
    }
    if (!clear) continue;
    const Vec3 p = way.back();
    const double y = t.sample(t.duration()).yaw;
    const double gain = sel.candidates[static_cast<size_t>(order[k])].gain.total(strategy);
    const double rate = gain / t.duration() * weight(static_cast<size_t>(order[k]));
    if (rate <= best_rate) continue;
    best_rate = rate;
    out.found = true;
    out.outcome = GlobalPlan::kFound;
    out.trajectory = t;
    out.target = *targets[static_cast<size_t>(vp.target)];
    out.viewpoint = p;
    out.view_yaw = y;
    out.gain = gain;
    out.travel_time = t.duration();
    out.path_length = length;
  }
  return out;
}

}  // namespace mmx
