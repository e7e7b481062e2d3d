#include "uavgeo/analysis/campaign_confidence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

// Beyond this many bootstrap sums (resamples × waypoints of a phase, 160 MB)
// the time to accuracy is given without its interval.
constexpr std::size_t kMaxBootstrapCells = 20'000'000;
constexpr std::uint64_t kBootstrapSeed = 0x626f6f74;  // "boot"


Estimate estimate_of(const RunningMoments& m) {
  if (m.count == 0) return {kNaN, kNaN, kNaN, kNaN};
  const double se = std::sqrt(m.variance() / static_cast<double>(m.count));
  return {m.mean, se, m.mean - kNormalQuantile975 * se, m.mean + kNormalQuantile975 * se};
}

// Poisson(1) by inversion of its CDF on a 53-bit uniform, so that the
// weights do not depend on a library's distribution.
int poisson_one(std::mt19937_64& engine) {
  const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
  int k = 0;
  double term = std::exp(-1.0);
  double cdf = term;
  while (u >= cdf && k < 30) {
    ++k;
    term /= k;
    cdf += term;
  }
  return k;
}

// Unset (never) sorts last.
std::optional<int> percentile(std::vector<std::optional<int>> values, double q) {
  std::ranges::sort(values, [](const std::optional<int>& a, const std::optional<int>& b) {
    return a.has_value() && (!b.has_value() || *a < *b);
  });
  const auto index = static_cast<std::size_t>(std::clamp(q * static_cast<double>(values.size()), 0.0,
                                                          static_cast<double>(values.size() - 1)));
  return values[index];
}

// One phase's accumulators over the trials, in trial order.
struct PhaseAccumulator {
  int first_epoch = 0;
  int waypoints = 0;
  Vec2 emitter = Vec2::Zero();
  RunningMoments final_error;
  RunningMoments crlb, paired_error;  // over the trials with an estimate and a finite CRLB
  NeesMoments nees;                   // over the trials with an estimate
  double cross_deviation = 0.0;  // Σ (c − c̄)(e − ē) over those, by Welford's co-moment update
  std::vector<double> error_sum, error_count;  // [kBootstrapResamples · waypoints] when bootstrapping
  std::vector<double> all_sum, all_count;      // [waypoints] of the whole sample
  PhaseConfidence result;

  bool bootstrapping() const { return !error_sum.empty(); }
};

std::vector<double> rmse_curve(const double* sum, const double* count, int waypoints) {
  std::vector<double> rmse(static_cast<std::size_t>(waypoints));
  for (int w = 0; w < waypoints; ++w) rmse[static_cast<std::size_t>(w)] = count[w] > 0.0 ? std::sqrt(sum[w] / count[w]) : kNaN;
  return rmse;
}

WaypointEstimate waypoint_estimate(const PhaseAccumulator& phase, double threshold) {
  WaypointEstimate estimate;
  estimate.value = waypoints_until_below(rmse_curve(phase.all_sum.data(), phase.all_count.data(), phase.waypoints), 0,
                                         phase.waypoints, threshold);
  if (!phase.bootstrapping()) return estimate;
  std::vector<std::optional<int>> resampled;
  for (int b = 0; b < kBootstrapResamples; ++b) {
    const std::size_t offset = static_cast<std::size_t>(b) * static_cast<std::size_t>(phase.waypoints);
    resampled.push_back(waypoints_until_below(
        rmse_curve(phase.error_sum.data() + offset, phase.error_count.data() + offset, phase.waypoints), 0,
        phase.waypoints, threshold));
  }
  estimate.low = percentile(resampled, 0.025);
  estimate.high = percentile(resampled, 0.975);
  estimate.bootstrapped = true;
  return estimate;
}

}  // namespace

Estimate mean_estimate(const std::vector<double>& values) {
  RunningMoments m;
  for (const double x : values) {
    if (std::isfinite(x)) m.add(x);
  }
  return estimate_of(m);
}

