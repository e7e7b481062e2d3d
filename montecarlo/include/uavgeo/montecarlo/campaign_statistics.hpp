// Per-epoch statistics over the trials of a campaign (SPEC §8), stored in
// /summary. Analysis may use the truth: the error of trial n at epoch k is
// ‖p̂_n(k) − p_e‖² with p_e the true emitter of epoch k's phase.
//
// Which trials count at epoch k: those that are completed, have an estimate
// at k (a finite p̂(k): after a failed solve the mission carries the previous
// estimate forward, SPEC §5, so only epochs before a phase's first estimate
// lack one) and a finite CRLB(k).
// The MSE and the mean CRLB trace are both taken over that same set, so their
// ratio compares like with like; `trials_with_estimate` says how many there
// were, which shows when failures thin it out (at the first epochs of a phase,
// for instance). An epoch with no such trial has NaN statistics.
//
// The result depends only on the per-trial data, never on the thread or rank
// count or on the order trials finished: trials are accumulated in index order
// after all are written.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "uavgeo/core/geometry.hpp"

namespace uavgeo {

class CampaignFile;

struct EpochStatistics {
  std::vector<double> mse;         // [K] mean ‖p̂(k) − p‖², m²
  std::vector<double> mse_stderr;  // [K] standard error of that mean, m² (NaN for fewer than 2 trials)
  std::vector<double> crlb_trace;  // [K] mean trace CRLB(k), m²
  std::vector<double> efficiency;  // [K] crlb_trace / mse: 1 for an efficient estimator, < 1 above the bound
  std::vector<double> rmse;        // [K] sqrt(mse), m
  std::vector<std::int64_t> trials_with_estimate;  // [K] trials that count at epoch k

  int num_epochs() const { return static_cast<int>(mse.size()); }
};

// Adds trials one at a time, in trial order (Welford's update, so the
// standard error needs one pass and no stored squares).
class EpochStatisticsAccumulator {
 public:
  // truth[k]: the true emitter of epoch k's phase.
  explicit EpochStatisticsAccumulator(std::vector<Vec2> truth);

  // One completed trial: [K] estimates (NaN where none) and CRLBs.
  void add_trial(std::span<const Vec2> estimates, std::span<const Mat2> crlbs);
  EpochStatistics result() const;

 private:
  std::vector<Vec2> truth_;
  std::vector<std::int64_t> count_;
  std::vector<double> mean_error_;
  std::vector<double> sum_squared_deviation_;
  std::vector<double> crlb_trace_sum_;
};

// The statistics of every completed trial in `file`, read in blocks of trials.
EpochStatistics compute_epoch_statistics(const CampaignFile& file);

}  // namespace uavgeo
