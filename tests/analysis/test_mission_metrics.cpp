// The geometric metrics of one trial (core/mission_metrics.hpp) on
// hand-built records whose answers are known.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "uavgeo/core/mission_metrics.hpp"

namespace uavgeo {
namespace {

TEST(MissionMetrics, PositionsThatAreNotFiniteHaveNoGaps) {
  TrialRecord record;
  record.resize({.epochs = 1, .uavs = 4, .repeats = 1, .slots = 1});
  for (std::size_t i = 0; i < record.uav_positions.size(); ++i)
    record.uav_positions[i] = Vec2(std::cos(0.3 * static_cast<double>(i)), std::sin(0.3 * static_cast<double>(i)));
  record.uav_positions[2] = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  const std::vector<double> gaps = angular_gaps_deg(record, 0, Vec2::Zero());
  ASSERT_EQ(gaps.size(), 4u);
  for (const double gap : gaps) EXPECT_TRUE(std::isnan(gap));
}

// Two phases over five epochs: phase 0 spans s(0) … s(2), phase 1 s(2) … s(5),
// sharing s(2).
MissionGeometry two_phase_geometry() {
  MissionGeometry geometry;
  geometry.schedule.phase = {0, 0, 1, 1, 1};
  geometry.emitters = {Vec2(0.0, 0.0), Vec2(50000.0, 0.0)};
  return geometry;
}

// Three UAVs more than 11 km apart, drifting together.
Vec2 spread_position(int epoch, int uav) {
  return Vec2(1000.0 * epoch, -700.0 * epoch) + Vec2(10000.0 * uav, 5000.0 * (uav % 2));
}

// The spread UAVs but for a closer pair at s(1) (150 m, phase 0 only), s(2)
// (300 m, both phases) and s(5) (200 m, the position phase 1 ends at).
TrialRecord three_uav_record() {
  TrialRecord record;
  record.resize({.epochs = 5, .uavs = 3, .repeats = 1, .slots = 1, .phases = 2, .threats = 1});
  for (int k = 0; k <= 5; ++k)
    for (int i = 0; i < 3; ++i) record.uav_positions[static_cast<std::size_t>(3 * k + i)] = spread_position(k, i);
  const auto place = [&record](int epoch, int uav, int other, const Vec2& offset) {
    record.uav_positions[static_cast<std::size_t>(3 * epoch + uav)] = record.position(epoch, other) + offset;
  };
  place(1, 2, 0, Vec2(90.0, 120.0));
  place(2, 1, 2, Vec2(-180.0, 240.0));
  place(5, 0, 2, Vec2(0.0, -200.0));
  return record;
}

TEST(MissionMetrics, MinPairwiseDistanceSpansEachPhaseThroughTheStepAfterItsLastEpoch) {
  const MissionGeometry geometry = two_phase_geometry();
  TrialRecord record = three_uav_record();
  EXPECT_NEAR(min_pairwise_distance(geometry, record, 0), 150.0, 1e-9);
  EXPECT_NEAR(min_pairwise_distance(geometry, record, 1), 200.0, 1e-9);

  // Without the close pair at s(1), phase 0's minimum is the one at s(2), not
  // phase 1's at s(5).
  record.uav_positions[3 * 1 + 2] = spread_position(1, 2);
  EXPECT_NEAR(min_pairwise_distance(geometry, record, 0), 300.0, 1e-9);
}

TEST(MissionMetrics, MinPairwiseDistanceIsNanWhenAPositionOfThePhaseIsMissing) {
  const MissionGeometry geometry = two_phase_geometry();
  TrialRecord record = three_uav_record();
  record.uav_positions[3 * 4 + 1] = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isnan(min_pairwise_distance(geometry, record, 1)));
  EXPECT_NEAR(min_pairwise_distance(geometry, record, 0), 150.0, 1e-9) << "s(4) is not in phase 0";
}

TEST(MissionMetrics, MinPairwiseDistanceOfOneUavIsInfinite) {
  const MissionGeometry geometry = two_phase_geometry();
  TrialRecord record;
  record.resize({.epochs = 5, .uavs = 1, .repeats = 1, .slots = 1});
  for (int k = 0; k <= 5; ++k) record.uav_positions[static_cast<std::size_t>(k)] = Vec2(100.0 * k, 0.0);
  for (int phase = 0; phase < 2; ++phase) {
    const double distance = min_pairwise_distance(geometry, record, phase);
    EXPECT_TRUE(std::isinf(distance) && distance > 0.0) << distance;
  }
}

// The record's metric rows are the functions' answers, phase by phase, with
// -1 for a phase whose UAVs never reach d_min.
TEST(MissionMetrics, RecordMissionMetricsFillsTheRowsOfEveryPhase) {
  MissionGeometry geometry = two_phase_geometry();
  geometry.threats = {ThreatConfig{.position = Vec2(20000.0, -3000.0), .kappa = 1000.0}};
  // A d_min circle wider than every UAV's distance to either emitter is
  // reached at the phase's first waypoint; one of 100 m never.
  geometry.min_range = 60000.0;
  geometry.step_length = 1000.0;
  TrialRecord record = three_uav_record();
  record_mission_metrics(geometry, record);
  EXPECT_EQ(record.waypoints_to_min_range, (std::vector<std::int32_t>{0, 0}));
  geometry.min_range = 100.0;
  record_mission_metrics(geometry, record);
  EXPECT_EQ(record.waypoints_to_min_range, (std::vector<std::int32_t>{kNeverReachedMinRange, kNeverReachedMinRange}));
  for (int phase = 0; phase < 2; ++phase) {
    const auto p = static_cast<std::size_t>(phase);
    EXPECT_EQ(record.min_threat_clearance[p], min_threat_clearance(geometry, record, phase, geometry.threats[0]));
    EXPECT_EQ(record.min_uav_separation[p], min_pairwise_distance(geometry, record, phase));
    const std::vector<double> gaps = final_angular_gaps_deg(geometry, record, phase);
    EXPECT_EQ(std::vector<double>(record.final_gaps.begin() + 3 * phase, record.final_gaps.begin() + 3 * phase + 3),
              gaps);
  }
  EXPECT_NEAR(record.min_uav_separation[0], 150.0, 1e-9);

  TrialRecord other_mission = three_uav_record();
  other_mission.resize({.epochs = 5, .uavs = 3, .repeats = 1, .slots = 1, .phases = 2, .threats = 0});
  EXPECT_THROW(record_mission_metrics(geometry, other_mission), std::logic_error);
}

}  // namespace
}  // namespace uavgeo
