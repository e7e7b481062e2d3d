#include <cmath>
#include <random>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace uavgeo
