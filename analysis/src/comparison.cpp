#include "uavgeo/analysis/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "uavgeo/analysis/ranking.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/text.hpp"

namespace uavgeo {
namespace {

MissionConfig stored_config(const CampaignFile& file) {
  const ConfigLoadResult loaded = parse_mission_config(file.header().config_yaml, file.path().string() + ":/config");
  if (!loaded.ok()) {
    throw std::runtime_error(file.path().string() + ": the stored /config does not parse: " +
                             loaded.errors.front().format());
  }
  return *loaded.config;
}

// The geometric rows, from the mission metrics phase_confidence() read
// (safety_confidence.hpp): stored per trial, so in every store mode.
void add_mission_metrics(std::vector<PhaseComparison>& phases) {
  for (PhaseComparison& p : phases) {
    const PhaseSafety& safety = p.confidence.safety;
    if (safety.trials == 0) continue;
    p.trials_reaching_min_range = std::ranges::count(safety.reaches_min_range.per_trial, 1.0);
    if (p.trials_reaching_min_range > 0) p.mean_waypoints_to_min_range = safety.waypoints_to_min_range.mean.value;
    for (const SafetyMetric& clearance : safety.threat_clearance) p.min_threat_clearance.push_back(clearance.smallest);
    for (const SafetyMetric& gap : safety.final_gaps) p.mean_final_gaps_deg.push_back(gap.mean.value);
    p.min_uav_separation = safety.uav_separation.smallest;
    // One UAV's +inf has no mean of finite values, and is its own mean.
    p.mean_min_uav_separation =
        std::isinf(p.min_uav_separation) ? p.min_uav_separation : safety.uav_separation.mean.value;
  }
}

// Whole metres or degrees; n/a where no trial counts.
std::string whole_numbers(const std::vector<double>& values, std::string_view separator) {
  return text::join(values, separator, [](double value) { return format("%.0f", value); });
}

// Decimetres where they matter, and three digits below a metre, where the
// TDOA mixes end (centimetres).
std::string length_text(double metres) { return format(std::abs(metres) >= 1.0 ? "%.1f" : "%.2g", metres); }

// The UAVs grouped by the sensors they carry, in order of first appearance:
// "3 x aoa+scan", or "2 x scan, 1 x aoa+scan".
std::string sensors_text(const MissionConfig& config) {
  std::vector<std::pair<SensorSet, int>> groups;
  for (const UavConfig& uav : config.uavs) {
    const auto it = std::ranges::find(groups, uav.sensors, &std::pair<SensorSet, int>::first);
    if (it == groups.end()) {
      groups.emplace_back(uav.sensors, 1);
    } else {
      ++it->second;
    }
  }
  std::string text;
  for (const auto& [sensors, count] : groups) {
    if (!text.empty()) text += ", ";
    text += std::to_string(count);
    text += " x ";
    const char* separator = "";
    for (const SensorKind kind : kSensorKinds) {
      if (!sensors.has(kind)) continue;
      text += separator;
      text += to_string(kind);
      separator = "+";
    }
  }
  return text;
}

}  // namespace

CampaignComparison compare_campaign(const CampaignFile& file) {
  const MissionConfig config = stored_config(file);
  const CampaignHeader& header = file.header();
  const std::vector<std::uint8_t> completed = file.completed();

  CampaignComparison comparison;
  comparison.file_name = file.path().filename().string();
  comparison.path = file.path().string();
  comparison.mission_name = header.mission_name;
  comparison.sensors = sensors_text(config);
  comparison.uavs = static_cast<int>(config.uavs.size());
  comparison.trials_completed = std::count(completed.begin(), completed.end(), std::uint8_t{1});
  comparison.header = header;
  comparison.has_trajectories = file.has_mission_metrics();
  const std::optional<EpochStatistics> stored = file.statistics();
  const EpochStatistics statistics = stored ? *stored : compute_epoch_statistics(file);
  std::vector<PhaseConfidence> confidence = phase_confidence(file);
  const std::vector<PhaseSummary> summaries = summarize_phases(header, statistics);
  for (std::size_t p = 0; p < summaries.size(); ++p) {
    PhaseComparison phase;
    phase.summary = summaries[p];
    phase.confidence = std::move(confidence.at(p));
    comparison.phases.push_back(std::move(phase));
  }
  if (comparison.has_trajectories) add_mission_metrics(comparison.phases);
  return comparison;
}

std::vector<std::string> campaign_labels(std::span<const CampaignComparison> campaigns) {
  const auto count = [&](auto field, const std::string& value) {
    return std::ranges::count(campaigns, value, field);
  };
  std::vector<std::string> labels;
  for (const CampaignComparison& c : campaigns) {
    if (!c.mission_name.empty() && count(&CampaignComparison::mission_name, c.mission_name) == 1) {
      labels.push_back(c.mission_name);
    } else if (count(&CampaignComparison::file_name, c.file_name) == 1) {
      labels.push_back(c.file_name);
    } else {
      labels.push_back(c.path);
    }
  }
  // A name that is another's file name, or one file given twice: the place
  // on the command line tells them apart.
  std::vector<std::string> unique = labels;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (std::ranges::count(labels, labels[i]) > 1) unique[i] += " (" + std::to_string(i + 1) + ")";
  }
  return unique;
}

