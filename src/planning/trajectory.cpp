#include "mmx/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace mmx {

FlatState PolyPiece::sample(double tau) const {
  tau = std::clamp(tau, 0.0, duration);
  FlatState s;
  double o[4];
  for (int i = 0; i < 3; ++i) {
    evalAxis(i, tau, o);
    s.p[i] = o[0];
    s.v[i] = o[1];
    s.a[i] = o[2];
    s.j[i] = o[3];
  }
  evalAxis(3, tau, o);
  s.yaw = o[0];
  s.yaw_rate = o[1];
  s.yaw_acc = o[2];
  return s;
}

PolyPiece PolyPiece::transformed(const Vec3& offset, double dyaw) const {
  PolyPiece out = *this;
  const double c = std::cos(dyaw), s = std::sin(dyaw);
  for (int k = 0; k < kNumCoeffs; ++k) {
    const double x = coeffs[0][k], y = coeffs[1][k];
    out.coeffs[0][k] = c * x - s * y;
    out.coeffs[1][k] = s * x + c * y;
  }
  out.coeffs[0][0] += offset.x();
  out.coeffs[1][0] += offset.y();
  out.coeffs[2][0] += offset.z();
  out.coeffs[3][0] += dyaw;
  return out;
}

PolyPiece PolyPiece::constant(const Vec3& p, double yaw, double duration) {
  PolyPiece out;
  for (int i = 0; i < 3; ++i) out.coeffs[static_cast<size_t>(i)][0] = p[i];
  out.coeffs[3][0] = yaw;
  out.duration = duration;
  return out;
}

Trajectory::Trajectory(std::vector<PolyPiece> pieces) {
  for (const auto& p : pieces) append(p);
}

void Trajectory::append(const PolyPiece& piece) {
  start_times_.push_back(total_);
  pieces_.push_back(piece);
  total_ += piece.duration;
}

FlatState Trajectory::sample(double t) const {
  if (pieces_.empty()) return FlatState{};
  t = std::clamp(t, 0.0, total_);
  // Last piece whose start time is <= t.
  auto it = std::upper_bound(start_times_.begin(), start_times_.end(), t);
  const size_t i =
      static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - start_times_.begin()) - 1));
  return pieces_[i].sample(t - start_times_[i]);
}

namespace {
bool blindAt(const FlatState& s, double speed, const SeenDirection& seen) {
  const double v = s.v.norm();
  return v > speed && !seen(rotationFromRpy(0, 0, s.yaw).transpose() * s.v / v);
}
}  // namespace

bool movesBlind(const PolyPiece& piece, double speed, const SeenDirection& seen) {
  constexpr int kSamples = 64;
  for (int k = 0; k <= kSamples; ++k)
    if (blindAt(piece.sample(piece.duration * k / kSamples), speed, seen)) return true;
  return false;
}

std::vector<std::uint8_t> blindSamples(const Trajectory& path, double from, double spacing,
                                       double max_speed, double speed, const SeenDirection& seen) {
  // The times of pathSamples (escape.cpp), sample for sample.
  const double dt = spacing / std::max(max_speed, 1e-6);
  const double end = path.duration();
  std::vector<std::uint8_t> blind;
  for (double t = std::min(from, end);; t += dt) {
    blind.push_back(blindAt(path.sample(std::min(t, end)), speed, seen));
    if (t >= end) break;
  }
  return blind;
}

}  // namespace mmx
