// SPEC §16: every statistic of summary and compare with its uncertainty,
// recomputed here from the trials, and the intervals' coverage on synthetic
// data of known mean.
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "montecarlo/synthetic_trials.hpp"
#include "uavgeo/analysis/campaign_confidence.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

class CampaignConfidenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / (std::string("uavgeo_confidence_") + info->name() + "_" +
                                         std::to_string(getpid()) + ".h5");
    fs::remove(path_);
  }
  void TearDown() override { fs::remove(path_); }

  // `trials` synthetic trials, of which `skipped` are left unrun; `edit`
  // changes each record before it is written.
  template <typename Edit>
  void write(std::int64_t trials, std::int64_t skipped, Edit edit) {
    CampaignFile out =
        CampaignFile::create(path_, CampaignHeader::from_config(config_, 11, trials, StoreMode::summary), false);
    for (std::int64_t n = skipped; n < trials; ++n) {
      TrialRecord record;
      testing::fill_synthetic_trial(config_, TrialNoise(11, static_cast<std::uint64_t>(n)), record);
      edit(record);
      out.write_trial(n, record);
    }
    out.write_statistics(compute_epoch_statistics(out));
    out.close();
  }

  MissionConfig config_ = testing::small_mission_config();
  fs::path path_;
};

// The final-epoch numbers equal a recomputation from every trial's record:
// the MSE and its standard error, the mean CRLB trace, the efficiency as
// the ratio of means over the trials with both, and the status counts.
TEST_F(CampaignConfidenceTest, EqualsARecomputationFromTheTrials) {
  write(40, 3, [](TrialRecord&) {});
  const CampaignFile file = CampaignFile::open(path_, false);
  const std::vector<PhaseConfidence> phases = phase_confidence(file);
  const EpochSchedule schedule = EpochSchedule::from_config(config_);
  ASSERT_EQ(phases.size(), 2u);
  for (std::size_t p = 0; p < 2; ++p) {
    SCOPED_TRACE("phase " + std::to_string(p));
    int last = -1, first = -1;
    for (int k = 0; k < schedule.num_epochs(); ++k) {
      if (schedule.phase[static_cast<std::size_t>(k)] != static_cast<int>(p)) continue;
      if (first < 0) first = k;
      last = k;
    }
    std::vector<double> errors, crlbs, paired_errors;
    StatusCounts expected;
    for (std::int64_t n = 3; n < 40; ++n) {
      TrialRecord r;
      file.read_trial(n, r);
      for (int k = first; k <= last; ++k) {
        const auto status = static_cast<std::size_t>(r.estimator_status[static_cast<std::size_t>(k)]);
        ++expected.solves[status];
        if (status != 0 && r.estimates[static_cast<std::size_t>(k)].allFinite()) ++expected.carried_forward;
      }
      const Vec2& estimate = r.estimates[static_cast<std::size_t>(last)];
      const bool converged = r.estimator_status[static_cast<std::size_t>(last)] == 0;
      expected.final_converged += converged;
      expected.final_carried_forward += !converged && estimate.allFinite();
      expected.final_without_estimate += !converged && !estimate.allFinite();
      if (!estimate.allFinite()) continue;
      const double error = (estimate - config_.emitters[p].position).squaredNorm();
      errors.push_back(error);
      const double crlb = r.crlb[static_cast<std::size_t>(last)].trace();
      if (std::isfinite(crlb)) {
        crlbs.push_back(crlb);
        paired_errors.push_back(error);
      }
      EXPECT_EQ(phases[p].final_squared_error[static_cast<std::size_t>(n)], error);
    }
    EXPECT_TRUE(std::isnan(phases[p].final_squared_error[0]));  // not run
    double mean = 0.0;
    for (const double e : errors) mean += e / static_cast<double>(errors.size());
    double variance = 0.0;
    for (const double e : errors) variance += (e - mean) * (e - mean) / static_cast<double>(errors.size() - 1);
    const double se = std::sqrt(variance / static_cast<double>(errors.size()));
    EXPECT_NEAR(phases[p].mse.value, mean, 1e-12 * mean);
    EXPECT_NEAR(phases[p].mse.standard_error, se, 1e-9 * se);
    EXPECT_NEAR(phases[p].mse.low, mean - 1.959963984540054 * se, 1e-9 * mean);
    EXPECT_NEAR(phases[p].rmse.value, std::sqrt(mean), 1e-12 * std::sqrt(mean));
    EXPECT_NEAR(phases[p].rmse.high, std::sqrt(phases[p].mse.high), 1e-12);
    double crlb_mean = 0.0, paired_mean = 0.0;
    for (std::size_t i = 0; i < crlbs.size(); ++i) {
      crlb_mean += crlbs[i] / static_cast<double>(crlbs.size());
      paired_mean += paired_errors[i] / static_cast<double>(crlbs.size());
    }
    EXPECT_NEAR(phases[p].crlb_trace.value, crlb_mean, 1e-12 * crlb_mean);
    EXPECT_NEAR(phases[p].efficiency.value, crlb_mean / paired_mean, 1e-12);
    EXPECT_GT(phases[p].efficiency.standard_error, 0.0);
    EXPECT_EQ(phases[p].statuses.solves, expected.solves);
    EXPECT_EQ(phases[p].statuses.carried_forward, expected.carried_forward);
    EXPECT_EQ(phases[p].statuses.final_converged, expected.final_converged);
    EXPECT_EQ(phases[p].statuses.final_carried_forward, expected.final_carried_forward);
    EXPECT_EQ(phases[p].statuses.final_without_estimate, expected.final_without_estimate);
    EXPECT_EQ(phases[p].trials, 37);
    // The synthetic estimates are within a few hundred metres from the first
    // epoch: the bootstrap's interval holds the point value.
    for (const WaypointEstimate* w : {&phases[p].waypoints_to_1km, &phases[p].waypoints_to_100m}) {
      ASSERT_TRUE(w->bootstrapped);
      if (w->value && w->low && w->high) {
        EXPECT_LE(*w->low, *w->value);
        EXPECT_LE(*w->value, *w->high);
      }
    }
    EXPECT_EQ(phases[p].waypoints_to_1km.value, std::optional<int>(1));
  }
}