namespace {

std::vector<std::vector<PhaseConfidence>> confidences(std::span<const CampaignComparison> campaigns) {
  std::vector<std::vector<PhaseConfidence>> all;
  for (const CampaignComparison& c : campaigns) {
    std::vector<PhaseConfidence>& phases = all.emplace_back();
    for (const PhaseComparison& p : c.phases) phases.push_back(p.confidence);
  }
  return all;
}

std::vector<std::vector<MetricRanking>> rank_campaigns(std::span<const CampaignComparison> campaigns,
                                                        const std::vector<std::vector<PhaseConfidence>>& phases) {
  std::vector<RankedCampaign> ranked;
  for (std::size_t c = 0; c < campaigns.size(); ++c) ranked.push_back({campaigns[c].header.seed, &phases[c]});
  return rank_phases(ranked);
}

}  // namespace

void write_comparison_csv(std::span<const CampaignComparison> campaigns, std::ostream& out) {
  const std::vector<std::string> labels = campaign_labels(campaigns);
  write_csv_header(out, {"campaign", "versus"});
  const std::vector<std::vector<PhaseConfidence>> phases = confidences(campaigns);
  for (std::size_t c = 0; c < campaigns.size(); ++c) write_confidence_csv({labels[c], ""}, phases[c], out);
  write_rankings_csv(rank_campaigns(campaigns, phases),
                     [&](std::size_t of, const std::size_t* versus) {
                       return CsvKey{labels[of], versus ? labels[*versus] : ""};
                     },
                     out);
}

