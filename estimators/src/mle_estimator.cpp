#include "uavgeo/estimators/mle_estimator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <ceres/tiny_solver.h>

#include "uavgeo/core/fim.hpp"
#include "mle_search.hpp"
#include "square_root_problem.hpp"

namespace uavgeo {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Relative change of ½‖r‖² below which a step only shuffles round-off.
constexpr double kCostRoundoff = 1e-13;
// Costs are χ²-like (about half the residual count at the truth); differences
// below this are no evidence of a better minimum, even where the cost is ~0.
constexpr double kCostResolution = 1e-12;

EstimatorStatus status_of(EstimatorTermination termination) {
  switch (termination) {
    case EstimatorTermination::converged:
      return EstimatorStatus::converged;
    case EstimatorTermination::max_reweighting_passes:
      return EstimatorStatus::not_converged;
    case EstimatorTermination::singular_information:
      return EstimatorStatus::singular_geometry;
    case EstimatorTermination::minimum_on_region_edge:
    case EstimatorTermination::no_fixed_point_in_region:
    case EstimatorTermination::no_global_minimizer:
      return EstimatorStatus::solver_failure;
    case EstimatorTermination::insufficient_data:
      return EstimatorStatus::insufficient_data;
    case EstimatorTermination::invalid_input:
      break;
  }
  return EstimatorStatus::invalid_input;
}

bool lower_cost(double cost, double than) { return cost < than - kCostRoundoff * than - kCostResolution; }

// Two minima whose costs differ by less than this (a likelihood ratio below
// e^12.5, that of one residual of 5σ) are not told apart by the data: when
// the measurements are no more than the unknowns, every root of the
// measurement equations fits them exactly (two TDOA hyperbolas cross twice).
constexpr double kAmbiguousCost = 12.5;

bool valid_noise(const RangeNoiseConfig& noise) {
  return noise.sigma_ref > 0.0 && std::isfinite(noise.sigma_ref) && noise.reference_range > 0.0 &&
         std::isfinite(noise.reference_range) && noise.range_exponent >= 0.0 && std::isfinite(noise.range_exponent);
}

void validate_setup(const EstimatorSetup& setup, const MleOptions& options) {
  std::string error;
  if (!options.is_valid(&error)) throw std::invalid_argument("MleOptions: " + error);
  const SensorSuite& sensors = setup.sensors;
  const SensorParameters& parameters = sensors.parameters();
  const SearchRegion& region = setup.search_region;
  if (sensors.num_uavs() == 0) throw std::invalid_argument("EstimatorSetup: no UAVs");
  if (sensors.repeats() < 1) throw std::invalid_argument("EstimatorSetup: repeats must be >= 1");
  if (!(region.xmin < region.xmax && region.ymin < region.ymax) ||
      !Eigen::Vector4d(region.xmin, region.xmax, region.ymin, region.ymax).allFinite())
    throw std::invalid_argument("EstimatorSetup: empty or non-finite search region");
  for (const SensorKind kind : sensors.slots()) {
    if (!valid_noise(parameters.of(kind)))
      throw std::invalid_argument("EstimatorSetup: invalid " + std::string(to_string(kind)) + " noise");
  }
  if (!sensors.valid_parameters())
    throw std::invalid_argument("EstimatorSetup: invalid sensor parameters (beam rate, beam direction or carrier)");
}

}  // namespace

