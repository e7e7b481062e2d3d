// The batched form of the bearing models (BearingModelBase, model_base.hpp):
// θ_i(p) of eq. (1) and its gradient for many offsets v = p − r_i at once,
// as the estimator's passes (kLanes epochs at a time) and its seeding grid
// (thousands of points per UAV) take them. The gradient is the models' own
// formula (bearing_gradient_of_offset, measurement.hpp), applied to Eigen
// arrays. The bearing is SLEEF's vectorized atan2 (3.5 ulp), where libm's
// scalar atan2, which the models' value() and the simulator's draws use, was
// a large cost of the passes. Neither atan2 can take the other's place: the
// simulator's bearings are in every stored measurement and SLEEF's in every
// stored estimate, and the two differ in the last bits.
//
// The SSE2 variants of SLEEF are named rather than dispatched at run time,
// so that every x86-64 machine computes the same bits.
#pragma once

#include <cstddef>

#include <Eigen/Core>
#include <sleef.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "uavgeo/core/geometry.hpp"

namespace uavgeo {

// theta[l] = atan2(dy[l], dx[l]) for every lane l whose bit is set in
// `lanes`, two lanes per SLEEF call and only where one of the two is asked
// for; the other lanes keep their value. Lanes is an Eigen array of an even
// number of doubles.
template <typename Lanes>
void bearing_lanes(const Lanes& dx, const Lanes& dy, unsigned lanes, Lanes& theta) {
  static_assert(Lanes::SizeAtCompileTime % 2 == 0);
  for (Eigen::Index l = 0; l < theta.size(); l += 2) {
    if (!(lanes & (3u << l))) continue;
    double computed[2];
#if defined(__SSE2__)
    _mm_storeu_pd(computed, Sleef_atan2d2_u35sse2(_mm_loadu_pd(dy.data() + l), _mm_loadu_pd(dx.data() + l)));
#else
    for (Eigen::Index m = 0; m < 2; ++m) computed[m] = Sleef_atan2_u35(dy[l + m], dx[l + m]);
#endif
    for (Eigen::Index m = 0; m < 2; ++m)
      if (lanes & (1u << (l + m))) theta[l + m] = computed[m];
  }
}

// The seeding grid's bearings, kGridBearingLanes at a time in single
// precision: out[g] ≈ atan2(y[g] − from.y, x[g] − from.x) for a count
// divisible by kGridBearingLanes. The offsets are rounded to float (relative
// error 6e-8) and SLEEF's float atan2 adds 3.5 ulp, so every bearing is
// within 1e-6 rad, 3e-5 of the paper's σ_aoa. The grid only ranks points to
// seed the solver, which polishes every seed with the exact cost; it takes
// thousands of bearings per epoch, and single precision halves their cost.
inline constexpr std::size_t kGridBearingLanes = 4;

inline void grid_bearings(const double* x, const double* y, std::size_t count, const Vec2& from, double* out) {
#if defined(__SSE2__)
  const __m128d from_x = _mm_set1_pd(from.x());
  const __m128d from_y = _mm_set1_pd(from.y());
  const auto offsets = [](const double* at, __m128d origin) {
    return _mm_movelh_ps(_mm_cvtpd_ps(_mm_sub_pd(_mm_loadu_pd(at), origin)),
                         _mm_cvtpd_ps(_mm_sub_pd(_mm_loadu_pd(at + 2), origin)));
  };
  for (std::size_t g = 0; g < count; g += kGridBearingLanes) {
    const __m128 theta = Sleef_atan2f4_u35sse2(offsets(y + g, from_y), offsets(x + g, from_x));
    _mm_storeu_pd(out + g, _mm_cvtps_pd(theta));
    _mm_storeu_pd(out + g + 2, _mm_cvtps_pd(_mm_movehl_ps(theta, theta)));
  }
#else
  for (std::size_t g = 0; g < count; ++g)
    out[g] = Sleef_atan2f_u35(static_cast<float>(y[g] - from.y()), static_cast<float>(x[g] - from.x()));
#endif
}

}  // namespace uavgeo
