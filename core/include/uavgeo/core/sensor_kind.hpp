// The list of sensor kinds (SPEC §13). A kind's static facts — its config
// spelling, its noise key and unit, its HDF5 slot unit, whether it measures
// differences across UAVs, its default noise, its draws' purposes — are
// written once, in kSensorKindInfo; the config schema, the file layout and
// the docs read them from there. Its mathematics lives in sensor_models.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string_view>

#include "uavgeo/core/enum_names.hpp"
#include "uavgeo/core/noise_purpose.hpp"

namespace uavgeo {

// In list order: slot order in /trials/measurements, draw order in the
// simulator, sum order in the FIM. Append, never reorder (the file format
// depends on it; the random streams do not: they go by purpose).
enum class SensorKind : std::uint8_t { aoa, scan, tdoa, fdoa };
inline constexpr std::array kSensorKinds{SensorKind::aoa, SensorKind::scan, SensorKind::tdoa, SensorKind::fdoa};
inline constexpr std::size_t kNumSensorKinds = kSensorKinds.size();

constexpr std::size_t index_of(SensorKind kind) { return static_cast<std::size_t>(kind); }

// sigma(d) = sigma_ref * (max(d, 1 km) / reference_range)^range_exponent (SPEC §3.1).
struct RangeNoiseConfig {
  double sigma_ref = 0.0;            // rad for AOA, s for scan and TDOA, Hz for FDOA; > 0
  double reference_range = 50000.0;  // m, > 0
  double range_exponent = 1.0;       // γ, >= 0 (0: range independent)
  friend bool operator==(const RangeNoiseConfig&, const RangeNoiseConfig&) = default;
};

struct SensorKindInfo {
  SensorKind kind;
  std::string_view name;       // in `sensors:` lists, `sensors.<name>` and the HDF5 attribute `slots`
  std::string_view sigma_key;  // the noise key, named after its config unit
  std::string_view sigma_unit;
  double sigma_to_internal;    // config unit -> unit of RangeNoiseConfig::sigma_ref (deg -> rad)
  std::string_view slot_unit;  // of the stored measurement (HDF5 attribute `slot_units`)
  // A difference kind measures the differences of its UAVs' raw values
  // against the first of them (an unknown common offset drops out), so it
  // needs two UAVs and gives one measurement fewer than it has UAVs.
  bool difference;
  RangeNoiseConfig default_noise;
  // Admissible config sigma, in sigma_unit, and why (docs/config.md).
  double sigma_min;
  double sigma_max;
  std::string_view sigma_why;
  std::string_view measures;  // one line for docs and help
  // Of its draws (noise_purpose.hpp): each measurement's, and, where its
  // model draws one per repeat (kDrawsPerRepeat), that draw's.
  NoisePurpose measurement_purpose;
  std::optional<NoisePurpose> repeat_purpose;
};

inline constexpr double kDegree = 3.14159265358979323846 / 180.0;

inline constexpr std::array<SensorKindInfo, kNumSensorKinds> kSensorKindInfo{{
    {SensorKind::aoa, "aoa", "sigma_deg", "deg", kDegree, "rad", false, {.sigma_ref = 2.5 * kDegree}, 1e-6, 180,
     "no direction finder resolves a microdegree, and beyond 180 deg a bearing says nothing",
     "the bearing from the UAV to the emitter (eq. 1)",
     noise_purpose("aoa measurement"), std::nullopt},
    {SensorKind::scan, "scan", "sigma_s", "s", 1.0, "rad", true, {.sigma_ref = 0.010}, 1e-12, 1e6,
     "a picosecond is beyond any intercept receiver's clock, and no noise exceeds the longest period",
     "the time the emitter's rotating beam crosses the UAV (eqs. 3-5)",
     noise_purpose("scan measurement"), noise_purpose("scan beam start")},
    {SensorKind::tdoa, "tdoa", "sigma_s", "s", 1.0, "s", true, {.sigma_ref = 2e-8}, 1e-15, 1,
     "a femtosecond is beyond any clock, and a second of timing error is 300 000 km of range",
     "the time of arrival of the emitter's signal, emission time unknown (SPEC 13)",
     noise_purpose("tdoa measurement"), std::nullopt},
    {SensorKind::fdoa, "fdoa", "sigma_hz", "Hz", 1.0, "Hz", true, {.sigma_ref = 1.0}, 1e-9, 1e9,
     "a nanohertz is beyond any frequency standard, and beyond a gigahertz the shift says nothing",
     "the Doppler shift of the emitter's carrier, carrier offset unknown (SPEC 13)",
     noise_purpose("fdoa measurement"), std::nullopt},
}};

constexpr const SensorKindInfo& info(SensorKind kind) { return kSensorKindInfo[index_of(kind)]; }

// The kinds' spellings (enum_names.hpp), from kSensorKindInfo.
inline constexpr EnumNames<SensorKind, kNumSensorKinds> kSensorKindNames = [] {
  EnumNames<SensorKind, kNumSensorKinds> names{};
  for (std::size_t i = 0; i < kNumSensorKinds; ++i) names[i] = {kSensorKindInfo[i].kind, kSensorKindInfo[i].name};
  return names;
}();
constexpr std::string_view to_string(SensorKind kind) { return name_of(kSensorKindNames, kind); }
constexpr std::optional<SensorKind> sensor_kind_from_string(std::string_view name) {
  return value_of(kSensorKindNames, name);
}

// Which sensors one UAV carries; the loader ensures at least one.
class SensorSet {
 public:
  constexpr SensorSet() = default;
  constexpr SensorSet(std::initializer_list<SensorKind> kinds) {
    for (const SensorKind kind : kinds) add(kind);
  }
  constexpr bool has(SensorKind kind) const { return (mask_ & bit(kind)) != 0; }
  constexpr void add(SensorKind kind) { mask_ = static_cast<std::uint8_t>(mask_ | bit(kind)); }
  constexpr bool empty() const { return mask_ == 0; }
  friend constexpr bool operator==(const SensorSet&, const SensorSet&) = default;

 private:
  static constexpr std::uint8_t bit(SensorKind kind) { return static_cast<std::uint8_t>(1u << index_of(kind)); }
  std::uint8_t mask_ = 0;
};

}  // namespace uavgeo
