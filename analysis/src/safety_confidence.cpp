#include "uavgeo/analysis/safety_confidence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "uavgeo/analysis/campaign_report.hpp"

namespace uavgeo {
namespace {

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

SafetyMetric metric(std::string csv_name, std::int64_t trials) {
  return {std::move(csv_name), std::vector<double>(static_cast<std::size_t>(trials), kMissing), {}, kMissing};
}

void finish(SafetyMetric& m) {
  m.mean = mean_estimate(m.per_trial);
  for (const double x : m.per_trial)
    if (!std::isnan(x) && !(m.smallest <= x)) m.smallest = x;
}

std::string number(const char* pattern, double value) {
  if (!std::isfinite(value)) return std::isinf(value) ? "inf" : "n/a";
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

// "4520 +/- 12.0 [4496, 4544], smallest 4410".
std::string with_smallest(const SafetyMetric& m) { return estimate_text(m.mean) + ", smallest " + number("%.4g", m.smallest); }

Estimate plain(double value) { return {value, kMissing, kMissing, kMissing}; }

}  // namespace

std::vector<PhaseSafety> safety_confidence(const CampaignFile& file, std::optional<std::int64_t> trial_limit) {
  const CampaignHeader& header = file.header();
  const int phases = static_cast<int>(header.emitters.size());
  std::vector<PhaseSafety> result(static_cast<std::size_t>(phases));
  if (!file.has_mission_metrics()) return result;
  const std::int64_t n = header.trials;
  const auto threats = header.threats.size();
  const auto uavs = static_cast<std::size_t>(header.num_uavs);
  for (PhaseSafety& phase : result) {
    phase.available = true;
    for (std::size_t t = 0; t < threats; ++t)
      phase.threat_clearance.push_back(metric("min_threat_clearance_m_threat" + std::to_string(t), n));
    phase.nearest_threat_clearance = metric("nearest_threat_clearance_m", threats > 0 ? n : 0);
    phase.uav_separation = metric("min_uav_separation_m", n);
    phase.waypoints_to_min_range = metric("waypoints_to_min_range", n);
    phase.reaches_min_range = metric("fraction_reaching_min_range", n);
    for (std::size_t j = 0; j < uavs; ++j) phase.final_gaps.push_back(metric("final_gap_deg_" + std::to_string(j), n));
  }
  const std::vector<std::uint8_t> completed = file.completed();
  const std::int64_t end = std::min(n, trial_limit.value_or(n));
  TrialRecord record;
  for (std::int64_t trial = 0; trial < end; ++trial) {
    if (completed[static_cast<std::size_t>(trial)] == 0) continue;
    file.read_mission_metrics(trial, record);
    const auto at = static_cast<std::size_t>(trial);
    for (std::size_t p = 0; p < result.size(); ++p) {
      PhaseSafety& phase = result[p];
      ++phase.trials;
      for (std::size_t t = 0; t < threats; ++t) {
        const double clearance = record.min_threat_clearance[p * threats + t];
        phase.threat_clearance[t].per_trial[at] = clearance;
        double& nearest = phase.nearest_threat_clearance.per_trial[at];
        nearest = t == 0 ? clearance : std::min(nearest, clearance);
      }
      phase.uav_separation.per_trial[at] = record.min_uav_separation[p];
      const std::int32_t waypoint = record.waypoints_to_min_range[p];
      const bool reached = waypoint != kNeverReachedMinRange;
      phase.waypoints_to_min_range.per_trial[at] = reached ? waypoint : kMissing;
      phase.reaches_min_range.per_trial[at] = reached ? 1.0 : 0.0;
      for (std::size_t j = 0; j < uavs; ++j) phase.final_gaps[j].per_trial[at] = record.final_gaps[p * uavs + j];
    }
  }
  for (PhaseSafety& phase : result) {
    for (SafetyMetric& m : phase.threat_clearance) finish(m);
    finish(phase.nearest_threat_clearance);
    finish(phase.uav_separation);
    finish(phase.waypoints_to_min_range);
    finish(phase.reaches_min_range);
    for (SafetyMetric& m : phase.final_gaps) finish(m);
  }
  return result;
}

void print_safety_report(const PhaseSafety& safety, std::ostream& out) {
  if (!safety.available) {
    out << "  mission metrics: n/a (summary store of a campaign format before 8: no trajectories to compute them "
           "from)\n";
    return;
  }
  out << "  mission metrics over " << safety.trials << " trials (mean +/- SE [95 %]):\n";
  out << "    threat clearance, m:";
  if (safety.threat_clearance.empty()) out << " no threats";
  for (std::size_t t = 0; t < safety.threat_clearance.size(); ++t)
    out << (t > 0 ? ";" : "") << " threat " << t << " " << with_smallest(safety.threat_clearance[t]);
  out << "\n    UAV separation, m: ";
  if (std::isinf(safety.uav_separation.smallest)) {
    out << "n/a (one UAV: no pair)\n";
  } else {
    out << with_smallest(safety.uav_separation) << "\n";
  }
  out << "    d_min circle reached in a fraction " << estimate_text(safety.reaches_min_range.mean)
      << " of trials, at waypoint " << estimate_text(safety.waypoints_to_min_range.mean)
      << " of the phase (0-based, over those)\n";
  out << "    final angular gaps, deg, smallest first:";
  for (const SafetyMetric& gap : safety.final_gaps) out << " " << interval_text(gap.mean);
  out << "\n";
}

void write_safety_csv(const std::vector<std::string>& key, int phase, const PhaseSafety& safety, std::ostream& out) {
  if (!safety.available) return;
  for (const SafetyMetric& m : safety.threat_clearance) {
    write_csv_row(out, key, phase, m.csv_name, m.mean);
    write_csv_row(out, key, phase, "smallest_" + m.csv_name, plain(m.smallest));
  }
  if (!safety.threat_clearance.empty())
    write_csv_row(out, key, phase, safety.nearest_threat_clearance.csv_name, safety.nearest_threat_clearance.mean);
  write_csv_row(out, key, phase, safety.uav_separation.csv_name, safety.uav_separation.mean);
  write_csv_row(out, key, phase, "smallest_" + safety.uav_separation.csv_name, plain(safety.uav_separation.smallest));
  write_csv_row(out, key, phase, safety.waypoints_to_min_range.csv_name, safety.waypoints_to_min_range.mean);
  write_csv_row(out, key, phase, safety.reaches_min_range.csv_name, safety.reaches_min_range.mean);
  for (const SafetyMetric& m : safety.final_gaps) write_csv_row(out, key, phase, m.csv_name, m.mean);
}

}  // namespace uavgeo
