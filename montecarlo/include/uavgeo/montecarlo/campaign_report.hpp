// What `uavgeo summary` prints (SPEC §10): per phase, the final-epoch MSE,
// RMSE, mean trace CRLB and efficiency (CRLB/MSE), and the time to accuracy.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <vector>

#include "uavgeo/core/geometry.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {

struct PhaseSummary {
  int phase = 0;
  Vec2 emitter = Vec2::Zero();  // true position, m
  int first_epoch = 0;          // global index of the phase's first epoch
  int waypoints = 0;
  // At the phase's last epoch.
  double mse = 0.0, mse_stderr = 0.0, rmse = 0.0, crlb_trace = 0.0, efficiency = 0.0;  // m², m², m, m², 1
  std::int64_t trials_with_estimate = 0;
  std::int64_t trials_with_crlb = 0;  // of those, trials with a finite CRLB (crlb_trace and efficiency count these)
  // Time to accuracy: the 1-based waypoint of the phase from which the RMSE
  // stays below 1 km (100 m) to the phase's end; unset if it never does.
  // "Stays" rather than "first dips": an RMSE over few trials can dip early.
  std::optional<int> waypoints_to_1km;
  std::optional<int> waypoints_to_100m;
};

// The first waypoint (1-based) of epochs [first, first + count) from which
// `rmse` stays below `threshold`.
std::optional<int> waypoints_until_below(const std::vector<double>& rmse, int first, int count, double threshold);

std::vector<PhaseSummary> summarize_phases(const CampaignHeader& header, const EpochStatistics& statistics);

// The report of `uavgeo summary FILE.h5`. An unfinished (partial) file is
// summarized over its completed trials, and says so.
void print_campaign_report(const CampaignFile& file, std::ostream& out);

}  // namespace uavgeo
