// The emitter estimator seen from the mission (SPEC §5). core/ only knows this
// interface; estimators/ implements it on Ceres. Its inputs are the UAV
// positions and their measurements — never the true emitter.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/enum_names.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {

// Stored as int8 in /trials/estimator_status; values are part of the file
// format (documented in its attributes, see describe()): append, never renumber.
enum class EstimatorStatus : std::int8_t {
  converged = 0,
  insufficient_data = 1,
  singular_geometry = 2,
  solver_failure = 3,
  not_converged = 4,
  invalid_input = 5,
};

// Every status in code order, with its spelling and its meaning for the
// reader of a campaign file (the attributes of /trials/estimator_status).
inline constexpr EnumNames<EstimatorStatus, 6> kEstimatorStatusNames{{
    {EstimatorStatus::converged, "converged", "a valid estimate: the reweighting reached its fixed point"},
    {EstimatorStatus::insufficient_data, "insufficient_data", "not enough independent measurements yet; no estimate"},
    {EstimatorStatus::singular_geometry, "singular_geometry",
     "the cost has no unique minimum (e.g. collinear bearings); no estimate"},
    {EstimatorStatus::solver_failure, "solver_failure",
     "no fixed point of the reweighting inside the search region is the global minimizer of its own cost (none "
     "inside it, or the cost's minimum over it lies on its edge); no estimate"},
    {EstimatorStatus::not_converged, "not_converged",
     "reweighting passes exhausted; the estimate is usable but not a fixed point"},
    {EstimatorStatus::invalid_input, "invalid_input",
     "the epoch's positions or measurements were malformed (wrong size, non-finite); epoch ignored, no estimate"},
}};
inline constexpr std::array kEstimatorStatuses = values_of(kEstimatorStatusNames);

static_assert(follows_codes(kEstimatorStatusNames));

// "unknown" for a code outside the table (a file of a newer version).
constexpr std::string_view to_string(EstimatorStatus status) { return name_of(kEstimatorStatusNames, status); }
constexpr std::string_view describe(EstimatorStatus status) {
  const EnumName<EstimatorStatus>* entry = find_name(kEstimatorStatusNames, status);
  return entry != nullptr ? entry->meaning : "unknown status";
}
inline bool has_estimate(EstimatorStatus status) {
  return status == EstimatorStatus::converged || status == EstimatorStatus::not_converged;
}

// Why an epoch's solve ended, finer than its EstimatorStatus (after Ceres'
// Solver::Summary::termination_type): the status says whether there is an
// estimate, this which step of SPEC §5's search decided it, so that a
// solver_failure tells "no fixed point inside the region" from "the minimum
// on its edge". Stored as int8 in /trials/estimator_termination (format 9);
// values are part of the file format: append, never renumber.
enum class EstimatorTermination : std::int8_t {
  converged = 0,
  max_reweighting_passes = 1,
  singular_information = 2,
  minimum_on_region_edge = 3,
  no_fixed_point_in_region = 4,
  no_global_minimizer = 5,
  insufficient_data = 6,
  invalid_input = 7,
};

// Every termination in code order, with its spelling and its meaning for the
// reader of a campaign file (the attributes of /trials/estimator_termination).
inline constexpr EnumNames<EstimatorTermination, 8> kEstimatorTerminationNames{{
    {EstimatorTermination::converged, "converged",
     "the fixed point of the reweighting, the global minimizer inside the search region (status converged)"},
    {EstimatorTermination::max_reweighting_passes, "max_reweighting_passes",
     "passes exhausted before a fixed point; the last pass's estimate stands (status not_converged)"},
    {EstimatorTermination::singular_information, "singular_information",
     "the information at the fixed point is singular, e.g. collinear bearings (status singular_geometry)"},
    {EstimatorTermination::minimum_on_region_edge, "minimum_on_region_edge",
     "the cost inside the search region is lowest on its edge: its minimum lies beyond (status solver_failure)"},
    {EstimatorTermination::no_fixed_point_in_region, "no_fixed_point_in_region",
     "the reweighting from every seed left the search region, or no seed lay inside it (status solver_failure)"},
    {EstimatorTermination::no_global_minimizer, "no_global_minimizer",
     "each fixed point inside the search region was beaten under its own weights (status solver_failure)"},
    {EstimatorTermination::insufficient_data, "insufficient_data",
     "fewer than two scalar measurements so far (status insufficient_data)"},
    {EstimatorTermination::invalid_input, "invalid_input", "a malformed epoch, ignored (status invalid_input)"},
}};
inline constexpr std::array kEstimatorTerminations = values_of(kEstimatorTerminationNames);

static_assert(follows_codes(kEstimatorTerminationNames));

// "unknown" for a code outside the table (a file of a newer version).
constexpr std::string_view to_string(EstimatorTermination termination) {
  return name_of(kEstimatorTerminationNames, termination);
}

struct EstimateResult {
  EstimatorStatus status = EstimatorStatus::insufficient_data;
  EstimatorTermination termination = EstimatorTermination::insufficient_data;
  // Finite whenever has_estimate(status); NaN otherwise.
  Vec2 estimate = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  int iterations = 0;  // solver iterations over all passes of this epoch
  double final_cost = std::numeric_limits<double>::quiet_NaN();  // ½ Σ whitened residual²
};

// What an estimator may know: the sensors, the noise model and the region to
// search. Deliberately not MissionConfig, which carries the true emitters.
struct EstimatorSetup {
  SensorSuite sensors;
  SearchRegion search_region;
  EstimatorMode mode = EstimatorMode::exact;

  static EstimatorSetup from_config(const MissionConfig& config);
};

class EmitterEstimator {
 public:
  virtual ~EmitterEstimator() = default;
  // Forget every epoch: each emitter's phase starts with no knowledge (SPEC §7).
  virtual void reset() = 0;
  // Adds one epoch and re-estimates from every epoch since reset(). The UAVs'
  // own velocities (SPEC §13) may be empty when no sensor reads them. Never
  // throws for numerical reasons: failures come back as a status.
  virtual EstimateResult add_epoch(std::span<const Vec2> uav_positions, std::span<const Vec2> uav_velocities,
                                   const EpochMeasurementsView& measurements) = 0;
};

}  // namespace uavgeo
