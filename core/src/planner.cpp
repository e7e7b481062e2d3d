#include "uavgeo/core/planner.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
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

Vec2 rotated(const Vec2& v, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

// The signed angle that turns a onto b, in [−π, π].
double angle_from(const Vec2& a, const Vec2& b) { return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)); }

// The UAV of `team` other than `self` nearest to `point` (the team has two at least).
std::size_t nearest_other(std::span<const Vec2> team, std::size_t self, const Vec2& point) {
  std::size_t nearest = self == 0 ? 1 : 0;
  for (std::size_t j = 0; j < team.size(); ++j) {
    if (j != self && (point - team[j]).squaredNorm() < (point - team[nearest]).squaredNorm()) nearest = j;
  }
  return nearest;
}

// The separation search of Planner::step: the turn δ ∈ [lowest, highest]
// (lowest ≤ 0 ≤ highest) of least |δ| for which
// admissible(δ) holds, to the grid's resolution in which side wins and to
// kTurnTolerance within it. Ties go to δ > 0, counter-clockwise.
constexpr double kTurnGrid = kPi / 360.0;  // 0.5°
constexpr double kTurnTolerance = 1e-9;    // rad

template <typename Admissible>
std::optional<double> least_admissible_turn(double lowest, double highest, Admissible admissible) {
  if (admissible(0.0)) return 0.0;
  // Bisects (inadmissible, admissible] toward the admissible end.
  const auto refine = [&](double blocked, double open) {
    while (std::abs(open - blocked) > kTurnTolerance) {
      const double middle = 0.5 * (blocked + open);
      (admissible(middle) ? open : blocked) = middle;
    }
    return open;
  };
  const double widest = std::max(-lowest, highest);
  for (int k = 1; (k - 1) * kTurnGrid < widest; ++k) {
    std::optional<double> best;
    for (const double sign : {1.0, -1.0}) {
      const double bound = sign > 0.0 ? highest : lowest;
      const double inner = sign * (k - 1) * kTurnGrid;
      if (std::abs(inner) >= std::abs(bound)) continue;  // this side's window is spent
      const double outer = sign * std::min(k * kTurnGrid, std::abs(bound));
      if (!admissible(outer)) continue;
      const double turn = refine(inner, outer);
      if (!best || std::abs(turn) < std::abs(*best)) best = turn;
    }
    if (best) return best;
  }
  return std::nullopt;
}

// The turn on the grid of the whole circle whose landing lies farthest from
// the nearest other UAV: where no turn is admissible, the least bad one.
template <typename Clearance>
double widest_clearance_turn(Clearance clearance) {
  double best_turn = 0.0;
  double best = clearance(0.0);
  for (int k = 1; k * kTurnGrid <= kPi; ++k) {
    for (const double turn : {k * kTurnGrid, -k * kTurnGrid}) {
      const double here = clearance(turn);
      if (here > best) {
        best = here;
        best_turn = turn;
      }
    }
  }
  return best_turn;
}

}  // namespace

