#include "uavgeo/montecarlo/trial_worker.hpp"

#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {
namespace {

class MissionTrialWorker final : public TrialWorker {
 public:
  explicit MissionTrialWorker(const MissionConfig& config)
      : estimator_(EstimatorSetup::from_config(config)),
        runner_(config, estimator_),
        geometry_(MissionGeometry::from_config(config)) {}

  // The mission metrics are the analysis's view of the flown positions, so
  // they are computed here, where the record is complete, not by the runner,
  // whose planner and estimator must not see the truth.
  bool run(const TrialNoise& noise, TrialRecord& record, StopToken stop) override {
    if (!runner_.run(noise, record, stop)) return false;
    record_mission_metrics(geometry_, record);
    return true;
  }

  void reestimate(const TrialRecord& stored, TrialRecord& record) {
    runner_.reestimate(stored, record);
    record_mission_metrics(geometry_, record);
  }

 private:
  MleEstimator estimator_;
  MissionRunner runner_;
  MissionGeometry geometry_;
};

}  // namespace

void reestimate_mission_trial(const MissionConfig& config, const TrialRecord& stored, TrialRecord& record) {
  MissionTrialWorker(config).reestimate(stored, record);
}

TrialWorkerFactory mission_trial_workers(const MissionConfig& config) {
  return [&config]() -> std::unique_ptr<TrialWorker> { return std::make_unique<MissionTrialWorker>(config); };
}

}  // namespace uavgeo
