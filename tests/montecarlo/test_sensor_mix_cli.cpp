// The SPEC §13 kinds end to end through the executable: validate, a campaign
// of the all-four mix (short: 15 + 15 waypoints), its file's measurement
// slots, summary and compare, and every trial replayed from its stored
// measurements with the velocities rebuilt from its stored positions.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::ProcessResult;
using testing::run_process;

const std::string kAllFour = std::string(UAVGEO_CONFIGS_DIR) + "/mix-all-four.yaml";
constexpr int kTrials = 6;

class SensorMixCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = testing::fresh_process_directory("uavgeo_mix_cli");
  }
  void TearDown() override { fs::remove_all(directory_); }
  ProcessResult run(const std::vector<std::string>& argv) { return run_process(argv, directory_); }
  fs::path out() const { return directory_ / "all-four.h5"; }
  ProcessResult campaign() {
    return run({UAVGEO_EXECUTABLE, "campaign", kAllFour, "--trials", std::to_string(kTrials), "--seed", "5", "--out",
                out().string(), "--threads", "2", "--set", "emitters[0].waypoints=15", "--set",
                "emitters[1].waypoints=15"});
  }
  fs::path directory_;
};

TEST_F(SensorMixCliTest, EveryMixConfigValidates) {
  std::vector<std::string> argv{UAVGEO_EXECUTABLE, "validate"};
  for (const char* mix : {"mix-tdoa", "mix-aoa-tdoa", "mix-aoa-fdoa", "mix-all-four"})
    argv.push_back(std::string(UAVGEO_CONFIGS_DIR) + "/" + mix + ".yaml");
  const ProcessResult result = run(argv);
  EXPECT_EQ(result.exit_code, 0) << result.err;
}

TEST_F(SensorMixCliTest, CampaignSummaryAndCompareOfAllFourKinds) {
  const ProcessResult ran = campaign();
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  const CampaignFile file = CampaignFile::open(out(), false);
  EXPECT_EQ(file.header().slots,
            (std::vector<SensorKind>{SensorKind::aoa, SensorKind::scan, SensorKind::tdoa, SensorKind::fdoa}));
  const ProcessResult summary = run({UAVGEO_EXECUTABLE, "summary", out().string()});
  ASSERT_EQ(summary.exit_code, 0) << summary.err;
  for (const char* text : {"6 of 6 trials", "3 UAVs measuring aoa scan tdoa fdoa, 1 measurement per waypoint"})
    EXPECT_NE(summary.out.find(text), std::string::npos) << text << "\n" << summary.out;
  const ProcessResult compare = run({UAVGEO_EXECUTABLE, "compare", out().string()});
  ASSERT_EQ(compare.exit_code, 0) << compare.err;
  EXPECT_NE(compare.out.find("3 x aoa+scan+tdoa+fdoa"), std::string::npos) << compare.out;
}

// SPEC §11: re-estimating from /trials/measurements at the stored UAV
// positions gives the stored estimates; FDOA's velocities come from the
// positions and the config (replay_velocities), bit for bit.
TEST_F(SensorMixCliTest, EveryTrialReplaysWithItsRebuiltVelocities) {
  ASSERT_EQ(campaign().exit_code, 0);
  const CampaignFile file = CampaignFile::open(out(), false);
  const CampaignHeader& header = file.header();
  const ConfigLoadResult config = parse_mission_config(header.config_yaml, "/config");
  ASSERT_TRUE(config.ok());
  const EstimatorSetup setup = EstimatorSetup::from_config(*config.config);
  ASSERT_TRUE(setup.sensors.needs_velocities());
  MleEstimator estimator(setup);
  const int slots = setup.sensors.num_slots();
  const auto uavs = static_cast<std::size_t>(header.num_uavs);
  const std::size_t epoch_size = epoch_measurement_size(header.num_uavs, header.repeats, slots);
  TrialRecord record;
  for (std::int64_t n = 0; n < kTrials; ++n) {
    file.read_trial(n, record);
    const std::vector<Vec2> velocities = replay_velocities(*config.config, record);
    for (int k = 0; k < header.num_epochs(); ++k) {
      const auto e = static_cast<std::size_t>(k);
      if (header.epochs.waypoint_in_phase[e] == 0) estimator.reset();
      const EstimateResult result = estimator.add_epoch(
          std::span<const Vec2>(&record.position(k, 0), uavs), std::span<const Vec2>(velocities).subspan(e * uavs, uavs),
          EpochMeasurementsView(std::span<const double>(record.measurements).subspan(e * epoch_size, epoch_size),
                                header.num_uavs, slots));
      ASSERT_EQ(static_cast<int>(result.status), record.estimator_status[e]) << "trial " << n << " epoch " << k;
      if (has_estimate(result.status)) {
        EXPECT_EQ(0, std::memcmp(result.estimate.data(), record.estimates[e].data(), sizeof(Vec2)))
            << "trial " << n << " epoch " << k;
      }
    }
  }
}

}  // namespace
}  // namespace uavgeo
