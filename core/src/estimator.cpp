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

std::string_view describe(EstimatorStatus status) {
  switch (status) {
    case EstimatorStatus::converged:
      return "a valid estimate: the reweighting reached its fixed point";
    case EstimatorStatus::insufficient_data:
      return "not enough independent measurements yet; no estimate";
    case EstimatorStatus::singular_geometry:
      return "the cost has no unique minimum (e.g. collinear bearings); no estimate";
    case EstimatorStatus::solver_failure:
      return "the solver failed or left the search region; no estimate";
    case EstimatorStatus::not_converged:
      return "reweighting passes exhausted; the estimate is usable but not a fixed point";
    case EstimatorStatus::invalid_input:
      return "the epoch's positions or measurements were malformed (wrong size, non-finite); epoch ignored, no estimate";
  }
  return "unknown status";
}

}  // namespace uavgeo
