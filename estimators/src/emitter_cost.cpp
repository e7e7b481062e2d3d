#include "uavgeo/estimators/emitter_cost.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/LU>
#include <sleef.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "uavgeo/core/fim.hpp"

namespace uavgeo {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

EmitterCost::EmitterCost(const SensorSuite& sensors)
    : parameters_(sensors.parameters()),
      needs_bearings_(std::ranges::any_of(kSensorKinds, [&](SensorKind kind) {
        return sensors.measures(kind) && visit_model(kind, [](auto model) { return decltype(model)::kAngle; });
      })),
      num_uavs_(sensors.num_uavs()),
      repeats_(sensors.repeats()),
      aoa_noise_(sensors.parameters().of(SensorKind::aoa)) {
  const std::span<const int> aoa = sensors.uavs_with(SensorKind::aoa);
  aoa_uavs_.assign(aoa.begin(), aoa.end());
  int differences = 0;
  for_each_model([&](auto model) {
    using Model = decltype(model);
    if constexpr (info(Model::kKind).difference) {
      const std::span<const int> uavs = sensors.uavs_with(Model::kKind);
      if (uavs.empty()) return;  // fewer than two UAVs measure nothing
      const double scale = Model::noise_scale(parameters_);
      groups_.push_back(DifferenceGroup{.kind = Model::kKind,
                                        .angle = Model::kAngle,
                                        .slot = sensors.slot_of(Model::kKind),
                                        .uavs = {uavs.begin(), uavs.end()},
                                        .noise = RangeNoise(parameters_.of(Model::kKind)),
                                        .scale_squared = scale * scale,
                                        .measured = {},
                                        .whitening = {}});
      differences += static_cast<int>(uavs.size()) - 1;
    }
  });
  const auto uavs = static_cast<std::size_t>(num_uavs_);
  gradient_scratch_.assign(2 * uavs * (1 + groups_.size()), 0.0);
  value_scratch_.assign(uavs * groups_.size(), 0.0);
  residuals_per_epoch_ = repeats_ * (static_cast<int>(aoa_uavs_.size()) + differences);
}

void EmitterCost::clear() {
  epochs_ = 0;
  positions_.clear();
  velocities_.clear();
  aoa_measured_.clear();
  aoa_weight_.clear();
  for (DifferenceGroup& group : groups_) {
    group.measured.clear();
    group.whitening.clear();
  }
  bearing_cache_.clear();
  cached_epochs_ = 0;
  cached_turns_ = 0;
  resumable_epochs_ = 0;
  summarized_epochs_ = 0;
  summary_ = NormalEquations{};
}

void EmitterCost::reserve(int epochs) {
  const auto k = static_cast<std::size_t>(epochs);
  const std::size_t aoa = aoa_uavs_.size();
  const auto repeats = static_cast<std::size_t>(repeats_);
  positions_.reserve(k * static_cast<std::size_t>(num_uavs_));
  velocities_.reserve(k * static_cast<std::size_t>(num_uavs_));
  bearing_cache_.reserve(k * static_cast<std::size_t>(num_uavs_));
  aoa_measured_.reserve(k * repeats * aoa);
  aoa_weight_.reserve(k * aoa);
  for (DifferenceGroup& group : groups_) {
    group.measured.reserve(k * repeats * group.differences());
    group.whitening.reserve(k * 3 * group.differences());
  }
  common_variance_scratch_.reserve(k);
}

std::span<const Vec2> EmitterCost::epoch_positions(int epoch) const {
  return {positions_.data() + static_cast<std::size_t>(epoch) * num_uavs_, static_cast<std::size_t>(num_uavs_)};
}

void EmitterCost::add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                            const EpochMeasurementsView& measurements) {
  assert(static_cast<int>(uav_positions.size()) == num_uavs_ && measurements.repeats() == repeats_);
  positions_.insert(positions_.end(), uav_positions.begin(), uav_positions.end());
  if (uav_velocities.empty()) {
    velocities_.resize(positions_.size(), Vec2::Zero());
  } else {
    assert(uav_velocities.size() == uav_positions.size());
    velocities_.insert(velocities_.end(), uav_velocities.begin(), uav_velocities.end());
  }
  bearing_cache_.resize(positions_.size());
  // AOA is the first kind of the list, so its slot is 0 whenever it is measured.
  for (int repeat = 0; repeat < repeats_; ++repeat) {
    for (const int i : aoa_uavs_) aoa_measured_.push_back(measurements.value(repeat, i, 0));
    for (DifferenceGroup& group : groups_) {
      // z̃_0j = z̃_j − z̃_0: the kind's unknown common offset (the beam's start
      // angle, the emission time, the carrier offset) cancels; angles wrap.
      const double reference = measurements.value(repeat, group.uavs.front(), group.slot);
      for (std::size_t j = 1; j < group.uavs.size(); ++j) {
        const double difference = measurements.value(repeat, group.uavs[j], group.slot) - reference;
        group.measured.push_back(group.angle ? wrap_angle(difference) : difference);
      }
    }
  }
  aoa_weight_.resize(aoa_weight_.size() + aoa_uavs_.size());
  for (DifferenceGroup& group : groups_) group.whitening.resize(group.whitening.size() + 3 * group.differences());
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

// Each epoch's linearized residuals r + J(p − q) about its own point q give
// ‖r‖² + 2(Jᵀr)ᵀ(p − q) + (p − q)ᵀJᵀJ(p − q); re-expanded about the anchor
// (p − q = Δ + δ, δ = anchor − q) they add up to one quadratic in Δ. The
// points lie within the relinearization tolerance of the anchor, so δ is small
// and the re-expansion loses nothing to cancellation.
bool EmitterCost::summarize(int end, const Vec2& at) {
  assert(summarized_epochs_ <= end && end <= epochs_);
  if (end == summarized_epochs_) return true;
  NormalEquations folded;
  auto sink = [&](double r, double dr_x, double dr_y) {
    folded.jtj(0, 0) += dr_x * dr_x;
    folded.jtj(0, 1) += dr_x * dr_y;
    folded.jtj(1, 1) += dr_y * dr_y;
    folded.jtr += Vec2(dr_x * r, dr_y * r);
    folded.squared_norm += r * r;
  };
  if (!accumulate<true>(at, summarized_epochs_, end, sink)) {
    cached_epochs_ = 0;  // the pass overwrote some of the bearings it holds
    return false;
  }
  folded.jtj(1, 0) = folded.jtj(0, 1);
  if (summarized_epochs_ == 0) {
    summary_ = NormalEquations{};
    summary_anchor_ = at;
  }
  const Vec2 offset = summary_anchor_ - at;
  const Vec2 jtj_offset = folded.jtj * offset;
  summary_.squared_norm += folded.squared_norm + 2.0 * folded.jtr.dot(offset) + offset.dot(jtj_offset);
  summary_.jtr += folded.jtr + jtj_offset;
  summary_.jtj += folded.jtj;
  summarized_epochs_ = end;
  return true;
}

void EmitterCost::drop_summary() {
  const int summarized = summarized_epochs_;
  if (summarized == 0) return;  // leaves the caches, and so exact mode's bits, alone
  summarized_epochs_ = 0;
  summary_ = NormalEquations{};
  cached_epochs_ = 0;  // the cache never held the summarized epochs' bearings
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
// Stored per difference j: a_j = 1/√S_j, b_j = c_{j−1}/√S_j, q_j = 1/v_j,
// so that r_j = a_j u_j − b_j s_{j−1}.
//
// The weights of different epochs are independent: each loop below runs over
// the epochs for one UAV (or difference) with the noise law fixed at compile
// time, and GCC vectorizes it, so that the square roots and divisions (most
// of the cost) go two at a time, correctly rounded as one at a time.
namespace {

// Squared distances from the reference (or the fixed range) to one UAV over
// epochs, as a select rather than a branch.
struct ReferenceRanges {
  const Vec2* positions;
  std::size_t uavs;
  bool at_point;
  double x, y, fixed_squared;
  double operator()(std::size_t epoch, int uav) const {
    const Vec2& position = positions[epoch * uavs + static_cast<std::size_t>(uav)];
    const double dx = x - position.x(), dy = y - position.y();
    const double squared = dx * dx + dy * dy;
    return at_point ? squared : fixed_squared;
  }
};

}  // namespace

void EmitterCost::weigh_epochs(int first, int end) {
  const ReferenceRanges range_squared{positions_.data(), static_cast<std::size_t>(num_uavs_), reference_is_point_,
                                      reference_.x(), reference_.y(), reference_range_ * reference_range_};
  with_law(aoa_noise_.law(), [&](auto law) { weigh_aoa<decltype(law)::value>(first, end, range_squared); });
  for (DifferenceGroup& group : groups_) {
    with_law(group.noise.law(),
             [&](auto law) { weigh_differences<decltype(law)::value>(group, first, end, range_squared); });
  }
}

template <RangeNoise::Law kLaw, typename Ranges>
void EmitterCost::weigh_aoa(int first, int end, const Ranges& range_squared) {
  const std::size_t aoa = aoa_uavs_.size();
  double* __restrict weight = aoa_weight_.data();
  for (std::size_t k = 0; k < aoa; ++k) {
    const int uav = aoa_uavs_[k];
    for (auto e = static_cast<std::size_t>(first); e < static_cast<std::size_t>(end); ++e)
      weight[e * aoa + k] = 1.0 / std::sqrt(aoa_noise_.variance_at_squared_range<kLaw>(range_squared(e, uav)));
  }
}

template <RangeNoise::Law kLaw, typename Ranges>
void EmitterCost::weigh_differences(DifferenceGroup& group, int first, int end, const Ranges& range_squared) {
  const std::size_t differences = group.differences();
  const double scale_squared = group.scale_squared;
  const RangeNoise& law = group.noise;
  double* __restrict whitening = group.whitening.data();
  double* __restrict common_variance = common_variance_scratch_.data();
  const auto begin = static_cast<std::size_t>(first), stop = static_cast<std::size_t>(end);
  for (std::size_t e = begin; e < stop; ++e)
    common_variance[e] = scale_squared * law.variance_at_squared_range<kLaw>(range_squared(e, group.uavs.front()));
  for (std::size_t j = 1; j <= differences; ++j) {
    const int uav = group.uavs[j];
    for (std::size_t e = begin; e < stop; ++e) {
      const double variance = scale_squared * law.variance_at_squared_range<kLaw>(range_squared(e, uav));
      const double inv_sqrt_innovation = 1.0 / std::sqrt(variance + common_variance[e]);
      double* w = whitening + (e * differences + (j - 1)) * 3;
      w[0] = inv_sqrt_innovation;
      w[1] = inv_sqrt_innovation * common_variance[e];
      w[2] = 1.0 / variance;
      common_variance[e] *= variance * inv_sqrt_innovation * inv_sqrt_innovation;
    }
  }
}

namespace {

// Above this |tan| of a bearing's turn the series in accumulate() is not exact.
constexpr double kSeriesLimit = 0.03;


}  // namespace

namespace {

// One repeat of one difference kind: the whitened residuals r_j = a_j u_j −
// b_j s_{j−1} of its M−1 differences and their Jacobians, with values[i] and
// (gradient_x, gradient_y)[i] its model's raw value and Jacobian at UAV i.
template <bool kAngle, bool kWithJacobian, typename Sink>
void whiten_differences(const int* uavs, std::size_t differences, const double* values, const double* gradient_x,
                        const double* gradient_y, const double*& measured, const double* w, Sink& sink) {
  const auto reference = static_cast<std::size_t>(uavs[0]);
  double sum = 0.0, sum_x = 0.0, sum_y = 0.0;
  for (std::size_t j = 1; j <= differences; ++j, w += 3) {
    const auto i = static_cast<std::size_t>(uavs[j]);
    // For scan φ = θ ± π, so φ_j − φ_0 ≡ θ_j − θ_0 (mod 2π) and wrap() makes them equal.
    const double raw = *measured++ - (values[i] - values[reference]);
    const double difference = kAngle ? wrap_angle_near(raw) : raw;
    const double residual = w[0] * difference - w[1] * sum;
    sum += w[2] * difference;
    if constexpr (kWithJacobian) {
      const double difference_x = gradient_x[reference] - gradient_x[i];
      const double difference_y = gradient_y[reference] - gradient_y[i];
      sink(residual, w[0] * difference_x - w[1] * sum_x, w[0] * difference_y - w[1] * sum_y);
      sum_x += w[2] * difference_x;
      sum_y += w[2] * difference_y;
    } else {
      sink(residual, 0.0, 0.0);
    }
  }
}

}  // namespace

template <bool kWithJacobian>
void EmitterCost::predict_epoch(const Vec2& p, std::size_t epoch) {
  const std::size_t uavs = static_cast<std::size_t>(num_uavs_);
  const Vec2* positions = positions_.data() + epoch * uavs;
  const Vec2* velocities = velocities_.data() + epoch * uavs;
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const DifferenceGroup& group = groups_[g];
    if (group.angle) continue;
    double* values = value_scratch_.data() + g * uavs;
    double* gradient_x = gradient_scratch_.data() + 2 * (g + 1) * uavs;
    double* gradient_y = gradient_x + uavs;
    visit_model(group.kind, [&](auto model) {
      for (const int uav : group.uavs) {
        const auto i = static_cast<std::size_t>(uav);
        Vec2 jacobian;
        values[i] = model.template predict<double>(p, positions[i], velocities[i], parameters_,
                                                   kWithJacobian ? &jacobian : nullptr);
        if constexpr (kWithJacobian) {
          gradient_x[i] = jacobian.x();
          gradient_y[i] = jacobian.y();
        }
      }
    });
  }
}

// One pass over every residual at `emitter`, handing each (r, ∂r/∂p) to the
// sink. The bearings θ_i(p) come from the cache: as they are when it holds
// this very point, turned when it holds a nearby one (at most
// kMaxBearingTurns times in a row, so that round-off cannot build up), and
// from atan2 otherwise. The cache then holds `emitter`.
//
// The turn: for v = p − r_i and a step Δ, θ(p + Δ) − θ(p) is the angle from v
// to v + Δ, whose tangent is t = (v × Δ)/(v·(v + Δ)). Successive solver
// iterates turn every bearing by far less than kSeriesLimit, where atan's odd
// series to t⁹ is exact to 2e-18 rad (next term t¹¹/11), at a fraction of the
// cost of an atan2.
//
// A pass from first_epoch past the summarized epochs continues one that
// ended at this very point (cached bearings) over the epochs before it; the
// caller holds its sums. A pass that stops short of the latest epoch (a fold
// into the summary) does not use the cache and leaves it valid for the epochs
// after its own, which its caller then summarizes.
template <bool kWithJacobian, typename Sink>
bool EmitterCost::accumulate(const Vec2& emitter, int first_epoch, int end_epoch, Sink& sink) {
  enum class Source { cached, turned, computed };
  // Locals throughout: the stores below go through double pointers, which
  // could otherwise alias `emitter` and the members and force reloads.
  const Vec2 p = emitter;
  const std::size_t uavs = static_cast<std::size_t>(num_uavs_);
  const std::size_t aoa = aoa_uavs_.size();
  const int repeats = repeats_;
  const int epochs = end_epoch;
  const bool full = end_epoch == epochs_;
  const bool needs_bearings = needs_bearings_;
  const Source cached_source = p == cached_point_               ? Source::cached
                               : cached_turns_ < kMaxBearingTurns ? Source::turned
                                                                  : Source::computed;
  const int cached_epochs = full ? cached_epochs_ : 0;
  const double step_x = p.x() - cached_point_.x();
  const double step_y = p.y() - cached_point_.y();
  assert(first_epoch == summarized_epochs_ || (p == cached_point_ && first_epoch <= cached_epochs));
  if (full) cached_epochs_ = 0;  // until the pass completes
  resumable_epochs_ = 0;
  double* __restrict gradient_x = gradient_scratch_.data();
  double* __restrict gradient_y = gradient_scratch_.data() + uavs;
  const int* aoa_uavs = aoa_uavs_.data();
  // Each group's data as locals, walked in storage order (epoch, repeat,
  // difference) by cursors, for the same reason. The one angle group (scan),
  // whose values are the bearings, first, as in the list; the others, whose
  // values their models give, in a loop that Part I's mixes never enter.
  struct GroupCursor {
    const int* uavs = nullptr;
    std::size_t differences = 0;
    const double* values = nullptr;
    const double* gradient_x = nullptr;
    const double* gradient_y = nullptr;
    const double* measured = nullptr;
    const double* whitening = nullptr;  // of epoch 0: each epoch's are 3·differences further
  };
  const auto cursor_of = [&](const DifferenceGroup& group, const double* values, const double* group_x,
                             const double* group_y) {
    const std::size_t differences = group.differences();
    return GroupCursor{
        .uavs = group.uavs.data(),
        .differences = differences,
        .values = values,
        .gradient_x = group_x,
        .gradient_y = group_y,
        .measured = group.measured.data() + static_cast<std::size_t>(first_epoch) * repeats * differences,
        .whitening = group.whitening.data()};
  };
  GroupCursor angle;  // differences == 0: none
  std::array<GroupCursor, kNumSensorKinds> valued;
  std::size_t valued_groups = 0;
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const DifferenceGroup& group = groups_[g];
    if (group.angle) {
      assert(g == 0);  // the list has one angle difference kind, scan, before the others
      angle = cursor_of(group, nullptr, gradient_x, gradient_y);
    } else {
      const double* group_x = gradient_scratch_.data() + 2 * (g + 1) * uavs;
      valued[valued_groups++] = cursor_of(group, value_scratch_.data() + g * uavs, group_x, group_x + uavs);
    }
  }
  for (int e = first_epoch; e < epochs; ++e) {
    const auto epoch = static_cast<std::size_t>(e);
    const Vec2* __restrict positions = positions_.data() + epoch * uavs;
    double* __restrict bearings = bearing_cache_.data() + epoch * uavs;
    const double* aoa_measured = aoa_measured_.data() + epoch * static_cast<std::size_t>(repeats) * aoa;
    const double* aoa_weight = aoa_weight_.data() + epoch * aoa;
    const Source source = e < cached_epochs ? cached_source : Source::computed;
    // Without an angle kind only the UAV positions are checked (see below).
    for (std::size_t i = 0; i < (needs_bearings ? uavs : 0); ++i) {
      const double dx = p.x() - positions[i].x();
      const double dy = p.y() - positions[i].y();
      // Also false for a non-finite emitter: no bearing, no residual.
      if (!(dx * dx + dy * dy > 0.0)) return false;
      if (source == Source::turned) {
        const double old_x = dx - step_x, old_y = dy - step_y;
        const double cross = old_x * step_y - old_y * step_x;
        const double dot = old_x * dx + old_y * dy;
        if (dot > 0.0 && std::abs(cross) < kSeriesLimit * dot) {
          const double t = cross / dot;
          const double t2 = t * t;
          const double turned =
              bearings[i] + t * (1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 * (1.0 / 7.0 - t2 * (1.0 / 9.0)))));
          bearings[i] = turned > kPi ? turned - kTwoPi : turned < -kPi ? turned + kTwoPi : turned;
        } else {
          bearings[i] = aoa_bearing<double>(p, positions[i]);
        }
      } else if (source == Source::computed) {
        bearings[i] = aoa_bearing<double>(p, positions[i]);
      }
      if constexpr (kWithJacobian) {
        const Vec2 gradient = bearing_gradient<double>(p, positions[i]);
        gradient_x[i] = gradient.x();
        gradient_y[i] = gradient.y();
      }
    }
    if (!needs_bearings) {
      for (std::size_t i = 0; i < uavs; ++i) {
        const double dx = p.x() - positions[i].x();
        const double dy = p.y() - positions[i].y();
        // A range or range rate is undefined there too.
        if (!(dx * dx + dy * dy > 0.0)) return false;
      }
    }
    if (valued_groups > 0) predict_epoch<kWithJacobian>(p, epoch);
    for (int repeat = 0; repeat < repeats; ++repeat) {
      for (std::size_t k = 0; k < aoa; ++k) {
        const auto i = static_cast<std::size_t>(aoa_uavs[k]);
        const double weight = aoa_weight[k];
        const double residual = weight * wrap_angle_near(*aoa_measured++ - bearings[i]);
        if constexpr (kWithJacobian) {
          sink(residual, -weight * gradient_x[i], -weight * gradient_y[i]);
        } else {
          sink(residual, 0.0, 0.0);
        }
      }
      if (angle.differences > 0) {
        whiten_differences<true, kWithJacobian>(angle.uavs, angle.differences, bearings, angle.gradient_x,
                                                angle.gradient_y, angle.measured,
                                                angle.whitening + epoch * 3 * angle.differences, sink);
      }
      for (std::size_t g = 0; g < valued_groups; ++g) {
        GroupCursor& c = valued[g];
        whiten_differences<false, kWithJacobian>(c.uavs, c.differences, c.values, c.gradient_x, c.gradient_y,
                                                 c.measured, c.whitening + epoch * 3 * c.differences, sink);
      }
    }
  }
  if (!full) return true;
  cached_turns_ = cached_source == Source::cached                        ? cached_turns_
                  : cached_source == Source::turned && cached_epochs > 0 ? cached_turns_ + 1
                                                                         : 0;
  cached_point_ = p;
  cached_epochs_ = epochs;
  return true;
}