// A phase whose every last solve failed reads as such, not as "N trials with
// an estimate".
// Trial n's noise depends on (seed, n) only: the first 25 trials of a
// 40-trial file are the 25-trial campaign, bootstrap intervals included.
TEST_F(CampaignConfidenceTest, ATrialLimitGivesTheStatisticsOfTheSmallerCampaign) {
  write(40, 0, [](TrialRecord&) {});
  const std::vector<PhaseConfidence> limited = phase_confidence(CampaignFile::open(path_, false), 25);
  fs::remove(path_);
  write(25, 0, [](TrialRecord&) {});
  const std::vector<PhaseConfidence> fresh = phase_confidence(CampaignFile::open(path_, false));
  ASSERT_EQ(limited.size(), fresh.size());
  for (std::size_t p = 0; p < fresh.size(); ++p) {
    EXPECT_EQ(limited[p].trials, 25);
    EXPECT_EQ(limited[p].final_squared_error, fresh[p].final_squared_error);
    EXPECT_EQ(limited[p].mse.value, fresh[p].mse.value);
    EXPECT_EQ(limited[p].mse.standard_error, fresh[p].mse.standard_error);
    EXPECT_EQ(limited[p].efficiency.value, fresh[p].efficiency.value);
    EXPECT_EQ(limited[p].nees.value, fresh[p].nees.value);
    EXPECT_EQ(limited[p].waypoints_to_1km.low, fresh[p].waypoints_to_1km.low);
    EXPECT_EQ(limited[p].waypoints_to_1km.high, fresh[p].waypoints_to_1km.high);
    EXPECT_EQ(limited[p].statuses.solves, fresh[p].statuses.solves);
  }
}

