// The weighted nonlinear least-squares cost of the MLE (paper eqs. 6–7,
// SPEC §5, §13) over every stored epoch, with the range-dependent noise
// weights held fixed at a reference point:
//
//   C(p) = ½ Σ_epochs Σ_repeats ( Σ_aoa (wrap(θ̃_i − θ_i(p)) / σ_aoa,i)²  +  Σ_kinds ‖L⁻¹ u(p)‖² ),
//   u_j(p) = z̃_0j − (h_j(p) − h_0(p)),   L Lᵀ = Σ_kind,
//
// for every difference kind (scan, TDOA, FDOA) with h_i its model's raw
// value (sensors/<kind>.hpp; for scan the bearing, and u_j wrapped), the σ
// σ(d_i(reference)) (SPEC §3.1, range clamped at 1 km) and Σ_kind the
// difference covariance of the epoch's M UAVs of that kind. Each epoch's
// measurements are appended once; one pass over them yields the cost, the
// gradient and the Gauss–Newton matrix JᵀJ from the models' Jacobians.
//
// Incremental mode (SPEC §18): the epochs before summarized_epochs() enter
// through the sum of their Gauss–Newton quadratics instead, each linearized at
// the point and with the weights it was folded at; set_reference() then
// reweighs only the epochs kept exactly.
//
// Optimization layer: a pass runs over the epochs kLanes at a time, every
// per-epoch value stored as a column contiguous over the epochs (structure
// of arrays), so that the residuals and Jacobians of kLanes epochs are
// computed at once as Eigen arrays (SIMD) and summed in per-lane partial
// sums. The angle kinds (AOA, scan) share one bearing per UAV, which the pass
// keeps cached and turns incrementally between iterates, taking the bearing
// models' batched form (core's sensors/bearing_lanes.hpp: their Jacobian's
// formula, SLEEF's vectorized atan2) where it must compute one, as the
// seeding grid does in batches; the other kinds' models are evaluated per epoch.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {

// Gauss–Newton data of one evaluation; J is ∂r/∂p in 1/m.
struct NormalEquations {
  Mat2 jtj = Mat2::Zero();    // JᵀJ, 1/m²
  Vec2 jtr = Vec2::Zero();    // Jᵀr, 1/m
  double squared_norm = 0.0;  // ‖r‖² = 2 C(p)
};

// C(p) and its derivatives over the epochs of one emitter's phase.
class EmitterCost {
 public:
  explicit EmitterCost(const SensorSuite& sensors);

  // Drops every epoch; keeps the buffers, so that the next phase allocates nothing.
  void clear();
  void reserve(int epochs);