double EmitterCost::cost(const Vec2& emitter) {
  double squared_norm = 0.0;
  auto sink = [&](double r, double, double) { squared_norm += r * r; };
  if (!accumulate<false>(emitter, summarized_epochs_, epochs_, sink)) return kInfinity;
  if (summarized_epochs_ > 0) {
    NormalEquations summary;
    add_summary(emitter, summary);
    squared_norm += summary.squared_norm;
  }
  return 0.5 * squared_norm;
}

namespace {

// atan2(y − from.y, x − from.x) for `count` points (an even count), two at a
// time with SLEEF's SSE2 atan2 (3.5 ulp): the seeding grid takes thousands of
// bearings per epoch, where libm's scalar atan2 was the largest single cost.
// The SSE2 variant is named rather than dispatched at run time, so that every
// x86-64 machine computes the same bits.
void batch_bearings(const double* x, const double* y, std::size_t count, const Vec2& from, double* out) {
#if defined(__SSE2__)
  const __m128d from_x = _mm_set1_pd(from.x());
  const __m128d from_y = _mm_set1_pd(from.y());
  for (std::size_t g = 0; g < count; g += 2) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(x + g), from_x);
    const __m128d dy = _mm_sub_pd(_mm_loadu_pd(y + g), from_y);
    _mm_storeu_pd(out + g, Sleef_atan2d2_u35sse2(dy, dx));
  }
