// What MleEstimator keeps between epochs and the steps of SPEC §5's search,
// behind its public header so that the cost (emitter_cost.hpp) stays inside
// the library.
#pragma once

#include <span>
#include <utility>
#include <vector>

#include "emitter_cost.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {

class MleEstimator::Search {
 public:
  Search(EstimatorSetup setup, MleOptions options);

  void reset();
  EstimateResult add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                           const EpochMeasurementsView& measurements);
  const MleSummary& summary() const { return summary_; }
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
    // Why there is none when !solution.valid.
    EstimatorTermination failure = EstimatorTermination::no_fixed_point_in_region;
  };

  bool valid_input(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                   const EpochMeasurementsView& measurements) const;
  bool in_region(const Vec2& point) const;
  // Within the region widened by its own size on every side.
  bool in_reach(const Vec2& point) const;
  // The distance from a point inside the region to its nearest edge.
  double edge_distance(const Vec2& point) const;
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
  // Records why the epoch ended and what it left, for its result and summary_.
  EstimateResult end_epoch(EstimatorTermination termination);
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
  MleSummary summary_;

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
