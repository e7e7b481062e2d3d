#include "uavgeo/analysis/campaign_report.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "uavgeo/core/text.hpp"

namespace uavgeo {

std::string format(const char* pattern, double value) {
  if (std::isnan(value)) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

namespace {

// Where some estimates have no finite CRLB (the FIM at the truth is
// singular), the CRLB and efficiency are over the others.
std::string crlb_subset(const PhaseSummary& phase) {
  if (phase.trials_with_crlb == phase.trials_with_estimate) return "";
  return ", over the " + std::to_string(phase.trials_with_crlb) + " of " + std::to_string(phase.trials_with_estimate) +
         " trials with an estimate whose CRLB is finite (the FIM at the truth is singular for the others)";
}

std::string minutes_into_phase(int waypoint, const CampaignHeader& header, int first_epoch) {
  const auto k = static_cast<std::size_t>(first_epoch + waypoint - 1);
  const double start = header.epochs.time.at(static_cast<std::size_t>(first_epoch));
  return format("%.1f", (header.epochs.time.at(k) - start) / 60.0);
}

std::string time_to_accuracy(const WaypointEstimate& waypoint, const CampaignHeader& header, int first_epoch) {
  std::string text = waypoint.value ? "from waypoint " + std::to_string(*waypoint.value) + " (" +
                                          minutes_into_phase(*waypoint.value, header, first_epoch) +
                                          " min into the phase)"
                                    : std::string("not reached");
  if (!waypoint.bootstrapped) return text + ", no interval (phase too long to resample)";
  return text + "," + waypoint_interval(waypoint);
}

std::string final_outcomes(const StatusCounts& statuses) {
  return std::to_string(statuses.final_converged) + " trials whose last solve converged, " +
         std::to_string(statuses.final_carried_forward) + " carrying an earlier estimate forward, " +
         std::to_string(statuses.final_without_estimate) + " without an estimate";
}

// Appended piece by piece: gcc 12 misreports `"[" + std::string` (-Wrestrict).
std::string band_text(std::int64_t trials) {
  const NeesBand band = nees_band(trials);
  std::string text = "[";
  text += format("%#.3g", band.low);
  text += ", ";
  text += format("%#.3g", band.high);
  text += "]";
  return text;
}

// One band where both means are over the same trials or one has none (a
// file of format 5 or older has no own covariance); else one for each.
std::string nees_text(const PhaseConfidence& c) {
  const std::int64_t own = c.trials_with_nees;
  const std::int64_t crlb = c.trials_with_nees_crlb;
  const std::string text =
      estimate_text(c.nees) + " (own covariance), " + estimate_text(c.nees_crlb) + " (CRLB); 95 % band ";
  if (own == crlb || own == 0 || crlb == 0) {
    const std::int64_t n = std::max(own, crlb);
    return text + "for " + std::to_string(n) + " trials " + band_text(n);
  }
  return text + "for the " + std::to_string(own) + " trials with an own covariance " + band_text(own) +
         ", for the " + std::to_string(crlb) + " with a CRLB " + band_text(crlb);
}

std::string solve_counts(const StatusCounts& statuses) {
  std::string text;
  for (const EstimatorStatus status : kEstimatorStatuses) {
    const std::int64_t count = statuses.solves[static_cast<std::size_t>(status)];
    if (count == 0 && status != EstimatorStatus::converged) continue;
    if (!text.empty()) text += ", ";
    text += std::string(to_string(status)) + " " + std::to_string(count);
    if (status == EstimatorStatus::solver_failure) text += termination_breakdown(statuses.failure_terminations);
  }
  return text + "; " + std::to_string(statuses.carried_forward) + " failed solves kept the previous estimate";
}

}  // namespace

std::string interval_text(const Estimate& estimate) {
  if (std::isnan(estimate.value)) return "n/a";
  if (std::isnan(estimate.low)) return format("%#.3g", estimate.value);
  return format("%#.3g", estimate.value) + " [" + format("%#.3g", estimate.low) + ", " + format("%#.3g", estimate.high) +
         "]";
}

std::string estimate_text(const Estimate& estimate) {
  if (std::isnan(estimate.value) || std::isnan(estimate.standard_error)) return interval_text(estimate);
  return format("%#.3g", estimate.value) + " +/- " + format("%#.3g", estimate.standard_error) + " [" +
         format("%#.3g", estimate.low) + ", " + format("%#.3g", estimate.high) + "]";
}

void print_aligned_rows(const std::vector<std::vector<std::string>>& rows, std::string_view indent, std::ostream& out) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()), 0);
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  }
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) line += "  " + row[i] + std::string(widths[i] - row[i].size(), ' ');
    out << indent << line.substr(0, line.find_last_not_of(' ') + 1) << "\n";
  }
}

