// The maximum-likelihood emitter estimator of SPEC §5 (paper eqs. 6–7): the
// global minimizer, inside the search region, of the weighted least-squares
// cost of every epoch so far, with the range-dependent noise weights at the
// fixed point of the reweighting. Solved with ceres::TinySolver.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/estimators/emitter_cost.hpp"

namespace uavgeo {

struct MleOptions {
  // The reweighting stops once the estimate moves less than this fraction of
  // its range between passes (SPEC §5). (0, 1).
  double reweighting_tolerance = 1e-6;
  // "A few passes": after this many the estimate is returned as not_converged. >= 1.
  int max_reweighting_passes = 8;
  // Levenberg–Marquardt iterations per solve with fixed weights. >= 1.
  int max_solver_iterations = 100;
  // A solve stops when its next step is shorter than this fraction of the
  // range: a tenth of reweighting_tolerance, so that every pass ends at the
  // minimizer of its fixed-weight cost to well within what the reweighting
  // resolves. (0, reweighting_tolerance].
  double step_tolerance = 1e-7;

  // The estimate is "well conditioned" once sqrt(trace CRLB(p̂))/range, with
  // the CRLB of all epochs so far at p̂, is below this: the cost is then close
  // to quadratic over the whole uncertainty region and the next epoch
  // warm-starts from p̂(k−1). Until then every epoch seeds from the global
  // search. An estimate the global search found ambiguous (another minimum of
  // nearly its cost, as at either crossing of two TDOA hyperbolas) is never
  // well conditioned, whatever its CRLB. (0, 1].
  double warm_start_max_relative_uncertainty = 0.05;
  // Seeding grid: polar about the centroid of the latest UAV positions,
  // grid_bearings uniform bearings × grid_ranges ranges spaced geometrically
  // from grid_min_range (m) to the farthest corner of the search region, so
  // that its resolution follows the bearing-like shape of the cost. >= 4, >= 2, > 0.
  int grid_bearings = 48;
  int grid_ranges = 16;
  double grid_min_range = 1000.0;
  // The grid evaluates the cost of at most this many epochs, evenly spaced
  // back from the latest (EmitterCost::set_batch); seeds are polished on all
  // of them. >= 1.
  int grid_max_epochs = 8;
  // How many of the lowest local minima of the grid are polished by a local
  // solve. >= 1.
  int grid_seeds = 6;
  // Fixed points tried per epoch by the global search, each checked against
  // a fresh grid under its own weights. >= 1.
  int max_global_rounds = 3;

  // Incremental mode (SPEC §18): once the estimate is well conditioned, every
  // epoch but the last incremental_exact_epochs is summarized by its
  // Gauss–Newton quadratic about the estimate when it was folded. >= 1.
  int incremental_exact_epochs = 32;
  // The summary is rebuilt about the estimate (relinearized, as iSAM2 does
  // once a variable's update exceeds its threshold) whenever the estimate
  // lies farther from the summary's anchor than either bound: this many of
  // its standard deviations sqrt(trace CRLB), which bounds the error of the
  // dropped curvature of the Jacobians (∝ Δ²/range), or this fraction of its
  // range, which bounds that of the weights frozen at the fold and of the
  // dropped second derivatives of the residuals (∝ Δ/range, relative to the
  // deviation). (0, 1] and (0, 0.01].
  double relinearize_deviations = 0.2;
  double relinearize_range_fraction = 2e-4;

  // Epochs whose buffers are reserved up front (more grow geometrically). >= 0.
  int reserve_epochs = 256;

  // True when every field is in range; otherwise false and, if `error` is not
  // null, the first offending field.
  bool is_valid(std::string* error) const;
};

// What the last add_epoch() did, for tests and diagnostics.
struct MleEpochInfo {
  bool global_search = false;         // seeded from the grid (not warm-started)
  int reweighting_passes = 0;         // passes of the accepted fixed point
  int cost_evaluations = 0;           // passes over the residuals, grid included
  double relative_uncertainty = 0.0;  // sqrt(trace CRLB(p̂))/range; +∞ without an estimate
};

// One estimator per trial and thread, in the setup's mode (SPEC §18). It
// keeps every epoch since reset() and the buffers for them: add_epoch() appends that epoch's residual data and,
// once the estimate is well conditioned, reweights from one Gauss–Newton
// step off p̂(k−1) without allocating anything; before that, every epoch runs the global
// search. Statuses: insufficient_data below two scalar measurements;
// singular_geometry when the FIM at the fixed point is singular (collinear
// bearings); solver_failure when no fixed point inside the region is the
// global minimizer of its own cost (bearings meeting beyond the region, say);
// not_converged after max_reweighting_passes; invalid_input for a malformed
// epoch, which is not stored. Copyable, so that a benchmark can snapshot it.
class MleEstimator final : public EmitterEstimator {
 public:
  // Throws std::invalid_argument for an invalid setup or options (a
  // programming error: both come from a validated configuration).
  explicit MleEstimator(EstimatorSetup setup, MleOptions options = {});

