// core/estimator.hpp: what the estimator may know of a mission, and the
// statuses it reports.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimator_test_support.hpp"

namespace uavgeo::estimator_tests {
namespace {

TEST(EstimatorSetup, FromConfigTakesEverythingButTheTruth) {
  MissionConfig config;
  config.uavs = {{.position = Vec2(-45e3, 25e3), .sensors = sensors(true, false)},
                 {.position = Vec2(-42e3, 30e3), .sensors = sensors(true, true)}};
  config.emitters = {{.position = Vec2(0, 0), .waypoints = 10}};
  config.emitter_scan = {.period_s = 4.0, .direction = BeamDirection::cw};
  config.measurements_per_waypoint = 3;
  const EstimatorSetup setup = EstimatorSetup::from_config(config);
  const std::vector<SensorSet>& layout = setup.sensors.layout();
  ASSERT_EQ(layout.size(), 2u);
  EXPECT_TRUE(layout[0].has(SensorKind::aoa) && !layout[0].has(SensorKind::scan) && layout[1].has(SensorKind::scan));
  EXPECT_EQ(setup.sensors.repeats(), 3);
  const SensorParameters& parameters = setup.sensors.parameters();
  EXPECT_DOUBLE_EQ(parameters.omega, kPi / 2.0);
  EXPECT_EQ(parameters.beam_sign, -1.0);
  EXPECT_DOUBLE_EQ(parameters.of(SensorKind::aoa).sigma_ref, config.noise(SensorKind::aoa).sigma_ref);
  const SearchRegion expected = config.resolved_search_region();
  EXPECT_EQ(setup.search_region.xmin, expected.xmin);
  EXPECT_EQ(setup.search_region.ymax, expected.ymax);
}

TEST(EstimatorStatus, NamesAreDistinct) {
  const std::vector<EstimatorStatus> all{EstimatorStatus::converged,         EstimatorStatus::insufficient_data,
                                         EstimatorStatus::singular_geometry, EstimatorStatus::solver_failure,
                                         EstimatorStatus::not_converged,     EstimatorStatus::invalid_input};
  std::vector<std::string> names;
  for (const EstimatorStatus status : all) names.emplace_back(to_string(status));
  EXPECT_EQ(names.front(), "converged");
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
  EXPECT_TRUE(has_estimate(EstimatorStatus::not_converged));
  EXPECT_FALSE(has_estimate(EstimatorStatus::invalid_input));
}

}  // namespace
}  // namespace uavgeo::estimator_tests
