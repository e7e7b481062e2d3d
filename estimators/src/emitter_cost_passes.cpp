// The passes over the epochs (SPEC §5): the lane kernels of accumulate(),
// and what runs them: the cost, the warm start's evaluate(), the residuals
// and the incremental summary. One translation unit, so that each caller
// inlines the pass it runs.
#include "emitter_cost.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "uavgeo/core/sensors/bearing_lanes.hpp"

namespace uavgeo {

// Each epoch's linearized residuals r + J(p − q) about its own point q give
// ‖r‖² + 2(Jᵀr)ᵀ(p − q) + (p − q)ᵀJᵀJ(p − q); re-expanded about the anchor
// (p − q = Δ + δ, δ = anchor − q) they add up to one quadratic in Δ. The
// points lie within the relinearization tolerance of the anchor, so δ is small
// and the re-expansion loses nothing to cancellation.
bool EmitterCost::summarize(int end, const Vec2& at) {
  assert(summarized_epochs_ <= end && end <= epochs_);
  if (end == summarized_epochs_) return true;
  LaneSums sums;
  if (!accumulate_sums<true>(at, summarized_epochs_, end, sums)) {
    cached_.end = 0;  // the pass overwrote some of the bearings it holds
    return false;
  }
  const NormalEquations folded = sums.total();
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

namespace {

// Above this |tan| of a bearing's turn the series in accumulate() is not exact.
constexpr double kSeriesLimit = 0.03;

// wrap_angle_near() lane by lane: with SSE2 the shifts by 2π are masked
// constants, two lanes at a time and without a branch, where GCC compiles
// the scalar selects to compares and jumps.
template <typename Lanes>
Lanes wrapped_near(const Lanes& angle) {
  Lanes out;
#if defined(__SSE2__)
  const __m128d pi = _mm_set1_pd(kPi), minus_pi = _mm_set1_pd(-kPi), two_pi = _mm_set1_pd(kTwoPi);
  for (Eigen::Index l = 0; l < angle.size(); l += 2) {
    __m128d a = _mm_loadu_pd(angle.data() + l);
    a = _mm_sub_pd(a, _mm_and_pd(_mm_cmpgt_pd(a, pi), two_pi));
    _mm_storeu_pd(out.data() + l, _mm_add_pd(a, _mm_and_pd(_mm_cmple_pd(a, minus_pi), two_pi)));
  }
#else
  for (Eigen::Index l = 0; l < angle.size(); ++l) out[l] = wrap_angle_near(angle[l]);
#endif
  return out;
}

// Bit l set where lane l is positive (not for NaN): SSE2 compares two lanes
// at a time and gathers their sign bits, with no branch per lane.
template <typename Lanes>
unsigned positive_lanes(const Lanes& a) {
  unsigned bits = 0;
#if defined(__SSE2__)
  static_assert(Lanes::SizeAtCompileTime % 2 == 0);
  for (Eigen::Index l = 0; l < a.size(); l += 2)
    bits |= static_cast<unsigned>(_mm_movemask_pd(_mm_cmpgt_pd(_mm_loadu_pd(a.data() + l), _mm_setzero_pd()))) << l;
#else
  for (Eigen::Index l = 0; l < a.size(); ++l) bits |= (a[l] > 0.0 ? 1u : 0u) << l;
#endif
  return bits;
}

}  // namespace

NormalEquations EmitterCost::LaneSums::total() const {
  // A fixed order, the same for every pass.
  const auto sum = [](const std::array<double, kLanes>& lanes) { return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]); };
  static_assert(kLanes == 4);
  NormalEquations out;
  out.jtj << sum(h00), sum(h01), sum(h01), sum(h11);
  out.jtr << sum(g0), sum(g1);
  out.squared_norm = sum(squared_norm);
  return out;
}

