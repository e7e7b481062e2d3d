// Test helper: campaign trials without the mission engine. A synthetic trial
// fills every buffer of a TrialRecord from its random stream, so that file,
// threading and resume behaviour can be checked in milliseconds, with
// estimates scattered about the truth, missing estimates at the start of each
// phase, and statuses of every kind.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "support/test_random.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/core/stop.hpp"
#include "uavgeo/montecarlo/trial_worker.hpp"

namespace uavgeo::testing {

// Two phases (4 + 3 epochs), three UAVs, two measurements per waypoint, two threats.
inline MissionConfig small_mission_config() {
  const char* yaml = R"(
name: synthetic
uavs:
  - {position: [-45000, 25000], sensors: [aoa, scan]}
  - {position: [-42000, 30000], sensors: [scan]}
  - {position: [-44000, 33000], sensors: [aoa, scan]}
emitters:
  - {position: [0, 0], waypoints: 4}
  - {position: [-10000, 50000], waypoints: 3}
measurements_per_waypoint: 2
threats:
  - {position: [-19000, 18000], kappa: 1000}
  - {position: [-25000, 2000], kappa: 5000}
)";
  ConfigLoadResult result = parse_mission_config(yaml, "synthetic.yaml");
  if (!result.ok()) throw std::runtime_error("synthetic config: " + result.errors.front().format());
  return *result.config;
}

// Random numbers of (seed, trial) alone, as a mission's are.
inline void fill_synthetic_trial(const MissionConfig& config, const TrialNoise& noise, TrialRecord& record) {
  TestRandom rng(noise.seed(), noise.trial());
  const EpochSchedule schedule = EpochSchedule::from_config(config);
  const int epochs = schedule.num_epochs();
  const int uavs = static_cast<int>(config.uavs.size());
  record.resize(config.trial_sizes());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (Vec2& position : record.uav_positions) position = Vec2(1e4 * rng.normal(), 1e4 * rng.normal());
  for (double& value : record.measurements) value = rng.uniform() < 0.2 ? nan : rng.normal();
  for (int k = 0; k < epochs; ++k) {
    const auto e = static_cast<std::size_t>(k);
    const Vec2& truth = config.emitters[static_cast<std::size_t>(schedule.phase[e])].position;
    const double sigma = 100.0 * (1.0 + rng.uniform());
    record.crlb[e] << sigma * sigma, 10.0 * rng.normal(), 0.0, sigma * sigma * (1.0 + rng.uniform());
    record.crlb[e](1, 0) = record.crlb[e](0, 1);
    const bool first_of_phase = schedule.waypoint_in_phase[e] == 0;
    const bool estimate = !(first_of_phase && rng.uniform() < 0.5);
    record.estimates[e] = estimate ? Vec2(truth.x() + sigma * rng.normal(), truth.y() + sigma * rng.normal())
                                   : Vec2::Constant(nan);
    record.estimator_status[e] =
        static_cast<std::int8_t>(estimate ? (rng.uniform() < 0.9 ? 0 : 4) : 1 + static_cast<int>(3 * rng.uniform()));
    record.estimator_iterations[e] = static_cast<std::int32_t>(50 * rng.uniform());
    for (int i = 0; i < uavs; ++i) record.projected[e * static_cast<std::size_t>(uavs) + static_cast<std::size_t>(i)] = rng.uniform() < 0.3;
  }
  // Drawn after everything else, so that the other buffers are those of
  // before there was a covariance: the CRLB scaled by a factor about 1, NaN
  // where there is no estimate.
  for (int k = 0; k < epochs; ++k) {
    const auto e = static_cast<std::size_t>(k);
    const double scale = 0.8 + 0.4 * rng.uniform();
    record.covariance[e] = record.estimates[e].allFinite() ? Mat2(scale * record.crlb[e]) : Mat2::Constant(nan);
  }
  // Drawn last for the same reason: the termination each status comes of,
  // a solver_failure's one of its three ways.
  for (int k = 0; k < epochs; ++k) {
    const auto e = static_cast<std::size_t>(k);
    using enum EstimatorTermination;
    constexpr std::array<EstimatorTermination, 3> kFailures{minimum_on_region_edge, no_fixed_point_in_region,
                                                            no_global_minimizer};
    constexpr std::array<EstimatorTermination, 5> kOfStatus{converged, insufficient_data, singular_information,
                                                            no_fixed_point_in_region, max_reweighting_passes};
    const auto status = static_cast<std::size_t>(record.estimator_status[e]);
    const EstimatorTermination termination =
        status == static_cast<std::size_t>(EstimatorStatus::solver_failure)
            ? kFailures[static_cast<std::size_t>(3 * rng.uniform())]
            : kOfStatus[status];
    record.estimator_termination[e] = static_cast<std::int8_t>(termination);
  }
  record_mission_metrics(MissionGeometry::from_config(config), record);
}

// Stops a campaign after a number of completed trials over all threads, as
// a user pressing Ctrl-C would; pass `source.token()` as CampaignOptions::stop.
struct StopAfterTrials {
  explicit StopAfterTrials(int count) : trials(count) {}
  int trials;
  std::atomic<int> completed{0};
  StopSource source;
};

// Sleeps a random fraction of a millisecond per trial, so that trials finish
// out of order on several threads. A trial that starts after a stop request
// ends at once, unfinished, as a mission does at its next epoch.
class SyntheticWorker final : public TrialWorker {
 public:
  SyntheticWorker(const MissionConfig& config, StopAfterTrials* stop_after) : config_(config), stop_after_(stop_after) {}

  bool run(const TrialNoise& noise, TrialRecord& record, StopToken stop) override {
    if (stop.stop_requested()) return false;
    fill_synthetic_trial(config_, noise, record);
    TestRandom pause(noise.seed() + 1, noise.trial());
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int>(800 * pause.uniform())));
    if (stop_after_ != nullptr && ++stop_after_->completed == stop_after_->trials) {
      stop_after_->source.request_stop(SIGINT);
    }
    return true;
  }

 private:
  const MissionConfig& config_;
  StopAfterTrials* stop_after_;
};

inline TrialWorkerFactory synthetic_workers(const MissionConfig& config, StopAfterTrials* stop_after = nullptr) {
  return [&config, stop_after]() -> std::unique_ptr<TrialWorker> {
    return std::make_unique<SyntheticWorker>(config, stop_after);
  };
}

}  // namespace uavgeo::testing