std::string waypoint_bound_text(const std::optional<int>& waypoint) {
  return waypoint ? std::to_string(*waypoint) : std::string("never");
}

std::string waypoint_interval(const WaypointEstimate& waypoint) {
  if (!waypoint.bootstrapped) return "";
  return " [" + waypoint_bound_text(waypoint.low) + ", " + waypoint_bound_text(waypoint.high) + "]";
}

std::string waypoint_interval_text(const WaypointEstimate& waypoint) {
  return waypoint_bound_text(waypoint.value) + waypoint_interval(waypoint);
}

namespace {


// Full precision; empty for a number that does not exist.
std::string csv_number(double value) {
  return std::isnan(value) ? "" : text::significant(value, 17);
}

// Labels are file names and study levels, which may hold a comma or a quote:
// every text field is quoted as RFC 4180 says.
std::string csv_field(std::string_view text) {
  std::string field = "\"";
  for (const char c : text) field += c == '"' ? std::string("\"\"") : std::string(1, c);
  field += '"';
  return field;
}

// A consistent estimator's mean NEES, 2 (the dimension), with its 95 % band
// as the interval; nothing without a trial.
Estimate nees_band_estimate(std::int64_t trials) {
  const NeesBand band = nees_band(trials);
  return {trials > 0 ? 2.0 : kNaN, kNaN, band.low, band.high};
}

Estimate waypoint_estimate(const WaypointEstimate& waypoint) {
  const auto number = [](const std::optional<int>& w) { return w ? static_cast<double>(*w) : kNaN; };
  return {number(waypoint.value), kNaN, number(waypoint.low), number(waypoint.high)};
}

}  // namespace

Estimate plain_number(double value) { return {value, kNaN, kNaN, kNaN}; }
Estimate count_estimate(std::int64_t count) { return plain_number(static_cast<double>(count)); }

void write_csv_header(std::ostream& out, const std::vector<std::string>& key_columns) {
  // A study's factor names may hold a comma or a quote; plain names stay bare.
  for (const std::string& column : key_columns)
    out << (column.find_first_of(",\"\r\n") == std::string::npos ? column : csv_field(column)) << ',';
  out << "phase,metric,value,standard_error,ci95_low,ci95_high\n";
}

void write_csv_row(std::ostream& out, const CsvKey& key, int phase, std::string_view metric,
                   const Estimate& estimate) {
  for (const std::string& field : key) out << csv_field(field) << ',';
  out << phase << ',' << metric << ',' << csv_number(estimate.value) << ',' << csv_number(estimate.standard_error)
      << ',' << csv_number(estimate.low) << ',' << csv_number(estimate.high) << '\n';
}

