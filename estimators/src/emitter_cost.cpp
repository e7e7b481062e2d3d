// The epochs the cost holds (SPEC §5, §18): storing each epoch's columns,
// the range-dependent weights at the reference point, the incremental
// summary's quadratic, and the closed-form starts. The passes over them are
// emitter_cost_passes.cpp, the seeding grid's batches emitter_cost_grid.cpp.
#include "emitter_cost.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/LU>

#include "uavgeo/core/fim.hpp"

namespace uavgeo {

EmitterCost::EmitterCost(const SensorSuite& sensors)
    : parameters_(sensors.parameters()),
      needs_bearings_(std::ranges::any_of(kSensorKinds, [&](SensorKind kind) {
        return sensors.measures(kind) && visit_model(kind, [](auto model) { return decltype(model)::kAngle; });
      })),
      needs_velocities_(sensors.needs_velocities()),
      num_uavs_(sensors.num_uavs()),
      repeats_(sensors.repeats()),
      aoa_noise_(sensors.parameters().of(SensorKind::aoa)) {
  const std::span<const int> aoa = sensors.uavs_with(SensorKind::aoa);
  aoa_uavs_.assign(aoa.begin(), aoa.end());
  const auto repeats = static_cast<std::size_t>(repeats_);
  int differences = 0;
  for_each_model([&](auto model) {
    using Model = decltype(model);
    if constexpr (info(Model::kKind).difference) {
      const std::span<const int> uavs = sensors.uavs_with(Model::kKind);
      if (uavs.empty()) return;  // fewer than two UAVs measure nothing
      const double scale = Model::noise_scale(parameters_);
      DifferenceGroup& group = groups_.emplace_back(DifferenceGroup{.kind = Model::kKind,
                                                                    .angle = Model::kAngle,
                                                                    .slot = sensors.slot_of(Model::kKind),
                                                                    .uavs = {uavs.begin(), uavs.end()},
                                                                    .noise = RangeNoise(parameters_.of(Model::kKind)),
                                                                    .scale_squared = scale * scale,
                                                                    .measured = {},
                                                                    .whitening = {}});
      group.measured.set_columns(repeats * group.differences());
      group.whitening.set_columns(3 * group.differences());
      differences += static_cast<int>(uavs.size()) - 1;
    }
  });
  const auto uavs = static_cast<std::size_t>(num_uavs_);
  uav_columns_.set_columns(2 * uavs);
  range_squared_.set_columns(uavs);
  velocity_columns_.set_columns(needs_velocities_ ? 2 * uavs : 0);
  bearing_cache_.set_columns(needs_bearings_ ? uavs : 0);
  aoa_measured_.set_columns(repeats * aoa_uavs_.size());
  aoa_inverse_variance_.set_columns(aoa_uavs_.size());
  block_scratch_.assign((1 + groups_.size()) * uavs * 3 * kLanes, 0.0);
  residuals_per_epoch_ = repeats_ * (static_cast<int>(aoa_uavs_.size()) + differences);
}

void EmitterCost::EpochColumns::set_columns(std::size_t columns) {
  columns_ = columns;
  capacity_ = 0;
  size_ = 0;
  data_.clear();
}

void EmitterCost::EpochColumns::relayout(std::size_t capacity) {
  std::vector<double> moved(columns_ * capacity, 0.0);
  for (std::size_t c = 0; c < columns_; ++c)
    std::copy_n(data_.data() + c * capacity_, size_, moved.data() + c * capacity);
  data_.swap(moved);
  capacity_ = capacity;
}

void EmitterCost::EpochColumns::reserve(std::size_t epochs) {
  const std::size_t blocks = (epochs + kLanes - 1) / kLanes * kLanes;
  if (blocks > capacity_) relayout(blocks);
}

void EmitterCost::EpochColumns::resize(std::size_t epochs) {
  const std::size_t blocks = (epochs + kLanes - 1) / kLanes * kLanes;
  if (blocks > capacity_) relayout(std::max(blocks, 2 * capacity_));
  size_ = blocks;
}

void EmitterCost::clear() {
  epochs_ = 0;
  positions_.clear();
  for (EpochColumns* columns :
       {&uav_columns_, &velocity_columns_, &aoa_measured_, &aoa_inverse_variance_, &range_squared_, &bearing_cache_})
    columns->clear();
  for (DifferenceGroup& group : groups_) {
    group.measured.clear();
    group.whitening.clear();
  }
  cached_ = CachedBearings{};
  refolded_ = CachedBearings{};
  resumable_epochs_ = 0;
  summarized_epochs_ = 0;
  summary_ = NormalEquations{};
}

void EmitterCost::reserve(int epochs) {
  const auto k = static_cast<std::size_t>(epochs);
  positions_.reserve(k * static_cast<std::size_t>(num_uavs_));
  for (EpochColumns* columns :
       {&uav_columns_, &velocity_columns_, &aoa_measured_, &aoa_inverse_variance_, &range_squared_, &bearing_cache_})
    columns->reserve(k);
  for (DifferenceGroup& group : groups_) {
    group.measured.reserve(k);
    group.whitening.reserve(k);
  }
  common_variance_scratch_.reserve(k);
}

std::span<const Vec2> EmitterCost::epoch_positions(int epoch) const {
  return {positions_.data() + static_cast<std::size_t>(epoch) * num_uavs_, static_cast<std::size_t>(num_uavs_)};
}

void EmitterCost::add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                            const EpochMeasurementsView& measurements) {
  assert(static_cast<int>(uav_positions.size()) == num_uavs_ && measurements.repeats() == repeats_);
  const auto epoch = static_cast<std::size_t>(epochs_);
  positions_.insert(positions_.end(), uav_positions.begin(), uav_positions.end());
  for (EpochColumns* columns :
       {&uav_columns_, &velocity_columns_, &aoa_measured_, &aoa_inverse_variance_, &range_squared_, &bearing_cache_})
    columns->resize(epoch + 1);
  for (std::size_t i = 0; i < uav_positions.size(); ++i) {
    uav_columns_[2 * i][epoch] = uav_positions[i].x();
    uav_columns_[2 * i + 1][epoch] = uav_positions[i].y();
  }
  if (needs_velocities_) {
    assert(uav_velocities.size() == uav_positions.size());
    for (std::size_t i = 0; i < uav_velocities.size(); ++i) {
      velocity_columns_[2 * i][epoch] = uav_velocities[i].x();
      velocity_columns_[2 * i + 1][epoch] = uav_velocities[i].y();
    }
  }
  const std::size_t aoa = aoa_uavs_.size();
  for (DifferenceGroup& group : groups_) {
    group.measured.resize(epoch + 1);
    group.whitening.resize(epoch + 1);
  }
  // AOA is the first kind of the list, so its slot is 0 whenever it is measured.
  for (int repeat = 0; repeat < repeats_; ++repeat) {
    const auto r = static_cast<std::size_t>(repeat);
    for (std::size_t k = 0; k < aoa; ++k) aoa_measured_[r * aoa + k][epoch] = measurements.value(repeat, aoa_uavs_[k], 0);
    for (DifferenceGroup& group : groups_) {
      // z̃_0j = z̃_j − z̃_0: the kind's unknown common offset (the beam's start
      // angle, the emission time, the carrier offset) cancels; angles wrap.
      const double reference = measurements.value(repeat, group.uavs.front(), group.slot);
      for (std::size_t j = 1; j < group.uavs.size(); ++j) {
        const double difference = measurements.value(repeat, group.uavs[j], group.slot) - reference;
        group.measured[r * group.differences() + j - 1][epoch] = group.angle ? wrap_angle(difference) : difference;
      }
    }
  }
  ++epochs_;
  common_variance_scratch_.resize(static_cast<std::size_t>(epochs_));
  weigh_epochs(epochs_ - 1, epochs_);
}

