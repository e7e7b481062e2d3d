// The bearing models' batched form (sensors/bearing_lanes.hpp) against their
// scalar form: the same Jacobian to the bit (one formula), the bearing within
// SLEEF's stated accuracy of libm's atan2, only on the lanes asked for, and
// the seeding grid's single-precision bearings within their stated 1e-6 rad.
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_random.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/sensors/bearing_lanes.hpp"

namespace uavgeo {
namespace {

using Lanes = Eigen::Array<double, 4, 1>;

// An offset p − r from 1 m to 200 km long, in any direction, and one on
// each half-axis, where atan2 picks ±π/2, 0 and π.
std::vector<Vec2> test_offsets(testing::TestRandom& rng, int count) {
  std::vector<Vec2> offsets{Vec2(3.0, 0.0), Vec2(0.0, 3.0), Vec2(-3.0, 0.0), Vec2(0.0, -3.0)};
  for (int i = 0; i < count; ++i) {
    const double length = std::pow(10.0, 5.3 * rng.uniform());
    const double angle = kTwoPi * rng.uniform() - kPi;
    offsets.emplace_back(length * std::cos(angle), length * std::sin(angle));
  }
  return offsets;
}

// The spacing of doubles at |value|.
double ulp_at(double value) {
  return std::nextafter(std::abs(value), std::numeric_limits<double>::infinity()) - std::abs(value);
}

TEST(BearingLanes, GradientEqualsTheModelsGradientBitForBit) {
  testing::TestRandom rng(25, 1);
  const std::vector<Vec2> offsets = test_offsets(rng, 400);
  const Vec2 uav(-45e3, 25e3);
  for (std::size_t start = 0; start + 4 <= offsets.size(); start += 4) {
    Lanes dx, dy;
    for (Eigen::Index l = 0; l < 4; ++l) {
      dx[l] = offsets[start + static_cast<std::size_t>(l)].x();
      dy[l] = offsets[start + static_cast<std::size_t>(l)].y();
    }
    const auto [gradient_x, gradient_y] = bearing_gradient_of_offset<Lanes>(dx, dy, dx * dx + dy * dy);
    for (Eigen::Index l = 0; l < 4; ++l) {
      const Vec2 emitter = uav + Vec2(dx[l], dy[l]);
      // The offset the model sees is emitter − uav, rounded again.
      const Vec2 offset = emitter - uav;
      const Vec2 expected = bearing_gradient<double>(emitter, uav);
      const auto [one_x, one_y] = bearing_gradient_of_offset<Lanes>(
          Lanes::Constant(offset.x()), Lanes::Constant(offset.y()),
          Lanes::Constant(offset.x() * offset.x() + offset.y() * offset.y()));
      EXPECT_EQ(one_x[0], expected.x());
      EXPECT_EQ(one_y[0], expected.y());
      // Lanes do not mix: each lane is the scalar formula on its own offset.
      const BearingGradient<double> scalar =
          bearing_gradient_of_offset<double>(dx[l], dy[l], dx[l] * dx[l] + dy[l] * dy[l]);
      EXPECT_EQ(gradient_x[l], scalar.x);
      EXPECT_EQ(gradient_y[l], scalar.y);
    }
  }
}

TEST(BearingLanes, BearingIsWithinSleefsAccuracyOfLibmsAtan2) {
  testing::TestRandom rng(25, 2);
  const std::vector<Vec2> offsets = test_offsets(rng, 400);
  for (std::size_t start = 0; start + 4 <= offsets.size(); start += 4) {
    Lanes dx, dy;
    for (Eigen::Index l = 0; l < 4; ++l) {
      dx[l] = offsets[start + static_cast<std::size_t>(l)].x();
      dy[l] = offsets[start + static_cast<std::size_t>(l)].y();
    }
    Lanes theta = Lanes::Constant(7.0);
    bearing_lanes(dx, dy, 0b1111u, theta);
    for (Eigen::Index l = 0; l < 4; ++l) {
      const double libm = std::atan2(dy[l], dx[l]);
      // SLEEF's 3.5 ulp against the exact value, libm's 1 ulp.
      EXPECT_LE(std::abs(theta[l] - libm), 4.5 * ulp_at(libm)) << dx[l] << ", " << dy[l];
    }
  }
}

TEST(BearingLanes, OnlyTheLanesAskedForChange) {
  const Lanes dx(1.0, -2.0, 3.0, -4.0);
  const Lanes dy(5.0, 6.0, -7.0, -8.0);
  Lanes all = Lanes::Zero();
  bearing_lanes(dx, dy, 0b1111u, all);
  for (unsigned lanes = 0; lanes < 16; ++lanes) {
    Lanes theta = Lanes::Constant(42.0);
    bearing_lanes(dx, dy, lanes, theta);
    for (Eigen::Index l = 0; l < 4; ++l) {
      // A lane's bearing does not depend on which others are computed with it.
      EXPECT_EQ(theta[l], (lanes & (1u << l)) ? all[l] : 42.0) << "lanes " << lanes << ", lane " << l;
    }
  }
}

TEST(BearingLanes, GridBearingsAreWithinAMicroradian) {
  testing::TestRandom rng(25, 3);
  const Vec2 uav(-44e3, 33e3);
  const std::vector<Vec2> offsets = test_offsets(rng, 1000);
  ASSERT_EQ(offsets.size() % kGridBearingLanes, 0u);
  std::vector<double> x, y;
  for (const Vec2& offset : offsets) {
    x.push_back(uav.x() + offset.x());
    y.push_back(uav.y() + offset.y());
  }
  std::vector<double> theta(offsets.size(), 7.0);
  grid_bearings(x.data(), y.data(), x.size(), uav, theta.data());
  for (std::size_t g = 0; g < offsets.size(); ++g) {
    const double exact = std::atan2(y[g] - uav.y(), x[g] - uav.x());
    // Near ±π the two may sit on either side of the cut.
    EXPECT_LE(std::abs(wrap_angle(theta[g] - exact)), 1e-6) << x[g] << ", " << y[g];
  }
}

}  // namespace
}  // namespace uavgeo
