// SPEC §18's guarantee: over whole closed-loop missions of every sensor mix,
// the incremental MLE's estimate at every epoch lies within 1e-3 ·
// sqrt(trace CRLB) of the exact MLE's on the same measurements. The missions
// are flown once with the exact estimator; both estimators then replay the
// stored positions, velocities and measurements epoch by epoch.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {
namespace {

constexpr std::uint64_t kSeed = 20261221;
constexpr double kTolerance = 1e-3;  // of sqrt(trace CRLB), SPEC §18

MissionConfig load(const std::string& name) {
  const ConfigLoadResult loaded = load_mission_config(std::string(UAVGEO_CONFIGS_DIR) + "/" + name + ".yaml");
  if (!loaded.ok()) throw std::runtime_error(loaded.errors.front().format());
  return *loaded.config;
}

// A config of the repository, or fig7a with every UAV carrying one kind.
struct Scenario {
  std::string name;
  std::string config;
  std::optional<SensorKind> only;
  int waypoints = 0;  // per emitter; 0: the config's
  int trials = 3;
};

MissionConfig config_of(const Scenario& scenario) {
  MissionConfig config = load(scenario.config);
  if (scenario.only) {
    for (UavConfig& uav : config.uavs) uav.sensors = SensorSet{*scenario.only};
  }
  if (scenario.waypoints > 0) {
    for (EmitterConfig& emitter : config.emitters) emitter.waypoints = scenario.waypoints;
  }
  return config;
}

struct Deviation {
  double worst = 0.0;  // the largest |incremental − exact| / sqrt(trace CRLB)
  int summarized_epochs = 0;  // epochs whose estimate came from a summarized cost
};

// Replays one trial through both estimators, adding to `deviation`.
void replay(const MissionConfig& config, const TrialRecord& record, const std::string& where, Deviation& deviation) {
  const EstimatorSetup exact_setup = EstimatorSetup::from_config(config);
  EstimatorSetup incremental_setup = exact_setup;
  incremental_setup.mode = EstimatorMode::incremental;
  MleEstimator exact(exact_setup), incremental(incremental_setup);
  const EpochSchedule schedule = EpochSchedule::from_config(config);
  const std::vector<Vec2> velocities = replay_velocities(config, record);
  const auto uavs = static_cast<std::size_t>(record.num_uavs);
  const std::size_t epoch_size = record.measurements.size() / static_cast<std::size_t>(record.num_epochs);
  const int slots = exact_setup.sensors.num_slots();
  for (int k = 0; k < record.num_epochs; ++k) {
    const auto epoch = static_cast<std::size_t>(k);
    if (schedule.waypoint_in_phase[epoch] == 0) {
      exact.reset();
      incremental.reset();
    }
    const std::span<const Vec2> positions(&record.position(k, 0), uavs);
    const std::span<const Vec2> epoch_velocities(velocities.data() + epoch * uavs, uavs);
    const EpochMeasurementsView measured(
        std::span<const double>(record.measurements.data() + epoch * epoch_size, epoch_size), record.num_uavs, slots);
    const EstimateResult expected = exact.add_epoch(positions, epoch_velocities, measured);
    const EstimateResult result = incremental.add_epoch(positions, epoch_velocities, measured);
    const std::string at = where + " epoch " + std::to_string(k);
    ASSERT_EQ(result.status, expected.status) << at;
    if (!has_estimate(expected.status)) continue;
    // The replay is the mission's own estimator, bit for bit.
    ASSERT_EQ(expected.estimate, record.estimates[epoch]) << at;
    const double scale = std::sqrt(record.crlb[epoch].trace());
    const double relative = (result.estimate - expected.estimate).norm() / scale;
    EXPECT_LE(relative, kTolerance) << at << ": incremental " << result.estimate.transpose() << ", exact "
                                    << expected.estimate.transpose() << ", sqrt(trace CRLB) " << scale << " m";
    deviation.worst = std::max(deviation.worst, relative);
    if (incremental.last_summary().summarized_epochs > 0) ++deviation.summarized_epochs;
  }
}

class IncrementalMatchesExact : public ::testing::TestWithParam<Scenario> {};
INSTANTIATE_TEST_SUITE_P(
    Mixes, IncrementalMatchesExact,
    ::testing::Values(Scenario{"aoa", "fig7a", SensorKind::aoa}, Scenario{"scan", "fig7a", SensorKind::scan},
                      Scenario{"tdoa", "mix-tdoa", {}}, Scenario{"fdoa", "mix-aoa-fdoa", SensorKind::fdoa},
                      Scenario{"hybrid", "fig7a", {}}, Scenario{"aoa_tdoa", "mix-aoa-tdoa", {}},
                      Scenario{"aoa_fdoa", "mix-aoa-fdoa", {}}, Scenario{"all_four", "mix-all-four", {}},
                      Scenario{"hybrid_long", "fig7a", {}, 1000, 1}),
    [](const auto& info) { return info.param.name; });

TEST_P(IncrementalMatchesExact, AtEveryEpochOfWholeMissions) {
  const Scenario& scenario = GetParam();
  const MissionConfig config = config_of(scenario);
  MleEstimator estimator(EstimatorSetup::from_config(config));
  MissionRunner runner(config, estimator);
  TrialRecord record;
  Deviation deviation;
  for (int n = 0; n < scenario.trials; ++n) {
    ASSERT_TRUE(runner.run(TrialNoise(kSeed, static_cast<std::uint64_t>(n)), record));
    replay(config, record, scenario.name + " trial " + std::to_string(n), deviation);
  }
  // Otherwise the missions would not have exercised the summary.
  EXPECT_GT(deviation.summarized_epochs, scenario.trials * config.total_epochs() / 2);
  std::printf("%s: worst |incremental - exact| = %.3g sqrt(trace CRLB), %d of %d epochs summarized\n",
              scenario.name.c_str(), deviation.worst, deviation.summarized_epochs,
              scenario.trials * config.total_epochs());
}

}  // namespace
}  // namespace uavgeo
