#include "uavgeo/core/estimator.hpp"

namespace uavgeo {

EstimatorSetup EstimatorSetup::from_config(const MissionConfig& config) {
  return EstimatorSetup{.sensors = SensorSuite::from_config(config),
                        .search_region = config.resolved_search_region(),
                        .mode = config.estimator.mode};
}

}  // namespace uavgeo
