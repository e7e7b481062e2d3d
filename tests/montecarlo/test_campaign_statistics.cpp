// The statistical checks of SPEC §8 and §16 on the paper's figure 7(a)
// mission: over the last 20 epochs of each phase, where hundreds of epochs
// have made the MLE asymptotically efficient, the MSE must match the mean
// trace CRLB, and at the last epoch the mean NEES must be 2.
//
// Per trial n, a_n = mean over those epochs of ‖p̂_n(k) − p‖² and c_n = mean
// of trace CRLB_n(k) (the CRLB varies between trials: the paths adapt to the
// noise). The ratio r = Σ a_n / Σ c_n has, by the delta method, the standard
// error sqrt(var(a_n − r c_n) / N) / mean(c_n); we require |r − 1| < 4 of them.
// Epochs of one trial are strongly correlated, which the per-trial averaging
// accounts for; trials are independent.
//
// Consistency (SPEC §16) at each phase's final epoch: for an efficient,
// consistent estimator the NEES eᵀP⁻¹e of a trial is χ²₂, mean 2, against
// the CRLB and, as the estimate nears the truth, against its own covariance.
// The trials are independent, so the mean over them has the standard error
// s/√N of the per-trial values; we require |mean − 2| < 4 of them, and the
// mean to equal /summary's.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <tuple>

#include <Eigen/LU>

#include <gtest/gtest.h>

#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

constexpr int kTrials = 500;
constexpr int kLastEpochs = 20;

TEST(CampaignStatistics, Fig7aMseMatchesTheCrlbAndNeesIsTwoAtTheEndOfEachPhase) {
  const fs::path directory = testing::fresh_process_directory("uavgeo_statistics");
  const fs::path out = directory / "fig7a.h5";
  const testing::ProcessResult result = testing::run_process(
      {UAVGEO_EXECUTABLE, "campaign", std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml", "--trials",
       std::to_string(kTrials), "--seed", "20240601", "--out", out.string(), "--threads", "2", "--store", "summary"},
      directory);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::cout << result.err.substr(result.err.rfind("campaign:"));

  const CampaignFile file = CampaignFile::open(out, false);
  const CampaignHeader& header = file.header();
  std::vector<Vec2> estimates;
  std::vector<Mat2> crlbs, covariances;
  file.read_estimates(0, header.trials, estimates);
  file.read_crlbs(0, header.trials, crlbs);
  file.read_covariances(0, header.trials, covariances);
  const std::optional<EpochStatistics> stored = file.statistics();
  ASSERT_TRUE(stored.has_value());
  const auto epochs = static_cast<std::size_t>(header.num_epochs());

  for (std::size_t phase = 0; phase < header.emitters.size(); ++phase) {
    SCOPED_TRACE(phase);
    std::size_t end = 0;
    for (std::size_t k = 0; k < epochs; ++k) {
      if (static_cast<std::size_t>(header.epochs.phase[k]) == phase) end = k + 1;
    }
    const Vec2& truth = header.emitters[phase];
    std::vector<double> a(kTrials, 0.0), c(kTrials, 0.0);
    for (std::size_t n = 0; n < static_cast<std::size_t>(kTrials); ++n) {
      for (std::size_t k = end - kLastEpochs; k < end; ++k) {
        ASSERT_TRUE(estimates[n * epochs + k].allFinite()) << "trial " << n << " epoch " << k;
        a[n] += (estimates[n * epochs + k] - truth).squaredNorm() / kLastEpochs;
        c[n] += crlbs[n * epochs + k].trace() / kLastEpochs;
      }
    }
    double sum_a = 0.0, sum_c = 0.0;
    for (int n = 0; n < kTrials; ++n) {
      sum_a += a[static_cast<std::size_t>(n)];
      sum_c += c[static_cast<std::size_t>(n)];
    }
    const double ratio = sum_a / sum_c;
    double residual_squares = 0.0;
    for (int n = 0; n < kTrials; ++n) {
      const double residual = a[static_cast<std::size_t>(n)] - ratio * c[static_cast<std::size_t>(n)];
      residual_squares += residual * residual;
    }
    const double mean_c = sum_c / kTrials;
    const double stderr_ratio = std::sqrt(residual_squares / (kTrials - 1) / kTrials) / mean_c;
    std::cout << "phase " << phase << ": MSE/CRLB over the last " << kLastEpochs << " epochs = " << ratio
              << " +/- " << stderr_ratio << " (MSE " << sum_a / kTrials << " m^2, mean trace CRLB " << mean_c
              << " m^2, " << (ratio - 1.0) / stderr_ratio << " standard errors from 1)\n";
    EXPECT_LT(std::abs(ratio - 1.0), 4.0 * stderr_ratio);

    const std::size_t last = end - 1;
    for (const auto& [name, matrices, summary] :
         {std::tuple{"own covariance", &covariances, &stored->nees}, std::tuple{"CRLB", &crlbs, &stored->nees_crlb}}) {
      SCOPED_TRACE(name);
      double sum = 0.0, squares = 0.0;
      for (std::size_t n = 0; n < static_cast<std::size_t>(kTrials); ++n) {
        const Vec2 e = estimates[n * epochs + last] - truth;
        const double value = e.dot((*matrices)[n * epochs + last].inverse() * e);
        sum += value;
        squares += value * value;
      }
      const double mean = sum / kTrials;
      const double stderr_mean = std::sqrt((squares - kTrials * mean * mean) / (kTrials - 1) / kTrials);
      std::cout << "phase " << phase << ": final NEES against the " << name << " = " << mean << " +/- "
                << stderr_mean << " (" << (mean - 2.0) / stderr_mean << " standard errors from 2)\n";
      EXPECT_LT(std::abs(mean - 2.0), 4.0 * stderr_mean);
      EXPECT_NEAR((*summary)[last], mean, 1e-9 * mean);
    }
  }
  fs::remove_all(directory);
}

}  // namespace
}  // namespace uavgeo
