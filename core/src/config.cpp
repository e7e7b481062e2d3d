#include "uavgeo/core/config.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <numeric>

namespace uavgeo {

int MissionConfig::total_epochs() const {
  return std::accumulate(emitters.begin(), emitters.end(), 0,
                         [](int sum, const EmitterConfig& emitter) { return sum + emitter.waypoints; });
}

SearchRegion MissionConfig::resolved_search_region() const {
  if (estimator.search_region) return *estimator.search_region;
  // SPEC §5: 400 km x 400 km about the UAVs' centroid at s(0), wide enough for
  // any emitter the UAVs can sense without assuming where it is.
  constexpr double kHalfWidth = 200000.0;
  Vec2 centroid = Vec2::Zero();
  for (const UavConfig& uav : uavs) centroid += uav.position;
  centroid /= static_cast<double>(uavs.size());
  return SearchRegion{.xmin = centroid.x() - kHalfWidth,
                      .xmax = centroid.x() + kHalfWidth,
                      .ymin = centroid.y() - kHalfWidth,
                      .ymax = centroid.y() + kHalfWidth};
}

std::array<RangeNoiseConfig, kNumSensorKinds> MissionConfig::default_sensor_noise() {
  std::array<RangeNoiseConfig, kNumSensorKinds> noise;
  for (const SensorKindInfo& kind : kSensorKindInfo) noise[index_of(kind.kind)] = kind.default_noise;
  return noise;
}

std::vector<SensorKind> MissionConfig::sensor_kinds_present() const {
  std::vector<SensorKind> kinds;
  for (const SensorKind kind : kSensorKinds) {
    if (std::ranges::any_of(uavs, [&](const UavConfig& uav) { return uav.sensors.has(kind); })) kinds.push_back(kind);
  }
  return kinds;
}

std::vector<SensorSet> MissionConfig::sensor_layout() const {
  std::vector<SensorSet> layout;
  layout.reserve(uavs.size());
  for (const UavConfig& uav : uavs) layout.push_back(uav.sensors);
  return layout;
}

TrialSizes MissionConfig::trial_sizes() const {
  TrialSizes sizes{.uavs = static_cast<std::int64_t>(uavs.size()),
                   .repeats = measurements_per_waypoint,
                   .slots = static_cast<std::int64_t>(sensor_kinds_present().size()),
                   .phases = static_cast<std::int64_t>(emitters.size()),
                   .threats = static_cast<std::int64_t>(threats.size())};
  for (const EmitterConfig& emitter : emitters) sizes.epochs += emitter.waypoints;
  return sizes;
}

static_assert(names_are_distinct(kBeamDirectionNames) && names_are_distinct(kPlannerKindNames) &&
              names_are_distinct(kPlannerCriterionNames) && names_are_distinct(kPlannerFimNames) &&
              names_are_distinct(kGradientMethodNames) && names_are_distinct(kEstimatorModeNames) &&
              names_are_distinct(kSensorKindNames));

std::string_view to_string(BeamDirection value) { return name_of(kBeamDirectionNames, value); }
std::string_view to_string(PlannerKind value) { return name_of(kPlannerKindNames, value); }
std::string_view to_string(PlannerCriterion value) { return name_of(kPlannerCriterionNames, value); }
std::string_view to_string(PlannerFim value) { return name_of(kPlannerFimNames, value); }
std::string_view to_string(GradientMethod value) { return name_of(kGradientMethodNames, value); }
std::string_view to_string(EstimatorMode value) { return name_of(kEstimatorModeNames, value); }

std::optional<BeamDirection> beam_direction_from_string(std::string_view name) {
  return value_of(kBeamDirectionNames, name);
}
std::optional<PlannerKind> planner_kind_from_string(std::string_view name) { return value_of(kPlannerKindNames, name); }
std::optional<PlannerCriterion> planner_criterion_from_string(std::string_view name) {
  return value_of(kPlannerCriterionNames, name);
}
std::optional<PlannerFim> planner_fim_from_string(std::string_view name) { return value_of(kPlannerFimNames, name); }
std::optional<GradientMethod> gradient_method_from_string(std::string_view name) {
  return value_of(kGradientMethodNames, name);
}
std::optional<EstimatorMode> estimator_mode_from_string(std::string_view name) {
  return value_of(kEstimatorModeNames, name);
}

}  // namespace uavgeo
