// FDOA, SPEC §13: the Doppler shift f_i = −(f₀/c)·ḋ_i + n_i of the emitter's
// carrier at a UAV moving with velocity v_i, ḋ_i = v_iᵀ(r_i − p)/d_i the range
// rate (the shift is positive when closing). The carrier's own offset is
// unknown, so only the differences against the first FDOA UAV carry
// information.
#pragma once

#include <cmath>

#include "uavgeo/core/sensors/model_base.hpp"

namespace uavgeo {

struct FdoaModel : SensorModelBase<FdoaModel> {
  static constexpr SensorKind kKind = SensorKind::fdoa;
  static constexpr bool kAngle = false;
  static constexpr bool kReadsVelocity = true;

  static bool valid_parameters(const SensorParameters& parameters) {
    return parameters.carrier_hz > 0.0 && std::isfinite(parameters.carrier_hz);
  }

  // With u = (p − r_i)/d_i, f_i = (f₀/c)·vᵀu, Hz, and ∂f_i/∂p = (f₀/c)(I − u uᵀ)v/d_i.
  // The velocity is held: the planner does not differentiate it (SPEC §13).
  template <typename T>
  static T value(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2& velocity,
                 const SensorParameters& parameters) {
    using std::sqrt;
    const Vec2T<T> delta = emitter - uav;
    return T(parameters.carrier_hz / kSpeedOfLight) * velocity.cast<T>().dot(delta) / sqrt(delta.squaredNorm());
  }
  template <typename T>
  static Vec2T<T> jacobian(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2& velocity,
                           const SensorParameters& parameters) {
    using std::sqrt;
    const Vec2T<T> delta = emitter - uav;
    const T range = sqrt(delta.squaredNorm());
    const Vec2T<T> unit = delta / range;
    const Vec2T<T> v = velocity.cast<T>();
    return (T(parameters.carrier_hz / kSpeedOfLight) / range) * (v - unit * unit.dot(v));
  }

  // Stored: the measured shift f̃_i, Hz.
  static double draw(const Vec2& truth, const Vec2& uav, const Vec2& velocity, double sigma,
                     const SensorParameters& parameters, const RepeatState&, double standard_normal) {
    return value<double>(truth, uav, velocity, parameters) + sigma * standard_normal;
  }
};

}  // namespace uavgeo
