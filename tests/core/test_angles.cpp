#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "support/test_random.hpp"
#include "uavgeo/core/geometry.hpp"

namespace uavgeo {
namespace {

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(3.0 * kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_NEAR(wrap_angle(kTwoPi + 0.25), 0.25, 1e-15);
  EXPECT_NEAR(wrap_angle(-kTwoPi - 0.25), -0.25, 1e-15);
}

TEST(WrapAngle, PreservesAngleModuloTwoPi) {
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> angle(-40.0, 40.0);
  for (int i = 0; i < 10000; ++i) {
    const double a = angle(engine);
    const double w = wrap_angle(a);
    ASSERT_GT(w, -kPi);
    ASSERT_LE(w, kPi);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
  }
}

// The estimator's wrap: bit for bit wrap_angle() wherever a residual can be.
TEST(WrapAngleNear, IsWrapAngleWithinThreePi) {
  testing::TestRandom rng(31, 0);
  for (int i = 0; i < 100000; ++i) {
    const double a = (rng.uniform() * 2.0 - 1.0) * 3.0 * kPi;
    ASSERT_EQ(wrap_angle_near(a), wrap_angle(a)) << a;
  }
  for (const double a : {kPi, -kPi, std::nextafter(kPi, 4.0), std::nextafter(-kPi, -4.0), 0.0, -0.0,
                         std::nextafter(3.0 * kPi, 0.0), std::nextafter(-3.0 * kPi, 0.0)})
    EXPECT_EQ(wrap_angle_near(a), wrap_angle(a)) << a;
  EXPECT_EQ(std::abs(wrap_angle_near(3.0 * kPi)), kPi);
}

}  // namespace
}  // namespace uavgeo
