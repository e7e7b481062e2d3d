#include "uavgeo/analysis/study.hpp"

#include <algorithm>
#include <cinttypes>
#include <ostream>
#include <system_error>

#include "uavgeo/analysis/campaign_cache.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/analysis/ranking.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"

namespace uavgeo {

std::string StudyOptions::validate() const {
  if (trials < 1) return "--trials must be at least 1";
  if (threads < 1) return "--threads must be at least 1";
  if (std::string problem = unsupported_figure_format(formats); !problem.empty()) return problem;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(plotter.script, ec)) return "no plotting script at " + plotter.script.string();
  return {};
}

int exit_status(const StudyResult& result) {
  CampaignResult campaign;
  campaign.status = result.status;
  campaign.signal = result.signal;
  return exit_status(campaign);
}

std::filesystem::path point_path(const std::filesystem::path& out_dir, const StudyPoint& point) {
  return out_dir / "points" / (point.file_stem + ".h5");
}

namespace {

CsvKey point_key(const Study& study, const StudyPoint& point, const std::string& versus) {
  CsvKey key{point.name};
  for (std::size_t f = 0; f < study.factors.size(); ++f) key.push_back(study.factors[f].levels[point.levels[f]].name);
  key.push_back(versus);
  return key;
}

// Every point ranked per phase and metric. A study's points share one
// seed, so that every pair is paired trial by trial.
std::vector<std::vector<MetricRanking>> rank_points(const std::vector<PointStatistics>& points) {
  std::vector<RankedCampaign> campaigns;
  for (const PointStatistics& point : points) campaigns.push_back({0, &point});
  return rank_phases(campaigns);
}


}  // namespace

void write_study_csv(const Study& study, const std::vector<PointStatistics>& points, std::ostream& out) {
  std::vector<std::string> columns{"point"};
  for (const StudyFactor& factor : study.factors) columns.push_back(factor.name);
  columns.push_back("versus");
  write_csv_header(out, columns);
  for (std::size_t p = 0; p < study.points.size(); ++p)
    write_confidence_csv(point_key(study, study.points[p], ""), points.at(p), out);
  write_rankings_csv(rank_points(points),
                     [&](std::size_t of, const std::size_t* versus) {
                       return point_key(study, study.points[of], versus ? study.points[*versus].name : "");
                     },
                     out);
}

void print_study_report(const Study& study, const std::vector<PointStatistics>& points, std::ostream& out) {
  std::size_t phases = 0;
  for (std::size_t p = 0; p < study.points.size(); ++p) phases = std::max(phases, points.at(p).size());
  const std::vector<std::vector<MetricRanking>> rankings = rank_points(points);
  std::vector<std::string> names;
  for (const StudyPoint& point : study.points) names.push_back(point.name);
  const std::vector<std::string> headers{"trials", "final RMSE (m) [95%]", "final MSE (m^2) +/- SE [95%]",
                                         "waypoints to RMSE < 100 m [95%]", "last solve converged/carried/none"};
  for (std::size_t phase = 0; phase < phases; ++phase) {
    out << "phase " << phase << "\n";
    std::vector<std::vector<std::string>> rows;
    for (std::size_t p = 0; p < study.points.size(); ++p) {
      if (phase >= points[p].size()) continue;
      const PhaseConfidence& c = points[p][phase];
      const StatusCounts& s = c.statuses;
      rows.push_back({study.points[p].name, std::to_string(c.trials), interval_text(c.rmse), estimate_text(c.mse),
                      waypoint_interval_text(c.waypoints_to_100m),
                      std::to_string(s.final_converged) + "/" + std::to_string(s.final_carried_forward) + "/" +
                          std::to_string(s.final_without_estimate)});
    }
    rows.insert(rows.begin(), {"point"});
    rows.front().insert(rows.front().end(), headers.begin(), headers.end());
    print_aligned_rows(rows, "", out);
    for (std::size_t m = 0; m < kRankedMetrics.size(); ++m) {
      if (rankings[phase][m].ranks_any()) print_ranking(names, "point", kRankedMetrics[m], rankings[phase][m], "  ", out);
    }
  }
}

