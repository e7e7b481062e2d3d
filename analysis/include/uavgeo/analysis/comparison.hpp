// `uavgeo compare` (SPEC §10, §16): what a user needs to set sensor mixes and
// planner settings side by side, per phase, from campaign files alone, each
// statistic with its standard error or 95 % interval, and against the first
// file the paired differences that campaigns of one seed allow.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "uavgeo/analysis/campaign_confidence.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

struct PhaseComparison {
  PhaseSummary summary;  // final MSE, CRLB, efficiency, time to accuracy
  PhaseConfidence confidence;  // the same with their uncertainty, the status counts and per-trial errors
  // The geometric outcomes, from the mission metrics (safety_confidence.hpp);
  // unset for a --store summary file older than format 8, which has none.
  std::optional<double> mean_waypoints_to_min_range;  // over the trials that get there
  std::int64_t trials_reaching_min_range = 0;
  std::vector<double> min_threat_clearance;  // per threat, the smallest over every trial, m
  std::vector<double> mean_final_gaps_deg;   // sorted gaps about the emitter at the phase's end, mean over trials
  // The closest two UAVs come (min_pairwise_distance), m: over every trial,
  // and each trial's closest, mean over trials. +infinity for one UAV.
  double min_uav_separation = std::numeric_limits<double>::quiet_NaN();
  double mean_min_uav_separation = std::numeric_limits<double>::quiet_NaN();
};

struct CampaignComparison {
  std::string label;  // the file name
  std::string mission_name;
  std::string sensors;  // e.g. "3 x aoa+tdoa", from the stored config
  int uavs = 0;  // U, from the stored config
  std::int64_t trials_completed = 0;
  CampaignHeader header;  // its seed and trial count say whether it pairs with another
  bool has_trajectories = false;  // the mission metrics, stored or computed from them (has_mission_metrics)
  std::vector<PhaseComparison> phases;
};

// Reads every completed trial of `file` once. Throws std::runtime_error when
// the stored config does not parse.
CampaignComparison compare_campaign(const CampaignFile& file);

// The side-by-side table: one column per campaign, one block of rows per phase.
void print_comparison(std::span<const CampaignComparison> campaigns, std::ostream& out);

// `compare --csv`: every campaign's rows as summary's (write_confidence_csv),
// then for each campaign after the first that pairs with it, per phase,
// paired_diff_final_sq_error_m2 (other − first), paired_p_value,
// paired_trials and unpaired_trials_for_same_width.
void write_comparison_csv(std::span<const CampaignComparison> campaigns, std::ostream& out);

// Why `compare --paths` cannot draw trial `trial` of `file` (its store mode
// kept no positions, or it holds no such completed trial), naming the file;
// empty when it can.
std::string path_overlay_refusal(const CampaignFile& file, std::int64_t trial);

}  // namespace uavgeo
