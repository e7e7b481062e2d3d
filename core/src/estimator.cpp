#include "uavgeo/core/estimator.hpp"

namespace uavgeo {

EstimatorSetup EstimatorSetup::from_config(const MissionConfig& config) {
  return EstimatorSetup{.layout = config.sensor_layout(),
                        .noise = SensorNoise::from_config(config),
                        .repeats = config.measurements_per_waypoint,
                        .search_region = config.resolved_search_region()};
}

std::string_view to_string(EstimatorStatus status) {
  switch (status) {
    case EstimatorStatus::converged:
      return "converged";
    case EstimatorStatus::insufficient_data:
      return "insufficient_data";
    case EstimatorStatus::singular_geometry:
      return "singular_geometry";
    case EstimatorStatus::solver_failure:
      return "solver_failure";
    case EstimatorStatus::not_converged:
      return "not_converged";
    case EstimatorStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";  // a value read from a file written by a newer version
}

}  // namespace uavgeo
