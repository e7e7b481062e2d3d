#include "uavgeo/montecarlo/campaign_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>

#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {


// Trials read per block: bounds the memory of a summary over any N.
constexpr std::int64_t kTrialsPerBlock = 256;

}  // namespace

void RunningMoments::add(double value) {
  const double n = static_cast<double>(++count);
  const double delta = value - mean;
  mean += delta / n;
  sum_squared_deviation += delta * (value - mean);
}

double RunningMoments::variance() const {
  return count > 1 ? sum_squared_deviation / static_cast<double>(count - 1) : std::numeric_limits<double>::quiet_NaN();
}

double nees(const Vec2& error, const Mat2& covariance) {
  if (!covariance.allFinite()) return kNaN;
  const Eigen::LLT<Mat2> cholesky(covariance);
  if (cholesky.info() != Eigen::Success) return kNaN;
  return cholesky.matrixL().solve(error).squaredNorm();
}

void NeesMoments::add(const Vec2& error, const Mat2& own_covariance, const Mat2& crlb_covariance) {
  if (const double value = nees(error, own_covariance); std::isfinite(value)) own.add(value);
  if (const double value = nees(error, crlb_covariance); std::isfinite(value)) crlb.add(value);
}

NeesBand nees_band(std::int64_t trials) {
  if (trials < 1) return {};
  const auto n = static_cast<double>(trials);
  const boost::math::chi_squared_distribution<double> chi_squared(2.0 * n);
  return {boost::math::quantile(chi_squared, 0.025) / n, boost::math::quantile(chi_squared, 0.975) / n};
}

EpochStatisticsAccumulator::EpochStatisticsAccumulator(std::vector<Vec2> truth)
    : truth_(std::move(truth)),
      error_(truth_.size()),
      error_with_crlb_(truth_.size()),
      crlb_trace_sum_(truth_.size(), 0.0),
      nees_(truth_.size()) {}

void EpochStatisticsAccumulator::add_trial(std::span<const Vec2> estimates, std::span<const Mat2> crlbs,
                                           std::span<const Mat2> covariances) {
  for (std::size_t k = 0; k < truth_.size(); ++k) {
    if (!estimates[k].allFinite()) continue;
    const Vec2 deviation = estimates[k] - truth_[k];
    const double error = deviation.squaredNorm();
    error_[k].add(error);
    nees_[k].add(deviation, covariances[k], crlbs[k]);
    const double crlb_trace = crlbs[k].trace();
    if (!std::isfinite(crlb_trace)) continue;
    // The same updates as error_[k] when every estimate has a CRLB, so the
    // efficiency is then crlb_trace / mse to the bit.
    error_with_crlb_[k].add(error);
    crlb_trace_sum_[k] += crlb_trace;
  }
}

EpochStatistics EpochStatisticsAccumulator::result() const {
  const std::size_t epochs = truth_.size();
  EpochStatistics s;
  s.mse.assign(epochs, kNaN);
  s.mse_stderr.assign(epochs, kNaN);
  s.crlb_trace.assign(epochs, kNaN);
  s.efficiency.assign(epochs, kNaN);
  s.rmse.assign(epochs, kNaN);
  s.trials_with_estimate.assign(epochs, 0);
  s.trials_with_crlb.assign(epochs, 0);
  s.nees.assign(epochs, kNaN);
  s.nees_crlb.assign(epochs, kNaN);
  s.trials_with_nees.assign(epochs, 0);
  s.trials_with_nees_crlb.assign(epochs, 0);
  for (std::size_t k = 0; k < epochs; ++k) {
    s.trials_with_nees[k] = nees_[k].own.count;
    if (nees_[k].own.count > 0) s.nees[k] = nees_[k].own.mean;
    s.trials_with_nees_crlb[k] = nees_[k].crlb.count;
    if (nees_[k].crlb.count > 0) s.nees_crlb[k] = nees_[k].crlb.mean;
    const RunningMoments& all = error_[k];
    s.trials_with_estimate[k] = all.count;
    if (all.count == 0) continue;
    const auto n = static_cast<double>(all.count);
    s.mse[k] = all.mean;
    if (all.count > 1) s.mse_stderr[k] = std::sqrt(all.sum_squared_deviation / (n - 1.0) / n);
    s.rmse[k] = std::sqrt(s.mse[k]);
    const RunningMoments& with_crlb = error_with_crlb_[k];
    s.trials_with_crlb[k] = with_crlb.count;
    if (with_crlb.count == 0) continue;
    s.crlb_trace[k] = crlb_trace_sum_[k] / static_cast<double>(with_crlb.count);
    s.efficiency[k] = s.crlb_trace[k] / with_crlb.mean;
  }
  return s;
}

