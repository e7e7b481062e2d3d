#include "uavgeo/core/mission.hpp"

#include <algorithm>
#include <cassert>
#include <limits>
#include <stdexcept>

#include <unsupported/Eigen/AutoDiff>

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
// by Δp at range d, and its first-order Taylor expansion about the anchor
// by about 10(|Δp|/d)² (an AOA term ∝ 1/d⁴ has a second derivative of about
// 20/d² of itself): within this tolerance the expansion is within about
// 4e-5 of the FIM at p̂(k) (test_mission measures 4.4e-5 on fig7a, 8.4e-5
// on mix-all-four, against SPEC §16's 2e-4), while the anchor moves rarely
// enough that the sum costs 6 % of an exact fig7a mission (at 1e-4 without
// the derivative the anchor moved at most epochs and the newest 32 were
// summed exactly: 9 %).
constexpr double kFoldedFimTolerance = 2e-3;

using Dual = Eigen::AutoDiffScalar<Eigen::Vector2d>;

// epoch_fim() at `point` on dual numbers: the FIM and its derivatives by the
// point's x and y, with the weights at the point.
void add_epoch_fim_with_gradient(const Vec2& point, std::span<const Vec2> uavs, std::span<const Vec2> velocities,
                                 const SensorSuite& sensors, Mat2& fim, std::array<Mat2, 2>& gradient) {
  const Vec2T<Dual> emitter(Dual(point.x(), Eigen::Vector2d::UnitX()), Dual(point.y(), Eigen::Vector2d::UnitY()));
  const Mat2T<Dual> epoch = epoch_fim<Dual, double>(emitter, uavs, velocities, sensors);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      fim(r, c) += epoch(r, c).value();
      gradient[0](r, c) += epoch(r, c).derivatives().x();
      gradient[1](r, c) += epoch(r, c).derivatives().y();
    }
  }
}

}  // namespace

Mat2 MissionRunner::folded_fim_at_estimate(PhaseEstimation& phase, const TrialRecord& record, int epoch) const {
  const Vec2& point = phase.estimate;
  double range = std::numeric_limits<double>::infinity();
  for (int i = 0; i < record.num_uavs; ++i) range = std::min(range, (record.position(epoch, i) - point).norm());
  const bool moved = !((phase.anchor - point).norm() <= kFoldedFimTolerance * range);
  if (moved) {
    phase.anchor = point;
    phase.folded_end = phase.first_epoch;
    phase.folded_fim = Mat2::Zero();
    phase.folded_fim_gradient = {Mat2::Zero(), Mat2::Zero()};
  }
  const auto uavs = static_cast<std::size_t>(record.num_uavs);
  for (; phase.folded_end <= epoch; ++phase.folded_end) {
    const auto j = static_cast<std::size_t>(phase.folded_end);
    add_epoch_fim_with_gradient(phase.anchor, std::span<const Vec2>(&record.position(phase.folded_end, 0), uavs),
                                std::span<const Vec2>(velocity_history_).subspan(j * uavs, uavs), simulator_.suite(),
                                phase.folded_fim, phase.folded_fim_gradient);
  }
  const Vec2 offset = point - phase.anchor;
  return phase.folded_fim + offset.x() * phase.folded_fim_gradient[0] + offset.y() * phase.folded_fim_gradient[1];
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
    phase.folded_fim_gradient = {Mat2::Zero(), Mat2::Zero()};
  }
  const SensorSuite& sensors = simulator_.suite();
  const Vec2& truth = config_.emitters[static_cast<std::size_t>(schedule_.phase[k])].position;
  phase.truth_fim.add_epoch(epoch_fim(truth, positions, velocities, sensors));
  record.crlb[k] = phase.truth_fim.crlb();

  const int uavs = static_cast<int>(positions.size());
  const EstimateResult result =
      estimator_.add_epoch(positions, velocities, EpochMeasurementsView(measured, uavs, sensors.num_slots()));
  record.estimator_status[k] = static_cast<std::int8_t>(result.status);
  record.estimator_termination[k] = static_cast<std::int8_t>(result.termination);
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
  // failed solve, whose estimate is carried forward, has none. The
  // information is expanded about an anchor near p̂(k) rather than
  // evaluated at it: summed exactly at every epoch, it cost a third of an
  // exact mission and undid the incremental estimator's linear cost (SPEC §18).
  phase.estimate_fim = folded_fim_at_estimate(phase, record, epoch);
  record.covariance[k] = crlb_from_fim(phase.estimate_fim);
}

bool MissionRunner::run(const TrialNoise& noise, TrialRecord& record, StopToken stop) {
  const int uavs = static_cast<int>(config_.uavs.size());
  const int epochs = schedule_.num_epochs();
  record.resize(config_.trial_sizes());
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
  record.resize(config_.trial_sizes());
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
