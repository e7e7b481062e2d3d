// Mission configuration (SPEC §9): plain option structs with the paper's
// defaults (SPEC §7). Lengths in metres, times in seconds, angles in radians
// unless a field's name carries another unit. The YAML loader in
// config_yaml.hpp fills and validates these; code past the loader may assume
// every invariant documented here holds. Each field a key sets has its row
// (key, range, default, docs, this field) in config/src/config_keys.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/core/enum_names.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/sensor_kind.hpp"
#include "uavgeo/core/trial_record.hpp"

namespace uavgeo {

struct UavConfig {
  Vec2 position = Vec2::Zero();  // s_i(0), m
  SensorSet sensors;
  // Direction of the velocity at s(0), degrees from +x counter-clockwise: the
  // FDOA model needs a velocity before the UAV has moved (SPEC §13).
  double heading_deg = 0.0;
  friend bool operator==(const UavConfig&, const UavConfig&) = default;
};

struct EmitterConfig {
  // True emitter position, m. Only the measurement simulator and the CRLB may
  // read it (SPEC §5: no prior knowledge).
  Vec2 position = Vec2::Zero();
  int waypoints = 250;  // epochs in this emitter's phase, >= 1
  friend bool operator==(const EmitterConfig&, const EmitterConfig&) = default;
};

struct ThreatConfig {
  Vec2 position = Vec2::Zero();  // c_t, m
  double kappa = 1000.0;         // κ_t of eq. (16), m, > 0
  friend bool operator==(const ThreatConfig&, const ThreatConfig&) = default;
};

enum class BeamDirection { ccw, cw };
inline constexpr EnumNames<BeamDirection, 2> kBeamDirectionNames{{{BeamDirection::ccw, "ccw"}, {BeamDirection::cw, "cw"}}};

struct EmitterScanConfig {
  double period_s = 2.0;  // beam rotation period, s, > 0 (ω = 2π / period)
  BeamDirection direction = BeamDirection::ccw;
  friend bool operator==(const EmitterScanConfig&, const EmitterScanConfig&) = default;
};

struct PlatformConfig {
  double speed = 30.0;            // m/s, > 0
  double update_interval = 30.0;  // s between waypoints, > 0
  // The most a heading may turn per waypoint update (SPEC §14), degrees in
  // [0, 180]; 180 is no limit.
  double max_turn_deg = 180.0;
  friend bool operator==(const PlatformConfig&, const PlatformConfig&) = default;
};

// What the planner maximizes (SPEC §14); each is a struct of InformationCriteria
// (information_criterion.hpp), in this order.
enum class PlannerCriterion { d_optimal, a_optimal };
inline constexpr EnumNames<PlannerCriterion, 2> kPlannerCriterionNames{
    {{PlannerCriterion::d_optimal, "d_optimal"}, {PlannerCriterion::a_optimal, "a_optimal"}}};
inline constexpr std::array kPlannerCriteria = values_of(kPlannerCriterionNames);
// How the planner picks each UAV's step (SPEC §14): the paper's gradient of
// log J_c, or the non-adaptive orbit baseline.
enum class PlannerKind { gradient, orbit };
inline constexpr EnumNames<PlannerKind, 2> kPlannerKindNames{{{PlannerKind::gradient, "gradient"}, {PlannerKind::orbit, "orbit"}}};
enum class PlannerFim { instantaneous, cumulative };
inline constexpr EnumNames<PlannerFim, 2> kPlannerFimNames{
    {{PlannerFim::instantaneous, "instantaneous"}, {PlannerFim::cumulative, "cumulative"}}};
enum class GradientMethod { analytic, finite_difference };
inline constexpr EnumNames<GradientMethod, 2> kGradientMethodNames{
    {{GradientMethod::analytic, "analytic"}, {GradientMethod::finite_difference, "finite_difference"}}};

struct PlannerConfig {
  double beta_max = 0.0;  // β at the end of the ramp, >= 0
  // Waypoint (within a phase) at which β reaches beta_max is this - 1; unset:
  // each phase's own waypoint count. >= 1.
  std::optional<int> beta_ramp_waypoints;
  double min_range = 5000.0;  // d_min of eq. (17), m, >= 0
  // No two UAVs closer than this after any update (SPEC §14), m, >= 0; 0 is off.
  double min_separation = 0.0;
  PlannerKind kind = PlannerKind::gradient;
  PlannerCriterion criterion = PlannerCriterion::d_optimal;  // what eq. (14) maximizes (SPEC §14)
  PlannerFim fim = PlannerFim::instantaneous;
  GradientMethod gradient = GradientMethod::analytic;
  friend bool operator==(const PlannerConfig&, const PlannerConfig&) = default;
};

// Axis-aligned box, m: xmin < xmax, ymin < ymax.
struct SearchRegion {
  double xmin = 0.0, xmax = 0.0, ymin = 0.0, ymax = 0.0;
  friend bool operator==(const SearchRegion&, const SearchRegion&) = default;
};

// How the MLE treats past epochs (SPEC §18): every one exactly at every
// epoch, or the older ones summarized by their Gauss–Newton quadratic.
enum class EstimatorMode { exact, incremental };
inline constexpr EnumNames<EstimatorMode, 2> kEstimatorModeNames{
    {{EstimatorMode::exact, "exact"}, {EstimatorMode::incremental, "incremental"}}};

struct EstimatorConfig {
  // Unset: a 400 km x 400 km box centred on the UAVs' centroid at s(0).
  std::optional<SearchRegion> search_region;
  EstimatorMode mode = EstimatorMode::exact;
  friend bool operator==(const EstimatorConfig&, const EstimatorConfig&) = default;
};

struct MissionConfig {
  std::string name;
  std::vector<UavConfig> uavs;          // >= 1
  std::vector<EmitterConfig> emitters;  // >= 1, localized in this order
  EmitterScanConfig emitter_scan;
  // Per kind, indexed by index_of(SensorKind); set for every kind, used for
  // the kinds some UAV carries.
  std::array<RangeNoiseConfig, kNumSensorKinds> sensor_noise = default_sensor_noise();
  double emitter_carrier_hz = 1e9;  // f₀ of the FDOA model, Hz, > 0
  int measurements_per_waypoint = 1;  // >= 1
  PlatformConfig platform;
  PlannerConfig planner;
  std::vector<ThreatConfig> threats;
  EstimatorConfig estimator;