EpochStatistics compute_epoch_statistics(const CampaignFile& file) {
  const CampaignHeader& header = file.header();
  const auto epochs = static_cast<std::size_t>(header.num_epochs());
  std::vector<Vec2> truth(epochs);
  for (std::size_t k = 0; k < epochs; ++k) {
    truth[k] = header.emitters.at(static_cast<std::size_t>(header.epochs.phase.at(k)));
  }
  EpochStatisticsAccumulator accumulator(std::move(truth));
  for_each_completed_trial(file, false, [&](const CompletedTrial& t) {
    accumulator.add_trial(t.estimates, t.crlbs, t.covariances);
  });
  return accumulator.result();
}

TerminationCounts count_terminations(const CampaignFile& file) {
  TerminationCounts counts{};
  for_each_completed_trial(file, true, [&](const CompletedTrial& t) {
    for (const std::int8_t code : t.terminations)
      if (code >= 0) ++counts[static_cast<std::size_t>(code)];
  });
  return counts;
}

std::string termination_breakdown(const TerminationCounts& counts) {
  std::string text;
  for (const EstimatorTermination termination : kEstimatorTerminations) {
    const std::int64_t count = counts[static_cast<std::size_t>(termination)];
    if (count == 0) continue;
    text += text.empty() ? " (" : ", ";
    text += std::string(to_string(termination)) + " " + std::to_string(count);
  }
  return text.empty() ? text : text + ")";
}

void for_each_completed_trial(const CampaignFile& file, bool with_statuses,
                              const std::function<void(const CompletedTrial&)>& visit) {
  const CampaignHeader& header = file.header();
  const auto epochs = static_cast<std::size_t>(header.num_epochs());
  const std::vector<std::uint8_t> completed = file.completed();
  std::vector<Vec2> estimates;
  std::vector<Mat2> crlbs;
  std::vector<Mat2> covariances;
  std::vector<std::int8_t> statuses;
  std::vector<std::int8_t> terminations;
  for (std::int64_t first = 0; first < header.trials; first += kTrialsPerBlock) {
    const std::int64_t count = std::min(kTrialsPerBlock, header.trials - first);
    // Rows of trials not run are fill values: a barely started campaign of
    // many trials reads only its first blocks.
    const auto block = completed.begin() + first;
    if (std::none_of(block, block + count, [](std::uint8_t done) { return done != 0; })) continue;
    file.read_estimates(first, count, estimates);
    file.read_crlbs(first, count, crlbs);
    file.read_covariances(first, count, covariances);
    if (with_statuses) {
      file.read_statuses(first, count, statuses);
      file.read_terminations(first, count, terminations);
    }
    for (std::int64_t j = 0; j < count; ++j) {
      if (completed[static_cast<std::size_t>(first + j)] == 0) continue;
      const std::size_t offset = static_cast<std::size_t>(j) * epochs;
      CompletedTrial trial{first + j, std::span<const Vec2>(estimates).subspan(offset, epochs),
                           std::span<const Mat2>(crlbs).subspan(offset, epochs),
                           std::span<const Mat2>(covariances).subspan(offset, epochs), {}, {}};
      if (with_statuses) {
        trial.statuses = std::span<const std::int8_t>(statuses).subspan(offset, epochs);
        trial.terminations = std::span<const std::int8_t>(terminations).subspan(offset, epochs);
      }
      visit(trial);
    }
  }
}

}  // namespace uavgeo