bool MleOptions::is_valid(std::string* error) const {
  const auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(reweighting_tolerance > 0.0 && reweighting_tolerance < 1.0))
    return fail("reweighting_tolerance must be in (0, 1)");
  if (max_reweighting_passes < 1) return fail("max_reweighting_passes must be >= 1");
  if (max_solver_iterations < 1) return fail("max_solver_iterations must be >= 1");
  if (!(step_tolerance > 0.0 && step_tolerance <= reweighting_tolerance))
    return fail("step_tolerance must be in (0, reweighting_tolerance]");
  if (!(warm_start_max_relative_uncertainty > 0.0 && warm_start_max_relative_uncertainty <= 1.0))
    return fail("warm_start_max_relative_uncertainty must be in (0, 1]");
  if (grid_bearings < 4) return fail("grid_bearings must be >= 4");
  if (grid_ranges < 2) return fail("grid_ranges must be >= 2");
  if (!(grid_min_range > 0.0) || !std::isfinite(grid_min_range)) return fail("grid_min_range must be > 0");
  if (grid_max_epochs < 1) return fail("grid_max_epochs must be >= 1");
  if (grid_seeds < 1) return fail("grid_seeds must be >= 1");
  if (max_global_rounds < 1) return fail("max_global_rounds must be >= 1");
  if (incremental_exact_epochs < 1) return fail("incremental_exact_epochs must be >= 1");
  if (!(relinearize_deviations > 0.0 && relinearize_deviations <= 1.0))
    return fail("relinearize_deviations must be in (0, 1]");
  if (!(relinearize_range_fraction > 0.0 && relinearize_range_fraction <= 0.01))
    return fail("relinearize_range_fraction must be in (0, 0.01]");
  if (reserve_epochs < 0) return fail("reserve_epochs must be >= 0");
  return true;
}

MleEstimator::Search::Search(EstimatorSetup setup, MleOptions options)
    : setup_((validate_setup(setup, options), std::move(setup))),
      options_(options),
      cost_(setup_.sensors) {
  cost_.reserve(options_.reserve_epochs);
  const auto grid_size = static_cast<std::size_t>(options_.grid_bearings) * options_.grid_ranges;
  grid_points_.reserve(grid_size);
  grid_in_region_.reserve(grid_size);
  grid_region_points_.reserve(grid_size);
  grid_region_cost_.reserve(grid_size);
  grid_cost_.reserve(grid_size);
  grid_minima_.reserve(grid_size);
  // Grid seeds, the previous candidates and three more (SPEC §5 seeds).
  const auto seeds = 2 * static_cast<std::size_t>(options_.grid_seeds) + 3;
  seeds_.reserve(seeds);
  candidates_.reserve(seeds);
  escaped_.reserve(seeds);
  reset();
}

void MleEstimator::Search::reset() {
  cost_.clear();
  has_estimate_ = false;
  well_conditioned_ = false;
  estimate_ = Vec2::Zero();
  summary_ = MleSummary{};
}

bool MleEstimator::Search::in_region(const Vec2& point) const {
  const SearchRegion& region = setup_.search_region;
  return point.x() >= region.xmin && point.x() <= region.xmax && point.y() >= region.ymin && point.y() <= region.ymax;
}

double MleEstimator::Search::edge_distance(const Vec2& point) const {
  const SearchRegion& region = setup_.search_region;
  return std::min({point.x() - region.xmin, region.xmax - point.x(), point.y() - region.ymin, region.ymax - point.y()});
}

bool MleEstimator::Search::in_reach(const Vec2& point) const {
  const SearchRegion& region = setup_.search_region;
  const double width = region.xmax - region.xmin, height = region.ymax - region.ymin;
  return point.x() >= region.xmin - width && point.x() <= region.xmax + width && point.y() >= region.ymin - height &&
         point.y() <= region.ymax + height;
}

bool MleEstimator::Search::valid_input(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                                       const EpochMeasurementsView& measurements) const {
  const SensorSuite& sensors = setup_.sensors;
  const int uavs = sensors.num_uavs();
  if (static_cast<int>(uav_positions.size()) != uavs || measurements.num_uavs() != uavs ||
      measurements.num_slots() != sensors.num_slots() ||
      measurements.raw().size() != epoch_measurement_size(uavs, sensors.repeats(), sensors.num_slots()))
    return false;
  for (const Vec2& position : uav_positions)
    if (!position.allFinite()) return false;
  if (sensors.needs_velocities()) {
    if (static_cast<int>(uav_velocities.size()) != uavs) return false;
    for (const Vec2& velocity : uav_velocities)
      if (!velocity.allFinite()) return false;
  }
  for (int repeat = 0; repeat < sensors.repeats(); ++repeat) {
    for (int i = 0; i < uavs; ++i) {
      for (int slot = 0; slot < sensors.num_slots(); ++slot) {
        const SensorKind kind = sensors.slots()[static_cast<std::size_t>(slot)];
        if (sensors.layout()[static_cast<std::size_t>(i)].has(kind) &&
            !std::isfinite(measurements.value(repeat, i, slot)))
          return false;
      }
    }
  }
  return true;
}