#else
  for (std::size_t g = 0; g < count; ++g) out[g] = Sleef_atan2_u35(y[g] - from.y(), x[g] - from.x());
#endif
}


}  // namespace

void EmitterCost::set_batch(std::span<const Vec2> points, int max_epochs) {
  assert(epochs_ > 0 && max_epochs >= 1 && summarized_epochs_ == 0);
  const int stride = std::max(1, (epochs_ + max_epochs - 1) / max_epochs);
  batch_epochs_.clear();
  // Evenly spaced, ending on the latest epoch.
  for (int e = (epochs_ - 1) % stride; e < epochs_; e += stride) batch_epochs_.push_back(e);
  batch_scale_ = static_cast<double>(epochs_) / static_cast<double>(batch_epochs_.size());

  batch_points_ = points.size();
  const std::size_t padded = batch_points_ + batch_points_ % 2;
  batch_x_.resize(padded);
  batch_y_.resize(padded);
  for (std::size_t g = 0; g < batch_points_; ++g) {
    batch_x_[g] = points[g].x();
    batch_y_[g] = points[g].y();
  }
  if (padded > batch_points_) {  // a copy of the last point fills the last lane
    batch_x_.back() = batch_x_[padded - 2];
    batch_y_.back() = batch_y_[padded - 2];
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
        batch_bearings(batch_x_.data(), batch_y_.data(), padded, uav, bearings);
        bearings += padded;
      }
      for (std::size_t g = 0; g < padded; ++g)
        if (batch_x_[g] == uav.x() && batch_y_[g] == uav.y()) batch_blocked_[g] = kInfinity;
    }
    const Vec2* velocities = velocities_.data() + static_cast<std::size_t>(batch_epochs_[s]) * uavs;
    for (std::size_t k = 0; k < groups_.size(); ++k) {
      const DifferenceGroup& group = groups_[k];
      if (group.angle) continue;
      visit_model(group.kind, [&](auto model) {
        for (const int uav : group.uavs) {
          const auto i = static_cast<std::size_t>(uav);
          double* values = batch_values_.data() + ((k * sampled + s) * uavs + i) * padded;
          // A blocked point's value is never used: it costs +∞.
          for (std::size_t g = 0; g < padded; ++g) {
            values[g] = model.template predict<double>(Vec2(batch_x_[g], batch_y_[g]), positions[i], velocities[i],
                                                       parameters_, nullptr);
          }
        }
      });
    }
  }
}