  // Appends one epoch, weighted at the current reference. Preconditions (the
  // estimator checks them): uav_positions has one finite entry per UAV,
  // uav_velocities too when a kind reads them (else it may be empty), the
  // view has `repeats` repeats and a finite value for every sensor of the layout.
  void add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                 const EpochMeasurementsView& measurements);

  // Fixes the noise weights of every epoch kept exactly at σ(d_i(reference)).
  void set_reference(const Vec2& reference);
  // Fixes every weight at σ(range) (all UAVs at the same range), for when no
  // estimate exists yet: at a short baseline every UAV is at nearly the same
  // range from a far emitter, so this barely changes the shape of the cost.
  void set_reference_range(double range);

  // Folds epochs [summarized_epochs(), end) into the summary, linearized at
  // `at` with their current weights: from then on they cost O(1) per
  // evaluation. False (nothing folded) when `at` sits on a UAV position.
  bool summarize(int end, const Vec2& at);
  // Every epoch exact again, weighed at the current reference.
  void drop_summary();
  int summarized_epochs() const { return summarized_epochs_; }
  // The point the summary is expanded about: its first fold's.
  const Vec2& summary_anchor() const { return summary_anchor_; }

  int num_epochs() const { return epochs_; }
  // N_aoa + Σ_kinds (M_kind − 1) per epoch and repeat: the scalar
  // measurements that carry information about p.
  int num_residuals() const { return epochs_ * residuals_per_epoch_; }
  std::span<const Vec2> epoch_positions(int epoch) const;
  // "Range" of SPEC §5: mean distance from p to the UAVs of the latest epoch.
  double mean_range(const Vec2& emitter) const;
  Vec2 latest_centroid() const;

  // Evaluations keep the bearings θ_i(p) of their pass: at the same point
  // again (after set_reference(), say) they are reused, and at a nearby point
  // (the next solver iterate) turned by the small angle between the two,
  // either way without atan2. Hence evaluations are not const.

  // ½‖r(p)‖²; +∞ at a UAV position, where a bearing is undefined.
  double cost(const Vec2& emitter);

  // The seeding grid's stand-in for the cost at many points at once: cost()
  // over at most max_epochs epochs evenly spaced back from the latest, scaled
  // to all of them (a subset of epochs spanning the same geometry already
  // shows the cost's shape). set_batch() fixes the points and takes their
  // bearings from the sampled epochs, vectorized and in single precision
  // (within 1e-6 rad, see grid_bearings()); batch_costs() then weighs
  // them under the current weights, as often as the weights change, without
  // trigonometry. The batch lasts until the next add_epoch() or clear().
  // max_epochs >= 1; without a summary.
  void set_batch(std::span<const Vec2> points, int max_epochs);
  // One sampled cost per point of the batch, in its order; +∞ at a UAV position.
  void batch_costs(std::span<double> costs);

  // Cost, gradient and JᵀJ at p in one pass; false (and `out` unspecified) at
  // a UAV position.
  bool evaluate(const Vec2& emitter, NormalEquations& out);

  // Every residual and, if jacobian is not null, ∂r/∂p (N × 2), in the order
  // epoch, repeat, AOA UAVs, then each difference kind's differences in list
  // order; NaN at a UAV position. Without a summary.
  // For tests and diagnostics.
  void residuals(const Vec2& emitter, Eigen::VectorXd& residuals, Eigen::Matrix<double, Eigen::Dynamic, 2>* jacobian);

  // Closed-form pseudo-linear (orthogonal-vector, Stansfield) estimate from the
  // AOA measurements alone: minimizes Σ w_i (n_iᵀ(p − r_i))², n_i ⟂ θ̃_i, whose
  // terms are d_i sin(θ_i − θ̃_i) ≈ d_i e_i, so w_i = 1/(σ_i d_i)² with the
  // distances of the reference (1 when weights are uniform). False without two
  // independent bearings. Without a summary.
  bool pseudo_linear_aoa(Vec2& estimate) const;

 private:
  // Epochs per SIMD block of a pass.
  static constexpr int kLanes = 4;

  // Per-epoch values in columns, each contiguous over the epochs and padded
  // to whole blocks of kLanes, so that a pass loads kLanes epochs of a column
  // at once. Growing past the capacity moves every column (amortized O(1)).
  class EpochColumns {
   public:
    // Drops every value.
    void set_columns(std::size_t columns);
    void reserve(std::size_t epochs);
    // Room for `epochs` (rounded up to whole blocks); the values stored stay.
    void resize(std::size_t epochs);
    void clear() { size_ = 0; }  // keeps the buffer
    double* operator[](std::size_t column) { return data_.data() + column * capacity_; }
    const double* operator[](std::size_t column) const { return data_.data() + column * capacity_; }

   private:
    void relayout(std::size_t capacity);
    std::vector<double> data_;
    std::size_t columns_ = 0;
    std::size_t capacity_ = 0;  // a multiple of kLanes
    std::size_t size_ = 0;      // epochs in use, rounded up to whole blocks
  };

  // The differences of one difference kind against its first UAV (SPEC §3.3, §13).
  struct DifferenceGroup {
    SensorKind kind;
    bool angle;                // scan: the values are bearings, differences are wrapped
    int slot;                  // in the epoch's measurements
    std::vector<int> uavs;     // the first is the reference
    RangeNoise noise;          // σ(d) of the raw value's noise, in the model's noise unit
    double scale_squared;      // (noise_scale)²: the raw value's variance is this · σ(d)²
    EpochColumns measured;     // [repeat · (M−1) + j − 1] z̃_0j
    // [3(j − 1) + {0, 1, 2}] {ω_j, c_{j−1}, q_j} of the whitening recursion (see .cpp).
    EpochColumns whitening;
    std::size_t differences() const { return uavs.size() - 1; }
  };

  // The partial sums of a pass, one per lane (epoch mod kLanes): a pass
  // resumed at a later epoch adds to them in the same order as a whole pass,
  // so that both give the same bits.
  struct LaneSums {
    std::array<double, kLanes> h00{}, h01{}, h11{}, g0{}, g1{}, squared_norm{};
    NormalEquations total() const;
  };

  // Weighs epochs [first, end) at the current reference, one UAV (or
  // difference) at a time over the epochs, for each noise law.
  void weigh_epochs(int first, int end);
  // ranges_to(uav)[epoch]: the squared distance the weights are taken at.
  template <RangeNoise::Law kLaw, typename Ranges>
  void weigh_aoa(int first, int end, const Ranges& ranges_to);
  template <RangeNoise::Law kLaw, typename Ranges>
  void weigh_differences(DifferenceGroup& group, int first, int end, const Ranges& ranges_to);
  // Over epochs [first_epoch, end_epoch), kLanes at a time; see the .cpp.
  template <bool kWithJacobian, typename Sink>
  bool accumulate(const Vec2& emitter, int first_epoch, int end_epoch, Sink& sink);
  // The sums of accumulate() over [first_epoch, end_epoch), added to `sums`.
  template <bool kWithJacobian>
  bool accumulate_sums(const Vec2& emitter, int first_epoch, int end_epoch, LaneSums& sums);
  // Adds the summary's quadratic at p to `out`.
  void add_summary(const Vec2& emitter, NormalEquations& out) const;

  std::vector<int> aoa_uavs_;  // indices of the AOA UAVs, in order
  std::vector<DifferenceGroup> groups_;  // the difference kinds measured, in list order
  SensorParameters parameters_;
  bool needs_bearings_;  // some angle kind is measured
  bool needs_velocities_;  // some kind's model reads the velocities
  int num_uavs_;
  int repeats_;
  int residuals_per_epoch_;
  RangeNoise aoa_noise_;

  int epochs_ = 0;
  std::vector<Vec2> positions_;        // [epoch][uav], for the grid and the centroid
  EpochColumns uav_columns_;           // [2 uav] x, [2 uav + 1] y of the positions
  EpochColumns velocity_columns_;      // the same of the velocities, when some kind reads them
  EpochColumns aoa_measured_;          // [repeat · N_aoa + aoa uav] θ̃
  EpochColumns aoa_inverse_variance_;  // [aoa uav] the weight 1/σ_aoa² at the reference, rad⁻²
  EpochColumns range_squared_;         // [uav] squared distance the weights were taken at (scratch)
  std::vector<double> common_variance_scratch_;  // [epoch] c_j of the whitening recursion
  bool reference_is_point_ = false;
  Vec2 reference_ = Vec2::Zero();
  double reference_range_ = 0.0;

  // The summary: ‖r‖² ≈ s + 2gᵀΔ + ΔᵀHΔ over the summarized epochs, with
  // Δ = p − summary_anchor_, held as {H, g, s} (zero without a summary).
  int summarized_epochs_ = 0;
  NormalEquations summary_;
  Vec2 summary_anchor_ = Vec2::Zero();

  // Bearings θ_i, [uav][epoch], held in bearing_cache_ for a run of epochs
  // ending at `end`: at `point`, where the last `turns` passes in a row
  // turned them instead of taking their atan2.
  struct CachedBearings {
    Vec2 point = Vec2::Zero();
    int end = 0;
    int turns = 0;
  };
  static constexpr int kMaxBearingTurns = 64;
  EpochColumns bearing_cache_;
  // Those of the last evaluation, for epochs [summarized_epochs_, cached_.end).
  CachedBearings cached_;
  // Those of the last fold of every epoch (a relinearization), for epochs
  // [0, refolded_.end): summarized since, so no exact pass overwrote them.
  CachedBearings refolded_;
  // One block's values per UAV of a pass, kLanes each: the bearings and their
  // gradients, then per non-angle group the raw values and their gradients.
  std::vector<double> block_scratch_;
  // The lane sums of the last evaluate() over epochs [summarized_epochs_,
  // resumable_epochs_), at cached_.point with the current weights (0: none).
  LaneSums resumable_;
  int resumable_epochs_ = 0;

  // The batch of set_batch(): its points' coordinates (padded to whole
  // blocks of the four-lane atan2), the epochs sampled, their bearings
  // [sampled epoch][uav][point] and the non-angle groups' raw values
  // [group][sampled epoch][uav][point], the cost scale, and +∞ at points that
  // sit on a sampled UAV position (0 elsewhere).
  std::vector<double> batch_x_;
  std::vector<double> batch_y_;
  std::size_t batch_points_ = 0;
  std::vector<int> batch_epochs_;
  std::vector<double> batch_bearings_;
  std::vector<double> batch_values_;
  double batch_scale_ = 1.0;
  std::vector<double> batch_blocked_;
  std::vector<double> batch_difference_sum_;  // scratch: the whitening sum s_{j−1} per point
};

}  // namespace uavgeo
