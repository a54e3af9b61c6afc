#include "mmx/planning/primitive.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace mmx {
namespace {

// End conditions of the normalised polynomial q(s) = sum d_k s^k, s = tau / T, on the
// coefficients d4..d7 (d0..d3 are fixed by the start): rows are q, q', q'', q''' at s = 1.
const Eigen::Matrix4d& endConditionInverse() {
  static const Eigen::Matrix4d inv = [] {
    Eigen::Matrix4d m;
    m << 1, 1, 1, 1,     //
        4, 5, 6, 7,      //
        12, 20, 30, 42,  //
        24, 60, 120, 210;
    return Eigen::Matrix4d(m.inverse());
  }();
  return inv;
}

// Coefficients c[0..3] from the start's value and derivatives, and c[4..4+n) from the
// normalised d4.. (q(s) = sum d_k s^k, s = tau / T): c_k = d_k / T^k.
void writeCoefficients(const double start[4], const double* d, int n, double T, double* c) {
  c[0] = start[0];
  c[1] = start[1];
  c[2] = 0.5 * start[2];
  c[3] = start[3] / 6.0;
  double Tk = T * T * T * T;
  for (int k = 4; k < 4 + n; ++k) {
    c[k] = d[k - 4] / Tk;
    Tk *= T;
  }
}

void solveAxis(const double start[4], const double end[4], double T, double* c) {
  const double T2 = T * T, T3 = T2 * T;
  const double d0 = start[0], d1 = start[1] * T, d2 = 0.5 * start[2] * T2, d3 = start[3] * T3 / 6.0;
  Eigen::Vector4d r;
  r << end[0] - (d0 + d1 + d2 + d3), end[1] * T - (d1 + 2 * d2 + 3 * d3),
      end[2] * T2 - (2 * d2 + 6 * d3), end[3] * T3 - 6 * d3;
  const Eigen::Vector4d d = endConditionInverse() * r;
  writeCoefficients(start, d.data(), 4, T, c);
}

// The same end conditions with the end value free: the least-snap piece then meets the
// natural condition q^(7)(1) = 0, so d7 = 0 and the rows q', q'', q''' at s = 1 fix d4..d6.
const Eigen::Matrix3d& freeEndConditionInverse() {
  static const Eigen::Matrix3d inv = [] {
    Eigen::Matrix3d m;
    m << 4, 5, 6,    //
        12, 20, 30,  //
        24, 60, 120;
    return Eigen::Matrix3d(m.inverse());
  }();
  return inv;
}

// One axis of a stop to rest: start value and derivatives `start`, zero first to third
// derivatives at T, the end value free (coefficients c[0..7], c[7] = 0).
void solveFreeEndStopAxis(const double start[4], double T, double* c) {
  const double T2 = T * T, T3 = T2 * T;
  const double d1 = start[1] * T, d2 = 0.5 * start[2] * T2, d3 = start[3] * T3 / 6.0;
  const Eigen::Vector3d r(-(d1 + 2 * d2 + 3 * d3), -(2 * d2 + 6 * d3), -6 * d3);
  const Eigen::Vector3d d = freeEndConditionInverse() * r;
  writeCoefficients(start, d.data(), 3, T, c);
  c[7] = 0.0;
}

// The largest of |v|/max_speed, |a|/max_accel, |yaw rate|/max_yaw_rate and |yaw
// acceleration|/max_yaw_acc (inv_wa = 0 without that limit) at sample k of n (a NaN term is
// never the largest: std::max keeps its first argument unless it is less).
inline double sampleRatio(const PolyPiece& piece, int k, int n, double inv_v, double inv_a,
                          double inv_w, double inv_wa) {
  const double tau = piece.duration * k / (n - 1);
  double o[4];
  Vec3 v, a;
  for (int i = 0; i < 3; ++i) {
    piece.evalAxis(i, tau, o);
    v[i] = o[1];
    a[i] = o[2];
  }
  piece.evalAxis(3, tau, o);
  return std::max(
      {0.0, v.norm() * inv_v, a.norm() * inv_a, std::abs(o[1]) * inv_w, std::abs(o[2]) * inv_wa});
}

// 1 / the yaw-acceleration limit, 0 without one.
double invYawAcc(const MotionLimits& limits) {
  return limits.max_yaw_acc > 0.0 ? 1.0 / limits.max_yaw_acc : 0.0;
}

}  // namespace

PolyPiece solvePiece(const BoundaryConditions& bc, double duration) {
  PolyPiece piece;
  piece.duration = duration;
  for (int i = 0; i < 3; ++i) {
    const double s[4] = {bc.start.p[i], bc.start.v[i], bc.start.a[i], bc.start.j[i]};
    const double e[4] = {bc.end.p[i], bc.end.v[i], bc.end.a[i], bc.end.j[i]};
    solveAxis(s, e, duration, piece.coeffs[static_cast<size_t>(i)].data());
  }
  const double s[4] = {bc.start.yaw, bc.start.yaw_rate, bc.start.yaw_acc, 0.0};
  const double e[4] = {bc.end.yaw, bc.end.yaw_rate, bc.end.yaw_acc, 0.0};
  solveAxis(s, e, duration, piece.coeffs[3].data());
  return piece;
}