PlannerOptions PlannerOptions::from_config(const MissionConfig& config) {
  return PlannerOptions{.step_length = config.platform.speed * config.platform.update_interval,
                        .min_range = config.planner.min_range,
                        .max_turn = deg_to_rad(config.platform.max_turn_deg),
                        .min_separation = config.planner.min_separation,
                        .kind = config.planner.kind,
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
  assert(options_.max_turn >= 0.0 && options_.max_turn <= kPi && options_.min_separation >= 0.0);
  assert(options_.kind != PlannerKind::orbit || options_.min_range > 0.0);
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

std::vector<Planner::Command> Planner::commands(std::span<const Vec2> uav_positions, std::span<const Vec2> headings,
                                                std::span<const Vec2> uav_velocities, const Vec2& emitter_estimate,
                                                double beta, const Mat2& prior_fim) const {
  std::vector<Command> commands(uav_positions.size());
  if (options_.kind == PlannerKind::orbit) {
    for (std::size_t i = 0; i < uav_positions.size(); ++i) commands[i] = orbit_command(uav_positions[i], emitter_estimate);
    return commands;
  }
  std::vector<Vec2> gradient_blocks(uav_positions.size(), Vec2::Zero());
  gradient(uav_positions, uav_velocities, emitter_estimate, beta, prior_fim, gradient_blocks);
  for (std::size_t i = 0; i < uav_positions.size(); ++i) {
    // Eq. (13) with M(k) normalizing every UAV's step to step_length (ascent:
    // J_c is maximized).
    const Vec2& g = gradient_blocks[i];
    const bool usable = g.allFinite() && !g.isZero(0.0);
    commands[i] = {usable ? Vec2(g.normalized()) : headings[i], options_.step_length};
  }
  return commands;
}

// Within half a step of the circle counts as on it: a UAV just outside would
// otherwise spend a step flying the last metres in.
Planner::Command Planner::orbit_command(const Vec2& uav, const Vec2& emitter_estimate) const {
  const double step = options_.step_length;
  const double radius = options_.min_range;
  const Vec2 offset = uav - emitter_estimate;
  const double range = offset.norm();
  if (range > radius + 0.5 * step) return {-offset / range, step};
  // One step of arc, at most half a turn when the circle is smaller than a step.
  const Vec2 radial = range > 0.0 ? Vec2(offset / range) : Vec2::UnitX();
  const Vec2 target = emitter_estimate + radius * rotated(radial, std::min(step / radius, kPi));
  const Vec2 chord = target - uav;
  const double length = chord.norm();
  if (length == 0.0) return {Vec2::Zero(), step};
  return {chord / length, std::min(length, step)};
}

Vec2 Planner::landing(const Vec2& from, const Vec2& direction, double length, const Vec2* estimate,
                      std::uint8_t& flags) const {
  Vec2 next = from + length * direction;
  if (estimate == nullptr) return next;
  // Eq. (17). A UAV that lands exactly on the estimate goes back the way it
  // came; one that sat on it and held leaves along +x.
  const Vec2 offset = next - *estimate;
  const double range = offset.norm();
  if (range < options_.min_range) {
    const Vec2 fallback = from - *estimate;
    const Vec2 radial = range > 0.0              ? Vec2(offset / range)
                        : !fallback.isZero(0.0) ? Vec2(fallback.normalized())
                                                : Vec2::UnitX();
    next = *estimate + options_.min_range * radial;
    flags |= kFlagMinRange;
  }
  return next;
}

bool Planner::separated(std::span<const Vec2> team, std::size_t self, const Vec2& point) const {
  const double limit = options_.min_separation * options_.min_separation;
  for (std::size_t j = 0; j < team.size(); ++j) {
    if (j != self && (point - team[j]).squaredNorm() < limit) return false;
  }
  return true;
}

Vec2 Planner::place(std::span<const Vec2> team, std::size_t self, const Vec2& heading, Command command,
                    const Vec2* estimate, std::uint8_t& flags) const {
  const Vec2 from = team[self];
  // A UAV that has not moved yet may take any first heading (SPEC §14).
  const bool turn_limited = options_.max_turn < kPi && !heading.isZero(0.0);
  if (turn_limited && !command.direction.isZero(0.0)) {
    const double turn = angle_from(heading, command.direction);
    if (std::abs(turn) > options_.max_turn) {
      command.direction = rotated(heading, std::copysign(options_.max_turn, turn));
      flags |= kFlagTurnLimit;
    }
  }
  std::uint8_t landing_flags = 0;
  const Vec2 free = landing(from, command.direction, command.length, estimate, landing_flags);
  if (options_.min_separation == 0.0 || separated(team, self, free)) {
    flags |= landing_flags;
    return free;
  }

  flags |= kFlagSeparation;
  Vec2 base = command.direction;
  if (base.isZero(0.0)) {
    // A holding UAV in the way: it leaves away from the nearest other UAV.
    const Vec2 away = free - team[nearest_other(team, self, free)];
    base = away.isZero(0.0) ? Vec2::UnitX() : Vec2(away.normalized());
  }
  const auto landing_at = [&](double turn, std::uint8_t& bits) {
    return landing(from, rotated(base, turn), command.length, estimate, bits);
  };
  const auto admissible = [&](double turn) {
    std::uint8_t ignored = 0;
    return separated(team, self, landing_at(turn, ignored));
  };
  std::optional<double> turn;
  if (turn_limited) {
    const double offset = angle_from(heading, base);
    turn = least_admissible_turn(-options_.max_turn - offset, options_.max_turn - offset, admissible);
  }
  if (!turn) {
    if (turn_limited) flags |= kFlagRelaxed;
    turn = least_admissible_turn(-kPi, kPi, admissible);
  }
  if (!turn) {
    flags |= kFlagRelaxed;
    turn = widest_clearance_turn([&](double t) {
      std::uint8_t ignored = 0;
      const Vec2 point = landing_at(t, ignored);
      return (point - team[nearest_other(team, self, point)]).norm();
    });
  }
  return landing_at(*turn, flags);
}

void Planner::fly(std::span<Vec2> uav_positions, std::span<Vec2> headings, std::span<const Command> commands,
                  const Vec2* estimate, std::span<std::uint8_t> flags) const {
  assert(headings.size() == uav_positions.size() && flags.size() == uav_positions.size());
  for (std::size_t i = 0; i < uav_positions.size(); ++i) {
    const Vec2 previous = uav_positions[i];
    flags[i] = 0;
    const Vec2 next = place(uav_positions, i, headings[i], commands[i], estimate, flags[i]);
    // A planned step's heading is the direction it moved, projection
    // included; a coasting UAV flies straight on, so its heading changes only
    // where the separation turned it. A UAV pushed straight back to where it
    // was (a radial step from the d_min circle) moves by rounding only and
    // keeps its heading.
    const Vec2 moved = next - previous;
    const bool turned = estimate != nullptr || flags[i] != 0;
    if (turned && moved.norm() > 1e-9 * options_.step_length) headings[i] = moved.normalized();
    uav_positions[i] = next;
  }
}

void Planner::step(std::span<Vec2> uav_positions, std::span<Vec2> headings, std::span<const Vec2> uav_velocities,
                   const Vec2& emitter_estimate, double beta, const Mat2& prior_fim,
                   std::span<std::uint8_t> flags) const {
  fly(uav_positions, headings, commands(uav_positions, headings, uav_velocities, emitter_estimate, beta, prior_fim),
      &emitter_estimate, flags);
}

void Planner::coast(std::span<Vec2> uav_positions, std::span<Vec2> headings, std::span<std::uint8_t> flags) const {
  std::vector<Command> straight_on(uav_positions.size());
  for (std::size_t i = 0; i < headings.size(); ++i) straight_on[i] = {headings[i], options_.step_length};
  fly(uav_positions, headings, straight_on, nullptr, flags);
}

}  // namespace uavgeo
