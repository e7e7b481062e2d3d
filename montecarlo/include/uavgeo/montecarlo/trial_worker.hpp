// What a campaign runs per trial. Each OpenMP thread owns one worker, so a
// worker may keep mutable state (an estimator, solver scratch) without locks.
#pragma once

#include <functional>
#include <memory>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/stop.hpp"

namespace uavgeo {

class TrialWorker {
 public:
  virtual ~TrialWorker() = default;
  // Fills `record` from `noise` alone: the same noise gives the same record,
  // whichever worker runs it. False when `stop` ended the trial before it
  // was complete; the record is then to be discarded.
  virtual bool run(const TrialNoise& noise, TrialRecord& record, StopToken stop) = 0;
};

// Makes one worker per thread; called from the campaign's thread before any
// trial starts.
using TrialWorkerFactory = std::function<std::unique_ptr<TrialWorker>()>;

// The mission of SPEC §7 flown by MissionRunner with the Ceres MLE of
// estimators/ (solving single-threaded: the campaign parallelizes over
// trials). `config` must outlive every worker.
TrialWorkerFactory mission_trial_workers(const MissionConfig& config);

// Re-estimates a stored trial of `config`'s mission with the estimator its
// workers use (MissionRunner::reestimate): the replay of SPEC §11.
void reestimate_mission_trial(const MissionConfig& config, const TrialRecord& stored, TrialRecord& record);

}  // namespace uavgeo