std::vector<PhaseConfidence> phase_confidence(const CampaignFile& file, std::int64_t trial_limit) {
  const CampaignHeader& header = file.header();
  const std::int64_t trials = std::min(header.trials, trial_limit);
  std::vector<PhaseAccumulator> phases;
  for (int k = 0; k < header.num_epochs();) {
    PhaseAccumulator phase;
    phase.first_epoch = k;
    const int index = header.epochs.phase.at(static_cast<std::size_t>(k));
    phase.emitter = header.emitters.at(static_cast<std::size_t>(index));
    while (k < header.num_epochs() && header.epochs.phase.at(static_cast<std::size_t>(k)) == index) ++k;
    phase.waypoints = k - phase.first_epoch;
    const auto cells = static_cast<std::size_t>(phase.waypoints);
    if (cells * kBootstrapResamples <= kMaxBootstrapCells) {
      phase.error_sum.assign(cells * kBootstrapResamples, 0.0);
      phase.error_count.assign(cells * kBootstrapResamples, 0.0);
    }
    phase.all_sum.assign(cells, 0.0);
    phase.all_count.assign(cells, 0.0);
    phase.result.final_squared_error.assign(static_cast<std::size_t>(trials), kNaN);
    phases.push_back(std::move(phase));
  }

  std::mt19937_64 engine(kBootstrapSeed);
  std::vector<int> weights(kBootstrapResamples);
  std::vector<double> errors;
  for_each_completed_trial(file, true, [&](const CompletedTrial& t) {
    if (t.trial >= trials) return;
    for (PhaseAccumulator& phase : phases) {
      if (phase.bootstrapping()) {
        for (int& w : weights) w = poisson_one(engine);
      }
      PhaseConfidence& out = phase.result;
      ++out.trials;
      errors.assign(static_cast<std::size_t>(phase.waypoints), kNaN);
      for (int w = 0; w < phase.waypoints; ++w) {
        const auto at = static_cast<std::size_t>(phase.first_epoch + w);
        const bool has_estimate = t.estimates[at].allFinite();
        // -1 (not run) in a completed trial is a damaged file the reader let
        // through: counted as no solve, never as an index.
        if (t.statuses[at] < 0) continue;
        const auto status = static_cast<std::size_t>(t.statuses[at]);
        ++out.statuses.solves[status];
        if (status == static_cast<std::size_t>(EstimatorStatus::solver_failure) && t.terminations[at] >= 0)
          ++out.statuses.failure_terminations[static_cast<std::size_t>(t.terminations[at])];
        if (status != 0 && has_estimate) ++out.statuses.carried_forward;
        if (!has_estimate) continue;
        const double error = (t.estimates[at] - phase.emitter).squaredNorm();
        errors[static_cast<std::size_t>(w)] = error;
        phase.all_sum[static_cast<std::size_t>(w)] += error;
        phase.all_count[static_cast<std::size_t>(w)] += 1.0;
        if (!phase.bootstrapping()) continue;
        for (int b = 0; b < kBootstrapResamples; ++b) {
          const std::size_t cell = static_cast<std::size_t>(b) * static_cast<std::size_t>(phase.waypoints) +
                                   static_cast<std::size_t>(w);
          phase.error_sum[cell] += weights[static_cast<std::size_t>(b)] * error;
          phase.error_count[cell] += weights[static_cast<std::size_t>(b)];
        }
      }
      const auto last = static_cast<std::size_t>(phase.first_epoch + phase.waypoints - 1);
      const double final_error = errors.back();
      if (t.statuses[last] == 0) {
        ++out.statuses.final_converged;
      } else if (std::isfinite(final_error)) {
        ++out.statuses.final_carried_forward;
      } else {
        ++out.statuses.final_without_estimate;
      }
      if (!std::isfinite(final_error)) continue;
      out.final_squared_error[static_cast<std::size_t>(t.trial)] = final_error;
      phase.final_error.add(final_error);
      phase.nees.add(t.estimates[last] - phase.emitter, t.covariances[last], t.crlbs[last]);
      const double crlb_trace = t.crlbs[last].trace();
      if (!std::isfinite(crlb_trace)) continue;
      // Welford's co-moment: the deviation of c from its old mean times
      // that of e from its new one.
      const double crlb_delta = crlb_trace - phase.crlb.mean;
      phase.crlb.add(crlb_trace);
      phase.paired_error.add(final_error);
      phase.cross_deviation += crlb_delta * (final_error - phase.paired_error.mean);
    }
  });

  std::vector<PhaseConfidence> results;
  for (PhaseAccumulator& phase : phases) {
    PhaseConfidence& out = phase.result;
    out.mse = estimate_of(phase.final_error);
    const double rmse = std::sqrt(out.mse.value);
    out.rmse = {rmse, out.mse.standard_error / (2.0 * rmse), std::sqrt(std::max(out.mse.low, 0.0)),
                std::sqrt(out.mse.high)};
    out.crlb_trace = estimate_of(phase.crlb);
    const std::int64_t n = phase.crlb.count;
    const double ratio = n > 0 ? phase.crlb.mean / phase.paired_error.mean : kNaN;
    double ratio_se = kNaN;
    if (n > 1) {
      const double covariance = phase.cross_deviation / static_cast<double>(n - 1);
      const double e = phase.paired_error.mean;
      ratio_se = std::sqrt(std::max(0.0, phase.crlb.variance() - 2.0 * ratio * covariance +
                                             ratio * ratio * phase.paired_error.variance()) /
                           (static_cast<double>(n) * e * e));
    }
    out.efficiency = {ratio, ratio_se, ratio - kNormalQuantile975 * ratio_se, ratio + kNormalQuantile975 * ratio_se};
    out.nees = estimate_of(phase.nees.own);
    out.nees_crlb = estimate_of(phase.nees.crlb);
    out.trials_with_nees = phase.nees.own.count;
    out.trials_with_nees_crlb = phase.nees.crlb.count;
    out.waypoints_to_1km = waypoint_estimate(phase, 1000.0);
    out.waypoints_to_100m = waypoint_estimate(phase, 100.0);
    results.push_back(std::move(out));
  }
  std::vector<PhaseSafety> safety = safety_confidence(file, trial_limit);
  for (std::size_t p = 0; p < results.size(); ++p) results[p].safety = std::move(safety[p]);
  return results;
}

PairedDifference paired_difference(const std::vector<double>& first, const std::vector<double>& other) {
  RunningMoments a, b, d;
  const std::size_t n = std::min(first.size(), other.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(first[i]) || !std::isfinite(other[i])) continue;
    a.add(first[i]);
    b.add(other[i]);
    d.add(other[i] - first[i]);
  }
  PairedDifference result;
  result.pairs = d.count;
  result.difference = estimate_of(d);
  if (d.variance() == 0.0) {
    // Every pair differs alike (a campaign against itself): exact.
    result.p_value = result.difference.value == 0.0 ? 1.0 : 0.0;
    result.unpaired_trials_for_the_same_width = std::numeric_limits<double>::infinity();
    return result;
  }
  const double z = result.difference.value / result.difference.standard_error;
  result.p_value = std::erfc(std::abs(z) / std::sqrt(2.0));
  result.unpaired_trials_for_the_same_width =
      static_cast<double>(d.count) * (a.variance() + b.variance()) / d.variance();
  return result;
}

}  // namespace uavgeo
