#include "uavgeo/core/planner.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <unsupported/Eigen/AutoDiff>

#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/information_criterion.hpp"

namespace uavgeo {
namespace {

// The gradient of eq. (14), under any criterion (information_criterion.hpp),
// is taken by forward-mode automatic differentiation through the same FIM
// kernels the CRLB uses (fim.hpp), with one UAV's two coordinates seeded per
// pass: N_U passes of O(N_U) work each, trivial for a team of a few UAVs. The
// derivative vector is a fixed-size 2-vector, so a pass allocates nothing (a
// dynamic one would allocate at every operation). Differentiating by hand
// would repeat the AOA sum, the scan Schur complement, the range-dependent
// weights of every UAV and each criterion's function of Φ in a second place
// that must be kept in step with them.
using Dual = Eigen::AutoDiffScalar<Eigen::Vector2d>;

constexpr double kNegativeInfinity = -std::numeric_limits<double>::infinity();

// log(1 − e^{−x}) for x ≥ 0 without cancellation at either end (Mächler,
// "Accurately computing log(1 − exp(−|a|))", 2012): expm1 for x near 0, where
// 1 − e^{−x} ≈ x (a UAV 1 m from a threat), log1p for large x, where the
// factor of eq. (16) is 1 − tiny.
double log_one_minus_exp_neg(double x) {
  return x < std::numbers::ln2 ? std::log(-std::expm1(-x)) : std::log1p(-std::exp(-x));
}

}  // namespace

PlannerOptions PlannerOptions::from_config(const MissionConfig& config) {
  return PlannerOptions{.step_length = config.platform.speed * config.platform.update_interval,
                        .min_range = config.planner.min_range,
                        .threats = config.threats,
                        .criterion = config.planner.criterion,
                        .gradient = config.planner.gradient};
}

double beta_at(const PlannerConfig& planner, int waypoint_in_phase, int phase_waypoints) {
  assert(waypoint_in_phase >= 0 && phase_waypoints >= 1);
  const int ramp = planner.beta_ramp_waypoints.value_or(phase_waypoints);
  assert(ramp >= 1);
  if (waypoint_in_phase >= ramp - 1) return planner.beta_max;  // also ramp = 1: no ramp at all
  return planner.beta_max * static_cast<double>(waypoint_in_phase) / static_cast<double>(ramp - 1);
}

Planner::Planner(SensorSuite sensors, PlannerOptions options)
    : sensors_(std::move(sensors)), options_(std::move(options)) {
  assert(sensors_.num_uavs() >= 1 && sensors_.repeats() >= 1);
  assert(options_.step_length > 0.0 && options_.min_range >= 0.0 && options_.finite_difference_step > 0.0);
}

template <typename T>
T Planner::log_information_term(std::span<const Vec2T<T>> uav_positions, std::span<const Vec2> uav_velocities,
                                const Vec2& emitter_estimate, const Mat2& prior_fim) const {
  // Each UAV's noise weight is evaluated at its candidate range inside
  // epoch_fim, so the dual carries its derivative too.
  const Mat2T<T> fim = prior_fim.cast<T>() +
                       epoch_fim<T>(emitter_estimate.cast<T>(), uav_positions, uav_velocities, sensors_);
  return log_information(options_.criterion, fim);
}

// Derived by hand rather than with the dual numbers: both terms are one line,
// and a dual that carries a zero derivative through √0 or 1/expm1(0) turns it
// into NaN, so a UAV sitting on a threat would poison every other UAV's block.
double Planner::range_and_threat_terms(std::span<const Vec2> uav_positions, const Vec2& emitter_estimate,
                                       double beta, std::span<Vec2> gradient_out) const {
  // Eq. (15): log Σ_i d_i^β as a log-sum-exp of β log d_i, shifted by its
  // largest term, since d^β overflows a double once β log10 d > 308.
  const auto log_range_power = [&](const Vec2& uav) {
    return 0.5 * beta * std::log((uav - emitter_estimate).squaredNorm());
  };
  double shift = kNegativeInfinity;
  for (const Vec2& uav : uav_positions) shift = std::max(shift, log_range_power(uav));
  double power_sum = 0.0;
  for (const Vec2& uav : uav_positions) power_sum += std::exp(log_range_power(uav) - shift);
  double value = -(shift + std::log(power_sum));

  // Eq. (16): Σ_t Σ_i log(1 − exp(−x_it)), x_it = ‖s_i − c_t‖/κ_t.
  for (const ThreatConfig& threat : options_.threats) {
    for (const Vec2& uav : uav_positions) value += log_one_minus_exp_neg((uav - threat.position).norm() / threat.kappa);
  }
  if (gradient_out.empty()) return value;

  for (std::size_t i = 0; i < uav_positions.size(); ++i) {
    const Vec2 from_estimate = uav_positions[i] - emitter_estimate;
    // ∂/∂s_i of −LSE: −β · (d_i^β / Σ d^β) · (s_i − p̂)/d_i².
    const double share = std::exp(log_range_power(uav_positions[i]) - shift) / power_sum;
    gradient_out[i] -= (beta * share / from_estimate.squaredNorm()) * from_estimate;
    for (const ThreatConfig& threat : options_.threats) {
      // d/dx log(1 − e^{−x}) = 1/expm1(x); 0 once expm1 overflows far away.
      const Vec2 from_threat = uav_positions[i] - threat.position;
      const double distance = from_threat.norm();
      gradient_out[i] += (1.0 / (threat.kappa * std::expm1(distance / threat.kappa) * distance)) * from_threat;
    }
  }
  return value;
}

double Planner::log_objective(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                              const Vec2& emitter_estimate, double beta, const Mat2& prior_fim) const {
  assert(static_cast<int>(uav_positions.size()) == sensors_.num_uavs());
  return log_information_term<double>(uav_positions, uav_velocities, emitter_estimate, prior_fim) +
         range_and_threat_terms(uav_positions, emitter_estimate, beta, {});
}

void Planner::gradient(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                       const Vec2& emitter_estimate, double beta, const Mat2& prior_fim,
                       std::span<Vec2> gradient_out) const {
  assert(static_cast<int>(uav_positions.size()) == sensors_.num_uavs() && gradient_out.size() == uav_positions.size());
  if (options_.gradient == GradientMethod::analytic) {
    analytic_gradient(uav_positions, uav_velocities, emitter_estimate, beta, prior_fim, gradient_out);
  } else {
    finite_difference_gradient(uav_positions, uav_velocities, emitter_estimate, beta, prior_fim, gradient_out);
  }
}

void Planner::analytic_gradient(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                                const Vec2& emitter_estimate, double beta, const Mat2& prior_fim,
                                std::span<Vec2> gradient_out) const {
  std::vector<Vec2T<Dual>> dual_positions(uav_positions.size());
  for (std::size_t j = 0; j < uav_positions.size(); ++j) dual_positions[j] = uav_positions[j].cast<Dual>();
  for (std::size_t i = 0; i < uav_positions.size(); ++i) {
    const Vec2& uav = uav_positions[i];
    dual_positions[i] = Vec2T<Dual>(Dual(uav.x(), 2, 0), Dual(uav.y(), 2, 1));
    gradient_out[i] =
        log_information_term<Dual>(dual_positions, uav_velocities, emitter_estimate, prior_fim).derivatives();
    dual_positions[i] = uav.cast<Dual>();
  }
  range_and_threat_terms(uav_positions, emitter_estimate, beta, gradient_out);
}

// The paper's first-order (forward) differences [7], one coordinate at a time.
void Planner::finite_difference_gradient(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                                         const Vec2& emitter_estimate, double beta, const Mat2& prior_fim,
                                         std::span<Vec2> gradient_out) const {
  const double h = options_.finite_difference_step;
  const double base = log_objective(uav_positions, uav_velocities, emitter_estimate, beta, prior_fim);
  std::vector<Vec2> shifted(uav_positions.begin(), uav_positions.end());
  for (std::size_t i = 0; i < shifted.size(); ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      const double original = shifted[i][axis];
      shifted[i][axis] = original + h;
      gradient_out[i][axis] = (log_objective(shifted, uav_velocities, emitter_estimate, beta, prior_fim) - base) / h;
      shifted[i][axis] = original;
    }
  }
}

