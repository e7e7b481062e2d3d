// `uavgeo compare` numbers against a recomputation from the per-trial data of
// a small campaign, and the figures' key numbers against recorded values.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "support/reference_cases.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/analysis/ranking.hpp"
#include "uavgeo/analysis/figures.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"
#include "uavgeo/montecarlo/campaign.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

MissionConfig load_panel(const std::string& panel, const std::vector<std::string>& overrides = {}) {
  ConfigLoadResult loaded = load_mission_config(std::string(UAVGEO_CONFIGS_DIR) + "/" + panel + ".yaml", overrides);
  if (!loaded.ok()) throw std::runtime_error(loaded.errors.front().format());
  return *loaded.config;
}

// ctest runs each test in a process of its own, side by side: one file each.
fs::path scratch_file(const std::string& stem) {
  return fs::temp_directory_path() / ("uavgeo-comparison-" + stem + "-" + std::to_string(getpid()) + ".h5");
}

CampaignResult run_small_campaign(const MissionConfig& config, const fs::path& output, std::int64_t trials,
                                  StoreMode store = StoreMode::full, std::uint64_t seed = 77) {
  CampaignOptions options;
  options.seed = seed;
  options.trials = trials;
  options.threads = 2;
  options.store = store;
  options.output = output;
  options.force = true;
  const MpiSession mpi;
  return run_campaign(config, options, mission_trial_workers(config), mpi);
}

// The line of `table` (print_comparison) that holds row `name` of `phase`.
std::string table_row(const std::string& table, int phase, const std::string& name) {
  std::istringstream lines(table);
  const std::string heading = "phase " + std::to_string(phase);
  bool in_phase = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("phase ")) in_phase = line == heading;
    if (in_phase && line.starts_with("  " + name + "  ")) return line;
  }
  return {};
}

class ComparisonTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    path_ = new fs::path(scratch_file("test"));
    config_ = new MissionConfig(load_panel("fig7a", {"emitters[0].waypoints=60", "emitters[1].waypoints=60"}));
    const CampaignResult result = run_small_campaign(*config_, *path_, 6);
    ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
  }
  static void TearDownTestSuite() {
    fs::remove(*path_);
    delete path_;
    delete config_;
  }
  static fs::path* path_;
  static MissionConfig* config_;
};
fs::path* ComparisonTest::path_ = nullptr;
MissionConfig* ComparisonTest::config_ = nullptr;

