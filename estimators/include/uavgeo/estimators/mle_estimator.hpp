// The maximum-likelihood emitter estimator of SPEC §5 (paper eqs. 6–7): the
// global minimizer, inside the search region, of the weighted least-squares
// cost of every epoch so far, with the range-dependent noise weights at the
// fixed point of the reweighting. Solved with ceres::TinySolver.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "uavgeo/core/enum_names.hpp"
#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"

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

// What the last add_epoch() did (Ceres' Solver::Summary): why it ended, what
// it took, and where the estimate lies against the search region.
struct MleSummary {
  EstimatorTermination termination = EstimatorTermination::insufficient_data;
  // Where the search region bounds the answer: the minimum of the cost inside
  // it lies on its edge (minimum_on_region_edge), or the estimate lies within
  // its own standard deviation sqrt(trace CRLB(p̂)) of the edge, so that the
  // region, not the data, cuts off part of its uncertainty.
  bool on_region_edge = false;
  bool warm_start = false;     // tried from p̂(k−1) (it may have fallen back on the global search)
  bool global_search = false;  // seeded from the grid
  int global_rounds = 0;       // fixed points the global search reweighted to
  int reweighting_passes = 0;  // passes of the accepted fixed point
  int solver_iterations = 0;   // Levenberg–Marquardt iterations over every solve of the epoch
  int cost_evaluations = 0;    // passes over the residuals, grid included
  int residuals = 0;           // scalar residuals of every epoch since reset()
  int summarized_epochs = 0;   // epochs entering through their quadratic (incremental mode)
  double relative_uncertainty = std::numeric_limits<double>::infinity();  // sqrt(trace CRLB(p̂))/range
};

// The estimator's cost (estimators/src/emitter_cost.hpp), internal to the
// library: its tests read it through MleEstimator::cost().
class EmitterCost;

// One estimator per trial and thread, in the setup's mode (SPEC §18). It
// keeps every epoch since reset() and the buffers for them: add_epoch() appends that epoch's residual data and,
// once the estimate is well conditioned, reweights from one Gauss–Newton
// step off p̂(k−1) without allocating anything; before that, every epoch runs the global
// search. Statuses: insufficient_data below two scalar measurements;
// singular_geometry when the FIM at the fixed point is singular (collinear
// bearings); solver_failure when no fixed point inside the region is the
// global minimizer of its own cost (bearings meeting beyond the region, say),
// of which the result's termination tells the three ways apart;
// not_converged after max_reweighting_passes; invalid_input for a malformed
// epoch, which is not stored. Copyable, so that a benchmark can snapshot it;
// a moved-from estimator may only be assigned to or destroyed.
class MleEstimator final : public EmitterEstimator {
 public:
  // Throws std::invalid_argument for an invalid setup or options (a
  // programming error: both come from a validated configuration).
  explicit MleEstimator(EstimatorSetup setup, MleOptions options = {});
  MleEstimator(const MleEstimator& other);
  MleEstimator(MleEstimator&& other) noexcept;
  MleEstimator& operator=(const MleEstimator& other);
  MleEstimator& operator=(MleEstimator&& other) noexcept;
  ~MleEstimator() override;

  void reset() override;
  EstimateResult add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                           const EpochMeasurementsView& measurements) override;

  const MleSummary& last_summary() const;
  // The cost with the weights of the last solve (those of the estimate's
  // fixed point after a converged epoch).
  const EmitterCost& cost() const;

 private:
  class Search;  // the state and steps of SPEC §5's search (estimators/src/mle_search.hpp)
  std::unique_ptr<Search> search_;
};

}  // namespace uavgeo