void EmitterCost::set_reference(const Vec2& reference) {
  resumable_epochs_ = 0;
  reference_is_point_ = true;
  reference_ = reference;
  weigh_epochs(summarized_epochs_, epochs_);
}

void EmitterCost::set_reference_range(double range) {
  resumable_epochs_ = 0;
  reference_is_point_ = false;
  reference_range_ = range;
  weigh_epochs(summarized_epochs_, epochs_);
}


void EmitterCost::drop_summary() {
  const int summarized = summarized_epochs_;
  if (summarized == 0) return;  // leaves the caches, and so exact mode's bits, alone
  summarized_epochs_ = 0;
  summary_ = NormalEquations{};
  cached_.end = 0;  // the cache never held the summarized epochs' bearings
  resumable_epochs_ = 0;
  weigh_epochs(0, summarized);
}

void EmitterCost::add_summary(const Vec2& emitter, NormalEquations& out) const {
  const Vec2 offset = emitter - summary_anchor_;
  const Vec2 jtj_offset = summary_.jtj * offset;
  out.squared_norm += summary_.squared_norm + 2.0 * summary_.jtr.dot(offset) + offset.dot(jtj_offset);
  out.jtr += summary_.jtr + jtj_offset;
  out.jtj += summary_.jtj;
}

// A difference kind's residuals whiten u = (u_1 … u_{M−1}) by L⁻¹ with
// L Lᵀ = Σ = κ²(σ_0² 1·1ᵀ + diag(σ_1², …)), κ the model's noise scale (ω for
// scan, SPEC §3.3; 1 for TDOA and FDOA, §13), without forming Σ: u_j = z + n_j
// with z = −n_0 common to all, so L⁻¹u is the sequence of
// innovations of u_j given u_1 … u_{j−1} (the lower-triangular factor is
// unique), which for this structure is the O(M) recursion, with c_j the
// posterior variance of z and v_i = κ²σ_i²,
//   c_0 = v_0,  S_j = v_j + c_{j−1},  c_j = c_{j−1} v_j / S_j,
//   r_j = (u_j − c_{j−1} s_{j−1}) / √S_j,  s_j = s_{j−1} + u_j / v_j,  s_0 = 0.
// Stored per difference j: its weight ω_j = 1/S_j, c_{j−1} and q_j = 1/v_j,
// so that r_j = √ω_j ρ_j with ρ_j = u_j − c_{j−1} s_{j−1}. A pass sums only
// products of two residuals (ω ρ², ω ρ ∂ρ, ω ∂ρ ∂ρᵀ), so no weight needs a
// square root; nor does AOA's, whose weight is 1/σ². Square roots were a
// third of the cost of reweighing.
//
// The weights of different epochs are independent: each loop below runs over
// the epochs for one UAV (or difference) with the noise law fixed at compile
// time, and GCC vectorizes it, so that the divisions (most of the cost) go
// two at a time, correctly rounded as one at a time.
void EmitterCost::weigh_epochs(int first, int end) {
  // Each UAV's squared distance from the reference (or the fixed range) once,
  // for every kind that weighs it; a select rather than a branch.
  const double reference_x = reference_.x(), reference_y = reference_.y();
  const double fixed_squared = reference_range_ * reference_range_;
  const bool at_point = reference_is_point_;
  for (std::size_t i = 0; i < static_cast<std::size_t>(num_uavs_); ++i) {
    const double* __restrict x = uav_columns_[2 * i];
    const double* __restrict y = uav_columns_[2 * i + 1];
    double* __restrict squared = range_squared_[i];
    for (auto e = static_cast<std::size_t>(first); e < static_cast<std::size_t>(end); ++e) {
      const double dx = reference_x - x[e], dy = reference_y - y[e];
      const double distance_squared = dx * dx + dy * dy;
      squared[e] = at_point ? distance_squared : fixed_squared;
    }
  }
  const auto ranges_to = [&](int uav) { return std::as_const(range_squared_)[static_cast<std::size_t>(uav)]; };
  with_law(aoa_noise_.law(), [&](auto law) { weigh_aoa<decltype(law)::value>(first, end, ranges_to); });
  for (DifferenceGroup& group : groups_) {
    with_law(group.noise.law(),
             [&](auto law) { weigh_differences<decltype(law)::value>(group, first, end, ranges_to); });
  }
}

