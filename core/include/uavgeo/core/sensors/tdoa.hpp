// TDOA, SPEC §13: the time of arrival t_i = d_i/c + t_e + n_i of the
// emitter's signal, with the emission time t_e unknown, so that only the
// differences against the first TDOA UAV carry information.
#pragma once

#include <cmath>

#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/sensors/parameters.hpp"

namespace uavgeo {

struct TdoaModel {
  static constexpr SensorKind kKind = SensorKind::tdoa;
  static constexpr bool kAngle = false;

  static double noise_scale(const SensorParameters&) { return 1.0; }

  // d_i/c and ∂(d_i/c)/∂p = (p − r_i)/(c·d_i), s and s/m.
  template <typename T>
  static Vec2T<T> jacobian(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2&, const SensorParameters&) {
    using std::sqrt;
    const Vec2T<T> delta = emitter - uav;
    return delta / (T(kSpeedOfLight) * sqrt(delta.squaredNorm()));
  }
  template <typename T>
  static T predict(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2& velocity,
                   const SensorParameters& parameters, Vec2T<T>* jacobian_out) {
    using std::sqrt;
    if (jacobian_out) *jacobian_out = jacobian<T>(emitter, uav, velocity, parameters);
    return sqrt((emitter - uav).squaredNorm()) / T(kSpeedOfLight);
  }

  static void begin_repeat(RepeatState&, const SensorParameters&, RandomStream&) {}

  // Stored: t̃_i = d_i/c + n_i, s. The emission time is common to every UAV
  // and drops out of every difference, so it is not stored (nor drawn).
  static double draw(const Vec2& truth, const Vec2& uav, const Vec2&, double sigma, const SensorParameters&,
                     const RepeatState&, RandomStream& rng) {
    return (truth - uav).norm() / kSpeedOfLight + sigma * rng.normal();
  }
};

}  // namespace uavgeo