// One pass over every residual at `emitter`, kLanes epochs at a time: the
// sink takes each residual r = √ω ρ as the lanes of ρ, of ∂ρ/∂p as (jx, jy)
// with kWithJacobian, and of its weight ω, with the block's first epoch and
// the residual's row within its epoch (repeat, AOA UAVs, then each
// difference kind's differences), every lane outside [first_epoch,
// end_epoch) zero; each block works on a copy of
// the sink and assigns it back. The bearings θ_i(p) come from
// the cache: as they are when it holds this very point, turned when it holds
// a nearby one (at most kMaxBearingTurns times in a row, so that round-off
// cannot build up), and from atan2 otherwise. The cache then holds `emitter`.
//
// The turn: for v = p − r_i and a step Δ, θ(p + Δ) − θ(p) is the angle from v
// to v + Δ, whose tangent is t = (v × Δ)/(v·(v + Δ)). Successive solver
// iterates turn every bearing by far less than kSeriesLimit, where atan's odd
// series to t⁹ is exact to 2e-18 rad (next term t¹¹/11), at a fraction of the
// cost of an atan2; a lane that turns farther takes an atan2.
//
// A pass from first_epoch past the summarized epochs continues one that
// ended at this very point (cached bearings) over the epochs before it; the
// caller holds its sums. A pass that stops short of the latest epoch (a fold
// into the summary) leaves the cache valid for the epochs after its own,
// which its caller then summarizes. The bearings it computes stay in the
// cache's columns, which the exact passes no longer touch once the epochs
// are summarized: a relinearization, which folds every epoch again at a new
// point, turns those of the last one (the bulk of the summary) instead of
// taking an atan2 of each.
template <bool kWithJacobian, typename Sink>
bool EmitterCost::accumulate(const Vec2& emitter, int first_epoch, int end_epoch, Sink& sink) {
  using Lanes = Eigen::Array<double, kLanes, 1>;
  using Loaded = Eigen::Map<const Lanes>;
  using Stored = Eigen::Map<Lanes>;
  enum class Source { cached, turned, computed };
  // Locals throughout: the stores below go through double pointers, which
  // could otherwise alias `emitter` and the members and force reloads.
  const Vec2 p = emitter;
  const std::size_t uavs = static_cast<std::size_t>(num_uavs_);
  const std::size_t aoa = aoa_uavs_.size();
  const auto repeats = static_cast<std::size_t>(repeats_);
  const bool full = end_epoch == epochs_;
  const bool needs_bearings = needs_bearings_;
  // The bearings the pass starts from: the last evaluation's, or for a fold the last relinearization's.
  const CachedBearings origin = full ? cached_ : refolded_;
  const int cached_epochs = origin.end;
  const Source cached_source = p == origin.point                  ? Source::cached
                               : origin.turns < kMaxBearingTurns ? Source::turned
                                                                 : Source::computed;
  const double step_x = p.x() - origin.point.x();
  const double step_y = p.y() - origin.point.y();
  assert(first_epoch == summarized_epochs_ || (p == cached_.point && first_epoch <= cached_epochs));
  if (full) cached_.end = 0;  // until the pass completes
  refolded_.end = std::min(refolded_.end, first_epoch);  // the pass overwrites the rest
  resumable_epochs_ = 0;
  // A UAV's lanes in block_scratch_: value set 0 the bearings, 1 + g group g's
  // raw values; what 0 the value, 1 and 2 its gradient.
  double* const scratch = block_scratch_.data();
  const auto lanes_of = [&](std::size_t set, std::size_t uav, std::size_t what) {
    return scratch + ((set * uavs + uav) * 3 + what) * kLanes;
  };
  const Lanes zero = Lanes::Zero();

  // kPartial: a block with lanes outside [first_epoch, end_epoch), which
  // neither count nor touch the cache.
  constexpr unsigned kAllLanes = (1u << kLanes) - 1;
  const auto pass_block = [&]<bool kPartial>(int block) {
    // The sink's state (a pass's lane sums) as a local of the block: the
    // stores through double pointers below could alias the caller's copy and
    // would force a reload and a store per residual.
    Sink block_sink = sink;
    const auto e0 = static_cast<std::size_t>(block);
    // Bit l: epoch block + l is in the pass.
    unsigned in_pass = kAllLanes;
    if constexpr (kPartial) {
      for (int l = 0; l < kLanes; ++l)
        if (block + l < first_epoch || block + l >= end_epoch) in_pass &= ~(1u << l);
    }
    // Lanes whose bearing takes an atan2: those the cache does not hold.
    const int cached_lanes = std::clamp(cached_epochs - block, 0, kLanes);
    const unsigned uncached = cached_source == Source::computed ? kAllLanes : kAllLanes & ~((1u << cached_lanes) - 1);
    for (std::size_t i = 0; i < uavs; ++i) {
      const Lanes dx = p.x() - Loaded(uav_columns_[2 * i] + e0);
      const Lanes dy = p.y() - Loaded(uav_columns_[2 * i + 1] + e0);
      const Lanes squared = dx * dx + dy * dy;
      // Also for a non-finite emitter: no bearing, no range, no residual.
      if ((positive_lanes(squared) & in_pass) != in_pass) return false;
      if (!needs_bearings) continue;
      double* const cache = bearing_cache_[i] + e0;
      Lanes theta = Loaded(cache);
      unsigned direct = uncached;
      if (cached_source == Source::turned && direct != kAllLanes) {
        const Lanes old_x = dx - step_x, old_y = dy - step_y;
        const Lanes cross = old_x * step_y - old_y * step_x;
        const Lanes dot = old_x * dx + old_y * dy;
        const Lanes t = cross / dot;
        const Lanes t2 = t * t;
        // Back into (−π, π] by wrap_angle_near(): a turn leaves it by far less than π.
        theta = wrapped_near(
            Lanes(theta + t * (1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 * (1.0 / 7.0 - t2 * (1.0 / 9.0)))))));
        // dot > 0 and |cross| < kSeriesLimit · dot, where the series holds.
        direct |= kAllLanes & ~(positive_lanes(dot) & positive_lanes(Lanes(kSeriesLimit * dot - cross.abs())));
      }
      // An atan2 only where some lane of the pass needs one (the latest epoch, as a rule).
      bearing_lanes(dx, dy, direct & in_pass, theta);
      if constexpr (kPartial) {
        for (int l = 0; l < kLanes; ++l)
          if (in_pass & (1u << l)) cache[l] = theta[l];
      } else {
        Stored{cache} = theta;
      }
      Stored(lanes_of(0, i, 0)) = theta;
      if constexpr (kWithJacobian) {
        const auto [gradient_x, gradient_y] = bearing_gradient_of_offset<Lanes>(dx, dy, squared);
        Stored(lanes_of(0, i, 1)) = gradient_x;
        Stored(lanes_of(0, i, 2)) = gradient_y;
      }
    }
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      const DifferenceGroup& group = groups_[g];
      if (group.angle) continue;
      visit_model(group.kind, [&](auto model) {
        for (const int uav : group.uavs) {
          const auto i = static_cast<std::size_t>(uav);
          const double* x = uav_columns_[2 * i] + e0;
          const double* y = uav_columns_[2 * i + 1] + e0;
          double* value = lanes_of(1 + g, i, 0);
          double* gradient_x = lanes_of(1 + g, i, 1);
          double* gradient_y = lanes_of(1 + g, i, 2);
          for (std::size_t l = 0; l < kLanes; ++l) {
            const Vec2 velocity = needs_velocities_ ? Vec2(velocity_columns_[2 * i][e0 + l],
                                                           velocity_columns_[2 * i + 1][e0 + l])
                                                    : Vec2::Zero();
            Vec2 jacobian;
            value[l] = model.template predict<double>(p, Vec2(x[l], y[l]), velocity, parameters_,
                                                      kWithJacobian ? &jacobian : nullptr);
            if constexpr (kWithJacobian) {
              gradient_x[l] = jacobian.x();
              gradient_y[l] = jacobian.y();
            }
          }
        }
      });
    }
    int row = 0;
    const auto emit = [&](Lanes residual, Lanes jx, Lanes jy, Lanes weight) {
      if constexpr (kPartial) {
        for (int l = 0; l < kLanes; ++l) {
          if (in_pass & (1u << l)) continue;
          residual[l] = jx[l] = jy[l] = weight[l] = 0.0;
        }
      }
      block_sink(block, row++, residual, jx, jy, weight);
    };
    for (std::size_t repeat = 0; repeat < repeats; ++repeat) {
      for (std::size_t k = 0; k < aoa; ++k) {
        const auto i = static_cast<std::size_t>(aoa_uavs_[k]);
        const Lanes weight = Loaded(aoa_inverse_variance_[k] + e0);
        const Lanes residual =
            wrapped_near(Lanes(Loaded(aoa_measured_[repeat * aoa + k] + e0) - Loaded(lanes_of(0, i, 0))));
        if constexpr (kWithJacobian) {
          emit(residual, -Loaded(lanes_of(0, i, 1)), -Loaded(lanes_of(0, i, 2)), weight);
        } else {
          emit(residual, zero, zero, weight);
        }
      }
      // The whitened residuals ρ_j = u_j − c_{j−1} s_{j−1} of each kind's M−1
      // differences, of weight ω_j, and their Jacobians by the same recursion.
      for (std::size_t g = 0; g < groups_.size(); ++g) {
        const DifferenceGroup& group = groups_[g];
        const std::size_t set = group.angle ? 0 : 1 + g;
        const std::size_t differences = group.differences();
        const auto reference = static_cast<std::size_t>(group.uavs.front());
        const Lanes reference_value = Loaded(lanes_of(set, reference, 0));
        Lanes sum = zero, sum_x = zero, sum_y = zero;
        for (std::size_t j = 1; j <= differences; ++j) {
          const auto i = static_cast<std::size_t>(group.uavs[j]);
          // For scan φ = θ ± π, so φ_j − φ_0 ≡ θ_j − θ_0 (mod 2π) and wrap() makes them equal.
          const Lanes raw = Loaded(group.measured[repeat * differences + j - 1] + e0) -
                            (Loaded(lanes_of(set, i, 0)) - reference_value);
          const Lanes difference = group.angle ? wrapped_near(raw) : raw;
          const Lanes weight = Loaded(group.whitening[3 * (j - 1)] + e0);
          const Lanes prior = Loaded(group.whitening[3 * (j - 1) + 1] + e0);
          const Lanes q = Loaded(group.whitening[3 * (j - 1) + 2] + e0);
          const Lanes residual = difference - prior * sum;
          sum += q * difference;
          if constexpr (kWithJacobian) {
            const Lanes difference_x = Loaded(lanes_of(set, reference, 1)) - Loaded(lanes_of(set, i, 1));
            const Lanes difference_y = Loaded(lanes_of(set, reference, 2)) - Loaded(lanes_of(set, i, 2));
            emit(residual, difference_x - prior * sum_x, difference_y - prior * sum_y, weight);
            sum_x += q * difference_x;
            sum_y += q * difference_y;
          } else {
            emit(residual, zero, zero, weight);
          }
        }
      }
    }
    sink = block_sink;
    return true;
  };
  for (int block = first_epoch - first_epoch % kLanes; block < end_epoch; block += kLanes) {
    const bool partial = block < first_epoch || block + kLanes > end_epoch;
    if (!(partial ? pass_block.template operator()<true>(block) : pass_block.template operator()<false>(block)))
      return false;
  }
  const int turns = cached_source == Source::cached                        ? origin.turns
                    : cached_source == Source::turned && cached_epochs > 0 ? origin.turns + 1
                                                                           : 0;
  if (full) {
    cached_ = CachedBearings{.point = p, .end = epochs_, .turns = turns};
  } else if (first_epoch == 0) {
    refolded_ = CachedBearings{.point = p, .end = end_epoch, .turns = turns};
  }
  return true;
}

