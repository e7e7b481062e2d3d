// Scan based, SPEC §3.3 (paper eqs. 3–5): the time at which the emitter's
// rotating beam points at the UAV. The receiver turns it into the beam's
// bearing at that time, ψ̃_i = wrap(φ_i(p) + s·ω·n_i); only differences
// against the first scan UAV carry information, because the beam's start
// angle is unknown. The value is the bearing θ_i from the UAV: φ_i = θ_i ± π,
// so φ_j − φ_0 ≡ θ_j − θ_0 (mod 2π), and one Jacobian serves both.
#pragma once

#include <cmath>

#include "uavgeo/core/sensors/model_base.hpp"

namespace uavgeo {

struct ScanModel : BearingModelBase<ScanModel> {
  static constexpr SensorKind kKind = SensorKind::scan;

  static bool valid_parameters(const SensorParameters& parameters) {
    return parameters.omega > 0.0 && std::isfinite(parameters.omega) &&
           (parameters.beam_sign == 1.0 || parameters.beam_sign == -1.0);
  }

  // The TOI noise σ(d), s, is ω·σ(d) of beam angle.
  static double noise_scale(const SensorParameters& parameters) { return parameters.omega; }

  // The receiver never learns where the beam started; it is drawn so that
  // the TOIs are those of a real rotating beam, modulo its period.
  static constexpr bool kDrawsPerRepeat = true;
  static void begin_repeat(RepeatState& state, const SensorParameters&, double uniform) {
    state.beam_start = kTwoPi * uniform - kPi;
  }

  // Stored: the beam's bearing at the measured intercept time, rad.
  static double draw(const Vec2& truth, const Vec2& uav, const Vec2&, double sigma,
                     const SensorParameters& parameters, const RepeatState& state, double standard_normal) {
    const double omega = parameters.omega;
    const double period = kTwoPi / omega;
    const double sweep = parameters.beam_sign * (beam_bearing<double>(truth, uav) - state.beam_start);
    const double intercept_time = std::fmod(sweep + 2.0 * kTwoPi, kTwoPi) / omega + sigma * standard_normal;
    const double beam_at_intercept = state.beam_start + parameters.beam_sign * omega * std::fmod(intercept_time, period);
    return wrap_angle(beam_at_intercept);
  }
};

}  // namespace uavgeo
