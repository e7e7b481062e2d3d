// The emitter estimator seen from the mission (SPEC §5). core/ only knows this
// interface; estimators/ implements it on Ceres. Its inputs are the UAV
// positions and their measurements — never the true emitter.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"

namespace uavgeo {

// Stored as int8 in /trials/estimator_status; values are part of the file
// format (documented in its attributes): append, never renumber.
enum class EstimatorStatus : std::int8_t {
  converged = 0,          // a valid estimate: the reweighting reached its fixed point
  insufficient_data = 1,  // not enough independent measurements yet; no estimate
  singular_geometry = 2,  // the cost has no unique minimum (e.g. collinear bearings); no estimate
  solver_failure = 3,     // the solver failed or left the search region; no estimate
  not_converged = 4,      // reweighting passes exhausted; the estimate is usable but not a fixed point
  invalid_input = 5,      // the epoch's positions or measurements were malformed (wrong size, non-finite); epoch ignored, no estimate
};

std::string_view to_string(EstimatorStatus);
inline bool has_estimate(EstimatorStatus status) {
  return status == EstimatorStatus::converged || status == EstimatorStatus::not_converged;
}

struct EstimateResult {
  EstimatorStatus status = EstimatorStatus::insufficient_data;
  // Finite whenever has_estimate(status); NaN otherwise.
  Vec2 estimate = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  int iterations = 0;  // solver iterations over all passes of this epoch
  double final_cost = std::numeric_limits<double>::quiet_NaN();  // ½ Σ whitened residual²
};

// What an estimator may know: the sensors, the noise model and the region to
// search. Deliberately not MissionConfig, which carries the true emitters.
struct EstimatorSetup {
  std::vector<SensorSet> layout;
  SensorNoise noise;
  int repeats = 1;  // measurements per waypoint
  SearchRegion search_region;

  static EstimatorSetup from_config(const MissionConfig& config);
};

class EmitterEstimator {
 public:
  virtual ~EmitterEstimator() = default;
  // Forget every epoch: each emitter's phase starts with no knowledge (SPEC §7).
  virtual void reset() = 0;
  // Adds one epoch and re-estimates from every epoch since reset(). Never
  // throws for numerical reasons: failures come back as a status.
  virtual EstimateResult add_epoch(std::span<const Vec2> uav_positions, const EpochMeasurementsView& measurements) = 0;
};

}  // namespace uavgeo
