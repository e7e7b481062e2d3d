// Per-epoch statistics over the trials of a campaign (SPEC §8), stored in
// /summary. Analysis may use the truth: the error of trial n at epoch k is
// ‖p̂_n(k) − p_e‖² with p_e the true emitter of epoch k's phase.
//
// Which trials count at epoch k: the completed ones with an estimate at k (a
// finite p̂(k): after a failed solve the mission carries the previous
// estimate forward, SPEC §5, so only epochs before a phase's first estimate
// lack one) for the MSE, its standard error and the RMSE; of those, the ones
// whose CRLB(k) is finite for the mean CRLB trace and the efficiency, so that
// the ratio compares like with like. The CRLB is NaN where the FIM at the
// truth is singular (degenerate geometry), which must not hide the estimates
// that exist. `trials_with_estimate` and `trials_with_crlb` say how many
// there were, which shows when failures thin them out (at the first epochs of
// a phase, for instance). A statistic with no trial to count is NaN.
//
// Consistency (SPEC §16): the NEES of trial n at epoch k is eᵀP⁻¹e, e =
// p̂_n(k) − p_e, not divided by the dimension, so 2 on average for a
// consistent estimator; P is the estimator's own covariance
// (/trials/covariance) for `nees` and the CRLB for `nees_crlb`. Each is the
// mean over the trials with an estimate whose P is positive definite, and
// n·mean is χ²₂ₙ for a consistent estimator of n independent trials, whence
// nees_band().
//
// The result depends only on the per-trial data, never on the thread or rank
// count or on the order trials finished: trials are accumulated in index order
// after all are written.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/geometry.hpp"

namespace uavgeo {

class CampaignFile;

struct EpochStatistics {
  std::vector<double> mse;         // [K] mean ‖p̂(k) − p‖², m²
  std::vector<double> mse_stderr;  // [K] standard error of that mean, m² (NaN for fewer than 2 trials)
  std::vector<double> crlb_trace;  // [K] mean trace CRLB(k) over the trials_with_crlb, m²
  // [K] crlb_trace / (MSE over the trials_with_crlb): 1 for an efficient
  // estimator, < 1 above the bound; crlb_trace / mse when every estimate has a CRLB.
  std::vector<double> efficiency;
  std::vector<double> rmse;                        // [K] sqrt(mse), m
  std::vector<std::int64_t> trials_with_estimate;  // [K] trials with a finite p̂(k)
  std::vector<std::int64_t> trials_with_crlb;      // [K] of those, trials with a finite CRLB(k) too
  // [K] mean NEES against the estimator's own covariance and against the
  // CRLB, and the trials each is over. Empty when read from a file of
  // format 5 or older, which stored none.
  std::vector<double> nees;
  std::vector<double> nees_crlb;
  std::vector<std::int64_t> trials_with_nees;
  std::vector<std::int64_t> trials_with_nees_crlb;

  int num_epochs() const { return static_cast<int>(mse.size()); }
};

// eᵀP⁻¹e; NaN unless P is finite and positive definite (its Cholesky
// factor exists).
double nees(const Vec2& error, const Mat2& covariance);

// The two-sided 95 % band of the mean NEES of `trials` independent trials
// of a consistent 2-D estimator, [χ²₂ₙ(0.025)/n, χ²₂ₙ(0.975)/n] (Boost.Math's
// quantiles); NaN without a trial.
struct NeesBand {
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
};
NeesBand nees_band(std::int64_t trials);

// Welford's running mean and sum of squared deviations, one value at a time
// (one pass, no stored squares); `summary`'s per-epoch statistics and
// campaign_confidence.hpp's intervals both keep theirs so.
struct RunningMoments {
  std::int64_t count = 0;
  double mean = 0.0;
  double sum_squared_deviation = 0.0;
  void add(double value);
  // The sample variance; NaN for fewer than two values.
  double variance() const;
};

// The mean NEES against the estimator's own covariance and against the
// CRLB, each over the estimates whose P is positive definite: what /summary
// keeps per epoch and `summary` at each phase's end.
struct NeesMoments {
  RunningMoments own;
  RunningMoments crlb;
  // `error` = p̂ − p of one estimate.
  void add(const Vec2& error, const Mat2& own_covariance, const Mat2& crlb_covariance);
};

// Adds trials one at a time, in trial order (Welford's update, so the
// standard error needs one pass and no stored squares).
class EpochStatisticsAccumulator {
 public:
  // truth[k]: the true emitter of epoch k's phase.
  explicit EpochStatisticsAccumulator(std::vector<Vec2> truth);

  // One completed trial: [K] estimates (NaN where none), CRLBs and the
  // estimator's own covariances.
  void add_trial(std::span<const Vec2> estimates, std::span<const Mat2> crlbs, std::span<const Mat2> covariances);
  EpochStatistics result() const;

 private:

  std::vector<Vec2> truth_;
  std::vector<RunningMoments> error_;            // [K] over the trials with an estimate
  std::vector<RunningMoments> error_with_crlb_;  // [K] over those with a finite CRLB too
  std::vector<double> crlb_trace_sum_;         // [K] over the latter
  std::vector<NeesMoments> nees_;              // [K] over the trials with an estimate
};

// One completed trial's [K] rows, as for_each_completed_trial reads them.
struct CompletedTrial {
  std::int64_t trial = 0;
  std::span<const Vec2> estimates;
  std::span<const Mat2> crlbs;
  std::span<const Mat2> covariances;
  std::span<const std::int8_t> statuses;  // empty unless asked for
  std::span<const std::int8_t> terminations;  // likewise; -1 throughout in a file older than format 9
};

// Visits the completed trials of `file` in trial order (with their statuses
// and terminations if `with_statuses`), reading their rows
// in blocks of trials: bounded memory over any N.
void for_each_completed_trial(const CampaignFile& file, bool with_statuses,
                              const std::function<void(const CompletedTrial&)>& visit);

// The statistics of every completed trial in `file`, read in blocks of trials.
EpochStatistics compute_epoch_statistics(const CampaignFile& file);

// Solves by EstimatorTermination code: what a status such as solver_failure
// came of (no fixed point inside the search region, or its minimum on the
// region's edge).
using TerminationCounts = std::array<std::int64_t, kEstimatorTerminations.size()>;

// Every solve of `file`'s completed trials by termination; all zero for a
// file older than format 9, which stores none.
TerminationCounts count_terminations(const CampaignFile& file);

// " (no_fixed_point_in_region 40, minimum_on_region_edge 20)": the nonzero
// counts in code order; empty when every count is zero.
std::string termination_breakdown(const TerminationCounts& counts);

}  // namespace uavgeo
