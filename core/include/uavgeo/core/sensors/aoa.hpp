// AOA, SPEC §3.2 (paper eqs. 1–2): the bearing from the UAV to the emitter,
// independent across UAVs.
#pragma once

#include <cmath>

#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/sensors/parameters.hpp"

namespace uavgeo {

struct AoaModel {
  static constexpr SensorKind kKind = SensorKind::aoa;
  // Residuals are angles and are wrapped.
  static constexpr bool kAngle = true;

  // σ of the value below = noise_scale · σ(d).
  static double noise_scale(const SensorParameters&) { return 1.0; }

  // θ_i(p) and ∂θ_i/∂p.
  template <typename T>
  static Vec2T<T> jacobian(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2&, const SensorParameters&) {
    return bearing_gradient<T>(emitter, uav);
  }
  template <typename T>
  static T predict(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2& velocity,
                   const SensorParameters& parameters, Vec2T<T>* jacobian_out) {
    if (jacobian_out) *jacobian_out = jacobian<T>(emitter, uav, velocity, parameters);
    return aoa_bearing<T>(emitter, uav);
  }

  static void begin_repeat(RepeatState&, const SensorParameters&, RandomStream&) {}

  // Stored: the measured bearing wrap(θ_i(p) + n_i), rad.
  static double draw(const Vec2& truth, const Vec2& uav, const Vec2&, double sigma, const SensorParameters&,
                     const RepeatState&, RandomStream& rng) {
    const double noise = sigma * rng.normal();
    return wrap_angle(aoa_bearing<double>(truth, uav) + noise);
  }
};

}  // namespace uavgeo