template <bool kWithJacobian>
bool EmitterCost::accumulate_sums(const Vec2& emitter, int first_epoch, int end_epoch, LaneSums& sums) {
  using Lanes = Eigen::Array<double, kLanes, 1>;
  using Loaded = Eigen::Map<const Lanes>;
  struct Sink {
    Lanes h00, h01, h11, g0, g1, squared_norm;
    void operator()(int, int, const Lanes& r, const Lanes& jx, const Lanes& jy, const Lanes& w) {
      const Lanes weighted = w * r;
      if constexpr (kWithJacobian) {
        const Lanes weighted_x = w * jx, weighted_y = w * jy;
        h00 += weighted_x * jx;
        h01 += weighted_x * jy;
        h11 += weighted_y * jy;
        g0 += weighted * jx;
        g1 += weighted * jy;
      }
      squared_norm += weighted * r;
    }
  };
  Sink sink{Loaded(sums.h00.data()), Loaded(sums.h01.data()), Loaded(sums.h11.data()),
            Loaded(sums.g0.data()),  Loaded(sums.g1.data()),  Loaded(sums.squared_norm.data())};
  if (!accumulate<kWithJacobian>(emitter, first_epoch, end_epoch, sink)) return false;
  using Stored = Eigen::Map<Lanes>;
  Stored(sums.h00.data()) = sink.h00;
  Stored(sums.h01.data()) = sink.h01;
  Stored(sums.h11.data()) = sink.h11;
  Stored(sums.g0.data()) = sink.g0;
  Stored(sums.g1.data()) = sink.g1;
  Stored(sums.squared_norm.data()) = sink.squared_norm;
  return true;
}

