// The geometric metrics of one trial (analysis/mission_metrics.hpp) on
// hand-built records whose answers are known.
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "uavgeo/analysis/mission_metrics.hpp"

namespace uavgeo {
namespace {

TEST(MissionMetrics, PositionsThatAreNotFiniteHaveNoGaps) {
  TrialRecord record;
  record.resize(1, 4, 1, 1);
  for (std::size_t i = 0; i < record.uav_positions.size(); ++i)
    record.uav_positions[i] = Vec2(std::cos(0.3 * static_cast<double>(i)), std::sin(0.3 * static_cast<double>(i)));
  record.uav_positions[2] = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  const std::vector<double> gaps = angular_gaps_deg(record, 0, Vec2::Zero());
  ASSERT_EQ(gaps.size(), 4u);
  for (const double gap : gaps) EXPECT_TRUE(std::isnan(gap));
}

}  // namespace
}  // namespace uavgeo
