// AOA, SPEC §3.2 (paper eqs. 1–2): the bearing from the UAV to the emitter,
// independent across UAVs.
#pragma once

#include "uavgeo/core/sensors/model_base.hpp"

namespace uavgeo {

struct AoaModel : BearingModelBase<AoaModel> {
  static constexpr SensorKind kKind = SensorKind::aoa;

  // Stored: the measured bearing wrap(θ_i(p) + n_i), rad.
  static double draw(const Vec2& truth, const Vec2& uav, const Vec2&, double sigma, const SensorParameters&,
                     const RepeatState&, double standard_normal) {
    return wrap_angle(aoa_bearing<double>(truth, uav) + sigma * standard_normal);
  }
};

}  // namespace uavgeo