void print_comparison(std::span<const CampaignComparison> campaigns, std::ostream& out) {
  using Cell = std::function<std::string(const CampaignComparison&, const PhaseComparison&)>;
  struct Row {
    const char* name;
    Cell cell;
  };
  const auto geometric = [](Cell cell) {
    return [cell](const CampaignComparison& c, const PhaseComparison& p) {
      return c.has_trajectories ? cell(c, p) : std::string("(summary store)");
    };
  };
  const std::vector<Row> rows{
      {"final MSE (m^2), +/- SE [95%]", [](auto&, auto& p) { return estimate_text(p.confidence.mse); }},
      {"final RMSE (m) [95%]", [](auto&, auto& p) { return interval_text(p.confidence.rmse); }},
      {"final sqrt(CRLB) (m)", [](auto&, auto& p) { return length_text(std::sqrt(p.summary.crlb_trace)); }},
      {"efficiency CRLB/MSE [95%]", [](auto&, auto& p) { return interval_text(p.confidence.efficiency); }},
      {"waypoints to RMSE < 1 km [95%]",
       [](auto&, auto& p) { return waypoint_interval_text(p.confidence.waypoints_to_1km); }},
      {"waypoints to RMSE < 100 m [95%]",
       [](auto&, auto& p) { return waypoint_interval_text(p.confidence.waypoints_to_100m); }},
      {"last solve: converged/carried/none", [](auto&, auto& p) {
         const StatusCounts& s = p.confidence.statuses;
         return std::to_string(s.final_converged) + "/" + std::to_string(s.final_carried_forward) + "/" +
                std::to_string(s.final_without_estimate);
       }},
      {"waypoints to d_min circle", geometric([](auto& c, auto& p) {
         if (!p.mean_waypoints_to_min_range) return std::string("never");
         std::string text = format("%.1f", *p.mean_waypoints_to_min_range);
         if (p.trials_reaching_min_range < c.trials_completed) {
           text += " (";
           text += std::to_string(p.trials_reaching_min_range);
           text += " trials)";
         }
         return text;
       })},
      {"final gaps (deg)", geometric([](auto&, auto& p) {
         return whole_numbers(p.mean_final_gaps_deg, "/");
       })},
      {"min threat clearance (m)", geometric([](auto&, auto& p) {
         if (p.min_threat_clearance.empty()) return std::string("no threats");
         return whole_numbers(p.min_threat_clearance, ", ");
       })},
      {"min UAV separation (m)", geometric([](auto& c, auto& p) {
         if (c.uavs < 2) return std::string("one UAV");
         return length_text(p.min_uav_separation) + " (mean " + length_text(p.mean_min_uav_separation) + ")";
       })},
  };

  std::size_t name_width = 0;
  for (const Row& row : rows) name_width = std::max(name_width, std::string(row.name).size());
  const std::vector<std::string> labels = campaign_labels(campaigns);
  std::vector<std::size_t> widths;
  for (std::size_t c = 0; c < campaigns.size(); ++c) {
    widths.push_back(
        std::max({labels[c].size(), campaigns[c].file_name.size(), campaigns[c].sensors.size(), std::size_t{12}}));
  }
  std::size_t phases = 0;
  for (const CampaignComparison& c : campaigns) phases = std::max(phases, c.phases.size());
  const std::vector<std::vector<PhaseConfidence>> confidence = confidences(campaigns);
  const std::vector<std::vector<MetricRanking>> rankings = rank_campaigns(campaigns, confidence);
  // Every cell first, so that the columns can be as wide as their widest cell.
  std::vector<std::vector<std::vector<std::string>>> cells(phases);
  for (std::size_t p = 0; p < phases; ++p) {
    for (const Row& row : rows) {
      std::vector<std::string> line;
      for (std::size_t c = 0; c < campaigns.size(); ++c) {
        line.push_back(p < campaigns[c].phases.size() ? row.cell(campaigns[c], campaigns[c].phases[p]) : "-");
        widths[c] = std::max(widths[c], line.back().size());
      }
      cells[p].push_back(line);
    }
  }
  const auto pad = [](const std::string& text, std::size_t width) { return text + std::string(width - text.size(), ' '); };
  out << pad("", name_width + 2);
  for (std::size_t c = 0; c < campaigns.size(); ++c) out << "  " << pad(labels[c], widths[c]);
  out << "\n" << pad("file", name_width + 2);
  for (std::size_t c = 0; c < campaigns.size(); ++c) out << "  " << pad(campaigns[c].file_name, widths[c]);
  out << "\n" << pad("seed", name_width + 2);
  for (std::size_t c = 0; c < campaigns.size(); ++c)
    out << "  " << pad(std::to_string(campaigns[c].header.seed), widths[c]);
  out << "\n" << pad("trials", name_width + 2);
  for (std::size_t c = 0; c < campaigns.size(); ++c)
    out << "  " << pad(std::to_string(campaigns[c].trials_completed), widths[c]);
  out << "\n" << pad("sensors", name_width + 2);
  for (std::size_t c = 0; c < campaigns.size(); ++c) out << "  " << pad(campaigns[c].sensors, widths[c]);
  out << "\n";
  for (std::size_t p = 0; p < phases; ++p) {
    out << "phase " << p << "\n";
    for (std::size_t r = 0; r < rows.size(); ++r) {
      out << "  " << pad(rows[r].name, name_width);
      for (std::size_t c = 0; c < campaigns.size(); ++c) out << "  " << pad(cells[p][r][c], widths[c]);
      out << "\n";
    }
    if (p >= rankings.size()) continue;
    for (std::size_t m = 0; m < kRankedMetrics.size(); ++m) {
      if (rankings[p][m].ranks_any()) print_ranking(labels, "campaign", kRankedMetrics[m], rankings[p][m], "  ", out);
    }
  }
}

std::string path_overlay_refusal(const CampaignFile& file, std::int64_t trial) {
  const CampaignHeader& header = file.header();
  const std::string name = file.path().string();
  if (header.store != StoreMode::full) {
    return name + ": stored with --store " + std::string(to_string(header.store)) +
           ", which keeps no UAV positions to draw (run the campaign with --store full)";
  }
  if (trial < 0 || trial >= header.trials) {
    return name + ": no trial " + std::to_string(trial) + " to draw: the file holds " + std::to_string(header.trials) +
           (header.trials == 1 ? " trial (0)" : " trials (0 to " + std::to_string(header.trials - 1) + ")");
  }
  if (!file.completed()[static_cast<std::size_t>(trial)])
    return name + ": trial " + std::to_string(trial) + " is not completed (resume the campaign first)";
  return {};
}

}  // namespace uavgeo
