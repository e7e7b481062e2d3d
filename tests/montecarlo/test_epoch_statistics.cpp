// The per-epoch statistics of /summary (SPEC §8, §16): the MSE, CRLB trace,
// efficiency and NEES against a direct recomputation from the trials, the
// trials each counts, the χ² band of the NEES, and their independence of
// the order the trials were written in.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "montecarlo/synthetic_campaign_test.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

using EpochStatisticsTest = testing::SyntheticCampaignTest;
using testing::same_bytes;

double mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// eᵀP⁻¹e by the closed-form inverse of a symmetric 2×2, NaN unless P is
// positive definite (p00 > 0 and det P > 0).
double closed_form_nees(const Vec2& e, const Mat2& p) {
  const double det = p(0, 0) * p(1, 1) - p(0, 1) * p(1, 0);
  if (!(p(0, 0) > 0.0 && det > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (p(1, 1) * e.x() * e.x() - 2.0 * p(0, 1) * e.x() * e.y() + p(0, 0) * e.y() * e.y()) / det;
}

// MSE and its standard error by the textbook two-pass formulas over the
// trials with a finite estimate at each epoch; the mean CRLB trace and the
// efficiency over those of them with a finite CRLB too; the mean NEES
// against each P over the trials whose P is positive definite.
EpochStatistics recompute(const CampaignFile& file) {
  const CampaignHeader& header = file.header();
  const auto epochs = static_cast<std::size_t>(header.num_epochs());
  const std::vector<std::uint8_t> completed = file.completed();
  std::vector<std::vector<double>> errors(epochs), errors_with_crlb(epochs), traces(epochs);
  std::vector<std::vector<double>> nees(epochs), nees_crlb(epochs);
  for (std::int64_t n = 0; n < header.trials; ++n) {
    if (completed[static_cast<std::size_t>(n)] == 0) continue;
    TrialRecord record;
    file.read_trial(n, record);
    for (std::size_t k = 0; k < epochs; ++k) {
      const Vec2& truth = header.emitters[static_cast<std::size_t>(header.epochs.phase[k])];
      if (!record.estimates[k].allFinite()) continue;
      errors[k].push_back((record.estimates[k] - truth).squaredNorm());
      const Vec2 e = record.estimates[k] - truth;
      if (const double own = closed_form_nees(e, record.covariance[k]); std::isfinite(own)) nees[k].push_back(own);
      if (const double bound = closed_form_nees(e, record.crlb[k]); std::isfinite(bound)) nees_crlb[k].push_back(bound);
      if (!std::isfinite(record.crlb[k].trace())) continue;
      errors_with_crlb[k].push_back(errors[k].back());
      traces[k].push_back(record.crlb[k].trace());
    }
  }
  EpochStatistics s;
  for (std::size_t k = 0; k < epochs; ++k) {
    const auto n = static_cast<double>(errors[k].size());
    const double mse = mean(errors[k]);
    double squares = 0.0;
    for (double e : errors[k]) squares += (e - mse) * (e - mse);
    s.mse.push_back(mse);
    s.mse_stderr.push_back(std::sqrt(squares / (n - 1.0) / n));
    s.crlb_trace.push_back(mean(traces[k]));
    s.efficiency.push_back(mean(traces[k]) / mean(errors_with_crlb[k]));
    s.trials_with_estimate.push_back(static_cast<std::int64_t>(errors[k].size()));
    s.trials_with_crlb.push_back(static_cast<std::int64_t>(traces[k].size()));
    s.nees.push_back(mean(nees[k]));
    s.nees_crlb.push_back(mean(nees_crlb[k]));
    s.trials_with_nees.push_back(static_cast<std::int64_t>(nees[k].size()));
    s.trials_with_nees_crlb.push_back(static_cast<std::int64_t>(nees_crlb[k].size()));
  }
  return s;
}

TEST_F(EpochStatisticsTest, StatisticsEqualARecomputationFromTheTrials) {
  constexpr std::int64_t kTrials = 40;
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, kTrials, StoreMode::summary);
  CampaignFile out = CampaignFile::create(file("stats.h5"), header, false);
  for (std::int64_t n = 0; n < kTrials; ++n) {
    TrialRecord record = synthetic_trial(n);
    // Degenerate geometry in some trials: the FIM at the truth is singular
    // at epochs that have an estimate.
    if (n % 4 == 1) record.crlb[2] = record.crlb[5] = Mat2::Constant(std::numeric_limits<double>::quiet_NaN());
    // An own covariance that is singular, or (from a damaged file) indefinite.
    if (n % 5 == 2) record.covariance[3] = Mat2::Constant(std::numeric_limits<double>::quiet_NaN());
    if (n % 7 == 3) record.covariance[6] << 1.0, 2.0, 2.0, 1.0;
    if (n % 9 != 5) out.write_trial(n, record);  // some trials never ran
  }
  const EpochStatistics computed = compute_epoch_statistics(out);
  out.write_statistics(computed);
  out.close();

  const CampaignFile in = CampaignFile::open(file("stats.h5"), false);
  const std::optional<EpochStatistics> stored = in.statistics();
  ASSERT_TRUE(stored.has_value());
  const EpochStatistics expected = recompute(in);
  ASSERT_EQ(stored->num_epochs(), header.num_epochs());
  for (int k = 0; k < header.num_epochs(); ++k) {
    SCOPED_TRACE(k);
    const auto e = static_cast<std::size_t>(k);
    EXPECT_EQ(stored->trials_with_estimate[e], expected.trials_with_estimate[e]);
    EXPECT_EQ(stored->trials_with_crlb[e], expected.trials_with_crlb[e]);
    EXPECT_NEAR(stored->mse[e], expected.mse[e], 1e-12 * expected.mse[e]);
    EXPECT_NEAR(stored->mse_stderr[e], expected.mse_stderr[e], 1e-9 * expected.mse_stderr[e]);
    EXPECT_NEAR(stored->crlb_trace[e], expected.crlb_trace[e], 1e-12 * expected.crlb_trace[e]);
    EXPECT_NEAR(stored->efficiency[e], expected.efficiency[e], 1e-12 * expected.efficiency[e]);
    EXPECT_DOUBLE_EQ(stored->rmse[e], std::sqrt(stored->mse[e]));
    EXPECT_EQ(stored->trials_with_nees[e], expected.trials_with_nees[e]);
    EXPECT_EQ(stored->trials_with_nees_crlb[e], expected.trials_with_nees_crlb[e]);
    EXPECT_NEAR(stored->nees[e], expected.nees[e], 1e-12 * expected.nees[e]);
    EXPECT_NEAR(stored->nees_crlb[e], expected.nees_crlb[e], 1e-12 * expected.nees_crlb[e]);
    // Where every estimate has a CRLB, as in a campaign of sound geometry,
    // the statistics are those of the MSE and CRLB over one set, to the bit.
    if (stored->trials_with_crlb[e] == stored->trials_with_estimate[e]) {
      EXPECT_EQ(stored->efficiency[e], stored->crlb_trace[e] / stored->mse[e]);
    }
  }
  // The synthetic trials lack an estimate at about half the phases' first
  // epochs, so the count must fall below the completed trials there.
  EXPECT_LT(stored->trials_with_estimate[0], kTrials - 4);
  EXPECT_EQ(stored->trials_with_estimate[1], kTrials - 4);
  // Trials 1, 9, 13, ..., 37 (not 5: it never ran) have no CRLB at epoch 2.
  EXPECT_EQ(stored->trials_with_estimate[2], kTrials - 4);
  EXPECT_EQ(stored->trials_with_crlb[2], kTrials - 4 - 9);
  EXPECT_EQ(stored->trials_with_nees_crlb[2], kTrials - 4 - 9);
  // Trials 2, 7, ..., 37 (not 32: it never ran) have a singular own
  // covariance at epoch 3, trials 3, 10, 17, 24, 31, 38 an indefinite one at 6.
  EXPECT_EQ(stored->trials_with_nees[3], kTrials - 4 - 7);
  EXPECT_EQ(stored->trials_with_nees[6], kTrials - 4 - 6);
}

TEST(EpochStatistics, ASingularFimHidesNoEstimate) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EpochStatisticsAccumulator accumulator({Vec2(0.0, 0.0), Vec2(0.0, 0.0)});
  const Mat2 singular = Mat2::Constant(nan);
  const Mat2 bound = Vec2(10.0, 20.0).asDiagonal();
  // Errors 25, 25 and 100 m² at both epochs; a CRLB only for the last trial
  // at epoch 0, for none at epoch 1.
  // The estimator's own covariance is singular where the CRLB is not, and
  // the other way round.
  accumulator.add_trial(std::vector<Vec2>{{3.0, 4.0}, {3.0, 4.0}}, std::vector<Mat2>{singular, singular},
                        std::vector<Mat2>{singular, bound});
  accumulator.add_trial(std::vector<Vec2>{{0.0, 5.0}, {0.0, 5.0}}, std::vector<Mat2>{singular, singular},
                        std::vector<Mat2>{singular, bound});
  accumulator.add_trial(std::vector<Vec2>{{6.0, 8.0}, {6.0, 8.0}}, std::vector<Mat2>{bound, singular},
                        std::vector<Mat2>{singular, singular});
  const EpochStatistics s = accumulator.result();
  for (std::size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(s.trials_with_estimate[k], 3);
    EXPECT_DOUBLE_EQ(s.mse[k], 50.0);
    EXPECT_DOUBLE_EQ(s.rmse[k], std::sqrt(50.0));
    EXPECT_TRUE(std::isfinite(s.mse_stderr[k]));
  }
  EXPECT_EQ(s.trials_with_crlb[0], 1);
  EXPECT_DOUBLE_EQ(s.crlb_trace[0], 30.0);
  EXPECT_DOUBLE_EQ(s.efficiency[0], 30.0 / 100.0);  // over the one trial with both
  EXPECT_EQ(s.trials_with_crlb[1], 0);
  EXPECT_TRUE(std::isnan(s.crlb_trace[1]));
  EXPECT_TRUE(std::isnan(s.efficiency[1]));
  // NEES: 6²/10 + 8²/20 against the one CRLB at epoch 0; (3²/10 + 4²/20 +
  // 5²/20) / 2 against the two own covariances at epoch 1.
  EXPECT_EQ(s.trials_with_nees_crlb[0], 1);
  EXPECT_DOUBLE_EQ(s.nees_crlb[0], 6.8);
  EXPECT_EQ(s.trials_with_nees[0], 0);
  EXPECT_TRUE(std::isnan(s.nees[0]));
  EXPECT_EQ(s.trials_with_nees[1], 2);
  EXPECT_DOUBLE_EQ(s.nees[1], (0.9 + 0.8 + 1.25) / 2.0);
  EXPECT_EQ(s.trials_with_nees_crlb[1], 0);
  EXPECT_TRUE(std::isnan(s.nees_crlb[1]));
}