  void reset() override;
  EstimateResult add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                           const EpochMeasurementsView& measurements) override;

  const MleEpochInfo& last_epoch_info() const { return info_; }
  // The cost with the weights of the last solve (those of the estimate's
  // fixed point after a converged epoch).
  const EmitterCost& cost() const { return cost_; }

 private:
  struct Solution {
    Vec2 estimate = Vec2::Zero();
    double cost = 0.0;
    NormalEquations normal;  // at `estimate`, with the weights of the solve
    bool valid = false;
  };
  struct FixedPoint {
    Solution solution;
    int passes = 0;
    bool converged = false;
    // The global search saw another minimum, distinct from this one, that the
    // data do not yet tell apart from it (see global_search()): the estimate
    // is then not well conditioned, whatever its CRLB.
    bool ambiguous = false;
  };

  bool valid_input(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                   const EpochMeasurementsView& measurements) const;
  bool in_region(const Vec2& point) const;
  // Within the region widened by its own size on every side.
  bool in_reach(const Vec2& point) const;
  Solution solve(const Vec2& start);
  // The fixed point of the reweighting from `start`, whose weights its first pass takes.
  FixedPoint reweight(const Vec2& start);
  // Where the warm start's reweighting begins (see the .cpp).
  Vec2 predicted_fixed_point();
  FixedPoint global_search();
  // Whether candidates_ hold a minimum distinct from `fixed_point` whose cost
  // under the same weights is within kAmbiguousCost of its own.
  bool ambiguous(const FixedPoint& fixed_point) const;
  // Replaces candidates_ by the local minima from `seeds` inside the region
  // (escaped_ by the seeds whose minimum lies outside); true when the last
  // seed's survived (it is then candidates_.back()).
  bool polish(std::span<const Vec2> seeds);
  // Lays the grid of this epoch; grid_seeds() adds the seeds of its cost
  // under the current weights.
  void build_grid();
  void grid_seeds();
  EstimateResult finish(const FixedPoint& fixed_point);
  // Incremental mode's warm start: reweight() from p̂(k−1) with the epochs
  // older than the exact window summarized, ending near the summary's anchor.
  FixedPoint incremental_reweight();
  // Folds the epochs older than the exact window into the cost's summary at
  // `at`, relinearizing it there first unless `at` is near its anchor.
  void update_summary(const Vec2& at, double deviation);
  // Within MleOptions' relinearization tolerance of the anchor, for a point
  // of standard deviation `deviation` (m).
  bool near_summary_anchor(const Vec2& point, double deviation) const;

  EstimatorSetup setup_;
  MleOptions options_;
  EmitterCost cost_;

  bool has_estimate_ = false;  // estimate_ holds the last valid estimate since reset()
  Vec2 estimate_ = Vec2::Zero();
  bool well_conditioned_ = false;  // the next epoch may warm-start from estimate_
  double deviation_ = 0.0;  // sqrt(trace CRLB(estimate_)), m
  MleEpochInfo info_;
  int iterations_ = 0;  // solver iterations of the epoch in hand

  // Global-search scratch, kept to allocate nothing once warm.
  std::vector<Vec2> grid_points_;         // [bearing][range]
  std::vector<int> grid_in_region_;       // indices of the points inside the region
  std::vector<Vec2> grid_region_points_;  // those points, the cost's batch
  std::vector<double> grid_region_cost_;
  std::vector<double> grid_cost_;  // [bearing][range], +∞ outside the region
  std::vector<std::pair<double, int>> grid_minima_;  // (cost, grid index)
  Vec2 grid_lowest_ = Vec2::Zero();                  // the grid's lowest point
  std::vector<Vec2> seeds_;
  std::vector<Solution> candidates_;
  std::vector<Vec2> escaped_;  // seeds whose polished minimum left the region
};

}  // namespace uavgeo