MleEstimator::Search::Solution MleEstimator::Search::solve(const Vec2& start) {
  Solution solution;
  const double scale = std::max(cost_.mean_range(start), kMinNoiseRange);
  SquareRootProblem problem(cost_, start, scale);
  const NormalEquations* at_start = problem.normal_equations(start);
  if (!at_start) {
    summary_.cost_evaluations += problem.evaluations();
    return solution;
  }
  ceres::TinySolver<SquareRootProblem> solver;
  solver.options.max_num_iterations = options_.max_solver_iterations;
  solver.options.parameter_tolerance = options_.step_tolerance;
  solver.options.gradient_tolerance = 0.0;
  // TinySolver compares the absolute change of ‖r‖² with this.
  solver.options.function_tolerance = kCostRoundoff * at_start->squared_norm;
  Eigen::Vector2d x = SquareRootProblem::start();
  const auto& outcome = solver.Solve(problem, &x);
  summary_.solver_iterations += std::max(outcome.iterations, 0);
  const Vec2 estimate = problem.position(x);
  const NormalEquations* normal = problem.normal_equations(estimate);
  summary_.cost_evaluations += problem.evaluations();
  if (!normal) return solution;
  solution.estimate = estimate;
  solution.normal = *normal;
  solution.cost = 0.5 * normal->squared_norm;
  solution.valid = estimate.allFinite() && std::isfinite(solution.cost);
  return solution;
}

// SPEC §5: weights fixed inside each solve, re-evaluated at its result, until
// the estimate stops moving (a fixed point p* = argmin C(·; w(p*))). Never
// weights that vary with p inside a solve: with σ ∝ d that cost falls as the
// estimate runs away to infinity.
MleEstimator::Search::FixedPoint MleEstimator::Search::reweight(const Vec2& start) {
  FixedPoint fixed_point;
  Vec2 point = start;
  for (int pass = 0; pass < options_.max_reweighting_passes; ++pass) {
    cost_.set_reference(point);
    const Vec2 reference = point;
    fixed_point.solution = solve(point);
    fixed_point.passes = pass + 1;
    // A pass may end outside the region, as long as the reweighting can still
    // bring it back: weights at a farther point move the minimum inwards.
    if (!fixed_point.solution.valid || !in_reach(fixed_point.solution.estimate)) break;
    point = fixed_point.solution.estimate;
    if ((point - reference).norm() < options_.reweighting_tolerance * cost_.mean_range(point)) {
      fixed_point.converged = true;
      break;
    }
  }
  fixed_point.solution.valid = fixed_point.solution.valid && in_region(fixed_point.solution.estimate);
  return fixed_point;
}

// The warm start's first point: one Gauss–Newton step from p̂(k−1) under the
// weights of its fixed point, at which the new epoch was weighed too. That
// evaluation only adds the new epoch to the previous epoch's last pass, and
// the step usually lands on the new fixed point to within the step
// tolerance, so that the reweighting from there confirms it in one pass over
// the epochs; solving under the old weights first took two. Where the step
// cannot be taken or leaves the region, the reweighting starts from p̂(k−1).
Vec2 MleEstimator::Search::predicted_fixed_point() {
  NormalEquations normal;
  ++summary_.cost_evaluations;
  if (!cost_.evaluate(estimate_, normal) || is_singular_fim(normal.jtj)) return estimate_;
  const Vec2 predicted = estimate_ - normal.jtj.inverse() * normal.jtr;
  return predicted.allFinite() && in_region(predicted) ? predicted : estimate_;
}

