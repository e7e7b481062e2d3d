// The closed loop of SPEC §7: at epoch k (phase e) measure emitter e at s(k),
// estimate p̂_e(k) from phase e's epochs only, plan s(k+1). A trial is a pure
// function of (config, trial noise) for a deterministic estimator.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/sensor_models.hpp"
#include "uavgeo/core/planner.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/stop.hpp"
#include "uavgeo/core/trial_record.hpp"

namespace uavgeo {

// What is the same for every trial of a mission: /epochs/* of SPEC §11.
struct EpochSchedule {
  std::vector<std::int32_t> phase;  // [K] emitter index of epoch k
  std::vector<double> time;         // [K] s since mission start
  std::vector<double> beta;         // [K] β used to plan from epoch k
  std::vector<std::int32_t> waypoint_in_phase;  // [K] 0-based index within its phase

  static EpochSchedule from_config(const MissionConfig& config);
  int num_epochs() const { return static_cast<int>(phase.size()); }
};

// The UAVs' velocities at every epoch of a trial (SPEC §13), [K·U], from the
// stored positions s(0)…s(K) and the config's headings and speed: what the
// mission gave the FDOA model, bit for bit, so that a trial replays from its
// stored measurements (SPEC §11) without a velocity dataset.
std::vector<Vec2> replay_velocities(const MissionConfig& config, const TrialRecord& record);

class MissionRunner {
 public:
  // The estimator is borrowed: one per thread, reset at every phase.
  MissionRunner(const MissionConfig& config, EmitterEstimator& estimator);

  // Runs one trial, every noise value from `noise` at its epoch's address,
  // into `record` (whose buffers are reused across trials). Returns false,
  // with `record` only partly filled, when `stop` was requested before the
  // last epoch: a trial of 10^5 waypoints takes minutes, and a stop must not
  // wait for it.
  bool run(const TrialNoise& noise, TrialRecord& record, StopToken stop = {});

  // Re-estimates a stored trial (SPEC §11): flies `stored`'s UAV positions
  // (with replay_velocities) through its measurements, epoch by epoch, and
  // fills `record` with them and with what run() computes from them alone:
  // the CRLBs, the estimator's statuses, iterations and estimates.
  // `projected`, the planner's, is copied from `stored` too. On a trial that
  // run() wrote, `record` equals `stored` bit for bit.
  void reestimate(const TrialRecord& stored, TrialRecord& record);

  const EpochSchedule& schedule() const { return schedule_; }

 private:
  // What estimation carries from one epoch of a phase to the next.
  struct PhaseEstimation {
    CumulativeFim truth_fim;  // at the true emitter, for CRLB(k)
    // p̂(k); after a failed solve the phase's last one, NaN before any
    Vec2 estimate = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    // The phase's cumulative FIM at p̂(k) (folded_fim_at_estimate), whose
    // inverse is its covariance; unset without an estimate.
    Mat2 estimate_fim = Mat2::Zero();
    int first_epoch = 0;      // of the phase
    // The FIM of the phase's epochs before `folded_end` at `anchor`, and its
    // derivatives by the emitter's x and y there, so that estimate_fim costs
    // O(1) per epoch rather than O(k).
    Mat2 folded_fim = Mat2::Zero();
    std::array<Mat2, 2> folded_fim_gradient{Mat2::Zero(), Mat2::Zero()};
    Vec2 anchor = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    int folded_end = 0;
  };
  // The part of epoch k that follows from the UAVs' positions, velocities
  // and measurements alone, shared by run() and reestimate() so that they
  // compute the same: CRLB(k), the estimator's solve and the covariance into
  // `record`, p̂(k) and its FIM into `phase` (reset at a phase's first
  // waypoint). The record must hold the positions through epoch k.
  void estimate_epoch(int epoch, std::span<const Vec2> positions, std::span<const Vec2> velocities,
                      std::span<const double> measured, PhaseEstimation& phase, TrialRecord& record);
  Mat2 cumulative_fim_at(const Vec2& point, const TrialRecord& record, int phase_first_epoch, int epoch) const;
  // The phase's cumulative FIM at p̂(k) through epoch k in O(1): every epoch
  // at the anchor, to first order in p̂(k) − anchor, the anchor moved to p̂(k)
  // whenever p̂(k) leaves it by more than kFoldedFimTolerance of the range to
  // the nearest UAV.
  Mat2 folded_fim_at_estimate(PhaseEstimation& phase, const TrialRecord& record, int epoch) const;

  const MissionConfig& config_;
  EmitterEstimator& estimator_;
  EpochSchedule schedule_;
  MeasurementSimulator simulator_;
  Planner planner_;
  // Per-trial scratch, kept to avoid allocating per epoch.
  std::vector<Vec2> positions_;
  std::vector<Vec2> headings_;
  std::vector<Vec2> velocities_;  // at positions_ (SPEC §13)
  std::vector<Vec2> velocity_history_;  // [K·U] of the trial in hand, for the cumulative FIM
};

}  // namespace uavgeo
