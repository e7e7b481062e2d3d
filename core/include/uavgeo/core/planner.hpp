// The waypoint update of SPEC §6 (paper eqs. 12–17): every UAV steps a fixed
// distance along its block of the gradient of log J_c at the emitter estimate,
// then is projected out of the d_min circle about the estimate. What J_T of
// eq. (14) measures of the FIM is the criterion of SPEC §14
// (information_criterion.hpp); the turn limit, the separation and the orbit
// baseline are SPEC §14's too.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {

struct PlannerOptions {
  double step_length = 900.0;  // speed × update_interval, m, > 0
  double min_range = 5000.0;   // d_min of eq. (17), m, >= 0
  double max_turn = kPi;       // the most a heading turns per update, rad, in [0, π]; π is no limit
  double min_separation = 0.0;  // m, >= 0; 0 is off
  PlannerKind kind = PlannerKind::gradient;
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

// The bits of /trials/projected (SPEC §14): what shaped UAV i's move when
// planning from epoch k. Bits 1, 2 and 4 are SPEC §14's; 8 is uavgeo's.
enum PlannerFlag : std::uint8_t {
  kFlagMinRange = 1,    // eq. (17) moved it onto the d_min circle
  kFlagSeparation = 2,  // planner.min_separation turned its heading
  kFlagTurnLimit = 4,   // platform.max_turn_deg turned the criterion's direction
  kFlagRelaxed = 8,     // no heading met every hard constraint, so the rule of step() gave one up
};

struct PlannerFlagInfo {
  PlannerFlag flag;
  std::string_view name;     // for the file's flag_meanings attribute
  std::string_view meaning;  // for its description
};
inline constexpr std::array<PlannerFlagInfo, 4> kPlannerFlags{{
    {kFlagMinRange, "min_range", "eq. (17) moved the UAV onto the d_min circle"},
    {kFlagSeparation, "separation", "planner.min_separation turned its heading"},
    {kFlagTurnLimit, "turn_limit", "platform.max_turn_deg turned the criterion's direction"},
    {kFlagRelaxed, "relaxed",
     "no heading met every hard constraint: the turn limit, then the separation, was given up"},
}};
// Every bit some flag uses.
inline constexpr std::uint8_t kPlannerFlagMask = kFlagMinRange | kFlagSeparation | kFlagTurnLimit | kFlagRelaxed;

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

  // One waypoint update in place. Each UAV i takes a commanded direction:
  //   gradient: g_i/‖g_i‖ (eq. 13, ascent); a zero or non-finite g_i gives
  //     headings[i] instead, and a UAV whose heading is still zero holds;
  //   orbit: straight at the estimate while farther than d_min + step/2 from
  //     it, else along the chord to the point one step of arc further
  //     counter-clockwise on the d_min circle.
  // Then, UAV by UAV in index order (a UAV yields to those before it):
  //  1. turn limit: a direction more than max_turn from a non-zero
  //     headings[i] is rotated toward it until exactly max_turn away (flag 4);
  //  2. the move is step_length along the direction, then eq. (17): a UAV
  //     closer than min_range to the estimate is projected radially onto the
  //     d_min circle (flag 1). So d_min always holds, and a projected move may
  //     turn further than max_turn: only free moves keep the limit;
  //  3. separation: if that position is within min_separation of another
  //     UAV — at its new position if placed before, else where it is now, so
  //     that no UAV crowds one that has yet to move — the direction turns,
  //     within the turn limit, by the least angle (0.5° grid, then bisection
  //     to 1e-9 rad; ties turn counter-clockwise) for which it is not
  //     (flag 2). A holding UAV in the way searches from the direction away
  //     from the nearest other UAV.
  // When no direction in the turn limit keeps the separation, the turn limit
  // is given up (any direction); when none at all does, the separation is,
  // for the direction that leaves the nearest other UAV farthest (flag 8
  // with 2). Pairs are checked at both placements, so the separation holds
  // between the new positions of every pair unless flag 8 says otherwise. flags[i] gets the bits of what shaped UAV i's move (0: the free
  // step). headings[i] becomes the unit direction of the move actually made,
  // projection included, and is left unchanged by a UAV that did not move.
  void step(std::span<Vec2> uav_positions, std::span<Vec2> headings, std::span<const Vec2> uav_velocities,
            const Vec2& emitter_estimate, double beta, const Mat2& prior_fim, std::span<std::uint8_t> flags) const;

  // While no estimate exists every UAV keeps its heading (SPEC §6): it moves
  // step_length along headings[i], or holds while that is zero, under the
  // separation of step() (there is no d_min circle without an estimate, and
  // a straight move turns nothing).
  void coast(std::span<Vec2> uav_positions, std::span<Vec2> headings, std::span<std::uint8_t> flags) const;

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

  // Where UAV i is sent and how far: what step() constrains.
  struct Command {
    Vec2 direction;  // unit, or zero to hold
    double length;   // m
  };
  std::vector<Command> commands(std::span<const Vec2> uav_positions, std::span<const Vec2> headings,
                                std::span<const Vec2> uav_velocities, const Vec2& emitter_estimate, double beta,
                                const Mat2& prior_fim) const;
  Command orbit_command(const Vec2& uav, const Vec2& emitter_estimate) const;
  // Steps 1–3 of step() for UAV `self` of `team`, which holds the new
  // positions of the UAVs before it and the current ones of the rest: its
  // new position and flags. estimate is null while coasting.
  Vec2 place(std::span<const Vec2> team, std::size_t self, const Vec2& heading, Command command,
             const Vec2* estimate, std::uint8_t& flags) const;
  // `length` along `direction` from `from`, then eq. (17) about *estimate
  // (flag 1 in `flags`).
  Vec2 landing(const Vec2& from, const Vec2& direction, double length, const Vec2* estimate,
               std::uint8_t& flags) const;
  // Whether `point` is min_separation from every UAV of `team` but `self`.
  bool separated(std::span<const Vec2> team, std::size_t self, const Vec2& point) const;
  // Places every UAV in index order (step() and coast()).
  void fly(std::span<Vec2> uav_positions, std::span<Vec2> headings, std::span<const Command> commands,
           const Vec2* estimate, std::span<std::uint8_t> flags) const;

  SensorSuite sensors_;
  PlannerOptions options_;
};

}  // namespace uavgeo