void write_confidence_csv(const CsvKey& key, const std::vector<PhaseConfidence>& phases, std::ostream& out) {
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const PhaseConfidence& c = phases[p];
    const int phase = static_cast<int>(p);
    write_csv_row(out, key, phase, "final_mse_m2", c.mse);
    write_csv_row(out, key, phase, "final_rmse_m", c.rmse);
    write_csv_row(out, key, phase, "final_crlb_trace_m2", c.crlb_trace);
    write_csv_row(out, key, phase, "efficiency", c.efficiency);
    write_csv_row(out, key, phase, "final_nees", c.nees);
    write_csv_row(out, key, phase, "final_nees_crlb", c.nees_crlb);
    write_csv_row(out, key, phase, "final_nees_band", nees_band_estimate(c.trials_with_nees));
    write_csv_row(out, key, phase, "final_nees_crlb_band", nees_band_estimate(c.trials_with_nees_crlb));
    write_csv_row(out, key, phase, "waypoints_to_rmse_1km", waypoint_estimate(c.waypoints_to_1km));
    write_csv_row(out, key, phase, "waypoints_to_rmse_100m", waypoint_estimate(c.waypoints_to_100m));
    for (const EstimatorStatus status : kEstimatorStatuses) {
      write_csv_row(out, key, phase, "solves_" + std::string(to_string(status)),
                    count_estimate(c.statuses.solves[static_cast<std::size_t>(status)]));
    }
    write_csv_row(out, key, phase, "solves_carried_forward", count_estimate(c.statuses.carried_forward));
    write_csv_row(out, key, phase, "final_converged", count_estimate(c.statuses.final_converged));
    write_csv_row(out, key, phase, "final_carried_forward", count_estimate(c.statuses.final_carried_forward));
    write_csv_row(out, key, phase, "final_without_estimate", count_estimate(c.statuses.final_without_estimate));
    write_safety_csv(key, phase, c.safety, out);
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  std::filesystem::path partial = path;
  partial += ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + partial.string() + ": " + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) {
      std::filesystem::remove(partial);
      throw std::runtime_error("cannot write " + partial.string() + ": " + std::strerror(errno));
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    std::filesystem::remove(partial);
    throw std::runtime_error("cannot rename " + partial.string() + " to " + path.string() + ": " + ec.message());
  }
}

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
  print_campaign_report(file, phase_confidence(file), out);
}

void print_campaign_report(const CampaignFile& file, const std::vector<PhaseConfidence>& confidence,
                           std::ostream& out) {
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
  out << ", " << text::counted(header.repeats, "measurement") << " per waypoint\n";
  if (header.shard) {
    const TrialRange range = header.trial_range();
    out << "shard " << header.shard->text() << " (trials " << range.first << " to " << range.end - 1
        << "): statistics over its completed trials only; uavgeo merge joins the shards\n";
  } else if (!stored) {
    out << "unfinished campaign: statistics over the completed trials only\n";
  }
  out << "efficiency = mean trace CRLB / MSE (1: efficient estimator; below 1: above the bound)\n";
  out << "NEES = mean e' P^-1 e (2 for a consistent estimator; the band is where 95 % of such means fall), P the "
         "estimator's own covariance or the CRLB\n";
  out << "+/- is a standard error; [a, b] a 95 % interval (mean +/- 1.96 SE; waypoints: " << kBootstrapResamples
      << " bootstrap resamples)\n";
  const std::vector<PhaseSummary> phases = summarize_phases(header, statistics);
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const PhaseSummary& phase = phases[p];
    const PhaseConfidence& c = confidence.at(p);
    out << "\nphase " << phase.phase << ": emitter (" << format("%.0f", phase.emitter.x()) << ", "
        << format("%.0f", phase.emitter.y()) << ") m, " << phase.waypoints << " waypoints\n";
    out << "  final epoch, " << final_outcomes(c.statuses) << ":\n";
    out << "    MSE " << estimate_text(c.mse) << " m^2, RMSE " << interval_text(c.rmse) << " m\n";
    out << "    mean trace CRLB " << estimate_text(c.crlb_trace) << " m^2, efficiency " << interval_text(c.efficiency)
        << crlb_subset(phase) << "\n";
    out << "    NEES " << nees_text(c) << "\n";
    out << "  RMSE < 1 km " << time_to_accuracy(c.waypoints_to_1km, header, phase.first_epoch) << "\n";
    out << "  RMSE < 100 m " << time_to_accuracy(c.waypoints_to_100m, header, phase.first_epoch) << "\n";
    out << "  solves " << solve_counts(c.statuses) << "\n";
    print_safety_report(c.safety, out);
  }
}

}  // namespace uavgeo
