#include "uavgeo/core/mission.hpp"

#include <algorithm>
#include <cassert>
#include <limits>
#include <stdexcept>

namespace uavgeo {

EpochSchedule EpochSchedule::from_config(const MissionConfig& config) {
  EpochSchedule schedule;
  const auto epochs = static_cast<std::size_t>(config.total_epochs());
  schedule.phase.reserve(epochs);
  schedule.time.reserve(epochs);
  schedule.beta.reserve(epochs);
  schedule.waypoint_in_phase.reserve(epochs);
  for (std::size_t e = 0; e < config.emitters.size(); ++e) {
    const int waypoints = config.emitters[e].waypoints;
    for (int w = 0; w < waypoints; ++w) {
      schedule.time.push_back(static_cast<double>(schedule.phase.size()) * config.platform.update_interval);
      schedule.phase.push_back(static_cast<std::int32_t>(e));
      schedule.beta.push_back(beta_at(config.planner, w, waypoints));
      schedule.waypoint_in_phase.push_back(w);
    }
  }
  return schedule;
}

std::vector<Vec2> replay_velocities(const MissionConfig& config, const TrialRecord& record) {
  const auto uavs = static_cast<std::size_t>(record.num_uavs);
  const double step_length = PlannerOptions::from_config(config).step_length;
  std::vector<Vec2> velocities(static_cast<std::size_t>(record.num_epochs) * uavs);
  for (int k = 0; k < record.num_epochs; ++k) {
    for (std::size_t i = 0; i < uavs; ++i) {
      const auto at = static_cast<std::size_t>(k) * uavs + i;
      const int uav = static_cast<int>(i);
      velocities[at] = k == 0 ? initial_velocity(config.uavs[i], config.platform.speed)
                              : next_velocity(velocities[at - uavs], record.position(k - 1, uav),
                                              record.position(k, uav), config.platform.speed, step_length);
    }
  }
  return velocities;
}

MissionRunner::MissionRunner(const MissionConfig& config, EmitterEstimator& estimator)
    : config_(config),
      estimator_(estimator),
      schedule_(EpochSchedule::from_config(config)),
      simulator_(SensorSuite::from_config(config)),
      planner_(simulator_.suite(), PlannerOptions::from_config(config)) {}

Mat2 MissionRunner::cumulative_fim_at(const Vec2& point, const TrialRecord& record, int phase_first_epoch,
                                      int epoch) const {
  Mat2 fim = Mat2::Zero();
  const auto uavs = static_cast<std::size_t>(record.num_uavs);
  for (int j = phase_first_epoch; j <= epoch; ++j) {
    const std::span<const Vec2> positions(&record.position(j, 0), uavs);
    const std::span<const Vec2> velocities(velocity_history_.data() + static_cast<std::size_t>(j) * uavs, uavs);
    fim += epoch_fim(point, positions, velocities, simulator_.suite());
  }
  return fim;
}

namespace {

// An epoch's FIM changes by about 2|Δp|/d relatively when the point moves
// by Δp at range d, so the folded epochs' information is within a few 1e-4
// of its value at p̂(k). The window, the incremental estimator's
// (estimators/mle_estimator.hpp), keeps the newest epochs exact: with 4
// the deviation doubles (2.7e-4 on fig7a) and nothing is faster, as the
// cost is in the refolds.
constexpr int kFoldedFimWindow = 32;
constexpr double kFoldedFimTolerance = 1e-4;

}  // namespace

Mat2 MissionRunner::folded_fim_at_estimate(PhaseEstimation& phase, const TrialRecord& record, int epoch) const {
  const Vec2& point = phase.estimate;
  const int window_start = std::max(phase.first_epoch, epoch - kFoldedFimWindow + 1);
  double range = std::numeric_limits<double>::infinity();
  for (int i = 0; i < record.num_uavs; ++i) range = std::min(range, (record.position(epoch, i) - point).norm());
  const bool moved = !((phase.anchor - point).norm() <= kFoldedFimTolerance * range);
  if (moved) {
    phase.anchor = point;
    phase.folded_end = phase.first_epoch;
    phase.folded_fim = Mat2::Zero();
  }
  if (phase.folded_end < window_start) {
    phase.folded_fim += cumulative_fim_at(phase.anchor, record, phase.folded_end, window_start - 1);
    phase.folded_end = window_start;
  }
  return phase.folded_fim + cumulative_fim_at(point, record, window_start, epoch);
}

void MissionRunner::estimate_epoch(int epoch, std::span<const Vec2> positions, std::span<const Vec2> velocities,
                                   std::span<const double> measured, PhaseEstimation& phase, TrialRecord& record) {
  const auto k = static_cast<std::size_t>(epoch);
  if (schedule_.waypoint_in_phase[k] == 0) {
    estimator_.reset();
    phase.truth_fim.reset();
    phase.estimate = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    phase.first_epoch = epoch;
    phase.anchor = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    phase.folded_end = epoch;
    phase.folded_fim = Mat2::Zero();
  }
  const SensorSuite& sensors = simulator_.suite();
  const Vec2& truth = config_.emitters[static_cast<std::size_t>(schedule_.phase[k])].position;
  phase.truth_fim.add_epoch(epoch_fim(truth, positions, velocities, sensors));
  record.crlb[k] = phase.truth_fim.crlb();

  const int uavs = static_cast<int>(positions.size());
  const EstimateResult result =
      estimator_.add_epoch(positions, velocities, EpochMeasurementsView(measured, uavs, sensors.num_slots()));
  record.estimator_status[k] = static_cast<std::int8_t>(result.status);
  record.estimator_iterations[k] = result.iterations;
  // A failed epoch keeps the previous estimate (SPEC §5); the status records it.
  if (has_estimate(result.status)) phase.estimate = result.estimate;
  record.estimates[k] = phase.estimate;
  if (!phase.estimate.allFinite()) {
    record.covariance[k] = Mat2::Constant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  // The estimate's own covariance is the inverse of this sum, the SPEC §16
  // definition: every epoch of the phase, each weighted at p̂(k)
  // with the FIM code of the CRLB, so that NEES against it and against
  // the CRLB differ only in where the information is evaluated. Not the
  // estimator's JᵀJ: that carries the weights of its last reweighting
  // pass, at p̂(k) only to within the reweighting tolerance after a
  // converged solve and anywhere after one that did not converge, and a
  // failed solve, whose estimate is carried forward, has none. The older
  // epochs' information is evaluated near p̂(k) rather than at it: summed
  // exactly at every epoch, it cost a third of an exact mission and undid
  // the incremental estimator's linear cost (SPEC §18).
  phase.estimate_fim = folded_fim_at_estimate(phase, record, epoch);
  record.covariance[k] = crlb_from_fim(phase.estimate_fim);
}

bool MissionRunner::run(const TrialNoise& noise, TrialRecord& record, StopToken stop) {
  const int uavs = static_cast<int>(config_.uavs.size());
  const int epochs = schedule_.num_epochs();
  const SensorSuite& sensors = simulator_.suite();
  record.resize(epochs, uavs, config_.measurements_per_waypoint, sensors.num_slots());
  positions_.resize(config_.uavs.size());
  std::transform(config_.uavs.begin(), config_.uavs.end(), positions_.begin(),
                 [](const UavConfig& uav) { return uav.position; });
  headings_.assign(config_.uavs.size(), Vec2::Zero());
  const double speed = config_.platform.speed;
  const double step_length = planner_.options().step_length;
  velocities_.resize(config_.uavs.size());
  std::transform(config_.uavs.begin(), config_.uavs.end(), velocities_.begin(),
                 [&](const UavConfig& uav) { return initial_velocity(uav, speed); });
  velocity_history_.resize(static_cast<std::size_t>(epochs) * config_.uavs.size());

  const std::size_t epoch_size = simulator_.epoch_size();
  PhaseEstimation estimation;

  for (int k = 0; k < epochs; ++k) {
    if (stop.stop_requested()) return false;
    const int phase = schedule_.phase[static_cast<std::size_t>(k)];
    const int waypoint = schedule_.waypoint_in_phase[static_cast<std::size_t>(k)];
    std::copy(positions_.begin(), positions_.end(), record.uav_positions.begin() + static_cast<std::ptrdiff_t>(k) * uavs);
    std::copy(velocities_.begin(), velocities_.end(), velocity_history_.begin() + static_cast<std::ptrdiff_t>(k) * uavs);

    const Vec2& truth = config_.emitters[static_cast<std::size_t>(phase)].position;
    const std::span<double> measured(record.measurements.data() + k * epoch_size, epoch_size);
    simulator_.draw(truth, positions_, velocities_, noise.epoch(phase, waypoint), measured);
    estimate_epoch(k, positions_, velocities_, measured, estimation, record);
    const Vec2& estimate = estimation.estimate;

    const std::span<std::uint8_t> projected(record.projected.data() + static_cast<std::size_t>(k) * uavs,
                                            static_cast<std::size_t>(uavs));
    if (estimate.allFinite()) {
      // The planner's prior stays exact in exact mode, as it was before the
      // covariance was kept.
      Mat2 prior = Mat2::Zero();
      if (config_.planner.fim == PlannerFim::cumulative) {
        prior = config_.estimator.mode == EstimatorMode::exact
                    ? cumulative_fim_at(estimate, record, estimation.first_epoch, k)
                    : estimation.estimate_fim;
      }
      planner_.step(positions_, headings_, velocities_, estimate, schedule_.beta[static_cast<std::size_t>(k)], prior,
                    projected);
    } else {
      planner_.coast(positions_, headings_, projected);
    }
    for (std::size_t i = 0; i < positions_.size(); ++i) {
      velocities_[i] = next_velocity(velocities_[i], record.position(k, static_cast<int>(i)), positions_[i], speed,
                                     step_length);
    }
  }
  std::copy(positions_.begin(), positions_.end(),
            record.uav_positions.begin() + static_cast<std::ptrdiff_t>(epochs) * uavs);
  return true;
}

void MissionRunner::reestimate(const TrialRecord& stored, TrialRecord& record) {
  const int epochs = schedule_.num_epochs();
  const int uavs = static_cast<int>(config_.uavs.size());
  const int slots = simulator_.suite().num_slots();
  if (stored.num_epochs != epochs || stored.num_uavs != uavs || stored.repeats != config_.measurements_per_waypoint ||
      stored.slots != slots) {
    throw std::logic_error("MissionRunner::reestimate: the record is not of this mission");
  }
  record.resize(epochs, uavs, stored.repeats, slots);
  record.uav_positions = stored.uav_positions;
  record.measurements = stored.measurements;
  record.projected = stored.projected;
  // As run() keeps it, so that the phase's cumulative FIM is at hand here too.
  velocity_history_ = replay_velocities(config_, stored);
  const std::size_t epoch_size = simulator_.epoch_size();
  const auto u = static_cast<std::size_t>(uavs);
  PhaseEstimation estimation;
  for (int k = 0; k < epochs; ++k) {
    const auto at = static_cast<std::size_t>(k);
    estimate_epoch(k, std::span<const Vec2>(&stored.position(k, 0), u),
                   std::span<const Vec2>(velocity_history_).subspan(at * u, u),
                   std::span<const double>(stored.measurements).subspan(at * epoch_size, epoch_size), estimation,
                   record);
  }
}

}  // namespace uavgeo
