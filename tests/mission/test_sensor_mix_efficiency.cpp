// The closed loop with the SPEC §13 sensor mixes: 500 trials of the paper
// scenario with TDOA on every UAV, and with all four kinds, must give an
// efficient estimator at the end of each phase — the MSE within 4 standard
// errors of the mean trace CRLB — and the planner must still spread the UAVs
// on the d_min circle. Computed from the trial records directly, not through
// the campaign statistics.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {
namespace {

constexpr std::uint64_t kSeed = 20261215;
constexpr int kTrials = 500;

MissionConfig load_mix(const std::string& name) {
  const ConfigLoadResult loaded = load_mission_config(std::string(UAVGEO_CONFIGS_DIR) + "/" + name + ".yaml");
  if (!loaded.ok()) throw std::runtime_error(loaded.errors.front().format());
  return *loaded.config;
}

struct PhaseEnd {
  double squared_error_sum = 0.0;
  double squared_error_square_sum = 0.0;
  double crlb_trace_sum = 0.0;
  int trials = 0;
  std::vector<double> gap_sums;
};

class SensorMixEfficiency : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Mixes, SensorMixEfficiency, ::testing::Values("mix-tdoa", "mix-all-four"),
                         [](const auto& info) {
                           std::string name = info.param;
                           std::erase(name, '-');
                           return name;
                         });

TEST_P(SensorMixEfficiency, MseMatchesCrlbAtEveryPhaseEnd) {
  const MissionConfig config = load_mix(GetParam());
  const MissionGeometry geometry = MissionGeometry::from_config(config);
  MleEstimator estimator(EstimatorSetup::from_config(config));
  MissionRunner runner(config, estimator);
  const EpochSchedule& schedule = runner.schedule();
  std::vector<PhaseEnd> phases(config.emitters.size());
  TrialRecord record;
  for (int n = 0; n < kTrials; ++n) {
    ASSERT_TRUE(runner.run(TrialNoise(kSeed, static_cast<std::uint64_t>(n)), record));
    for (int k = 0; k < schedule.num_epochs(); ++k) {
      const auto epoch = static_cast<std::size_t>(k);
      const bool phase_end = k + 1 == schedule.num_epochs() || schedule.phase[epoch + 1] != schedule.phase[epoch];
      if (!phase_end) continue;
      const auto phase = static_cast<std::size_t>(schedule.phase[epoch]);
      ASSERT_TRUE(has_estimate(static_cast<EstimatorStatus>(record.estimator_status[epoch])))
          << "trial " << n << " ends phase " << phase << " without an estimate";
      const double squared_error = (record.estimates[epoch] - config.emitters[phase].position).squaredNorm();
      PhaseEnd& end = phases[phase];
      end.squared_error_sum += squared_error;
      end.squared_error_square_sum += squared_error * squared_error;
      end.crlb_trace_sum += record.crlb[epoch].trace();
      ++end.trials;
      const std::vector<double> gaps = final_angular_gaps_deg(geometry, record, static_cast<int>(phase));
      end.gap_sums.resize(gaps.size(), 0.0);
      for (std::size_t g = 0; g < gaps.size(); ++g) end.gap_sums[g] += gaps[g];
    }
  }
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const PhaseEnd& end = phases[p];
    const double count = end.trials;
    const double mse = end.squared_error_sum / count;
    const double variance = (end.squared_error_square_sum / count - mse * mse) * count / (count - 1.0);
    const double standard_error = std::sqrt(variance / count);
    const double crlb = end.crlb_trace_sum / count;
    EXPECT_NEAR(mse, crlb, 4.0 * standard_error)
        << GetParam() << " phase " << p << ": MSE " << mse << " m², mean trace CRLB " << crlb
        << " m², standard error " << standard_error << " (MSE/CRLB " << mse / crlb << ")";
    // Every difference kind spreads three UAVs evenly, as scan does (SPEC §12).
    for (const double gap_sum : end.gap_sums) EXPECT_NEAR(gap_sum / count, 120.0, 5.0) << GetParam() << " phase " << p;
  }
}

}  // namespace
}  // namespace uavgeo