TEST_F(ComparisonTest, NumbersEqualARecomputationFromTheTrials) {
  const CampaignFile file = CampaignFile::open(*path_, false);
  const CampaignComparison comparison = compare_campaign(file);
  ASSERT_EQ(comparison.phases.size(), 2u);
  EXPECT_EQ(comparison.trials_completed, 6);
  EXPECT_TRUE(comparison.has_trajectories);

  const double reach = config_->planner.min_range + config_->platform.speed * config_->platform.update_interval;
  TrialRecord record;
  for (int phase = 0; phase < 2; ++phase) {
    const int first = 60 * phase, last = first + 59;
    const Vec2& emitter = config_->emitters[static_cast<std::size_t>(phase)].position;
    double squared_error_sum = 0.0, crlb_sum = 0.0, waypoint_sum = 0.0;
    int reached = 0;
    std::vector<double> clearance(config_->threats.size(), std::numeric_limits<double>::infinity());
    double separation = std::numeric_limits<double>::infinity(), separation_sum = 0.0;
    for (int n = 0; n < 6; ++n) {
      file.read_trial(n, record);
      squared_error_sum += (record.estimates[last] - emitter).squaredNorm();
      crlb_sum += record.crlb[last].trace();
      for (int w = 0; w <= 60; ++w) {
        bool all_close = true;
        for (int i = 0; i < 3; ++i) all_close &= (record.position(first + w, i) - emitter).norm() <= reach;
        if (all_close) {
          waypoint_sum += w;
          ++reached;
          break;
        }
      }
      for (std::size_t t = 0; t < clearance.size(); ++t)
        for (int k = first; k <= last + 1; ++k)
          for (int i = 0; i < 3; ++i)
            clearance[t] = std::min(clearance[t], (record.position(k, i) - config_->threats[t].position).norm());
      double trial_separation = std::numeric_limits<double>::infinity();
      for (int k = first; k <= last + 1; ++k)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            if (i != j)
              trial_separation = std::min(trial_separation, (record.position(k, i) - record.position(k, j)).norm());
      separation = std::min(separation, trial_separation);
      separation_sum += trial_separation;
    }
    const PhaseComparison& p = comparison.phases[static_cast<std::size_t>(phase)];
    EXPECT_NEAR(p.summary.rmse, std::sqrt(squared_error_sum / 6.0), 1e-9 * p.summary.rmse);
    EXPECT_NEAR(p.summary.crlb_trace, crlb_sum / 6.0, 1e-9 * p.summary.crlb_trace);
    EXPECT_NEAR(p.summary.efficiency, (crlb_sum / 6.0) / (squared_error_sum / 6.0), 1e-9);
    EXPECT_EQ(p.trials_reaching_min_range, reached);
    if (reached > 0) {
      ASSERT_TRUE(p.mean_waypoints_to_min_range);
      EXPECT_DOUBLE_EQ(*p.mean_waypoints_to_min_range, waypoint_sum / reached);
    }
    ASSERT_EQ(p.min_threat_clearance.size(), clearance.size());
    for (std::size_t t = 0; t < clearance.size(); ++t) EXPECT_DOUBLE_EQ(p.min_threat_clearance[t], clearance[t]);
    EXPECT_DOUBLE_EQ(p.min_uav_separation, separation);
    EXPECT_NEAR(p.mean_min_uav_separation, separation_sum / 6.0, 1e-12 * separation_sum);
    double gap_sum = 0.0;
    for (const double gap : p.mean_final_gaps_deg) gap_sum += gap;
    EXPECT_NEAR(gap_sum, 360.0, 1e-9);
  }
}

