#include "uavgeo/montecarlo/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace uavgeo {
namespace {

// NaN is a statistic with no trial to count.
std::string format(const char* pattern, double value) {
  if (std::isnan(value)) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

std::string counted(const PhaseSummary& phase) {
  std::string text = std::to_string(phase.trials_with_estimate) + " trials with an estimate";
  if (phase.trials_with_crlb == phase.trials_with_estimate) return text;
  return text + ", " + std::to_string(phase.trials_with_crlb) +
         " of them with a finite CRLB (the FIM at the truth is singular for the others), over which the CRLB and "
         "efficiency are taken";
}

std::string time_to_accuracy(const std::optional<int>& waypoint, const CampaignHeader& header, int first_epoch) {
  if (!waypoint) return "not reached";
  const auto k = static_cast<std::size_t>(first_epoch + *waypoint - 1);
  const double start = header.epochs.time.at(static_cast<std::size_t>(first_epoch));
  const double minutes = (header.epochs.time.at(k) - start) / 60.0;
  return "from waypoint " + std::to_string(*waypoint) + " (" + format("%.1f", minutes) + " min into the phase)";
}

}  // namespace

std::optional<int> waypoints_until_below(const std::vector<double>& rmse, int first, int count, double threshold) {
  std::optional<int> from;
  for (int w = count; w >= 1; --w) {
    // NaN (no trial counted) is not below any threshold.
    if (!(rmse.at(static_cast<std::size_t>(first + w - 1)) < threshold)) break;
    from = w;
  }
  return from;
}

std::vector<PhaseSummary> summarize_phases(const CampaignHeader& header, const EpochStatistics& statistics) {
  std::vector<PhaseSummary> phases;
  const int epochs = header.num_epochs();
  for (int k = 0; k < epochs;) {
    PhaseSummary phase;
    phase.phase = header.epochs.phase.at(static_cast<std::size_t>(k));
    phase.emitter = header.emitters.at(static_cast<std::size_t>(phase.phase));
    phase.first_epoch = k;
    while (k < epochs && header.epochs.phase.at(static_cast<std::size_t>(k)) == phase.phase) ++k;
    phase.waypoints = k - phase.first_epoch;
    const auto last = static_cast<std::size_t>(k - 1);
    phase.mse = statistics.mse.at(last);
    phase.mse_stderr = statistics.mse_stderr.at(last);
    phase.rmse = statistics.rmse.at(last);
    phase.crlb_trace = statistics.crlb_trace.at(last);
    phase.efficiency = statistics.efficiency.at(last);
    phase.trials_with_estimate = statistics.trials_with_estimate.at(last);
    phase.trials_with_crlb = statistics.trials_with_crlb.at(last);
    phase.waypoints_to_1km = waypoints_until_below(statistics.rmse, phase.first_epoch, phase.waypoints, 1000.0);
    phase.waypoints_to_100m = waypoints_until_below(statistics.rmse, phase.first_epoch, phase.waypoints, 100.0);
    phases.push_back(phase);
  }
  return phases;
}

void print_campaign_report(const CampaignFile& file, std::ostream& out) {
  const CampaignHeader& header = file.header();
  const std::vector<std::uint8_t> completed = file.completed();
  const auto done = std::count(completed.begin(), completed.end(), std::uint8_t{1});
  const std::optional<EpochStatistics> stored = file.statistics();
  const EpochStatistics statistics = stored ? *stored : compute_epoch_statistics(file);

  out << file.path().string() << ": mission \"" << header.mission_name << "\", " << done << " of " << header.trials
      << " trials, seed " << header.seed << ", store " << to_string(header.store) << "\n";
  out << "created " << header.created << " by uavgeo " << header.version << " (git " << header.git_revision << ")\n";
  out << header.num_uavs << " UAVs measuring";
  for (const SensorKind kind : header.slots) out << " " << to_string(kind);
  out << ", " << header.repeats << " measurement" << (header.repeats == 1 ? "" : "s") << " per waypoint\n";
  if (!stored) out << "unfinished campaign: statistics over the completed trials only\n";
  out << "efficiency = mean trace CRLB / MSE (1: efficient estimator; below 1: above the bound)\n";
  for (const PhaseSummary& phase : summarize_phases(header, statistics)) {
    out << "\nphase " << phase.phase << ": emitter (" << format("%.0f", phase.emitter.x()) << ", "
        << format("%.0f", phase.emitter.y()) << ") m, " << phase.waypoints << " waypoints\n";
    out << "  final epoch: MSE " << format("%.4g", phase.mse) << " m^2 (+/- " << format("%.2g", phase.mse_stderr)
        << "), RMSE " << format("%.4g", phase.rmse) << " m, mean trace CRLB " << format("%.4g", phase.crlb_trace)
        << " m^2, efficiency " << format("%.3f", phase.efficiency) << ", " << counted(phase) << "\n";
    out << "  RMSE < 1 km " << time_to_accuracy(phase.waypoints_to_1km, header, phase.first_epoch) << "\n";
    out << "  RMSE < 100 m " << time_to_accuracy(phase.waypoints_to_100m, header, phase.first_epoch) << "\n";
  }
}

}  // namespace uavgeo
