// Numerical faults (issue #7): geometries where the Fisher information is
// singular, the estimate sits on the search region's edge, a UAV stands on a
// threat or on the emitter, or β is extreme. With the real estimator, each
// mission either completes with a recorded estimator status at every epoch and
// finite UAV positions, or its config is refused up front with a reason.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {
namespace {

constexpr std::uint64_t kSeed = 7;

// The shared part of every mission here: AOA + scan, a 5 km hard constraint.
std::string mission_yaml(const std::string& uavs, const std::string& emitter, const std::string& extra = "") {
  return "name: numerical-fault\n"
         "uavs:\n" + uavs +
         "emitters:\n  - {position: " + emitter + ", waypoints: 30}\n"
         "emitter_scan: {period_s: 2.0, direction: ccw}\n"
         "sensors:\n"
         "  aoa:  {sigma_deg: 2.5, reference_range: 50000, range_exponent: 1}\n"
         "  scan: {sigma_s: 0.010, reference_range: 50000, range_exponent: 1}\n"
         "platform: {speed: 30, update_interval: 30}\n"
         "planner: {beta_max: 10, min_range: 5000}\n" + extra;
}

const std::string kThreeUavs =
    "  - {position: [-45000, 25000], sensors: [aoa, scan]}\n"
    "  - {position: [-42000, 30000], sensors: [aoa, scan]}\n"
    "  - {position: [-44000, 33000], sensors: [aoa, scan]}\n";

// What a run must leave behind when the config is accepted.
void expect_completed_with_finite_positions(const MissionConfig& config, const TrialRecord& record) {
  const int epochs = record.num_epochs;
  ASSERT_GT(epochs, 0);
  ASSERT_EQ(record.estimator_status.size(), static_cast<std::size_t>(epochs));
  bool estimated = false;  // one phase (emitter) in every mission here
  for (int k = 0; k < epochs; ++k) {
    SCOPED_TRACE("epoch " + std::to_string(k));
    const auto e = static_cast<std::size_t>(k);
    const auto status = static_cast<EstimatorStatus>(record.estimator_status[e]);
    EXPECT_GE(record.estimator_status[e], 0);
    EXPECT_LE(record.estimator_status[e], static_cast<int>(EstimatorStatus::invalid_input));
    // SPEC §5: an epoch without an estimate keeps the previous one, so the
    // record is NaN exactly until the first estimate, finite from then on.
    estimated = estimated || has_estimate(status);
    EXPECT_EQ(estimated, record.estimates[e].allFinite()) << to_string(status);
    if (estimated) {
      const SearchRegion region = config.resolved_search_region();
      EXPECT_GE(record.estimates[e].x(), region.xmin);
      EXPECT_LE(record.estimates[e].x(), region.xmax);
      EXPECT_GE(record.estimates[e].y(), region.ymin);
      EXPECT_LE(record.estimates[e].y(), region.ymax);
    }
  }
  for (const Vec2& position : record.uav_positions) ASSERT_TRUE(position.allFinite()) << position.transpose();
}

struct Outcome {
  bool accepted = false;
  std::string reasons;  // the diagnostics when refused
  TrialRecord record;
};

Outcome fly(const std::string& yaml) {
  Outcome outcome;
  const ConfigLoadResult loaded = parse_mission_config(yaml, "inline");
  for (const ConfigDiagnostic& error : loaded.errors) outcome.reasons += error.format() + "\n";
  if (!loaded.ok()) return outcome;
  outcome.accepted = true;
  MleEstimator estimator(EstimatorSetup::from_config(*loaded.config));
  MissionRunner runner(*loaded.config, estimator);
  runner.run(TrialNoise(kSeed, 0), outcome.record);
  expect_completed_with_finite_positions(*loaded.config, outcome.record);
  return outcome;
}

int count_status(const TrialRecord& record, EstimatorStatus status) {
  return static_cast<int>(std::count(record.estimator_status.begin(), record.estimator_status.end(),
                                     static_cast<std::int8_t>(status)));
}

TEST(NumericalFaults, CollinearBearingsGiveASingularCrlbAndAFiniteTrial) {
  // Three AOA-only UAVs on one line through the emitter: at the first
  // waypoint every bearing is the same and Φ (eq. 10) has rank 1.
  const Outcome outcome = fly(mission_yaml("  - {position: [-30000, 0], sensors: [aoa]}\n"
                                           "  - {position: [-40000, 0], sensors: [aoa]}\n"
                                           "  - {position: [-50000, 0], sensors: [aoa]}\n",
                                           "[0, 0]"));
  ASSERT_TRUE(outcome.accepted) << outcome.reasons;
  // The noisy bearings may still cross: whatever the estimator makes of
  // them is checked above; the bound itself must show the singularity.
  const Mat2& crlb = outcome.record.crlb[0];
  EXPECT_TRUE(!crlb.allFinite() || crlb.trace() > 1e12) << crlb;
}

TEST(NumericalFaults, ASingleAoaUavIsRefusedOrHasNoEstimateFromOneBearing) {
  const std::string yaml = mission_yaml("  - {position: [-40000, 10000], sensors: [aoa]}\n", "[0, 0]");
  // The instantaneous FIM of one bearing is singular at every epoch: refused.
  const Outcome refused = fly(yaml);
  EXPECT_FALSE(refused.accepted);
  EXPECT_NE(refused.reasons.find("independent measurements"), std::string::npos) << refused.reasons;
  // The cumulative one is not, but the first epoch alone cannot place it.
  std::string cumulative = yaml;
  cumulative.replace(cumulative.find("min_range: 5000}"), 16, "min_range: 5000, fim: cumulative}");
  const Outcome outcome = fly(cumulative);
  ASSERT_TRUE(outcome.accepted) << outcome.reasons;
  EXPECT_EQ(static_cast<EstimatorStatus>(outcome.record.estimator_status[0]), EstimatorStatus::insufficient_data);
}

TEST(NumericalFaults, EmitterOnTheEdgeOfTheSearchRegionKeepsEstimatesInside) {
  // The truth on the boundary x = 0: about half of the noisy minimizers lie
  // outside and must be reported as such, never returned outside the box.
  const Outcome outcome =
      fly(mission_yaml(kThreeUavs, "[0, 0]", "estimator: {search_region: [0, 100000, -50000, 50000]}\n"));
  ASSERT_TRUE(outcome.accepted) << outcome.reasons;
  EXPECT_GT(count_status(outcome.record, EstimatorStatus::converged) +
                count_status(outcome.record, EstimatorStatus::not_converged) +
                count_status(outcome.record, EstimatorStatus::solver_failure),
            0);
}

TEST(NumericalFaults, UavStartingExactlyOnAThreatStaysFinite) {
  // eq. (16)'s threat term at distance 0: its direction is undefined.
  const Outcome outcome =
      fly(mission_yaml(kThreeUavs, "[0, 0]", "threats:\n  - {position: [-42000, 30000], kappa: 1000}\n"));
  ASSERT_TRUE(outcome.accepted) << outcome.reasons;
}

TEST(NumericalFaults, UavStartingExactlyOnTheEmitterIsRefused) {
  // Range 0: every bearing and its gradient (eq. 1) is undefined there, so
  // the loader refuses it (issue #11, docs/config.md).
  const Outcome outcome = fly(mission_yaml("  - {position: [0, 0], sensors: [aoa, scan]}\n"
                                           "  - {position: [-42000, 30000], sensors: [aoa, scan]}\n"
                                           "  - {position: [-44000, 33000], sensors: [aoa, scan]}\n",
                                           "[0, 0]"));
  EXPECT_FALSE(outcome.accepted);
  EXPECT_NE(outcome.reasons.find("emitters[0].position: lies within 1 m of uavs[0]'s start"), std::string::npos)
      << outcome.reasons;
}

TEST(NumericalFaults, ThreatOnTheEmitterStaysFinite) {
  // The planner is pulled to the emitter estimate and pushed from a threat
  // at the same point: the two terms of eq. (16) meet head on.
  const Outcome outcome = fly(mission_yaml(kThreeUavs, "[0, 0]", "threats:\n  - {position: [0, 0], kappa: 5000}\n"));
  ASSERT_TRUE(outcome.accepted) << outcome.reasons;
}

TEST(NumericalFaults, BetaMax50CompletesWithFinitePositions) {
  std::string yaml = mission_yaml(kThreeUavs, "[0, 0]");
  yaml.replace(yaml.find("beta_max: 10"), 12, "beta_max: 50");
  const Outcome outcome = fly(yaml);
  ASSERT_TRUE(outcome.accepted) << outcome.reasons;
  EXPECT_GT(count_status(outcome.record, EstimatorStatus::converged), 0);
}

}  // namespace
}  // namespace uavgeo
