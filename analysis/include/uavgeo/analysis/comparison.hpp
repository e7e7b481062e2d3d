// `uavgeo compare` (SPEC §10, §16): what a user needs to set sensor mixes and
// planner settings side by side, per phase, from campaign files alone, each
// statistic with its standard error or 95 % interval, and per phase the
// campaigns ranked, with every pair's difference (ranking.hpp): paired
// for campaigns of one seed, on their shared trials, Welch's otherwise.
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
  std::string file_name;
  std::string path;  // as given
  std::string mission_name;
  std::string sensors;  // e.g. "3 x aoa+tdoa", from the stored config
  int uavs = 0;  // U, from the stored config
  std::int64_t trials_completed = 0;
  CampaignHeader header;  // its seed says whether it pairs with another (ranking.hpp)
  bool has_trajectories = false;  // the mission metrics, stored or computed from them (has_mission_metrics)
  std::vector<PhaseComparison> phases;
};

// Reads every completed trial of `file` once. Throws std::runtime_error when
// the stored config does not parse.
CampaignComparison compare_campaign(const CampaignFile& file);

// What names each campaign in the table and the CSV: its mission name, the
// file name where two campaigns share one, the path where two files share
// that, and its place on the command line where they are still not unique.
std::vector<std::string> campaign_labels(std::span<const CampaignComparison> campaigns);

// The side-by-side table: one column per campaign (named by
// campaign_labels, with its file, seed, trials and sensors below), one block
// of rows per phase, each ending with the ranking of print_ranking.
void print_comparison(std::span<const CampaignComparison> campaigns, std::ostream& out);

// `compare --csv`: columns campaign and versus (campaign_labels); every
// campaign's rows as summary's (write_confidence_csv) with versus empty,
// then per phase and ranked metric the ranks and every pair's difference
// (write_ranking_csv: campaign − versus, campaign after versus on the
// command line).
void write_comparison_csv(std::span<const CampaignComparison> campaigns, std::ostream& out);

// Why `compare --paths` cannot draw trial `trial` of `file` (its store mode
// kept no positions, or it holds no such completed trial), naming the file;
// empty when it can.
std::string path_overlay_refusal(const CampaignFile& file, std::int64_t trial);

}  // namespace uavgeo