bool MleEstimator::Search::polish(std::span<const Vec2> seeds) {
  candidates_.clear();
  escaped_.clear();
  bool last_survived = false;
  for (const Vec2& seed : seeds) {
    const Solution solution = solve(seed);
    last_survived = solution.valid && in_region(solution.estimate);
    if (last_survived) {
      candidates_.push_back(solution);
    } else if (solution.valid) {
      escaped_.push_back(seed);
    }
  }
  return last_survived;
}

// The seeding grid: polar about the latest UAV centroid, with geometric range
// spacing, because bearing-like cost surfaces vary with bearing at a rate ∝
// 1/range. The points inside the region form the cost's batch, so that every
// grid of this epoch (one per set of weights) reuses their bearings.
void MleEstimator::Search::build_grid() {
  const Vec2 centre = cost_.latest_centroid();
  const SearchRegion& region = setup_.search_region;
  double farthest = 0.0;
  for (const double x : {region.xmin, region.xmax})
    for (const double y : {region.ymin, region.ymax}) farthest = std::max(farthest, (Vec2(x, y) - centre).norm());
  const double nearest = std::min(options_.grid_min_range, 0.5 * farthest);
  const int bearings = options_.grid_bearings;
  const int ranges = options_.grid_ranges;
  const double growth = std::pow(farthest / nearest, 1.0 / (ranges - 1));
  grid_points_.clear();
  grid_in_region_.clear();
  grid_region_points_.clear();
  for (int b = 0; b < bearings; ++b) {
    const double angle = kTwoPi * b / bearings;
    const Vec2 direction(std::cos(angle), std::sin(angle));
    for (int r = 0; r < ranges; ++r) {
      const Vec2 point = centre + nearest * std::pow(growth, r) * direction;
      if (in_region(point)) {
        grid_in_region_.push_back(static_cast<int>(grid_points_.size()));
        grid_region_points_.push_back(point);
      }
      grid_points_.push_back(point);
    }
  }
  cost_.set_batch(grid_region_points_, options_.grid_max_epochs);
}

// Seeds at the lowest local minima of the grid's cost under the current weights.
void MleEstimator::Search::grid_seeds() {
  const int bearings = options_.grid_bearings;
  const int ranges = options_.grid_ranges;
  grid_region_cost_.resize(grid_region_points_.size());
  cost_.batch_costs(grid_region_cost_);
  summary_.cost_evaluations += static_cast<int>(grid_region_points_.size());
  grid_cost_.assign(grid_points_.size(), kInfinity);
  for (std::size_t k = 0; k < grid_in_region_.size(); ++k)
    grid_cost_[static_cast<std::size_t>(grid_in_region_[k])] = grid_region_cost_[k];
  const auto at = [&](int b, int r) {
    return grid_cost_[static_cast<std::size_t>(b) * ranges + static_cast<std::size_t>(r)];
  };
  const auto lowest = std::ranges::min_element(grid_cost_);
  grid_lowest_ = std::isfinite(*lowest) ? grid_points_[static_cast<std::size_t>(lowest - grid_cost_.begin())]
                                        : cost_.latest_centroid();
  grid_minima_.clear();
  for (int b = 0; b < bearings; ++b) {
    for (int r = 0; r < ranges; ++r) {
      const double c = at(b, r);
      if (!std::isfinite(c)) continue;
      bool minimum = true;
      for (int db = -1; db <= 1 && minimum; ++db) {
        for (int dr = -1; dr <= 1 && minimum; ++dr) {
          const int nr = r + dr;
          if ((db == 0 && dr == 0) || nr < 0 || nr >= ranges) continue;
          minimum = c <= at((b + db + bearings) % bearings, nr);
        }
      }
      if (minimum) grid_minima_.emplace_back(c, b * ranges + r);
    }
  }
  const auto count = std::min(grid_minima_.size(), static_cast<std::size_t>(options_.grid_seeds));
  std::partial_sort(grid_minima_.begin(), grid_minima_.begin() + static_cast<std::ptrdiff_t>(count),
                    grid_minima_.end());
  for (std::size_t m = 0; m < count; ++m)
    seeds_.push_back(grid_points_[static_cast<std::size_t>(grid_minima_[m].second)]);
}

