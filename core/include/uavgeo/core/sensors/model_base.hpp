// What every sensor model shares (sensor_models.hpp lists them). A model
// derives from SensorModelBase<Model> and defines
//   static constexpr SensorKind kKind;  static constexpr bool kAngle;
//   template <typename T> static T value(emitter, uav, velocity, parameters);     h_i(p)
//   template <typename T> static Vec2T<T> jacobian(emitter, uav, velocity, parameters);  ∂h_i/∂p
//   static double draw(truth, uav, velocity, sigma, parameters, repeat_state, standard_normal);
// (the value at the truth plus sigma times the unit normal the trial's noise
// gives it, SPEC §15) and, where its defaults below do not fit,
// kReadsVelocity, noise_scale, kDrawsPerRepeat with begin_repeat, and
// valid_parameters.
#pragma once

#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/sensors/parameters.hpp"

namespace uavgeo {

template <typename Model>
struct SensorModelBase {
  // Whether value() depends on the UAV's velocity: the mission then tracks
  // velocities (SPEC §13), and the estimator needs them.
  static constexpr bool kReadsVelocity = false;

  // The value and, unless jacobian_out is null, its Jacobian: the one call
  // the estimator makes per residual (as a factor's evaluateError does).
  template <typename T>
  static T predict(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2& velocity,
                   const SensorParameters& parameters, Vec2T<T>* jacobian_out) {
    if (jacobian_out) *jacobian_out = Model::template jacobian<T>(emitter, uav, velocity, parameters);
    return Model::template value<T>(emitter, uav, velocity, parameters);
  }

  // σ of the value = noise_scale · σ(d), σ(d) the range law of the kind's noise.
  static double noise_scale(const SensorParameters&) { return 1.0; }

  // Whether a repeat draws for this kind before its UAVs' draws, as
  // begin_repeat(state, parameters, uniform on [0, 1)) (scan: the beam's start).
  static constexpr bool kDrawsPerRepeat = false;

  // Beyond the noise law (checked for every kind): the parameters the model
  // itself reads. The config loader's ranges guarantee them; the estimator
  // checks them for a setup built by hand.
  static bool valid_parameters(const SensorParameters&) { return true; }
};

// Kinds whose value is the bearing θ_i(p) from the UAV to the emitter (eq. 1).
// Their batched form, for many offsets p − r_i at once, is bearing_lanes.hpp:
// the same Jacobian formula (bearing_gradient_of_offset), and SLEEF's atan2
// where value() has libm's, which the simulator's draws keep (see there).
template <typename Model>
struct BearingModelBase : SensorModelBase<Model> {
  static constexpr bool kAngle = true;  // residuals are wrapped

  template <typename T>
  static T value(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2&, const SensorParameters&) {
    return aoa_bearing<T>(emitter, uav);
  }
  template <typename T>
  static Vec2T<T> jacobian(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2&, const SensorParameters&) {
    return bearing_gradient<T>(emitter, uav);
  }
};

}  // namespace uavgeo
