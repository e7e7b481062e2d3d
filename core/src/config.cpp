#include "uavgeo/core/config.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>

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

std::optional<SensorKind> sensor_kind_from_string(std::string_view name) {
  const auto it = std::ranges::find(kSensorKindInfo, name, &SensorKindInfo::name);
  if (it == kSensorKindInfo.end()) return std::nullopt;
  return it->kind;
}

std::vector<SensorSet> MissionConfig::sensor_layout() const {
  std::vector<SensorSet> layout;
  layout.reserve(uavs.size());
  for (const UavConfig& uav : uavs) layout.push_back(uav.sensors);
  return layout;
}

std::uint64_t MissionConfig::trial_record_bytes() const {
  // In double: 1000 UAVs × 1000 repeats × 10^9 epochs is near 2^64 bytes, and
  // a saturated answer is as good as an exact one for the caps it is held to.
  const double epochs =
      std::accumulate(emitters.begin(), emitters.end(), 0.0,
                      [](double sum, const EmitterConfig& emitter) { return sum + emitter.waypoints; });
  const auto count = [](auto n) { return static_cast<double>(n); };
  const double u = count(uavs.size());
  const double slots = count(sensor_kinds_present().size());
  const double per_epoch_uav =
      sizeof(Vec2) + count(measurements_per_waypoint) * slots * sizeof(double) + sizeof(std::uint8_t);
  const double per_epoch = sizeof(Vec2) + sizeof(Mat2) + sizeof(std::int8_t) + sizeof(std::int32_t);
  const double bytes = u * sizeof(Vec2) + epochs * (per_epoch + u * per_epoch_uav);
  constexpr auto kMax = std::numeric_limits<std::uint64_t>::max();
  return bytes >= static_cast<double>(kMax) ? kMax : static_cast<std::uint64_t>(bytes);
}

namespace {

// One table per enum, so that the config spelling of each value is written
// exactly once and to_string / *_from_string cannot disagree.
template <typename Enum>
using NameTable = std::array<std::pair<Enum, std::string_view>, 2>;

constexpr NameTable<BeamDirection> kBeamDirectionNames{{{BeamDirection::ccw, "ccw"}, {BeamDirection::cw, "cw"}}};
constexpr NameTable<PlannerKind> kPlannerKindNames{{{PlannerKind::gradient, "gradient"}, {PlannerKind::orbit, "orbit"}}};
constexpr NameTable<PlannerCriterion> kPlannerCriterionNames{
    {{PlannerCriterion::d_optimal, "d_optimal"}, {PlannerCriterion::a_optimal, "a_optimal"}}};
constexpr NameTable<PlannerFim> kPlannerFimNames{
    {{PlannerFim::instantaneous, "instantaneous"}, {PlannerFim::cumulative, "cumulative"}}};
constexpr NameTable<GradientMethod> kGradientMethodNames{
    {{GradientMethod::analytic, "analytic"}, {GradientMethod::finite_difference, "finite_difference"}}};
constexpr NameTable<EstimatorMode> kEstimatorModeNames{
    {{EstimatorMode::exact, "exact"}, {EstimatorMode::incremental, "incremental"}}};

template <typename Enum>
std::string_view name_of(const NameTable<Enum>& table, Enum value) {
  const auto it = std::ranges::find(table, value, &std::pair<Enum, std::string_view>::first);
  return it->second;  // every enumerator is in its table
}

template <typename Enum>
std::optional<Enum> value_of(const NameTable<Enum>& table, std::string_view name) {
  const auto it = std::ranges::find(table, name, &std::pair<Enum, std::string_view>::second);
  if (it == table.end()) return std::nullopt;
  return it->first;
}

}  // namespace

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