double EmitterCost::cost(const Vec2& emitter) {
  LaneSums sums;
  if (!accumulate_sums<false>(emitter, summarized_epochs_, epochs_, sums)) {
    return std::numeric_limits<double>::infinity();
  }
  double squared_norm = sums.total().squared_norm;
  if (summarized_epochs_ > 0) {
    NormalEquations summary;
    add_summary(emitter, summary);
    squared_norm += summary.squared_norm;
  }
  return 0.5 * squared_norm;
}

// The warm start evaluates where the previous epoch's last pass ended, with
// the same weights: that pass's lane sums, in epoch order, are the first
// terms of this one's, so only the new epochs are added, to the same bits.
bool EmitterCost::evaluate(const Vec2& emitter, NormalEquations& out) {
  LaneSums sums;
  int first_epoch = summarized_epochs_;
  if (resumable_epochs_ > 0 && emitter == cached_.point) {
    sums = resumable_;
    first_epoch = resumable_epochs_;
  }
  if (!accumulate_sums<true>(emitter, first_epoch, epochs_, sums)) return false;
  resumable_ = sums;
  resumable_epochs_ = epochs_;
  out = sums.total();
  const bool finite = std::isfinite(out.squared_norm);
  if (summarized_epochs_ > 0) add_summary(emitter, out);
  return finite && out.jtj.allFinite();
}