namespace {

// batch_costs() for one repeat of one difference kind: values[i·padded + g]
// is its model's raw value at point g for UAV i.
template <bool kAngle>
void add_batch_differences(const int* uavs, std::size_t differences, const double* values, std::size_t padded,
                           std::size_t count, const double*& measured, const double* w, double* __restrict sum,
                           double* __restrict squared_norm) {
  const double* __restrict reference = values + static_cast<std::size_t>(uavs[0]) * padded;
  std::fill_n(sum, count, 0.0);
  for (std::size_t j = 1; j <= differences; ++j, w += 3) {
    const double* __restrict value = values + static_cast<std::size_t>(uavs[j]) * padded;
    const double z = *measured++;
    const double a = w[0], b = w[1], q = w[2];
    for (std::size_t g = 0; g < count; ++g) {
      const double raw = z - (value[g] - reference[g]);
      const double difference = kAngle ? wrap_angle_near(raw) : raw;
      const double residual = a * difference - b * sum[g];
      sum[g] += q * difference;
      squared_norm[g] += residual * residual;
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
    const double* aoa_measured = aoa_measured_.data() + epoch * static_cast<std::size_t>(repeats_) * aoa;
    const double* aoa_weight = aoa_weight_.data() + epoch * aoa;
    for (int repeat = 0; repeat < repeats_; ++repeat) {
      for (std::size_t k = 0; k < aoa; ++k) {
        const double* __restrict theta = epoch_bearings + static_cast<std::size_t>(aoa_uavs_[k]) * padded;
        const double weight = aoa_weight[k];
        const double measured = *aoa_measured++;
        for (std::size_t g = 0; g < count; ++g) {
          const double residual = weight * wrap_angle_near(measured - theta[g]);
          squared_norm[g] += residual * residual;
        }
      }
      for (std::size_t k = 0; k < groups_.size(); ++k) {
        const DifferenceGroup& group = groups_[k];
        const std::size_t differences = group.differences();
        const double* measured =
            group.measured.data() +
            (epoch * static_cast<std::size_t>(repeats_) + static_cast<std::size_t>(repeat)) * differences;
        const double* whitening = group.whitening.data() + epoch * 3 * differences;
        if (group.angle) {
          add_batch_differences<true>(group.uavs.data(), differences, epoch_bearings, padded, count, measured,
                                      whitening, sum, squared_norm);
        } else {
          const double* values = batch_values_.data() + (k * sampled + s) * uavs * padded;
          add_batch_differences<false>(group.uavs.data(), differences, values, padded, count, measured, whitening,
                                       sum, squared_norm);
        }
      }
    }
  }
  const double* blocked = batch_blocked_.data();
  for (std::size_t g = 0; g < count; ++g) costs[g] = 0.5 * squared_norm[g] * batch_scale_ + blocked[g];
}

// The warm start evaluates where the previous epoch's last pass ended, with
// the same weights: that pass's sums, in epoch order, are the first terms of
// this one's, so only the new epochs are added, to the same bits.
bool EmitterCost::evaluate(const Vec2& emitter, NormalEquations& out) {
  double h00 = 0.0, h01 = 0.0, h11 = 0.0, g0 = 0.0, g1 = 0.0, squared_norm = 0.0;
  int first_epoch = summarized_epochs_;
  if (resumable_epochs_ > 0 && emitter == cached_point_) {
    h00 = resumable_.jtj(0, 0);
    h01 = resumable_.jtj(0, 1);
    h11 = resumable_.jtj(1, 1);
    g0 = resumable_.jtr.x();
    g1 = resumable_.jtr.y();
    squared_norm = resumable_.squared_norm;
    first_epoch = resumable_epochs_;
  }
  auto sink = [&](double r, double dr_x, double dr_y) {
    h00 += dr_x * dr_x;
    h01 += dr_x * dr_y;
    h11 += dr_y * dr_y;
    g0 += dr_x * r;
    g1 += dr_y * r;
    squared_norm += r * r;
  };
  if (!accumulate<true>(emitter, first_epoch, epochs_, sink)) return false;
  out.jtj << h00, h01, h01, h11;
  out.jtr << g0, g1;
  out.squared_norm = squared_norm;
  resumable_ = out;
  resumable_epochs_ = epochs_;
  if (summarized_epochs_ > 0) add_summary(emitter, out);
  return std::isfinite(squared_norm) && out.jtj.allFinite();
}

void EmitterCost::residuals(const Vec2& emitter, Eigen::VectorXd& residuals,
                            Eigen::Matrix<double, Eigen::Dynamic, 2>* jacobian) {
  residuals.resize(num_residuals());
  if (jacobian) jacobian->resize(num_residuals(), 2);
  Eigen::Index row = 0;
  auto sink = [&](double r, double dr_x, double dr_y) {
    residuals[row] = r;
    if (jacobian) jacobian->row(row) << dr_x, dr_y;
    ++row;
  };
  assert(summarized_epochs_ == 0);
  if (!accumulate<true>(emitter, 0, epochs_, sink)) {
    residuals.setConstant(std::numeric_limits<double>::quiet_NaN());
    if (jacobian) jacobian->setConstant(std::numeric_limits<double>::quiet_NaN());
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
  const double* measured = aoa_measured_.data();
  for (int e = 0; e < epochs_; ++e) {
    const std::span<const Vec2> uavs = epoch_positions(e);
    const double* aoa_weight = aoa_weight_.data() + static_cast<std::size_t>(e) * aoa_uavs_.size();
    for (int repeat = 0; repeat < repeats_; ++repeat) {
      for (std::size_t k = 0; k < aoa_uavs_.size(); ++k, ++measured) {
        const Vec2& uav = uavs[static_cast<std::size_t>(aoa_uavs_[k])];
        const Vec2 normal_to_bearing(std::sin(*measured), -std::cos(*measured));
        const double range = reference_is_point_ ? std::max((reference_ - uav).norm(), kMinNoiseRange) : 1.0;
        const double weight = aoa_weight[k] * aoa_weight[k] / (range * range);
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
