#include "uavgeo/core/estimator.hpp"

#include <array>

namespace uavgeo {

EstimatorSetup EstimatorSetup::from_config(const MissionConfig& config) {
  return EstimatorSetup{.sensors = SensorSuite::from_config(config),
                        .search_region = config.resolved_search_region(),
                        .mode = config.estimator.mode};
}

namespace {

struct StatusText {
  EstimatorStatus status;
  std::string_view name;
  std::string_view meaning;
};

// Indexed by the status code, which is the file format's (append only).
constexpr std::array<StatusText, kEstimatorStatuses.size()> kStatusTexts{{
    {EstimatorStatus::converged, "converged", "a valid estimate: the reweighting reached its fixed point"},
    {EstimatorStatus::insufficient_data, "insufficient_data", "not enough independent measurements yet; no estimate"},
    {EstimatorStatus::singular_geometry, "singular_geometry",
     "the cost has no unique minimum (e.g. collinear bearings); no estimate"},
    {EstimatorStatus::solver_failure, "solver_failure", "the solver failed or left the search region; no estimate"},
    {EstimatorStatus::not_converged, "not_converged",
     "reweighting passes exhausted; the estimate is usable but not a fixed point"},
    {EstimatorStatus::invalid_input, "invalid_input",
     "the epoch's positions or measurements were malformed (wrong size, non-finite); epoch ignored, no estimate"},
}};

constexpr bool texts_follow_codes() {
  for (std::size_t code = 0; code < kStatusTexts.size(); ++code)
    if (static_cast<std::size_t>(kStatusTexts[code].status) != code || kEstimatorStatuses[code] != kStatusTexts[code].status)
      return false;
  return true;
}
static_assert(texts_follow_codes());

// A value read from a file written by a newer version may lie outside.
const StatusText* find_text(EstimatorStatus status) {
  const auto code = static_cast<std::size_t>(static_cast<unsigned char>(status));
  return code < kStatusTexts.size() ? &kStatusTexts[code] : nullptr;
}

}  // namespace

std::string_view to_string(EstimatorStatus status) {
  const StatusText* text = find_text(status);
  return text ? text->name : "unknown";
}

std::string_view describe(EstimatorStatus status) {
  const StatusText* text = find_text(status);
  return text ? text->meaning : "unknown status";
}

}  // namespace uavgeo
