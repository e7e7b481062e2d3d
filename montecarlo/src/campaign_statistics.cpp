#include "uavgeo/montecarlo/campaign_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Trials read per block: bounds the memory of a summary over any N.
constexpr std::int64_t kTrialsPerBlock = 256;

}  // namespace

EpochStatisticsAccumulator::EpochStatisticsAccumulator(std::vector<Vec2> truth)
    : truth_(std::move(truth)),
      count_(truth_.size(), 0),
      mean_error_(truth_.size(), 0.0),
      sum_squared_deviation_(truth_.size(), 0.0),
      crlb_trace_sum_(truth_.size(), 0.0) {}

void EpochStatisticsAccumulator::add_trial(std::span<const Vec2> estimates, std::span<const Mat2> crlbs) {
  for (std::size_t k = 0; k < truth_.size(); ++k) {
    const double crlb_trace = crlbs[k].trace();
    if (!estimates[k].allFinite() || !std::isfinite(crlb_trace)) continue;
    const double error = (estimates[k] - truth_[k]).squaredNorm();
    const double n = static_cast<double>(++count_[k]);
    const double delta = error - mean_error_[k];
    mean_error_[k] += delta / n;
    sum_squared_deviation_[k] += delta * (error - mean_error_[k]);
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
  s.trials_with_estimate = count_;
  for (std::size_t k = 0; k < epochs; ++k) {
    const auto n = static_cast<double>(count_[k]);
    if (count_[k] == 0) continue;
    s.mse[k] = mean_error_[k];
    if (count_[k] > 1) s.mse_stderr[k] = std::sqrt(sum_squared_deviation_[k] / (n - 1.0) / n);
    s.crlb_trace[k] = crlb_trace_sum_[k] / n;
    s.efficiency[k] = s.crlb_trace[k] / s.mse[k];
    s.rmse[k] = std::sqrt(s.mse[k]);
  }
  return s;
}

EpochStatistics compute_epoch_statistics(const CampaignFile& file) {
  const CampaignHeader& header = file.header();
  const auto epochs = static_cast<std::size_t>(header.num_epochs());
  std::vector<Vec2> truth(epochs);
  for (std::size_t k = 0; k < epochs; ++k) {
    truth[k] = header.emitters[static_cast<std::size_t>(header.epochs.phase[k])];
  }
  EpochStatisticsAccumulator accumulator(std::move(truth));

  const std::vector<std::uint8_t> completed = file.completed();
  std::vector<Vec2> estimates;
  std::vector<Mat2> crlbs;
  for (std::int64_t first = 0; first < header.trials; first += kTrialsPerBlock) {
    const std::int64_t count = std::min(kTrialsPerBlock, header.trials - first);
    file.read_estimates(first, count, estimates);
    file.read_crlbs(first, count, crlbs);
    for (std::int64_t j = 0; j < count; ++j) {
      if (completed[static_cast<std::size_t>(first + j)] == 0) continue;
      const std::size_t offset = static_cast<std::size_t>(j) * epochs;
      accumulator.add_trial(std::span<const Vec2>(estimates).subspan(offset, epochs),
                            std::span<const Mat2>(crlbs).subspan(offset, epochs));
    }
  }
  return accumulator.result();
}

}  // namespace uavgeo
