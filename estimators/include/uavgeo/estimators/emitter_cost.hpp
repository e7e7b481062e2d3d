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
// Optimization layer: the angle kinds (AOA, scan) share one bearing per UAV,
// which the pass keeps cached and turns incrementally between iterates, and
// the seeding grid takes in batches with a vectorized atan2; the other kinds
// evaluate their models directly.
#pragma once

#include <cmath>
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

  bool has_reference_point() const { return reference_is_point_; }
  const Vec2& reference_point() const { return reference_; }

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
  // bearings from the sampled epochs, vectorized; batch_costs() then weighs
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
  // The differences of one difference kind against its first UAV (SPEC §3.3, §13).
  struct DifferenceGroup {
    SensorKind kind;
    bool angle;                // scan: the values are bearings, differences are wrapped
    int slot;                  // in the epoch's measurements
    std::vector<int> uavs;     // the first is the reference
    RangeNoise noise;          // σ(d) of the raw value's noise, in the model's noise unit
    double scale_squared;      // (noise_scale)²: the raw value's variance is this · σ(d)²
    std::vector<double> measured;   // [epoch][repeat][j = 1…M−1] z̃_0j
    // [epoch][j = 1…M−1] {a_j, b_j, q_j} of the whitening recursion (see .cpp).
    std::vector<double> whitening;
    std::size_t differences() const { return uavs.size() - 1; }
  };

  // Weighs epochs [first, end) at the current reference, one UAV (or
  // difference) at a time over the epochs, for each noise law.
  void weigh_epochs(int first, int end);
  // range_squared(epoch, uav): the squared distance the weights are taken at.
  template <RangeNoise::Law kLaw, typename Ranges>
  void weigh_aoa(int first, int end, const Ranges& range_squared);
  template <RangeNoise::Law kLaw, typename Ranges>
  void weigh_differences(DifferenceGroup& group, int first, int end, const Ranges& range_squared);
  // Over epochs [first_epoch, end_epoch).
  template <bool kWithJacobian, typename Sink>
  bool accumulate(const Vec2& emitter, int first_epoch, int end_epoch, Sink& sink);
  // Adds the summary's quadratic at p to `out`.
  void add_summary(const Vec2& emitter, NormalEquations& out) const;
  // The raw values (and Jacobians) of the non-angle kinds at p for one epoch,
  // into the group's rows of value_scratch_ and gradient_scratch_.
  template <bool kWithJacobian>
  void predict_epoch(const Vec2& p, std::size_t epoch);

  std::vector<int> aoa_uavs_;  // indices of the AOA UAVs, in order
  std::vector<DifferenceGroup> groups_;  // the difference kinds measured, in list order
  SensorParameters parameters_;
  bool needs_bearings_;  // some angle kind is measured
  int num_uavs_;
  int repeats_;
  int residuals_per_epoch_;
  RangeNoise aoa_noise_;

  int epochs_ = 0;
  std::vector<Vec2> positions_;        // [epoch][uav]
  std::vector<Vec2> velocities_;       // [epoch][uav], zero when no kind reads them
  std::vector<double> aoa_measured_;   // [epoch][repeat][aoa uav] θ̃
  std::vector<double> aoa_weight_;     // [epoch][aoa uav] 1/σ_aoa at the reference, rad⁻¹
  std::vector<double> common_variance_scratch_;  // [epoch] c_j of the whitening recursion
  bool reference_is_point_ = false;
  Vec2 reference_ = Vec2::Zero();
  double reference_range_ = 0.0;

  // The summary: ‖r‖² ≈ s + 2gᵀΔ + ΔᵀHΔ over the summarized epochs, with
  // Δ = p − summary_anchor_, held as {H, g, s} (zero without a summary).
  int summarized_epochs_ = 0;
  NormalEquations summary_;
  Vec2 summary_anchor_ = Vec2::Zero();

  // Bearings θ_i of the last evaluation, [epoch][uav], valid for epochs
  // [summarized_epochs_, cached_epochs_) at cached_point_; cached_turns_ of the last passes
  // updated them incrementally instead of by atan2.
  static constexpr int kMaxBearingTurns = 64;
  std::vector<double> bearing_cache_;
  Vec2 cached_point_ = Vec2::Zero();
  int cached_epochs_ = 0;
  int cached_turns_ = 0;
  // ∂h_i/∂p of the epoch in hand, per value row: row 0 the bearings, then
  // one row per group; each row [uav] x, then [uav] y.
  std::vector<double> gradient_scratch_;
  std::vector<double> value_scratch_;  // [group][uav] h_i(p) of the non-angle groups
  // The sums of the last evaluate() over epochs [summarized_epochs_,
  // resumable_epochs_), at cached_point_ with the current weights (0: none).
  NormalEquations resumable_;
  int resumable_epochs_ = 0;

  // The batch of set_batch(): its points' coordinates (padded to an even
  // count for the two-lane atan2), the epochs sampled, their bearings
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