  const RangeNoiseConfig& noise(SensorKind kind) const { return sensor_noise[index_of(kind)]; }
  RangeNoiseConfig& noise(SensorKind kind) { return sensor_noise[index_of(kind)]; }
  static std::array<RangeNoiseConfig, kNumSensorKinds> default_sensor_noise();

  // Derived quantities, so that no caller re-derives them differently.
  int total_epochs() const;                   // K = Σ waypoints
  SearchRegion resolved_search_region() const;
  std::vector<SensorSet> sensor_layout() const;
  // The kinds some UAV carries, in list order: the measurement slots.
  std::vector<SensorKind> sensor_kinds_present() const;
  // K, U, M, S of its trial records (trial_record.hpp), in 64 bits, so that
  // a config can be judged before its counts are known to be small.
  TrialSizes trial_sizes() const;
  std::uint64_t trial_record_bytes() const { return uavgeo::trial_record_bytes(trial_sizes()); }

  // Exact, field by field: a config written by to_yaml and read back compares
  // equal (config_yaml.hpp).
  friend bool operator==(const MissionConfig&, const MissionConfig&) = default;
};

// The loader refuses a mission whose trial_record_bytes() exceeds this, so
// that one trial's buffers can always be allocated; a campaign must still
// check trials × trial_record_bytes() against what it keeps in memory.
inline constexpr std::uint64_t kMaxTrialRecordBytes = std::uint64_t{1} << 30;

std::string_view to_string(BeamDirection);
std::string_view to_string(PlannerKind);
std::string_view to_string(PlannerCriterion);
std::string_view to_string(PlannerFim);
std::string_view to_string(GradientMethod);
std::string_view to_string(EstimatorMode);
std::optional<BeamDirection> beam_direction_from_string(std::string_view);
std::optional<PlannerKind> planner_kind_from_string(std::string_view);
std::optional<PlannerCriterion> planner_criterion_from_string(std::string_view);
std::optional<PlannerFim> planner_fim_from_string(std::string_view);
std::optional<GradientMethod> gradient_method_from_string(std::string_view);
std::optional<EstimatorMode> estimator_mode_from_string(std::string_view);

}  // namespace uavgeo