// SPEC §5: the estimate must be the global minimizer of the cost with the
// weights of its own fixed point. Seeds (grid minima, the pseudo-linear AOA
// estimate, the previous estimate) are polished under reference weights and
// the lowest is reweighted to a fixed point p*. Under w(p*) a fresh grid, the
// other candidates and p* itself are polished again: p* stands if none of them
// beats it; otherwise the one that does is reweighted in turn. A candidate
// whose reweighting leaves the region has no fixed point inside it and drops
// out. If no p* survives, there is no estimate — unless the last p* was
// beaten only by polished copies of itself, no farther from it than the
// reweighting resolves (in a long flat valley each solve stops a little
// further along): it then stands, to that resolution, as the global
// minimizer. p* is ambiguous when another candidate, outside p*'s own
// standard deviation, has nearly its cost (kAmbiguousCost). Without an
// estimate, the last p* tells why: beaten by a point from which the descent
// leaves the region (the lowest grid point, or p* itself polished again), the
// minimum inside the region is on its edge; beaten by another minimum inside,
// there was none that stood; no p* at all, no fixed point inside the region.
MleEstimator::Search::FixedPoint MleEstimator::Search::global_search() {
  summary_.global_search = true;
  // Over every epoch exactly, as in exact mode.
  cost_.drop_summary();
  if (has_estimate_) {
    cost_.set_reference(estimate_);
  } else {
    // Any kind's reference range is a range where its noise law is known to
    // apply; the first measured kind's, so that Part I keeps its weights.
    const SensorSuite& sensors = setup_.sensors;
    cost_.set_reference_range(sensors.parameters().of(sensors.slots().front()).reference_range);
  }
  seeds_.clear();
  build_grid();
  grid_seeds();
  if (Vec2 linear; cost_.pseudo_linear_aoa(linear) && in_region(linear)) seeds_.push_back(linear);
  if (has_estimate_ && in_region(estimate_)) seeds_.push_back(estimate_);
  polish(seeds_);

  FixedPoint beaten_by_itself;  // invalid until one is
  EstimatorTermination failure = EstimatorTermination::no_fixed_point_in_region;
  for (int round = 0; round < options_.max_global_rounds; ++round) {
    Vec2 start;
    if (!candidates_.empty()) {
      const auto lowest = std::ranges::min_element(candidates_, {}, &Solution::cost);
      start = lowest->estimate;
      candidates_.erase(lowest);
    } else if (!escaped_.empty()) {
      // Only seeds whose fixed-weight minimum lies beyond the region are left;
      // under weights at their own range it may lie inside.
      start = escaped_.back();
      escaped_.pop_back();
    } else {
      break;
    }
    const FixedPoint fixed_point = reweight(start);
    ++summary_.global_rounds;
    if (!fixed_point.solution.valid) continue;
    beaten_by_itself = FixedPoint{};  // only the last fixed point may stand so
    failure = EstimatorTermination::minimum_on_region_edge;
    seeds_.clear();
    grid_seeds();
    for (const Solution& candidate : candidates_) seeds_.push_back(candidate.estimate);
    seeds_.push_back(fixed_point.solution.estimate);
    if (polish(seeds_)) {
      const double own_cost = candidates_.back().cost;
      // The lowest grid point beats p* too if it is lower, even where
      // polishing from it leaves the region: the minimum inside the region is
      // then on its edge.
      const bool grid_beats = lower_cost(cost_.cost(grid_lowest_), own_cost);
      if (!grid_beats &&
          std::ranges::none_of(candidates_, [&](const Solution& c) { return lower_cost(c.cost, own_cost); })) {
        FixedPoint accepted = fixed_point;
        accepted.ambiguous = ambiguous(accepted);
        return accepted;
      }
      if (!grid_beats) failure = EstimatorTermination::no_global_minimizer;
      const Vec2& own = fixed_point.solution.estimate;
      const double resolution = options_.reweighting_tolerance * cost_.mean_range(own);
      if (!grid_beats && std::ranges::none_of(candidates_, [&](const Solution& c) {
            return lower_cost(c.cost, own_cost) && (c.estimate - own).norm() >= resolution;
          })) {
        beaten_by_itself = fixed_point;
        beaten_by_itself.ambiguous = ambiguous(beaten_by_itself);
      }
      candidates_.pop_back();  // beaten under its own weights: not the global minimizer
    }
  }
  beaten_by_itself.failure = failure;
  return beaten_by_itself;
}

