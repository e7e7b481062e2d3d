// TDOA, SPEC §13: the time of arrival t_i = d_i/c + t_e + n_i of the
// emitter's signal, with the emission time t_e unknown, so that only the
// differences against the first TDOA UAV carry information.
#pragma once

#include <cmath>

#include "uavgeo/core/sensors/model_base.hpp"

namespace uavgeo {

struct TdoaModel : SensorModelBase<TdoaModel> {
  static constexpr SensorKind kKind = SensorKind::tdoa;
  static constexpr bool kAngle = false;

  // d_i/c, s, and ∂(d_i/c)/∂p = (p − r_i)/(c·d_i), s/m.
  template <typename T>
  static T value(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2&, const SensorParameters&) {
    using std::sqrt;
    return sqrt((emitter - uav).squaredNorm()) / T(kSpeedOfLight);
  }
  template <typename T>
  static Vec2T<T> jacobian(const Vec2T<T>& emitter, const Vec2T<T>& uav, const Vec2&, const SensorParameters&) {
    using std::sqrt;
    const Vec2T<T> delta = emitter - uav;
    return delta / (T(kSpeedOfLight) * sqrt(delta.squaredNorm()));
  }

  // Stored: t̃_i = d_i/c + n_i, s. The emission time is common to every UAV
  // and drops out of every difference, so it is not stored (nor drawn).
  static double draw(const Vec2& truth, const Vec2& uav, const Vec2&, double sigma, const SensorParameters&,
                     const RepeatState&, double standard_normal) {
    return (truth - uav).norm() / kSpeedOfLight + sigma * standard_normal;
  }
};

}  // namespace uavgeo
