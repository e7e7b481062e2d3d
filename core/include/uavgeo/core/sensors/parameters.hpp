// What the sensor models need beyond one UAV's geometry: each kind's noise
// law, the emitter's beam (scan) and carrier (FDOA). Deliberately free of the
// emitter's position.
#pragma once

#include <array>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/sensor_kind.hpp"

namespace uavgeo {

// c of SPEC §13, m/s (exact by the definition of the metre).
inline constexpr double kSpeedOfLight = 299792458.0;

struct SensorParameters {
  std::array<RangeNoiseConfig, kNumSensorKinds> noise = MissionConfig::default_sensor_noise();
  double omega = kPi;         // scan beam rate ω, rad/s
  double beam_sign = 1.0;     // s of SPEC §3.3: +1 ccw, −1 cw
  double carrier_hz = 1e9;    // FDOA carrier f₀

  const RangeNoiseConfig& of(SensorKind kind) const { return noise[index_of(kind)]; }
  RangeNoiseConfig& of(SensorKind kind) { return noise[index_of(kind)]; }

  static SensorParameters from_config(const MissionConfig& config);
};

// What the simulator draws once per repeat and shares between UAVs: where the
// scan beam pointed when the epoch began.
struct RepeatState {
  double beam_start = 0.0;
};

}  // namespace uavgeo