template <RangeNoise::Law kLaw, typename Ranges>
void EmitterCost::weigh_aoa(int first, int end, const Ranges& ranges_to) {
  // A local copy: a member could alias the stores, which would keep GCC from
  // hoisting the law's constants out of the loop.
  const RangeNoise law = aoa_noise_;
  for (std::size_t k = 0; k < aoa_uavs_.size(); ++k) {
    const double* __restrict range_squared = ranges_to(aoa_uavs_[k]);
    double* __restrict inverse_variance = aoa_inverse_variance_[k];
    for (auto e = static_cast<std::size_t>(first); e < static_cast<std::size_t>(end); ++e)
      inverse_variance[e] = 1.0 / law.variance_at_squared_range<kLaw>(range_squared[e]);
  }
}

template <RangeNoise::Law kLaw, typename Ranges>
void EmitterCost::weigh_differences(DifferenceGroup& group, int first, int end, const Ranges& ranges_to) {
  const double scale_squared = group.scale_squared;
  const RangeNoise law = group.noise;  // a local copy, as in weigh_aoa()
  double* __restrict common_variance = common_variance_scratch_.data();
  const auto begin = static_cast<std::size_t>(first), stop = static_cast<std::size_t>(end);
  const double* __restrict reference_squared = ranges_to(group.uavs.front());
  for (std::size_t e = begin; e < stop; ++e)
    common_variance[e] = scale_squared * law.variance_at_squared_range<kLaw>(reference_squared[e]);
  for (std::size_t j = 1; j <= group.differences(); ++j) {
    const double* __restrict range_squared = ranges_to(group.uavs[j]);
    double* __restrict weight = group.whitening[3 * (j - 1)];
    double* __restrict prior = group.whitening[3 * (j - 1) + 1];
    double* __restrict q = group.whitening[3 * (j - 1) + 2];
    for (std::size_t e = begin; e < stop; ++e) {
      const double variance = scale_squared * law.variance_at_squared_range<kLaw>(range_squared[e]);
      const double common = common_variance[e];
      const double inverse_innovation = 1.0 / (variance + common);
      weight[e] = inverse_innovation;
      prior[e] = common;
      q[e] = 1.0 / variance;
      common_variance[e] = common * variance * inverse_innovation;
    }
  }
}


