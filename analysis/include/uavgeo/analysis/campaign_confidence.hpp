// The statistics of `summary` and `compare` with their uncertainty (SPEC
// §16), from the per-trial datasets rather than /summary: each phase's final
// MSE, RMSE, mean trace CRLB, efficiency and mean NEES (against the
// estimator's own covariance and against the CRLB) with a standard error and
// a 95 % interval, the time to accuracy with a bootstrap interval, the
// estimator's status counts, and paired differences between campaigns of one
// seed.
//
// Intervals are large-sample: mean ± 1.96 standard errors (the RMSE's is the
// square root of the MSE's; the efficiency's comes from the delta method for
// a ratio of means). The time to accuracy has no standard error, so its
// interval is the 2.5 and 97.5 percentiles over kBootstrapResamples Poisson
// bootstrap resamples of the trials (weights Poisson(1) from a fixed-seed
// generator, so a report is reproducible), which streams over the trials.
// Analysis may use the truth.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "uavgeo/analysis/estimate.hpp"
#include "uavgeo/analysis/safety_confidence.hpp"
#include "uavgeo/core/estimator.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

inline constexpr int kBootstrapResamples = 200;

// The waypoint (1-based, as PhaseSummary's) from which the RMSE stays below
// a threshold, with the bootstrap's 95 % percentile interval; unset bounds
// are "never within the phase".
struct WaypointEstimate {
  std::optional<int> value;
  std::optional<int> low;
  std::optional<int> high;
  bool bootstrapped = false;  // false for a phase too long to resample: no interval
};

// How the estimator fared over a phase (SPEC §16: status counts).
struct StatusCounts {
  std::array<std::int64_t, kEstimatorStatuses.size()> solves{};  // [status] over every epoch of every trial
  std::int64_t carried_forward = 0;  // solves that failed while an earlier estimate stood, and was kept
  // The solver_failure solves by termination; all zero for a file older than format 9.
  TerminationCounts failure_terminations{};
  // At the phase's last epoch, one per completed trial:
  std::int64_t final_converged = 0;       // its last solve converged
  std::int64_t final_carried_forward = 0;  // it failed, and an earlier estimate stands
  std::int64_t final_without_estimate = 0;
};

struct PhaseConfidence {
  std::int64_t trials = 0;  // completed trials
  Estimate mse;             // final epoch, m², over the trials with an estimate
  Estimate rmse;            // m; its standard error by the delta method, SE(MSE) / (2 RMSE)
  Estimate crlb_trace;      // m², over the trials with an estimate and a finite CRLB
  Estimate efficiency;      // mean CRLB trace / MSE over those trials
  // Mean NEES (campaign_statistics.hpp) with P the estimator's own
  // covariance and with P the CRLB, over the trials with an estimate whose P
  // is positive definite; nees_band() of each count is its consistency band.
  Estimate nees;
  Estimate nees_crlb;
  std::int64_t trials_with_nees = 0;
  std::int64_t trials_with_nees_crlb = 0;
  WaypointEstimate waypoints_to_1km;
  WaypointEstimate waypoints_to_100m;
  StatusCounts statuses;
  // Per trial (index n of the file, NaN where not completed or without an
  // estimate at the phase's last epoch): what paired differences pair.
  std::vector<double> final_squared_error;
  PhaseSafety safety;  // the mission metrics, per trial and over them
};

// One entry per phase, in phase order, from every completed trial of the
// first `trial_limit` (all by default). Trial n's noise depends on (seed, n)
// only, so the first N trials of a larger file are exactly an N-trial
// campaign: a study asked for fewer trials than a point holds uses them.
std::vector<PhaseConfidence> phase_confidence(const CampaignFile& file,
                                              std::int64_t trial_limit = std::numeric_limits<std::int64_t>::max());

// Other − first of the per-trial final squared errors, over the trials both
// have (SPEC §16), with a two-sided p-value of "no difference" (normal
// approximation) and how many unpaired trials per campaign would give an
// interval as narrow: n · (Var a + Var b) / Var(b − a).
struct PairedDifference {
  std::int64_t pairs = 0;
  Estimate difference;  // m²
  double p_value = 0.0;
  double unpaired_trials_for_the_same_width = 0.0;
};
PairedDifference paired_difference(const std::vector<double>& first, const std::vector<double>& other);

}  // namespace uavgeo
