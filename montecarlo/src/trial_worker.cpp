#include "uavgeo/montecarlo/trial_worker.hpp"

#include "uavgeo/core/estimator.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {
namespace {

class MissionTrialWorker final : public TrialWorker {
 public:
  explicit MissionTrialWorker(const MissionConfig& config)
      : estimator_(EstimatorSetup::from_config(config)), runner_(config, estimator_) {}

  bool run(const TrialNoise& noise, TrialRecord& record, StopToken stop) override {
    return runner_.run(noise, record, stop);
  }

  void reestimate(const TrialRecord& stored, TrialRecord& record) { runner_.reestimate(stored, record); }

 private:
  MleEstimator estimator_;
  MissionRunner runner_;
};

}  // namespace

void reestimate_mission_trial(const MissionConfig& config, const TrialRecord& stored, TrialRecord& record) {
  MissionTrialWorker(config).reestimate(stored, record);
}

TrialWorkerFactory mission_trial_workers(const MissionConfig& config) {
  return [&config]() -> std::unique_ptr<TrialWorker> { return std::make_unique<MissionTrialWorker>(config); };
}

}  // namespace uavgeo
