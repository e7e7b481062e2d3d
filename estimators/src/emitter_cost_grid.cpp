// The seeding grid's batched cost (SPEC §5): every candidate point's cost
// over a stride of the epochs, computed a batch of points at a time.
#include "emitter_cost.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "uavgeo/core/sensors/bearing_lanes.hpp"

namespace uavgeo {


void EmitterCost::set_batch(std::span<const Vec2> points, int max_epochs) {
  assert(epochs_ > 0 && max_epochs >= 1 && summarized_epochs_ == 0);
  const int stride = std::max(1, (epochs_ + max_epochs - 1) / max_epochs);
  batch_epochs_.clear();
  // Evenly spaced, ending on the latest epoch.
  for (int e = (epochs_ - 1) % stride; e < epochs_; e += stride) batch_epochs_.push_back(e);
  batch_scale_ = static_cast<double>(epochs_) / static_cast<double>(batch_epochs_.size());

  batch_points_ = points.size();
  const std::size_t padded = (batch_points_ + kGridBearingLanes - 1) / kGridBearingLanes * kGridBearingLanes;
  batch_x_.resize(padded);
  batch_y_.resize(padded);
  for (std::size_t g = 0; g < batch_points_; ++g) {
    batch_x_[g] = points[g].x();
    batch_y_[g] = points[g].y();
  }
  if (batch_points_ > 0) {  // copies of the last point fill the last lanes
    const auto last = static_cast<std::ptrdiff_t>(batch_points_);
    std::fill(batch_x_.begin() + last, batch_x_.end(), batch_x_[batch_points_ - 1]);
    std::fill(batch_y_.begin() + last, batch_y_.end(), batch_y_[batch_points_ - 1]);
  }
  const auto uavs = static_cast<std::size_t>(num_uavs_);
  const std::size_t sampled = batch_epochs_.size();
  batch_bearings_.resize(needs_bearings_ ? sampled * uavs * padded : 0);
  batch_values_.resize(groups_.size() * sampled * uavs * padded);
  batch_blocked_.assign(padded, 0.0);
  batch_difference_sum_.resize(padded);
  double* bearings = batch_bearings_.data();
  for (std::size_t s = 0; s < sampled; ++s) {
    const std::span<const Vec2> positions = epoch_positions(batch_epochs_[s]);
    for (const Vec2& uav : positions) {
      if (needs_bearings_) {
        grid_bearings(batch_x_.data(), batch_y_.data(), padded, uav, bearings);
        bearings += padded;
      }
      for (std::size_t g = 0; g < padded; ++g)
        if (batch_x_[g] == uav.x() && batch_y_[g] == uav.y()) {
          batch_blocked_[g] = std::numeric_limits<double>::infinity();
        }
    }
    const auto epoch = static_cast<std::size_t>(batch_epochs_[s]);
    for (std::size_t k = 0; k < groups_.size(); ++k) {
      const DifferenceGroup& group = groups_[k];
      if (group.angle) continue;
      visit_model(group.kind, [&](auto model) {
        for (const int uav : group.uavs) {
          const auto i = static_cast<std::size_t>(uav);
          double* values = batch_values_.data() + ((k * sampled + s) * uavs + i) * padded;
          const Vec2 velocity = needs_velocities_
                                    ? Vec2(velocity_columns_[2 * i][epoch], velocity_columns_[2 * i + 1][epoch])
                                    : Vec2::Zero();
          // A blocked point's value is never used: it costs +∞.
          for (std::size_t g = 0; g < padded; ++g) {
            values[g] = model.template predict<double>(Vec2(batch_x_[g], batch_y_[g]), positions[i], velocity,
                                                       parameters_, nullptr);
          }
        }
      });
    }
  }
}

namespace {

// batch_costs() for one repeat of one difference kind: values[i·padded + g]
// is its model's raw value at point g for UAV i, coefficients(j) the
// difference's {z̃_0j, ω_j, c_{j−1}, q_j}.
template <bool kAngle, typename Coefficients>
void add_batch_differences(const int* uavs, std::size_t differences, const double* values, std::size_t padded,
                           std::size_t count, const Coefficients& coefficients, double* __restrict sum,
                           double* __restrict squared_norm) {
  const double* __restrict reference = values + static_cast<std::size_t>(uavs[0]) * padded;
  std::fill_n(sum, count, 0.0);
  for (std::size_t j = 1; j <= differences; ++j) {
    const double* __restrict value = values + static_cast<std::size_t>(uavs[j]) * padded;
    const auto [z, weight, prior, q] = coefficients(j);
    for (std::size_t g = 0; g < count; ++g) {
      const double raw = z - (value[g] - reference[g]);
      const double difference = kAngle ? wrap_angle_near(raw) : raw;
      const double residual = difference - prior * sum[g];
      sum[g] += q * difference;
      squared_norm[g] += weight * residual * residual;
    }
  }
}

}  // namespace

void EmitterCost::batch_costs(std::span<double> costs) {
  assert(costs.size() == batch_points_);
  const std::size_t padded = batch_x_.size();
  const std::size_t uavs = static_cast<std::size_t>(num_uavs_);
  const std::size_t aoa = aoa_uavs_.size();
  const std::size_t sampled = batch_epochs_.size();
  // Summed per point in the order of accumulate(): epoch, repeat, AOA UAVs,
  // then each difference kind.
  double* __restrict sum = batch_difference_sum_.data();
  std::fill(costs.begin(), costs.end(), 0.0);
  double* __restrict squared_norm = costs.data();
  const std::size_t count = batch_points_;
  for (std::size_t s = 0; s < sampled; ++s) {
    const auto epoch = static_cast<std::size_t>(batch_epochs_[s]);
    const double* epoch_bearings = needs_bearings_ ? batch_bearings_.data() + s * uavs * padded : nullptr;
    for (std::size_t repeat = 0; repeat < static_cast<std::size_t>(repeats_); ++repeat) {
      for (std::size_t k = 0; k < aoa; ++k) {
        const double* __restrict theta = epoch_bearings + static_cast<std::size_t>(aoa_uavs_[k]) * padded;
        const double weight = aoa_inverse_variance_[k][epoch];
        const double measured = aoa_measured_[repeat * aoa + k][epoch];
        for (std::size_t g = 0; g < count; ++g) {
          const double residual = wrap_angle_near(measured - theta[g]);
          squared_norm[g] += weight * residual * residual;
        }
      }
      for (std::size_t k = 0; k < groups_.size(); ++k) {
        const DifferenceGroup& group = groups_[k];
        const std::size_t differences = group.differences();
        const auto coefficients = [&](std::size_t j) {
          const std::size_t w = 3 * (j - 1);
          return std::array{group.measured[repeat * differences + j - 1][epoch], group.whitening[w][epoch],
                            group.whitening[w + 1][epoch], group.whitening[w + 2][epoch]};
        };
        if (group.angle) {
          add_batch_differences<true>(group.uavs.data(), differences, epoch_bearings, padded, count, coefficients,
                                      sum, squared_norm);
        } else {
          const double* values = batch_values_.data() + (k * sampled + s) * uavs * padded;
          add_batch_differences<false>(group.uavs.data(), differences, values, padded, count, coefficients, sum,
                                       squared_norm);
        }
      }
    }
  }
  const double* blocked = batch_blocked_.data();
  for (std::size_t g = 0; g < count; ++g) costs[g] = 0.5 * squared_norm[g] * batch_scale_ + blocked[g];
}

}  // namespace uavgeo