double EmitterCost::mean_range(const Vec2& emitter) const {
  assert(epochs_ > 0);
  double sum = 0.0;
  for (const Vec2& uav : epoch_positions(epochs_ - 1)) sum += (emitter - uav).norm();
  return sum / num_uavs_;
}

Vec2 EmitterCost::latest_centroid() const {
  assert(epochs_ > 0);
  Vec2 sum = Vec2::Zero();
  for (const Vec2& uav : epoch_positions(epochs_ - 1)) sum += uav;
  return sum / num_uavs_;
}

bool EmitterCost::pseudo_linear_aoa(Vec2& estimate) const {
  assert(summarized_epochs_ == 0);
  Mat2 normal = Mat2::Zero();
  Vec2 rhs = Vec2::Zero();
  const std::size_t aoa = aoa_uavs_.size();
  for (int e = 0; e < epochs_; ++e) {
    const auto epoch = static_cast<std::size_t>(e);
    const std::span<const Vec2> uavs = epoch_positions(e);
    for (std::size_t repeat = 0; repeat < static_cast<std::size_t>(repeats_); ++repeat) {
      for (std::size_t k = 0; k < aoa; ++k) {
        const Vec2& uav = uavs[static_cast<std::size_t>(aoa_uavs_[k])];
        const double measured = aoa_measured_[repeat * aoa + k][epoch];
        const Vec2 normal_to_bearing(std::sin(measured), -std::cos(measured));
        const double range = reference_is_point_ ? std::max((reference_ - uav).norm(), kMinNoiseRange) : 1.0;
        const double weight = aoa_inverse_variance_[k][epoch] / (range * range);
        normal.noalias() += weight * normal_to_bearing * normal_to_bearing.transpose();
        rhs += weight * normal_to_bearing * normal_to_bearing.dot(uav);
      }
    }
  }
  if (is_singular_fim(normal)) return false;
  estimate = normal.inverse() * rhs;
  return estimate.allFinite();
}

}  // namespace uavgeo
