// The configs of the dynamics and lattice modules: defaults pass their own checks, every key
// is listed once, and bad values are caught.
#include <gtest/gtest.h>

#include <set>

#include "config_check.hpp"
#include "mmx/dynamics/controller.hpp"
#include "mmx/dynamics/quadrotor.hpp"
#include "mmx/planning/feasibility.hpp"
#include "mmx/planning/lattice.hpp"

namespace mmx {
namespace {

template <class C>
void expectValidDefaults(std::size_t expected_keys) {
  C c;
  const test::ConfigCheck v = test::checkConfig(c);
  EXPECT_TRUE(v.errors.empty()) << v.errors.front();
  EXPECT_EQ(v.keys.size(), expected_keys);
  EXPECT_EQ(std::set<std::string>(v.keys.begin(), v.keys.end()).size(), v.keys.size());
}

TEST(Configs, DefaultsAreValidAndKeysUnique) {
  expectValidDefaults<QuadrotorConfig>(15);
  expectValidDefaults<ControllerConfig>(6);
  expectValidDefaults<LatticeConfig>(10 + 4 + 4);  // own keys + limits + energy
  expectValidDefaults<FeasibilityConfig>(6);
}

TEST(Configs, BadValuesAreCaught) {
  QuadrotorConfig q;
  q.max_motor_speed = 100.0;  // cannot lift 1.04 kg
  EXPECT_FALSE(test::checkConfig(q).errors.empty());
  q = QuadrotorConfig{};
  q.physics_rate_hz = 200.0;  // below the 500 Hz floor
  EXPECT_FALSE(test::checkConfig(q).errors.empty());
  LatticeConfig l;
  l.speed_values = {0.0, 2.0};  // above the speed limit
  EXPECT_FALSE(test::checkConfig(l).errors.empty());
  l = LatticeConfig{};
  l.depth = 0;
  EXPECT_FALSE(test::checkConfig(l).errors.empty());
  l = LatticeConfig{};
  l.limits.max_yaw_acc = -1.0;  // 0 is "no limit"; below is no limit at all
  EXPECT_FALSE(test::checkConfig(l).errors.empty());
  FeasibilityConfig f;
  f.z_max = 0.2;
  EXPECT_FALSE(test::checkConfig(f).errors.empty());
  f = FeasibilityConfig{};
  f.keep_margin = f.safety_margin + 0.01;  // a committed motion kept nearer than planned only
  EXPECT_FALSE(test::checkConfig(f).errors.empty());
  ControllerConfig c;
  c.k_rate.z() = 0.0;
  EXPECT_FALSE(test::checkConfig(c).errors.empty());
}

TEST(Configs, DefaultVehicleIsTheRotorSPelican) {
  const QuadrotorConfig q;
  // 1.0 kg body + 4 x 0.01 kg rotors; hover thrust-to-weight of the rotors' limit ~2.75.
  EXPECT_DOUBLE_EQ(q.mass, 1.04);
  const double max_thrust = 4 * q.thrust_coefficient * q.max_motor_speed * q.max_motor_speed;
  EXPECT_NEAR(max_thrust / (q.mass * q.gravity), 2.75, 0.01);
  EXPECT_GE(q.physics_rate_hz, 500.0);
}

}  // namespace
}  // namespace mmx