bool MleEstimator::Search::ambiguous(const FixedPoint& fixed_point) const {
  const Solution& own = fixed_point.solution;
  if (is_singular_fim(own.normal.jtj)) return false;  // finish() reports it singular
  const double deviation = std::sqrt(own.normal.jtj.inverse().trace());
  return std::ranges::any_of(candidates_, [&](const Solution& c) {
    return c.cost < own.cost + kAmbiguousCost && (c.estimate - own.estimate).norm() > deviation;
  });
}

EstimateResult MleEstimator::Search::finish(const FixedPoint& fixed_point) {
  summary_.reweighting_passes = fixed_point.passes;
  summary_.relative_uncertainty = kInfinity;
  summary_.on_region_edge = false;
  const Solution& solution = fixed_point.solution;
  if (!solution.valid) {
    well_conditioned_ = false;
    summary_.on_region_edge = fixed_point.failure == EstimatorTermination::minimum_on_region_edge;
    return end_epoch(fixed_point.failure);
  }
  if (is_singular_fim(solution.normal.jtj)) {
    well_conditioned_ = false;
    EstimateResult result = end_epoch(EstimatorTermination::singular_information);
    result.final_cost = solution.cost;
    return result;
  }
  const Vec2& estimate = solution.estimate;
  // JᵀJ at p̂ with the weights at (within tolerance) p̂ is the cumulative FIM
  // at p̂ (SPEC §4), so this is the estimate's own CRLB.
  deviation_ = std::sqrt(solution.normal.jtj.inverse().trace());
  summary_.relative_uncertainty = deviation_ / cost_.mean_range(estimate);
  summary_.on_region_edge = edge_distance(estimate) <= deviation_;
  well_conditioned_ = fixed_point.converged && !fixed_point.ambiguous &&
                      summary_.relative_uncertainty < options_.warm_start_max_relative_uncertainty;
  has_estimate_ = true;
  estimate_ = estimate;
  EstimateResult result =
      end_epoch(fixed_point.converged ? EstimatorTermination::converged : EstimatorTermination::max_reweighting_passes);
  result.estimate = estimate;
  result.final_cost = solution.cost;
  return result;
}

EstimateResult MleEstimator::Search::end_epoch(EstimatorTermination termination) {
  summary_.termination = termination;
  summary_.residuals = cost_.num_residuals();
  summary_.summarized_epochs = cost_.summarized_epochs();
  return EstimateResult{
      .status = status_of(termination), .termination = termination, .iterations = summary_.solver_iterations};
}

bool MleEstimator::Search::near_summary_anchor(const Vec2& point, double deviation) const {
  const double moved = (point - cost_.summary_anchor()).norm();
  return moved <= std::min(options_.relinearize_deviations * deviation,
                           options_.relinearize_range_fraction * cost_.mean_range(point));
}

void MleEstimator::Search::update_summary(const Vec2& at, double deviation) {
  const int end = cost_.num_epochs() - options_.incremental_exact_epochs;
  if (end <= 0) return;
  if (cost_.summarized_epochs() > 0 && !near_summary_anchor(at, deviation)) cost_.drop_summary();
  // A well-conditioned estimate never sits on a UAV position; should one,
  // its epochs simply stay exact.
  static_cast<void>(cost_.summarize(end, at));
}