// The χ² quantiles against table values to their six digits: χ²₂ has the
// closed form −2 ln(1 − q); χ²₁₀ and χ²₂₀₀ as statistics tables print them.
TEST(NeesBand, IsTheChiSquaredQuantilesOverTheTrials) {
  const NeesBand one = nees_band(1);  // χ²₂
  EXPECT_NEAR(one.low, 0.0506356, 1e-7);
  EXPECT_NEAR(one.high, 7.37776, 1e-5);
  const NeesBand hundred = nees_band(100);  // χ²₂₀₀ / 100
  EXPECT_NEAR(hundred.low, 162.728 / 100, 1e-3 / 100);
  EXPECT_NEAR(hundred.high, 241.058 / 100, 1e-3 / 100);
  const NeesBand five = nees_band(5);  // χ²₁₀ / 5
  EXPECT_NEAR(five.low, 3.24697 / 5, 1e-5 / 5);
  EXPECT_NEAR(five.high, 20.4832 / 5, 1e-4 / 5);
  // Narrowing about 2 as 1/√n: ±1.96·2/√n for large n.
  const NeesBand many = nees_band(100000);
  EXPECT_NEAR(many.low, 2.0 - 1.96 * 2.0 / std::sqrt(100000.0), 1e-3);
  EXPECT_NEAR(many.high, 2.0 + 1.96 * 2.0 / std::sqrt(100000.0), 1e-3);
  EXPECT_TRUE(std::isnan(nees_band(0).low));
  EXPECT_TRUE(std::isnan(nees_band(0).high));
}