void EmitterCost::residuals(const Vec2& emitter, Eigen::VectorXd& residuals,
                            Eigen::Matrix<double, Eigen::Dynamic, 2>* jacobian) {
  using Lanes = Eigen::Array<double, kLanes, 1>;
  residuals.resize(num_residuals());
  if (jacobian) jacobian->resize(num_residuals(), 2);
  // A struct, not a lambda: accumulate() assigns its sinks.
  struct Sink {
    Eigen::VectorXd* residuals;
    Eigen::Matrix<double, Eigen::Dynamic, 2>* jacobian;
    int epochs, per_epoch;
    void operator()(int block, int row, const Lanes& r, const Lanes& jx, const Lanes& jy, const Lanes& w) {
      for (int l = 0; l < kLanes && block + l < epochs; ++l) {
        const Eigen::Index at = static_cast<Eigen::Index>(block + l) * per_epoch + row;
        const double root_weight = std::sqrt(w[l]);
        (*residuals)[at] = root_weight * r[l];
        if (jacobian) jacobian->row(at) << root_weight * jx[l], root_weight * jy[l];
      }
    }
  } sink{&residuals, jacobian, epochs_, residuals_per_epoch_};
  assert(summarized_epochs_ == 0);
  if (!accumulate<true>(emitter, 0, epochs_, sink)) {
    residuals.setConstant(std::numeric_limits<double>::quiet_NaN());
    if (jacobian) jacobian->setConstant(std::numeric_limits<double>::quiet_NaN());
  }
}

}  // namespace uavgeo