TEST_F(CampaignConfidenceTest, APhaseWhoseLastSolvesAllFailedSaysSo) {
  const int last_of_phase_0 = config_.emitters[0].waypoints - 1;
  write(6, 0, [&](TrialRecord& r) {
    r.estimator_status[static_cast<std::size_t>(last_of_phase_0)] = static_cast<std::int8_t>(EstimatorStatus::solver_failure);
    if (!r.estimates[static_cast<std::size_t>(last_of_phase_0)].allFinite()) {
      r.estimates[static_cast<std::size_t>(last_of_phase_0)] = Vec2(1.0, 2.0);
    }
  });
  const CampaignFile file = CampaignFile::open(path_, false);
  const std::vector<PhaseConfidence> phases = phase_confidence(file);
  const StatusCounts& s = phases.front().statuses;
  EXPECT_EQ(s.final_converged, 0);
  EXPECT_EQ(s.final_carried_forward, 6);
  EXPECT_GE(s.solves[static_cast<std::size_t>(EstimatorStatus::solver_failure)], 6);
  std::ostringstream report;
  print_campaign_report(file, report);
  EXPECT_NE(report.str().find("0 trials whose last solve converged, 6 carrying an earlier estimate forward"),
            std::string::npos)
      << report.str();
}

// The 95 % interval of a mean covers the true mean in 95 % ± 2 % of 1000
// replications, for squared errors as the campaigns have them (a scaled
// χ²₂, skewed) and for normal values.
TEST(CampaignConfidence, TheIntervalOfAMeanCoversItsTrueMean) {
  std::mt19937_64 engine(2026);
  std::exponential_distribution<double> chi_square_2(0.5);  // χ²₂: mean 2
  std::normal_distribution<double> normal(3.0, 2.0);
  constexpr int kReplications = 1000;
  for (const bool skewed : {true, false}) {
    int covered = 0;
    for (int r = 0; r < kReplications; ++r) {
      std::vector<double> sample(200);
      for (double& x : sample) x = skewed ? chi_square_2(engine) : normal(engine);
      const Estimate e = mean_estimate(sample);
      const double truth = skewed ? 2.0 : 3.0;
      covered += e.low <= truth && truth <= e.high;
    }
    EXPECT_NEAR(covered / static_cast<double>(kReplications), 0.95, 0.02) << (skewed ? "chi-square" : "normal");
  }
}

// Paired differences, by hand: b = a + 1 + small noise has a mean difference
// of 1 with a tiny interval, while the unpaired variance is that of a and b.
TEST(CampaignConfidence, PairedDifferencesAreRecomputed) {
  const std::vector<double> a{1.0, 4.0, 2.0, 8.0, 5.0, std::nan("")};
  const std::vector<double> b{2.1, 4.9, 3.0, 9.1, 5.9, 7.0};
  const PairedDifference d = paired_difference(a, b);
  EXPECT_EQ(d.pairs, 5);
  const std::vector<double> diffs{1.1, 0.9, 1.0, 1.1, 0.9};
  const Estimate expected = mean_estimate(diffs);
  EXPECT_NEAR(d.difference.value, 1.0, 1e-12);
  EXPECT_NEAR(d.difference.standard_error, expected.standard_error, 1e-12);
  EXPECT_NEAR(d.difference.high, 1.0 + 1.959963984540054 * expected.standard_error, 1e-12);
  EXPECT_NEAR(d.p_value, std::erfc(1.0 / expected.standard_error / std::sqrt(2.0)), 1e-15);
  // Var a = 7.5, Var b = 7.51 (b is a shifted by about 1), Var(b − a) = 0.01.
  const auto variance = [](const std::vector<double>& x) {
    double m = 0.0;
    for (const double v : x) m += v / static_cast<double>(x.size());
    double s = 0.0;
    for (const double v : x) s += (v - m) * (v - m) / static_cast<double>(x.size() - 1);
    return s;
  };
  const std::vector<double> a5(a.begin(), a.begin() + 5), b5(b.begin(), b.begin() + 5);
  EXPECT_NEAR(d.unpaired_trials_for_the_same_width, 5.0 * (variance(a5) + variance(b5)) / variance(diffs), 1e-9);
  EXPECT_GT(d.unpaired_trials_for_the_same_width, 1000.0);
}

}  // namespace
}  // namespace uavgeo
