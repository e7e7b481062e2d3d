// The waypoint update of SPEC §6 (paper eqs. 12–17): every UAV steps a fixed
// distance along its block of the gradient of log J_c at the emitter estimate,
// then is projected out of the d_min circle about the estimate. What J_T of
// eq. (14) measures of the FIM is the criterion of SPEC §14
// (information_criterion.hpp).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {

struct PlannerOptions {
  double step_length = 900.0;  // speed × update_interval, m, > 0
  double min_range = 5000.0;   // d_min of eq. (17), m, >= 0
  std::vector<ThreatConfig> threats;
  PlannerCriterion criterion = PlannerCriterion::d_optimal;
  GradientMethod gradient = GradientMethod::analytic;
  // Forward-difference step for GradientMethod::finite_difference, m, > 0.
  // Its relative error is about step / (2 ℓ), ℓ the smallest length the
  // objective varies over (range to the estimate, distance to a threat).
  double finite_difference_step = 1.0;

  static PlannerOptions from_config(const MissionConfig& config);
};

// β at waypoint `waypoint_in_phase` (0-based) of a phase with
// `phase_waypoints` epochs: linear from 0 to beta_max at waypoint
// ramp − 1 (ramp = beta_ramp_waypoints, default phase_waypoints), then flat;
// ramp = 1 gives beta_max from the first waypoint.
double beta_at(const PlannerConfig& planner, int waypoint_in_phase, int phase_waypoints);

struct PlannerStepResult {
  int uavs_projected = 0;  // how many UAVs eq. (17) moved onto the d_min circle
};

class Planner {
 public:
  // The suite's repeats (measurements_per_waypoint) count in the next epoch's FIM.
  Planner(SensorSuite sensors, PlannerOptions options);

  // log J_c(s) of eqs. (14)–(16) at the emitter estimate:
  //   log J_T(prior_fim + Φ_inst(estimate; s)) − log Σ_i ‖s_i − estimate‖^β
  //   + Σ_t Σ_i log(1 − exp(−‖s_i − c_t‖/κ_t)),
  // each UAV's noise weight taken at its candidate range ‖s_i − estimate‖,
  // and its velocity (FDOA) held at uav_velocities[i] (SPEC §13; empty when
  // no sensor reads velocities).
  // prior_fim is zero for planner.fim = instantaneous and the cumulative FIM
  // at the estimate of the phase's past epochs for planner.fim = cumulative.
  // log J_T is the criterion's (log det for d_optimal, log det − log trace
  // for a_optimal). −∞ where the FIM is singular (det ≤ 0) or a UAV sits on
  // a threat.
  double log_objective(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                       const Vec2& emitter_estimate, double beta, const Mat2& prior_fim) const;

  // ∂ log J_c / ∂ s_i for every UAV, by the configured method. Where log J_c
  // is −∞ the affected blocks are non-finite: all of them for a singular FIM;
  // only UAV i's when UAV i sits on a threat (analytic; finite differences
  // lose every block there).
  void gradient(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                const Vec2& emitter_estimate, double beta, const Mat2& prior_fim, std::span<Vec2> gradient_out) const;

  // One waypoint update (eq. 13, then eq. 17) in place. UAV i moves
  // step_length along g_i/‖g_i‖; a zero or non-finite g_i moves it along
  // headings[i] instead, and a UAV whose heading is still zero holds. Every
  // UAV then closer than min_range to the estimate is projected radially onto
  // the d_min circle (projected[i] = 1, else 0). headings[i] becomes the unit
  // direction from UAV i's old to its new position — the direction of its
  // last move, projection included — and is left unchanged by a UAV that did
  // not move.
  PlannerStepResult step(std::span<Vec2> uav_positions, std::span<Vec2> headings,
                         std::span<const Vec2> uav_velocities, const Vec2& emitter_estimate, double beta,
                         const Mat2& prior_fim, std::span<std::uint8_t> projected) const;

  // While no estimate exists every UAV keeps its heading (SPEC §6): it moves
  // step_length along headings[i], or holds while that is zero.
  void coast(std::span<Vec2> uav_positions, std::span<const Vec2> headings) const;

  const PlannerOptions& options() const { return options_; }

 private:
  // Eq. (14), log J_T(prior_fim + Φ_inst(estimate; s)) of the criterion, on
  // double for the value and on a forward-mode dual number for its gradient.
  template <typename T>
  T log_information_term(std::span<const Vec2T<T>> uav_positions, std::span<const Vec2> uav_velocities,
                         const Vec2& emitter_estimate, const Mat2& prior_fim) const;
  // Eqs. (15)–(16), the terms of log J_c outside the FIM; adds their
  // gradient to gradient_out unless it is empty.
  double range_and_threat_terms(std::span<const Vec2> uav_positions, const Vec2& emitter_estimate, double beta,
                                std::span<Vec2> gradient_out) const;
  void analytic_gradient(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                         const Vec2& emitter_estimate, double beta, const Mat2& prior_fim,
                         std::span<Vec2> gradient_out) const;
  void finite_difference_gradient(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                                  const Vec2& emitter_estimate, double beta, const Mat2& prior_fim,
                                  std::span<Vec2> gradient_out) const;

  SensorSuite sensors_;
  PlannerOptions options_;
};

}  // namespace uavgeo
