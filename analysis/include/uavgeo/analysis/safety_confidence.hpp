// The mission metrics of SPEC §12 (mission_metrics.hpp) over a campaign's
// trials, with their uncertainty (SPEC §16): per phase the minimum threat
// clearance per threat and the minimum UAV separation (mean ± SE [95 %] and
// the smallest over the trials), the fraction of trials whose UAVs reach the
// d_min circle and the waypoint they do (mean over those), and the final
// angular gaps about the emitter, smallest first. Read from the per-trial
// datasets of format 8, or computed from an older --store full file's
// trajectories; an older --store summary file has none (`available`).
// Analysis may use the truth.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "uavgeo/analysis/estimate.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

// One metric's values per trial (index n of the file; NaN where the trial is
// not completed, not among the first `trial_limit`, or the value does not
// exist, e.g. the waypoint of a trial that never reaches d_min) and what
// `summary` and the CSV say of them.
struct SafetyMetric {
  std::string csv_name;  // e.g. min_threat_clearance_m_threat0 (docs/SPEC.md §16)
  std::vector<double> per_trial;
  Estimate mean;        // over the finite values
  double smallest = 0;  // the smallest value that is not NaN (+inf for one UAV's separation); NaN without one
};

struct PhaseSafety {
  bool available = false;  // false for a file with no mission metrics: every vector empty
  std::int64_t trials = 0;  // trials counted: completed, within the limit
  std::vector<SafetyMetric> threat_clearance;  // one per threat, m
  // Per trial the smallest of its threat clearances, m: how close the UAVs
  // came to any threat, what a ranking ranks (no values without threats).
  SafetyMetric nearest_threat_clearance;
  // m; every value +inf for a mission of one UAV, which has no pair.
  SafetyMetric uav_separation;
  SafetyMetric waypoints_to_min_range;  // 0-based, over the trials that reach d_min
  SafetyMetric reaches_min_range;       // 1 or 0 per trial: its mean is the fraction reaching
  std::vector<SafetyMetric> final_gaps;  // [j]: the j-th smallest gap, deg

};

// One entry per phase, in phase order, over the completed trials among the
// first `trial_limit` (all of them when unset).
std::vector<PhaseSafety> safety_confidence(const CampaignFile& file,
                                           std::optional<std::int64_t> trial_limit = std::nullopt);

// summary's lines of one phase.
void print_safety_report(const PhaseSafety& safety, std::ostream& out);
// The rows of write_confidence_csv (campaign_report.hpp) for one phase:
// <csv_name> (value, SE, 95 % interval), smallest_<csv_name> of the
// clearances and the separation (value only), and for reaches_min_range
// its fraction with its interval.
void write_safety_csv(const std::vector<std::string>& key, int phase, const PhaseSafety& safety, std::ostream& out);

}  // namespace uavgeo