PlannerStepResult Planner::step(std::span<Vec2> uav_positions, std::span<Vec2> headings,
                                std::span<const Vec2> uav_velocities, const Vec2& emitter_estimate, double beta,
                                const Mat2& prior_fim, std::span<std::uint8_t> projected) const {
  assert(headings.size() == uav_positions.size() && projected.size() == uav_positions.size());
  std::vector<Vec2> gradient_blocks(uav_positions.size(), Vec2::Zero());
  gradient(uav_positions, uav_velocities, emitter_estimate, beta, prior_fim, gradient_blocks);

  PlannerStepResult result;
  for (std::size_t i = 0; i < uav_positions.size(); ++i) {
    const Vec2 previous = uav_positions[i];
    const Vec2& g = gradient_blocks[i];
    // Eq. (13) with M(k) normalizing every UAV's step to step_length (ascent:
    // J_c is maximized).
    const bool usable = g.allFinite() && !g.isZero(0.0);
    const Vec2 direction = usable ? Vec2(g.normalized()) : headings[i];
    Vec2 next = previous + options_.step_length * direction;

    // Eq. (17). A UAV that lands exactly on the estimate goes back the way it
    // came; one that sat on it and held leaves along +x.
    projected[i] = 0;
    const Vec2 offset = next - emitter_estimate;
    const double range = offset.norm();
    if (range < options_.min_range) {
      const Vec2 fallback = previous - emitter_estimate;
      const Vec2 radial = range > 0.0              ? Vec2(offset / range)
                          : !fallback.isZero(0.0) ? Vec2(fallback.normalized())
                                                  : Vec2::UnitX();
      next = emitter_estimate + options_.min_range * radial;
      projected[i] = 1;
      ++result.uavs_projected;
    }

    // The heading is the direction of the last move, projection included. A
    // UAV pushed straight back to where it was (a radial step from the d_min
    // circle) moves by rounding only and keeps its heading.
    const Vec2 moved = next - previous;
    if (moved.norm() > 1e-9 * options_.step_length) headings[i] = moved.normalized();
    uav_positions[i] = next;
  }
  return result;
}

void Planner::coast(std::span<Vec2> uav_positions, std::span<const Vec2> headings) const {
  assert(uav_positions.size() == headings.size());
  for (std::size_t i = 0; i < uav_positions.size(); ++i) uav_positions[i] += options_.step_length * headings[i];
}

}  // namespace uavgeo