// compare --csv: each campaign's rows, then per phase the ranks and every
// pair's rows, with the numbers paired_difference gives. One file given
// twice: its place on the command line tells the two apart.
TEST_F(ComparisonTest, CsvHoldsEveryCampaignTheRanksAndEveryPair) {
  const CampaignFile file = CampaignFile::open(*path_, false);
  const std::vector<CampaignComparison> campaigns{compare_campaign(file), compare_campaign(file)};
  std::ostringstream out;
  write_comparison_csv(campaigns, out);
  const std::string csv = out.str();
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "campaign,versus,phase,metric,value,standard_error,ci95_low,ci95_high");
  // Quoted, as RFC 4180 lets any name be.
  const std::string first = "\"" + path_->string() + " (1)\"";
  const std::string second = "\"" + path_->string() + " (2)\"";
  EXPECT_NE(csv.find(first + ",\"\",0,final_mse_m2,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(second + ",\"\",1,final_converged,"), std::string::npos) << csv;
  // A campaign against itself: the difference is exactly 0, p 1, and both rank first.
  EXPECT_NE(csv.find(second + "," + first + ",0,paired_diff_final_sq_error_m2,0,0,0,0\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(second + "," + first + ",1,paired_p_value,1,,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(second + "," + first + ",1,paired_p_holm,1,,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(second + "," + first + ",1,paired_trials,6,,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(second + ",\"\",0,rank_final_sq_error_m2,1,,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(first + ",\"\",0,best_group_final_sq_error_m2,1,,,\n"), std::string::npos) << csv;
  std::size_t rows = 0;
  for (const char c : csv) rows += c == '\n';
  // The mission metrics of fig7a's 2 threats and 3 UAVs: a clearance and its
  // smallest per threat, the nearest of them, the separation and its
  // smallest, the waypoint to d_min and the fraction reaching it, and the 3 gaps.
  const std::size_t mission_metrics = 2 * 2 + 1 + 2 + 2 + 3;
  const std::size_t per_phase = 10 + kEstimatorStatuses.size() + 4 + mission_metrics;
  // No trial of these short phases reaches the d_min circle: its waypoint has
  // no mean and is not ranked; the three other ranked metrics are.
  EXPECT_NE(csv.find(first + ",\"\",0,waypoints_to_min_range,,"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("rank_waypoints_to_min_range"), std::string::npos) << csv;
  EXPECT_NE(csv.find(second + "," + first + ",1,paired_p_holm_min_uav_separation_m,1,,,\n"), std::string::npos) << csv;
  const std::size_t ranked_metrics = kRankedMetrics.size() - 1;
  // Per phase and ranked metric: 2 campaigns' rank and group, one pair's 5 rows.
  EXPECT_EQ(rows, 1 + 2 * 2 * per_phase + 2 * ranked_metrics * (2 * 2 + 5));
}

TEST_F(ComparisonTest, TableHasAColumnPerCampaignEveryRowAndTheRanking) {
  const CampaignFile file = CampaignFile::open(*path_, false);
  const std::vector<CampaignComparison> campaigns{compare_campaign(file), compare_campaign(file)};
  std::ostringstream out;
  print_comparison(campaigns, out);
  const std::string table = out.str();
  for (const char* row :
       {"final MSE (m^2), +/- SE [95%]", "final RMSE (m) [95%]", "final sqrt(CRLB) (m)", "efficiency CRLB/MSE [95%]",
        "waypoints to RMSE < 1 km [95%]", "waypoints to RMSE < 100 m [95%]", "last solve: converged/carried/none",
        "waypoints to d_min circle", "final gaps (deg)", "min threat clearance (m)", "min UAV separation (m)",
        "phase 0", "phase 1", "final squared error (m^2), lower is better", "(best)", "paired on 6 trials"})
    EXPECT_NE(table.find(row), std::string::npos) << row << "\n" << table;
  const std::string header = table.substr(0, table.find('\n'));
  EXPECT_NE(header.find(path_->string() + " (1)"), std::string::npos) << table;
  EXPECT_NE(header.find(path_->string() + " (2)"), std::string::npos) << table;
  EXPECT_NE(table.find(interval_text(campaigns[0].phases[0].confidence.rmse)), std::string::npos) << table;
  // A campaign against itself: an exact zero difference, and both in the best group.
  EXPECT_NE(table.find("0.00 [0.00, 0.00], p 1 (Holm 1)"), std::string::npos) << table;
  EXPECT_NE(table.find("  1 *  "), std::string::npos) << table;
}

// Columns are named by the mission, the file name where two share a
// mission; campaigns of one seed but fewer trials pair on the shared
// trials, those of another seed are compared unpaired, and the table says so.
TEST_F(ComparisonTest, LabelsAreMissionNamesAndThePairingIsSaid) {
  const fs::path fewer = scratch_file("fewer"), other_seed = scratch_file("seed"), renamed = scratch_file("renamed");
  MissionConfig other_name = *config_;
  other_name.name = "other-mission";
  ASSERT_EQ(run_small_campaign(*config_, fewer, 4).status, CampaignStatus::completed);
  ASSERT_EQ(run_small_campaign(*config_, other_seed, 5, StoreMode::full, 78).status, CampaignStatus::completed);
  ASSERT_EQ(run_small_campaign(other_name, renamed, 6).status, CampaignStatus::completed);
  const std::vector<CampaignComparison> campaigns{
      compare_campaign(CampaignFile::open(*path_, false)), compare_campaign(CampaignFile::open(fewer, false)),
      compare_campaign(CampaignFile::open(other_seed, false)), compare_campaign(CampaignFile::open(renamed, false))};
  EXPECT_EQ(campaign_labels(campaigns),
            (std::vector<std::string>{path_->filename().string(), fewer.filename().string(),
                                      other_seed.filename().string(), "other-mission"}));
  std::ostringstream out;
  print_comparison(campaigns, out);
  const std::string table = out.str();
  const std::string a = path_->filename().string(), b = fewer.filename().string(), c = other_seed.filename().string();
  EXPECT_NE(table.find(b + " - " + a + ": "), std::string::npos) << table;
  EXPECT_NE(table.find("paired on the 4 shared trials"), std::string::npos) << table;
  EXPECT_NE(table.find(c + " - " + a + ": "), std::string::npos) << table;
  EXPECT_NE(table.find("unpaired (Welch: other seeds), 5 and 6 trials"), std::string::npos) << table;
  EXPECT_NE(table.find("other-mission - " + a + ": "), std::string::npos) << table;
  std::ostringstream csv;
  write_comparison_csv(campaigns, csv);
  EXPECT_NE(csv.str().find("\"" + c + "\",\"" + a + "\",0,welch_diff_final_sq_error_m2,"), std::string::npos);
  EXPECT_NE(csv.str().find("\"" + b + "\",\"" + a + "\",0,paired_trials,4,,,"), std::string::npos);
  for (const fs::path& path : {fewer, other_seed, renamed}) fs::remove(path);
}

TEST_F(ComparisonTest, SeparationRowShowsTheClosestPairOverTrialsAndTheMeanOfEachTrialsClosest) {
  const std::vector<CampaignComparison> campaigns{compare_campaign(CampaignFile::open(*path_, false))};
  std::ostringstream out;
  print_comparison(campaigns, out);
  for (int phase = 0; phase < 2; ++phase) {
    const PhaseComparison& p = campaigns[0].phases[static_cast<std::size_t>(phase)];
    // fig7a's UAVs stay metres apart and more, where length_text gives decimetres.
    ASSERT_GT(p.min_uav_separation, 1.0);
    ASSERT_GE(p.mean_min_uav_separation, p.min_uav_separation);
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.1f (mean %.1f)", p.min_uav_separation, p.mean_min_uav_separation);
    const std::string row = table_row(out.str(), phase, "min UAV separation (m)");
    EXPECT_NE(row.find(cell), std::string::npos) << "phase " << phase << ": " << cell << "\n" << out.str();
  }
}

// A --store summary file of format 8 has the mission metrics as stored per
// trial (one older than 8 says "(summary store)": test_safety_confidence).
TEST(ComparisonRows, SeparationNeedsTwoUavsButNoTrajectories) {
  const fs::path summary_store = scratch_file("summary-store");
  const fs::path one_uav = scratch_file("one-uav");
  const std::vector<std::string> short_phases{"emitters[0].waypoints=10", "emitters[1].waypoints=10"};
  const CampaignResult summary_run =
      run_small_campaign(load_panel("fig7a", short_phases), summary_store, 2, StoreMode::summary);
  ASSERT_EQ(summary_run.status, CampaignStatus::completed) << summary_run.message;
  // One AOA UAV measures one bearing per epoch: only the cumulative FIM is regular.
  MissionConfig single = load_panel("fig6a", short_phases);
  single.uavs.resize(1);
  single.planner.fim = PlannerFim::cumulative;
  const CampaignResult single_run = run_small_campaign(single, one_uav, 2);
  ASSERT_EQ(single_run.status, CampaignStatus::completed) << single_run.message;

  const std::vector<CampaignComparison> campaigns{compare_campaign(CampaignFile::open(summary_store, false)),
                                                  compare_campaign(CampaignFile::open(one_uav, false))};
  fs::remove(summary_store);
  fs::remove(one_uav);
  std::ostringstream out;
  print_comparison(campaigns, out);
  for (int phase = 0; phase < 2; ++phase) {
    const std::string row = table_row(out.str(), phase, "min UAV separation (m)");
    EXPECT_EQ(row.find("(summary store)"), std::string::npos) << out.str();
    const PhaseComparison& p = campaigns[0].phases[static_cast<std::size_t>(phase)];
    ASSERT_GT(p.min_uav_separation, 1.0);
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.1f (mean %.1f)", p.min_uav_separation, p.mean_min_uav_separation);
    const std::size_t summary_cell = row.find(cell);
    ASSERT_NE(summary_cell, std::string::npos) << cell << "\n" << out.str();
    EXPECT_NE(row.find("one UAV", summary_cell), std::string::npos) << out.str();
  }
  const PhaseComparison& single_phase = campaigns[1].phases[0];
  EXPECT_TRUE(std::isinf(single_phase.min_uav_separation) && std::isinf(single_phase.mean_min_uav_separation));
}

// Key numbers of the figures (trial 0 of the default seed of `uavgeo
// figures`): recorded in tests/data/figure_key_numbers.json. When the model
// changes on purpose, rerun with UAVGEO_UPDATE_GOLDEN=1 to record new values,
// and say why in the commit. The tolerances (0.01°, 1 m) absorb rounding-level
// differences between builds and are far below any change of the model.
TEST(FigureKeyNumbers, MatchTheRecordedValues) {
  const std::uint64_t figures_seed = FiguresOptions{}.seed;
  nlohmann::json actual;
  for (const std::string& panel : kPaperPanels) {
    const MissionConfig config = load_panel(panel);
    const MissionGeometry geometry = MissionGeometry::from_config(config);
    MleEstimator estimator(EstimatorSetup::from_config(config));
    MissionRunner runner(config, estimator);
    const TrialNoise noise(figures_seed, 0);
    TrialRecord record;
    runner.run(noise, record);
    for (int phase = 0; phase < geometry.num_phases(); ++phase) {
      nlohmann::json numbers;
      numbers["final_gaps_deg"] = final_angular_gaps_deg(geometry, record, phase);
      const auto waypoints = waypoints_to_min_range(geometry, record, phase);
      numbers["waypoints_to_min_range"] = waypoints ? *waypoints : -1;
      std::vector<double> clearances;
      for (const ThreatConfig& threat : geometry.threats)
        clearances.push_back(min_threat_clearance(geometry, record, phase, threat));
      numbers["min_threat_clearance_m"] = clearances;
      actual[panel].push_back(numbers);
    }
  }
  const fs::path golden = fs::path(UAVGEO_TEST_DATA_DIR) / "figure_key_numbers.json";
  if (const char* update = std::getenv("UAVGEO_UPDATE_GOLDEN"); update && std::string(update) == "1") {
    std::ofstream(golden) << actual.dump(1) << "\n";
    GTEST_SKIP() << "recorded " << golden;
  }
  const nlohmann::json expected = testing::load_reference("figure_key_numbers.json");
  for (const std::string& panel : kPaperPanels) {
    ASSERT_TRUE(expected.contains(panel)) << panel << " missing from " << golden;
    for (std::size_t phase = 0; phase < actual[panel].size(); ++phase) {
      const auto& a = actual[panel][phase];
      const auto& e = expected[panel][phase];
      SCOPED_TRACE(panel + " phase " + std::to_string(phase));
      EXPECT_EQ(a["waypoints_to_min_range"], e["waypoints_to_min_range"]);
      for (std::size_t g = 0; g < 3; ++g)
        EXPECT_NEAR(a["final_gaps_deg"][g].get<double>(), e["final_gaps_deg"][g].get<double>(), 1e-2);
      ASSERT_EQ(a["min_threat_clearance_m"].size(), e["min_threat_clearance_m"].size());
      for (std::size_t t = 0; t < a["min_threat_clearance_m"].size(); ++t)
        EXPECT_NEAR(a["min_threat_clearance_m"][t].get<double>(), e["min_threat_clearance_m"][t].get<double>(), 1.0);
    }
  }
}

}  // namespace
}  // namespace uavgeo
