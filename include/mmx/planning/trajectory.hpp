#pragma once
// Reference trajectories of the vehicle: piecewise polynomials in x, y, z and yaw (world
// frame, or body frame for the precomputed lattice), sampled as flat states for the SE(3)
// controller. A quadrotor is differentially flat in (p, yaw) (Mellinger & Kumar 2011), so
// position, its derivatives up to jerk and yaw with two derivatives are all the controller
// needs.
//
// Thread-safety: PolyPiece and Trajectory are plain values; const methods are safe to call
// concurrently.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "mmx/common/types.hpp"
#include "mmx/dynamics/flat_state.hpp"

namespace mmx {

/// One polynomial piece of degree kPolyDegree in local time tau in [0, duration]:
/// x(tau) = sum_k coeffs[0][k] tau^k, likewise y (row 1), z (row 2), yaw (row 3).
struct PolyPiece {
  static constexpr int kDegree = 7;
  static constexpr int kNumCoeffs = kDegree + 1;
  std::array<std::array<double, kNumCoeffs>, 4> coeffs{};  // [axis][power]
  double duration = 0.0;                                   // s

  /// Value and first three derivatives of axis `axis` at tau (not clamped). Inline: the
  /// limit checks and samplers call it per sample and read only some outputs, whose unused
  /// recurrences the compiler then drops (the ones they read are computed the same way).
  void evalAxis(int axis, double tau, double out[4]) const {
    // Horner for the value and the first three derivatives together.
    const auto& c = coeffs[static_cast<std::size_t>(axis)];
    double p = 0.0, d1 = 0.0, d2 = 0.0, d3 = 0.0;
    for (int k = kDegree; k >= 0; --k) {
      d3 = d3 * tau + 3.0 * d2;
      d2 = d2 * tau + 2.0 * d1;
      d1 = d1 * tau + p;
      p = p * tau + c[static_cast<std::size_t>(k)];
    }
    out[0] = p;
    out[1] = d1;
    out[2] = d2;
    out[3] = d3;
  }
  /// Flat state at local time tau, clamped to [0, duration].
  FlatState sample(double tau) const;

  /// The same piece seen from another level frame: p' = Rz(yaw) p + offset, yaw' = yaw + dyaw.
  /// Exact (the polynomial coefficients are rotated), so it commutes with sample().
  PolyPiece transformed(const Vec3& offset, double dyaw) const;

  /// A constant piece holding position p and yaw for `duration` seconds.
  static PolyPiece constant(const Vec3& p, double yaw, double duration);
};

/// A sequence of pieces, each starting where the previous one ends in time.
/// sample(t) is clamped to [0, duration()]; the pieces are expected (not checked) to be
/// continuous in p, v, a and yaw, yaw_rate, yaw_acc at their junctions.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<PolyPiece> pieces);

  void append(const PolyPiece& piece);
  double duration() const { return start_times_.empty() ? 0.0 : total_; }
  FlatState sample(double t) const;
  bool empty() const { return pieces_.empty(); }
  const std::vector<PolyPiece>& pieces() const { return pieces_; }
  /// Start time of piece i within the trajectory (s).
  double pieceStart(std::size_t i) const { return start_times_[i]; }

 private:
  std::vector<PolyPiece> pieces_;
  std::vector<double> start_times_;
  double total_ = 0.0;
};

/// `seen(d)`: whether the ToF camera sees the unit direction d of the body frame.
using SeenDirection = std::function<bool(const Vec3&)>;

/// True if the piece anywhere moves faster than `speed` in a direction `seen` rejects (64
/// samples; the velocity turned into the body frame at the piece's yaw there).
bool movesBlind(const PolyPiece& piece, double speed, const SeenDirection& seen);

/// Per sample of pathSamples(path, from, spacing, max_speed) (the same times): 1 where the
/// path moves faster than `speed` in a direction `seen` rejects.
std::vector<std::uint8_t> blindSamples(const Trajectory& path, double from, double spacing,
                                       double max_speed, double speed, const SeenDirection& seen);

}  // namespace mmx