PolyPiece solveFreeEndStop(const FlatState& start, double duration) {
  PolyPiece piece;
  piece.duration = duration;
  for (int i = 0; i < 3; ++i) {
    const double s[4] = {start.p[i], start.v[i], start.a[i], start.j[i]};
    solveFreeEndStopAxis(s, duration, piece.coeffs[static_cast<size_t>(i)].data());
  }
  const double s[4] = {start.yaw, start.yaw_rate, start.yaw_acc, 0.0};
  solveFreeEndStopAxis(s, duration, piece.coeffs[3].data());
  return piece;
}

double limitRatio(const PolyPiece& piece, const MotionLimits& limits, int n) {
  const double inv_v = 1.0 / limits.max_speed, inv_a = 1.0 / limits.max_accel,
               inv_w = 1.0 / limits.max_yaw_rate, inv_wa = invYawAcc(limits);
  double worst = 0.0;
  for (int k = 0; k < n; ++k)
    worst = std::max(worst, sampleRatio(piece, k, n, inv_v, inv_a, inv_w, inv_wa));
  return worst;
}

bool withinLimits(const PolyPiece& piece, const MotionLimits& limits, int n, double ok_ratio) {
  const double inv_v = 1.0 / limits.max_speed, inv_a = 1.0 / limits.max_accel,
               inv_w = 1.0 / limits.max_yaw_rate, inv_wa = invYawAcc(limits);
  // Sample k exceeds ok_ratio exactly when limitRatio's max over it would.
  auto exceeds = [&](int k) {
    return sampleRatio(piece, k, n, inv_v, inv_a, inv_w, inv_wa) > ok_ratio;
  };
  constexpr int kCoarse = 8;
  for (int k = 0; k < n; k += kCoarse)
    if (exceeds(k)) return false;
  for (int k = 0; k < n; ++k)
    if (k % kCoarse != 0 && exceeds(k)) return false;
  return true;
}

bool solveMinimumDuration(const BoundaryConditions& bc, const MotionLimits& limits,
                          PolyPiece& piece, const DurationSearch& search) {
  const double ok_ratio = 1.0 - search.margin;
  auto feasible = [&](double T, PolyPiece& out) {
    out = solvePiece(bc, T);
    return withinLimits(out, limits, search.check_samples, ok_ratio);
  };
  // Grow a bracket [lo, hi] with hi the first feasible duration of a geometric series,
  // then bisect: the shortest feasible duration to time_tolerance (within the bracket).
  PolyPiece candidate;
  double lo = 0.0, hi = search.min_duration;
  while (!feasible(hi, candidate)) {
    lo = hi;
    hi *= 1.25;
    if (hi > search.max_duration) return false;
  }
  PolyPiece best = candidate;
  while (hi - lo > search.time_tolerance && lo > 0.0) {
    const double mid = 0.5 * (lo + hi);
    if (feasible(mid, candidate)) {
      hi = mid;
      best = candidate;
    } else {
      lo = mid;
    }
  }
  piece = best;
  return true;
}

double pieceEnergy(const PolyPiece& piece, const EnergyModel& model, int intervals) {
  if (intervals % 2) ++intervals;
  const double k = 1.0 / std::sqrt(2.0 * model.air_density * model.disk_area);
  auto power = [&](double tau) {
    double o[4];
    Vec3 a;
    for (int i = 0; i < 3; ++i) {
      piece.evalAxis(i, tau, o);
      a[i] = o[2];
    }
    a.z() += model.gravity;
    const double thrust = model.mass * a.norm();
    return k * thrust * std::sqrt(thrust);
  };
  // Simpson's rule.
  const double h = piece.duration / intervals;
  double sum = power(0.0) + power(piece.duration);
  for (int i = 1; i < intervals; ++i) sum += (i % 2 ? 4.0 : 2.0) * power(i * h);
  return sum * h / 3.0;
}

double pieceLength(const PolyPiece& piece, int intervals) {
  if (intervals % 2) ++intervals;
  auto speed = [&](double tau) {
    double o[4];
    Vec3 v;
    for (int i = 0; i < 3; ++i) {
      piece.evalAxis(i, tau, o);
      v[i] = o[1];
    }
    return v.norm();
  };
  const double h = piece.duration / intervals;
  double sum = speed(0.0) + speed(piece.duration);
  for (int i = 1; i < intervals; ++i) sum += (i % 2 ? 4.0 : 2.0) * speed(i * h);
  return sum * h / 3.0;
}

}  // namespace mmx