StudyResult run_study(const Study& study, const StudyOptions& options, const MpiSession& mpi) {
  StudyResult result;
  if (std::string problem = options.validate(); !problem.empty()) {
    result.message = std::move(problem);
    return result;
  }
  const std::filesystem::path points_dir = options.out_dir / "points";
  std::error_code ec;
  std::filesystem::create_directories(points_dir, ec);
  if (ec) {
    result.message = "cannot create " + points_dir.string() + ": " + ec.message();
    return result;
  }
  const auto total_trials = static_cast<std::int64_t>(study.points.size()) * options.trials;
  for (std::size_t p = 0; p < study.points.size(); ++p) {
    const StudyPoint& point = study.points[p];
    if (mpi.is_root() && options.progress != nullptr) {
      std::fprintf(options.progress,
                   "uavgeo study %s: point %zu of %zu, %s (%" PRId64 " of %" PRId64 " trials before it)\n",
                   study.name.c_str(), p + 1, study.points.size(), point.name.c_str(),
                   static_cast<std::int64_t>(p) * options.trials, total_trials);
    }
    CampaignOptions campaign;
    campaign.seed = options.seed;
    campaign.trials = options.trials;
    campaign.threads = options.threads;
    campaign.store = options.store;
    campaign.output = point_path(options.out_dir, point);
    campaign.command_line = options.command_line;
    campaign.progress = options.progress;
    campaign.stop = options.stop;
    campaign.inputs = {study.file, study.base};
    const CampaignResult run = run_cached_campaign(point.config, campaign, mpi, IfMoreTrials::keep);
    if (run.status != CampaignStatus::completed) {
      result.status = run.status;
      result.signal = run.signal;
      result.message = "point " + point.name + ": " + run.message;
      if (run.status == CampaignStatus::interrupted) {
        // Not the campaign's own hint, which names --resume: study has none.
        result.message = "point " + point.name + ": interrupted by " + signal_name(run.signal) + " (" +
                         std::to_string(run.trials_done) +
                         " of its trials completed and kept); run the same command again to go on: finished "
                         "points are reused and this one continues where it stopped";
      }
      return result;
    }
    result.point_files.push_back(campaign.output);
  }
  if (!mpi.is_root()) {
    result.status = CampaignStatus::completed;
    return result;
  }
  try {
    for (const std::filesystem::path& file : result.point_files)
      result.points.push_back(phase_confidence(CampaignFile::open(file, false), options.trials));
    write_file_atomically(options.out_dir / "study.csv",
                          [&](std::ostream& out) { write_study_csv(study, result.points, out); });
    write_file_atomically(options.out_dir / "report.txt",
                          [&](std::ostream& out) { print_study_report(study, result.points, out); });
  } catch (const std::exception& e) {
    result.status = CampaignStatus::runtime_failure;
    result.message = e.what();
    return result;
  }
  if (std::string failure = options.plotter.draw({"--study", (options.out_dir / "study.csv").string(), "--out",
                                                   (options.out_dir / "plots").string(), "--formats",
                                                   comma_joined(options.formats)});
      !failure.empty()) {
    // Exit status 128 + the signal, as a campaign stopped by it (Plotter::draw).
    result.status =
        options.plotter.stop.stop_requested() ? CampaignStatus::interrupted : CampaignStatus::runtime_failure;
    result.signal = options.plotter.stop.reason();
    result.message = std::move(failure);
    return result;
  }
  result.status = CampaignStatus::completed;
  result.message = "study.csv, report.txt and plots/ in " + options.out_dir.string();
  return result;
}

namespace {

// `text` as one bash word.
std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string shell_quoted(const std::filesystem::path& path) {
  return shell_quoted(std::filesystem::absolute(path).lexically_normal().string());
}

}  // namespace

std::filesystem::path write_slurm_array(const Study& study, const StudyOptions& options,
                                        const SlurmArrayOptions& slurm) {
  const std::filesystem::path dir = options.out_dir / "slurm";
  std::filesystem::create_directories(dir / "configs");
  for (const StudyPoint& point : study.points) {
    write_file_atomically(dir / "configs" / (point.file_stem + ".yaml"),
                          [&](std::ostream& out) { out << to_yaml(point.config); });
  }
  write_file_atomically(dir / "points.tsv", [&](std::ostream& out) {
    for (const StudyPoint& point : study.points) {
      out << point.file_stem << '\t'
          << std::filesystem::absolute(dir / "configs" / (point.file_stem + ".yaml")).lexically_normal().string()
          << '\n';
    }
  });
  const std::filesystem::path settings = std::filesystem::absolute(dir / "settings.sh").lexically_normal();
  write_file_atomically(settings, [&](std::ostream& out) {
    out << "# The variables of scripts/slurm-array.sh for study " << study.name << " (" << study.points.size()
        << " points x " << slurm.shards << " shards), written by uavgeo study --slurm.\n"
        << "UAVGEO=" << shell_quoted(slurm.executable) << "\n"
        << "POINTS=" << shell_quoted(dir / "points.tsv") << "\n"
        << "TRIALS=" << options.trials << "\nSHARDS=" << slurm.shards << "\nSEED=" << options.seed
        << "\nSTORE=" << to_string(options.store) << "\n"
        << "OUT_DIR=" << shell_quoted(options.out_dir / "points") << "\n"
        << "CPUS_PER_TASK=" << options.threads << "\n"
        << "# The study itself, once every point is merged: it reuses them and writes its tables and plots.\n"
        << "AFTER_MERGE=(" << shell_quoted(slurm.executable) << " study " << shell_quoted(study.file) << " --out "
        << shell_quoted(options.out_dir) << " --trials " << options.trials << " --seed " << options.seed
        << " --store " << to_string(options.store) << " --formats " << comma_joined(options.formats)
        << " --plotter " << shell_quoted(options.plotter.script) << ")\n";
  });
  return settings;
}

}  // namespace uavgeo
