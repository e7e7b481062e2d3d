// The tables of a campaign file's per-trial and /summary datasets, from
// which its writer, reader, attributes and checks come, and the tests' lists
// of datasets: a dataset added to a table is written, read, described and
// checked, and no list elsewhere can leave it out. docs/file-format.md
// gives the format versions the first_format columns refer to.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/trial_record.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {

// How a campaign file stores each field of the trial record (kTrialFields,
// trial_record.hpp, which gives its name, shape, units and bytes): one row
// (trial) is one chunk.
struct TrialDatasetSpec : TrialField {
  double fill;       // what rows of trials not yet run read as
  bool full_only;    // dropped by --store summary
  int first_format;  // the campaign format that added it: older files lack it
};

inline constexpr std::array<TrialDatasetSpec, kTrialFieldCount> kTrialDatasets{{
    {kTrialFields[kUavPositions], kNaN, true, 1},
    {kTrialFields[kMeasurements], kNaN, true, 1},
    {kTrialFields[kProjected], 0.0, true, 1},
    {kTrialFields[kEstimate], kNaN, false, 1},
    {kTrialFields[kCrlb], kNaN, false, 1},
    // Kept by --store summary like the CRLB: NEES against it is a statistic.
    {kTrialFields[kCovariance], kNaN, false, 6},
    // -1 marks a trial not run: no estimator status has that code.
    {kTrialFields[kEstimatorStatus], -1.0, false, 1},
    {kTrialFields[kEstimatorIterations], 0.0, false, 1},
    // The mission metrics: all a --store summary file keeps of the
    // trajectories, so kept by both modes.
    {kTrialFields[kMinThreatClearance], kNaN, false, 8},
    {kTrialFields[kMinUavSeparation], kNaN, false, 8},
    {kTrialFields[kWaypointsToMinRange], static_cast<double>(kNeverReachedMinRange), false, 8},
    {kTrialFields[kFinalGaps], kNaN, false, 8},
    // -1 marks a trial not run, and is what a file older than format 9 reads as.
    {kTrialFields[kEstimatorTermination], -1.0, false, 9},
}};

// What a /summary dataset holds: a statistic per epoch ([K] float64), a
// trial count per epoch ([K] int64, between 0 and N), or the 95 % NEES band
// of a count's trials ([K, 2] float64, low and high; written for readers
// without chi-squared quantiles, never read back).
enum class SummaryValues : std::uint8_t { statistic, count, band };

// One dataset of /summary (SPEC §8, §16): a series of EpochStatistics.
struct SummaryDataset {
  std::string_view name;  // /summary/<name>
  SummaryValues values;
  std::vector<double> EpochStatistics::*statistic;  // a statistic's series; else null
  std::vector<std::int64_t> EpochStatistics::*count;  // a count's series, or the count a band is over
  std::string_view units;
  std::string_view long_name;
  int first_format;  // the campaign format that added it
  // A count of a subset of the trials another count counts (its name): at
  // most that count at every epoch. Empty for none.
  std::string_view at_most;
  // A count that a file older than first_format reads as another count (its
  // name), which counted the same trials there. Empty: it reads empty.
  std::string_view older_files_read_as;
};

inline constexpr std::array kSummaryDatasets = [] {
  using enum SummaryValues;
  using S = EpochStatistics;
  return std::array<SummaryDataset, 13>{{
      {"mse", statistic, &S::mse, nullptr, "m^2", "mean over trials of |estimate(k) - true emitter|^2", 1, {}, {}},
      {"mse_stderr", statistic, &S::mse_stderr, nullptr, "m^2",
       "standard error of mse (sample deviation / sqrt(count))", 1, {}, {}},
      {"crlb_trace", statistic, &S::crlb_trace, nullptr, "m^2", "mean over the trials_with_crlb of trace CRLB(k)", 1,
       {}, {}},
      {"efficiency", statistic, &S::efficiency, nullptr, "1",
       "crlb_trace / (mse over the trials_with_crlb): 1 efficient, < 1 above the bound", 1, {}, {}},
      {"rmse", statistic, &S::rmse, nullptr, "m", "sqrt(mse)", 1, {}, {}},
      {"trials_with_estimate", count, nullptr, &S::trials_with_estimate, "1",
       "completed trials with a finite estimate at epoch k", 1, {}, {}},
      // Format 1's trials_with_estimate counted only the trials with both an
      // estimate and a finite CRLB, and every statistic was over those.
      {"trials_with_crlb", count, nullptr, &S::trials_with_crlb, "1",
       "of those, trials with a finite CRLB(k): the FIM at the truth is singular for the others", 2,
       "trials_with_estimate", "trials_with_estimate"},
      {"nees", statistic, &S::nees, nullptr, "1",
       "mean over the trials_with_nees of e' P^-1 e, e = estimate(k) - true emitter, P = /trials/covariance "
       "(the estimator's own); 2 for a consistent estimator",
       6, {}, {}},
      {"nees_crlb", statistic, &S::nees_crlb, nullptr, "1",
       "the same with P = CRLB(k), over the trials_with_nees_crlb", 6, {}, {}},
      {"trials_with_nees", count, nullptr, &S::trials_with_nees, "1",
       "completed trials with a finite estimate and a positive definite /trials/covariance at epoch k", 6,
       "trials_with_estimate", {}},
      {"trials_with_nees_crlb", count, nullptr, &S::trials_with_nees_crlb, "1",
       "completed trials with a finite estimate and a positive definite CRLB(k)", 6, "trials_with_estimate", {}},
      {"nees_band", band, nullptr, &S::trials_with_nees, "1",
       "two-sided 95 % band of nees for a consistent estimator: "
       "[chi2_2n(0.025) / n, chi2_2n(0.975) / n], n = trials_with_nees",
       6, {}, {}},
      {"nees_crlb_band", band, nullptr, &S::trials_with_nees_crlb, "1",
       "the same for nees_crlb, n = trials_with_nees_crlb", 6, {}, {}},
  }};
}();

}  // namespace uavgeo
