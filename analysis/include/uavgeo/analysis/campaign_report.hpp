// What `uavgeo summary` prints (SPEC §10, §16): per phase, the final-epoch
// MSE, RMSE, mean trace CRLB, efficiency (CRLB/MSE) and NEES, and the time to
// accuracy, each with its standard error or 95 % interval, and the
// estimator's status counts. The texts of an estimate are shared with
// `compare`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/analysis/campaign_confidence.hpp"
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

// One number by a printf pattern; "n/a" for NaN, a statistic with no trial
// to count.
std::string format(const char* pattern, double value);
// "1.33 +/- 0.0620 [1.21, 1.45]" and "1.15 [1.10, 1.20]": three significant
// digits; "n/a" where no trial counts.
std::string estimate_text(const Estimate& estimate);
std::string interval_text(const Estimate& estimate);
// The text tables of study and compare: every cell padded to its column's
// widest, two spaces before each, a line per row after `indent`, without
// trailing spaces.
void print_aligned_rows(const std::vector<std::vector<std::string>>& rows, std::string_view indent, std::ostream& out);
// A bootstrap bound of a waypoint: its number, or "never".
std::string waypoint_bound_text(const std::optional<int>& waypoint);
// " [16, 17]", the bootstrap interval of a waypoint; empty without one.
std::string waypoint_interval(const WaypointEstimate& waypoint);
// "17 [16, 18]": the waypoint and its interval.
std::string waypoint_interval_text(const WaypointEstimate& waypoint);

// `--csv` of summary and compare, and study.csv: tidy rows of
//   KEY...,phase,metric,value,standard_error,ci95_low,ci95_high
// with full precision, and an empty field where a number does not exist
// (no standard error for a count, a waypoint never reached). The key fields
// say what a row is of: the campaign for summary and compare; the point,
// its factors' levels and the point a difference is against for a study.
// Metrics: final_mse_m2, final_rmse_m, final_crlb_trace_m2, efficiency,
// final_nees, final_nees_crlb, final_nees_band and final_nees_crlb_band (2,
// a consistent estimator's mean NEES, with the χ² band of the trials that
// mean is over as its interval), waypoints_to_rmse_1km,
// waypoints_to_rmse_100m, solves_<status> for every
// EstimatorStatus, solves_carried_forward, final_converged,
// final_carried_forward, final_without_estimate, the mission metrics'
// rows of write_safety_csv (safety_confidence.hpp); and the ranks and pairs
// of write_ranking_csv (ranking.hpp).
using CsvKey = std::vector<std::string>;
void write_csv_header(std::ostream& out, const std::vector<std::string>& key_columns);
void write_csv_row(std::ostream& out, const CsvKey& key, int phase, std::string_view metric, const Estimate& estimate);
// A row's value without a standard error or interval: a number, a count.
Estimate plain_number(double value);
Estimate count_estimate(std::int64_t count);
void write_confidence_csv(const CsvKey& key, const std::vector<PhaseConfidence>& phases, std::ostream& out);
// Writes `write(stream)` to `path` through path.partial and a rename, so
// that `path` never holds half a table; throws std::runtime_error naming the
// file when it cannot.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

// The report of `uavgeo summary FILE.h5`. An unfinished (partial) file is
// summarized over its completed trials, and says so.
void print_campaign_report(const CampaignFile& file, std::ostream& out);
// The same with the file's phase_confidence() computed already (for --csv).
void print_campaign_report(const CampaignFile& file, const std::vector<PhaseConfidence>& confidence,
                           std::ostream& out);

}  // namespace uavgeo