TEST(Nees, IsTheMahalanobisNormAndNaNWithoutAPositiveDefiniteCovariance) {
  Mat2 p;
  p << 4.0, 1.0, 1.0, 2.0;
  const Vec2 e(1.0, -2.0);
  EXPECT_NEAR(nees(e, p), e.dot(p.inverse() * e), 1e-14);
  EXPECT_DOUBLE_EQ(nees(e, Mat2::Identity()), 5.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(nees(e, Mat2::Constant(nan))));
  EXPECT_TRUE(std::isnan(nees(e, Mat2::Zero())));
  Mat2 indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;
  EXPECT_TRUE(std::isnan(nees(e, indefinite)));
}

TEST_F(EpochStatisticsTest, StatisticsDoNotDependOnWriteOrder) {
  constexpr std::int64_t kTrials = 12;
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, kTrials, StoreMode::summary);
  CampaignFile forward = CampaignFile::create(file("f.h5"), header, false);
  CampaignFile backward = CampaignFile::create(file("b.h5"), header, false);
  for (std::int64_t n = 0; n < kTrials; ++n) {
    forward.write_trial(n, synthetic_trial(n));
    backward.write_trial(kTrials - 1 - n, synthetic_trial(kTrials - 1 - n));
  }
  const EpochStatistics a = compute_epoch_statistics(forward);
  const EpochStatistics b = compute_epoch_statistics(backward);
  EXPECT_TRUE(same_bytes(a.mse, b.mse));
  EXPECT_TRUE(same_bytes(a.mse_stderr, b.mse_stderr));
  EXPECT_TRUE(same_bytes(a.crlb_trace, b.crlb_trace));
}

}  // namespace
}  // namespace uavgeo