// The estimate must end near the summary's anchor, whose quadratic is only
// accurate there: when the new epoch moves it farther (early on, one epoch
// moves it by a good part of its deviation), the summary is relinearized at
// the new estimate and the fixed point sought again from there, as iSAM2
// relinearizes the variables whose update exceeded its threshold. Within a
// few rounds the estimate stays; otherwise every epoch is taken exactly.
MleEstimator::Search::FixedPoint MleEstimator::Search::incremental_reweight() {
  constexpr int kMaxRelinearizations = 3;
  Vec2 at = estimate_;
  double deviation = deviation_;
  for (int round = 0; round <= kMaxRelinearizations; ++round) {
    update_summary(at, deviation);
    FixedPoint fixed_point = reweight(round == 0 ? predicted_fixed_point() : at);
    const Solution& solution = fixed_point.solution;
    if (!solution.valid || cost_.summarized_epochs() == 0 || is_singular_fim(solution.normal.jtj)) return fixed_point;
    deviation = std::sqrt(solution.normal.jtj.inverse().trace());
    if (near_summary_anchor(solution.estimate, deviation)) return fixed_point;
    at = solution.estimate;
    cost_.drop_summary();
  }
  return reweight(at);
}

EstimateResult MleEstimator::Search::add_epoch(std::span<const Vec2> uav_positions,
                                               std::span<const Vec2> uav_velocities,
                                               const EpochMeasurementsView& measurements) {
  summary_ = MleSummary{};
  if (!valid_input(uav_positions, uav_velocities, measurements)) return end_epoch(EstimatorTermination::invalid_input);
  cost_.add_epoch(uav_positions, setup_.sensors.needs_velocities() ? uav_velocities : std::span<const Vec2>{}, measurements);
  // Two scalar measurements are the least that can fix a 2-D position.
  if (cost_.num_residuals() < 2) return end_epoch(EstimatorTermination::insufficient_data);

  if (has_estimate_ && well_conditioned_) {
    summary_.warm_start = true;
    // Warm start from a Gauss–Newton step off p̂(k−1) (predicted_fixed_point()).
    const FixedPoint fixed_point =
        setup_.mode == EstimatorMode::incremental ? incremental_reweight() : reweight(predicted_fixed_point());
    if (fixed_point.solution.valid && !is_singular_fim(fixed_point.solution.normal.jtj)) {
      const EstimateResult result = finish(fixed_point);
      if (well_conditioned_) return result;
    }
    well_conditioned_ = false;
  }
  return finish(global_search());
}

MleEstimator::MleEstimator(EstimatorSetup setup, MleOptions options)
    : search_(std::make_unique<Search>(std::move(setup), options)) {}
MleEstimator::MleEstimator(const MleEstimator& other) : search_(std::make_unique<Search>(*other.search_)) {}
MleEstimator::MleEstimator(MleEstimator&& other) noexcept = default;
// Into the buffers this estimator already holds, which then need no allocation.
MleEstimator& MleEstimator::operator=(const MleEstimator& other) {
  if (this == &other) return *this;
  if (search_) {
    *search_ = *other.search_;
  } else {
    search_ = std::make_unique<Search>(*other.search_);
  }
  return *this;
}
MleEstimator& MleEstimator::operator=(MleEstimator&& other) noexcept = default;
MleEstimator::~MleEstimator() = default;

void MleEstimator::reset() { search_->reset(); }

EstimateResult MleEstimator::add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                                       const EpochMeasurementsView& measurements) {
  return search_->add_epoch(uav_positions, uav_velocities, measurements);
}

const MleSummary& MleEstimator::last_summary() const { return search_->summary(); }
const EmitterCost& MleEstimator::cost() const { return search_->cost(); }

}  // namespace uavgeo
