// The FIMs and CRLBs of the SPEC §13 kinds and their mixes against the
// independent reference of tests/data/generate_sensor_reference.py (explicit
// Jᵀ Σ⁻¹ J of each kind's difference vector in 50-digit arithmetic; see
// REFERENCE.md), to 1e-9 relative.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "support/reference_cases.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {
namespace {

using testing::load_reference;
using testing::matrices_near;
using testing::to_layout;
using testing::to_mat2;
using testing::to_parameters;
using testing::to_positions;
using testing::to_vec2;

constexpr double kTolerance = 1e-9;

SensorSuite suite_of(const nlohmann::json& c) {
  return SensorSuite(to_layout(c.at("sensors")), to_parameters(c.at("noise")),
                     c.at("measurements_per_waypoint").get<int>());
}

TEST(SensorReference, EpochFimOfEveryMixMatches) {
  const nlohmann::json cases = load_reference("sensor_fim.json");
  ASSERT_GE(cases.size(), 40u);
  for (std::size_t n = 0; n < cases.size(); ++n) {
    const nlohmann::json& c = cases[n];
    const std::string where = "case " + std::to_string(n) + " (" + c.at("mix").get<std::string>() + ")";
    const SensorSuite suite = suite_of(c);
    const Vec2 emitter = to_vec2(c.at("emitter"));
    const std::vector<Vec2> uavs = to_positions(c.at("uav_positions"));
    const std::vector<Vec2> velocities = to_positions(c.at("uav_velocities"));
    const Mat2 fim = epoch_fim(emitter, uavs, velocities, suite);
    EXPECT_TRUE(matrices_near(fim, to_mat2(c.at("fim")), kTolerance)) << where;
    EXPECT_TRUE(matrices_near(fim, to_mat2(c.at("fim_other_reference")), kTolerance)) << where;
    EXPECT_TRUE(matrices_near(crlb_from_fim(fim), to_mat2(c.at("crlb")), kTolerance)) << where;
    EXPECT_NEAR(std::log(fim.determinant()), c.at("log_det_fim").get<double>(),
                kTolerance * std::abs(c.at("log_det_fim").get<double>()))
        << where;
    // Each kind's block on its own, the epoch's repeats included.
    for_each_model([&](auto model) {
      using Model = decltype(model);
      const std::string name(to_string(Model::kKind));
      const auto& blocks = c.at("fim_by_kind");
      if (!blocks.contains(name)) return;
      const Mat2 block = static_cast<double>(suite.repeats()) * kind_fim<Model, double>(emitter, uavs, velocities, suite);
      EXPECT_TRUE(matrices_near(block, to_mat2(blocks.at(name)), kTolerance)) << where << ", " << name;
    });
  }
}

// A path flown with the velocity rule of SPEC §13: the velocities the rule
// derives from heading_deg and the positions, and the CRLB of the cumulative
// FIM after every epoch.
TEST(SensorReference, CrlbAlongAPathWithTheVelocityRule) {
  const nlohmann::json cases = load_reference("sensor_crlb_path.json");
  ASSERT_EQ(cases.size(), 2u);
  for (std::size_t n = 0; n < cases.size(); ++n) {
    const nlohmann::json& c = cases[n];
    const SensorSuite suite = suite_of(c);
    const Vec2 emitter = to_vec2(c.at("emitter"));
    const double speed = c.at("speed").get<double>();
    const auto& headings = c.at("uav_heading_deg");
    const auto& path = c.at("uav_positions");
    std::vector<Vec2> velocities;
    for (std::size_t i = 0; i < headings.size(); ++i) {
      const UavConfig uav{.position = Vec2::Zero(), .sensors = {}, .heading_deg = headings[i].get<double>()};
      velocities.push_back(initial_velocity(uav, speed));
    }
    CumulativeFim cumulative;
    for (std::size_t k = 0; k < path.size(); ++k) {
      const std::vector<Vec2> positions = to_positions(path[k]);
      if (k > 0) {
        const std::vector<Vec2> previous = to_positions(path[k - 1]);
        // 900 m steps: the rule's step length only judges a rounding-size move.
        for (std::size_t i = 0; i < positions.size(); ++i)
          velocities[i] = next_velocity(velocities[i], previous[i], positions[i], speed, 900.0);
      }
      const std::vector<Vec2> expected_velocities = to_positions(c.at("uav_velocities")[k]);
      for (std::size_t i = 0; i < positions.size(); ++i)
        EXPECT_LT((velocities[i] - expected_velocities[i]).norm(), 1e-12 * speed) << "case " << n << " epoch " << k;
      cumulative.add_epoch(epoch_fim(emitter, positions, velocities, suite));
      EXPECT_TRUE(matrices_near(cumulative.crlb(), to_mat2(c.at("crlb")[k]), kTolerance))
          << "case " << n << " epoch " << k;
    }
  }
}

}  // namespace
}  // namespace uavgeo
