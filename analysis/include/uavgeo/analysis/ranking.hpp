// Which of several campaigns (a study's points, compare's files) is best at
// a metric, per phase, and which cannot be told from the best (SPEC §23):
// every pair's difference of the per-trial values, with Holm-adjusted
// p-values over the family of all pairs of that metric and phase, and a rank
// for every campaign.
//
// Campaigns of one seed pair trial by trial (common random numbers, SPEC
// §15), on the trials both have: the first min(N_a, N_b) completed in both.
// Campaigns of different seeds are independent samples: Welch's unpaired
// comparison, its p-value and interval from Student's t with the
// Welch–Satterthwaite degrees of freedom.
//
// Holm's step-down adjustment keeps the chance of any false "different" in
// the family at α whatever the dependence between the pairs' tests, which
// all-pairs comparisons of shared trials have.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/analysis/campaign_confidence.hpp"
#include "uavgeo/analysis/campaign_report.hpp"

namespace uavgeo {

// The family-wise error rate of "not significantly different from the best".
inline constexpr double kRankingAlpha = 0.05;

// One metric that studies and compare rank by. Adding a metric is adding a
// row to kRankedMetrics.
struct RankedMetric {
  std::string_view key;    // in CSV names: <pairing>_diff_<key>, rank_<key>, best_group_<key>
  std::string_view label;  // in text
  std::string_view unit;   // of a value and a difference, in text
  Better better = Better::lower;
  // Per trial (index n of the file), NaN where trial n does not count.
  const std::vector<double>& (*per_trial)(const PhaseConfidence&) = nullptr;
  // Appended to the CSV names of a pair's p-values and trial counts
  // (paired_p_value<suffix>, ...): empty for the final squared error, whose
  // rows predate the table and keep their names (SPEC §16).
  std::string_view csv_suffix;
};

inline const std::array kRankedMetrics{
    RankedMetric{"final_sq_error_m2", "final squared error", "m^2", Better::lower,
                 [](const PhaseConfidence& c) -> const std::vector<double>& { return c.final_squared_error; }, ""},
    // The mission metrics of SPEC §23 (safety_confidence.hpp): a campaign
    // file without them (a summary store before format 8) is not ranked.
    RankedMetric{"nearest_threat_clearance_m", "closest approach to any threat", "m", Better::higher,
                 [](const PhaseConfidence& c) -> const std::vector<double>& {
                   return c.safety.nearest_threat_clearance.per_trial;
                 },
                 "_nearest_threat_clearance_m"},
    RankedMetric{"min_uav_separation_m", "minimum UAV separation", "m", Better::higher,
                 [](const PhaseConfidence& c) -> const std::vector<double>& { return c.safety.uav_separation.per_trial; },
                 "_min_uav_separation_m"},
    RankedMetric{"waypoints_to_min_range", "waypoints to the d_min circle (over the trials that reach it)", "waypoints",
                 Better::lower,
                 [](const PhaseConfidence& c) -> const std::vector<double>& {
                   return c.safety.waypoints_to_min_range.per_trial;
                 },
                 "_waypoints_to_min_range"},
};

enum class Pairing { paired, welch };
std::string_view to_string(Pairing pairing);  // "paired", "welch": the CSV names' prefix

// The difference `of` − `versus` of one metric's mean (indices into the
// candidates ranked).
struct MetricDifference {
  std::size_t of = 0;
  std::size_t versus = 0;
  Pairing pairing = Pairing::paired;
  Estimate difference;
  double p_value = kNaN;  // two-sided, of "no difference"
  double p_holm = kNaN;   // Holm-adjusted over the family; NaN where p_value is
  // Paired: the pairs it is over, and whether the trial counts differ, so
  // that it is over the shared trials only; the unpaired trials per
  // campaign that would give an interval as narrow (PairedDifference).
  std::int64_t pairs = 0;
  bool shared_trials_only = false;
  double unpaired_trials_for_the_same_width = kNaN;
  // Welch: the finite values of each, and the degrees of freedom.
  std::int64_t trials_of = 0;
  std::int64_t trials_versus = 0;
  double welch_df = kNaN;
};

// Holm's adjustment of a family of p-values, in their order: the i-th
// smallest becomes max over j <= i of min(1, (m − j + 1) p_(j)). NaN entries
// are no test and stay NaN; m counts the others.
std::vector<double> holm_adjusted(std::span<const double> p_values);

// Welch's unpaired difference of the means of the finite values, of − versus.
MetricDifference welch_difference(const std::vector<double>& of, const std::vector<double>& versus);

// One campaign as ranked: its seed and its per-trial values of the metric.
struct RankCandidate {
  std::uint64_t seed = 0;
  std::vector<double> values;  // empty for a campaign without the phase
};

struct MetricRanking {
  std::vector<Estimate> means;       // per candidate, over its finite values
  std::vector<std::size_t> order;    // best first; those without a mean last
  std::vector<int> rank;             // per candidate: 1 for the best, equal means equal ranks; 0 without a mean
  std::vector<bool> with_best;       // the best, and those whose difference from it has Holm p >= α
  std::vector<MetricDifference> differences;  // every pair once: of > versus in candidate order
  std::size_t family = 0;            // the pairs with a p-value, over which Holm adjusts

  const MetricDifference& between(std::size_t a, std::size_t b) const;
  // Whether any candidate has a mean: a metric no campaign has (no threats,
  // one UAV's separation, files without mission metrics) is neither printed
  // nor written.
  bool ranks_any() const { return !order.empty() && rank[order.front()] > 0; }
};

MetricRanking rank_candidates(std::span<const RankCandidate> candidates, Better better, double alpha = kRankingAlpha);

// One campaign's statistics, as ranked per phase.
struct RankedCampaign {
  std::uint64_t seed = 0;
  const std::vector<PhaseConfidence>* phases = nullptr;
};
// [phase][metric of kRankedMetrics], over the phases of the longest.
std::vector<std::vector<MetricRanking>> rank_phases(std::span<const RankedCampaign> campaigns);

// The ranked table of one metric and phase: rank (with * for the best
// group), name, mean [95%], difference from the best [95%] and its p-value
// (Holm); then every pair's difference. `noun` heads the names' column
// ("point", "campaign"); each line starts with `indent`.
void print_ranking(std::span<const std::string> names, std::string_view noun, const RankedMetric& metric,
                   const MetricRanking& ranking, std::string_view indent, std::ostream& out);

// Its CSV rows (SPEC §16): per candidate rank_<key> and best_group_<key>
// (1 or 0), keyed by key(c, nullptr); per pair the difference rows, keyed
// by key(of, &versus):
//   paired: paired_diff_<key>, paired_p_value<s>, paired_p_holm<s>,
//           paired_trials<s>, unpaired_trials_for_same_width<s>
//   welch:  welch_diff_<key>, welch_p_value<s>, welch_p_holm<s>, welch_df<s>
// with <s> the metric's csv_suffix.
void write_ranking_csv(const RankedMetric& metric, int phase, const MetricRanking& ranking,
                       const std::function<CsvKey(std::size_t of, const std::size_t* versus)>& key,
                       std::ostream& out);
// write_ranking_csv of every phase and metric of rank_phases.
void write_rankings_csv(const std::vector<std::vector<MetricRanking>>& rankings,
                        const std::function<CsvKey(std::size_t of, const std::size_t* versus)>& key,
                        std::ostream& out);

}  // namespace uavgeo
