// Frame and angle conventions of SPEC §2: 2-D Cartesian, x east, y north,
// metres; angles in radians.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Core>

namespace uavgeo {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
template <typename T>
using Vec2T = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Mat2T = Eigen::Matrix<T, 2, 2>;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
// A value that does not exist: no estimate, a singular FIM, a trial not run.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }

// wrap(a) of SPEC §2: maps a to (−π, π]. Exact for |a| < 2π, which covers
// every difference of two atan2 results.
template <typename T>
T wrap_angle(T a) {
  using std::floor;
  if (a > T(kPi) || a <= T(-kPi)) {
    a -= T(kTwoPi) * floor((a + T(kPi)) / T(kTwoPi));
    // floor may land on -π exactly; the interval is open there.
    if (a <= T(-kPi)) a += T(kTwoPi);
  }
  return a;
}

// wrap_angle() for |a| <= 3π: a measured minus a predicted angle, both in
// [−π, π], or (scan) a difference of such. One shift by 2π suffices, done as
// arithmetic on selected constants: no floor (which made wrap_angle() a
// fifth of an estimator pass) and no branch, so that loops over residuals
// vectorize. Equal to wrap_angle() for |a| < 3π; ±3π give ±π.
template <typename T>
T wrap_angle_near(T a) {
  a -= a > T(kPi) ? T(kTwoPi) : T(0.0);
  return a + (a <= T(-kPi) ? T(kTwoPi) : T(0.0));
}

}  // namespace uavgeo
