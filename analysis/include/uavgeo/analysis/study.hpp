// `uavgeo study` (SPEC §16): every point of a study's grid run as a campaign
// file DIR/points/NAME.h5, all with one seed, so that points differing in
// one factor pair trial by trial (common random numbers, SPEC §15); then
// DIR/study.csv, DIR/report.txt and one plot per factor in DIR/plots.
//
// A point's file is reused when it holds the same campaign, finished when
// interrupted, grown when it holds fewer trials, kept when it holds more (the
// study then uses its first N), and replaced when it is another
// (run_cached_campaign), so a study grows a factor level or re-plots without
// rerunning what it has, and never throws finished trials away.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "uavgeo/analysis/campaign_confidence.hpp"
#include "uavgeo/analysis/plotter.hpp"
#include "uavgeo/core/stop.hpp"
#include "uavgeo/config/study.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"

namespace uavgeo {

struct StudyOptions {
  std::filesystem::path out_dir;
  // Per point; the command line's, else the study file's, else these.
  std::int64_t trials = 100;
  std::uint64_t seed = 1;
  int threads = 1;
  // Summary by default: a study reads only what it keeps, and a point of
  // 300 fig7a trials is 15 MB with the trajectories, 10 MB without.
  StoreMode store = StoreMode::summary;
  std::vector<std::string> formats{"png"};  // png and/or pdf
  Plotter plotter;
  std::string command_line;       // root attribute command_line of every point's file (SPEC §17)
  std::FILE* progress = nullptr;  // campaign progress and the study's own
  StopToken stop;                 // ends the running point's campaign early

  std::string validate() const;  // empty when valid
};

// One point's statistics, per phase, from its campaign file.
using PointStatistics = std::vector<PhaseConfidence>;

struct StudyResult {
  CampaignStatus status = CampaignStatus::bad_input;
  std::string message;
  int signal = 0;  // set when a campaign was interrupted
  std::vector<std::filesystem::path> point_files;
  std::vector<PointStatistics> points;  // once every point is complete
};

int exit_status(const StudyResult& result);

std::filesystem::path point_path(const std::filesystem::path& out_dir, const StudyPoint& point);

// study.csv: the rows of write_confidence_csv for every point, keyed by
// point, one column per factor (its level) and `versus`, empty for them;
// then per phase and ranked metric (ranking.hpp) each point's rank and best
// group, and every pair's difference (point − versus, point after versus in
// the study's order), with `versus` naming the other point
// (write_ranking_csv).
void write_study_csv(const Study& study, const std::vector<PointStatistics>& points, std::ostream& out);

// What `uavgeo study` prints: per phase, each point's final RMSE and MSE,
// time to 100 m and last solves, with their intervals, then per ranked
// metric the points best first and every pair's difference (print_ranking).
void print_study_report(const Study& study, const std::vector<PointStatistics>& points, std::ostream& out);

// Runs every point (every rank calls it; rank 0 writes the tables and draws).
StudyResult run_study(const Study& study, const StudyOptions& options, const MpiSession& mpi);

// `study --slurm N` (SPEC §17): the study as one Slurm job array of points ×
// shards for scripts/slurm-array.sh, instead of running it here. Writes
// DIR/slurm/configs/NAME.yaml (each point's resolved config, whose campaign
// is the point's: to_yaml round-trips), DIR/slurm/points.tsv ("NAME<tab>
// CONFIG" per point) and DIR/slurm/settings.sh, which sets the script's
// variables so that the merge job writes every point's file where run_study
// looks for it, DIR/points/NAME.h5, and then runs this study, which reuses
// them and writes study.csv, report.txt and the plots. Returns the settings
// file; throws std::runtime_error when a file cannot be written.
struct SlurmArrayOptions {
  std::int64_t shards = 4;           // per point, 1 <= shards <= trials
  std::filesystem::path executable;  // the uavgeo the jobs run
};
std::filesystem::path write_slurm_array(const Study& study, const StudyOptions& options,
                                        const SlurmArrayOptions& slurm);

}  // namespace uavgeo
