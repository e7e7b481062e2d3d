// The mission metrics over a campaign (safety_confidence.hpp): their
// intervals and smallest values against a direct computation from the
// per-trial rows, the trial limit, the rows of `summary --csv`, and files of
// format 7, whose metrics come from their trajectories or, without them, are
// said to be absent.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "montecarlo/synthetic_trials.hpp"
#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/analysis/safety_confidence.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class SafetyConfidenceTest : public ::testing::Test {
 protected:
  void SetUp() override { directory_ = testing::fresh_test_directory("uavgeo_safety"); }
  void TearDown() override { fs::remove_all(directory_); }

  // Six synthetic trials of which trial 4 is not run.
  fs::path synthetic_file() {
    const fs::path path = directory_ / "synthetic.h5";
    const CampaignHeader header = CampaignHeader::from_config(config_, 3, 6, StoreMode::summary);
    CampaignFile out = CampaignFile::create(path, header, false);
    for (std::int64_t n = 0; n < 6; ++n) {
      if (n == 4) continue;
      TrialRecord record;
      testing::fill_synthetic_trial(config_, TrialNoise(3, static_cast<std::uint64_t>(n)), record);
      out.write_trial(n, record);
    }
    out.close();
    return path;
  }

  fs::path fixture(const char* name) {
    const fs::path copy = directory_ / name;
    fs::copy_file(fs::path(UAVGEO_TEST_DATA_DIR) / name, copy);
    return copy;
  }

  MissionConfig config_ = testing::small_mission_config();
  fs::path directory_;
};

TEST_F(SafetyConfidenceTest, IntervalsAndSmallestAreThoseOfTheStoredRows) {
  const CampaignFile file = CampaignFile::open(synthetic_file(), false);
  const std::vector<PhaseSafety> safety = safety_confidence(file);
  ASSERT_EQ(safety.size(), 2u);
  for (std::size_t p = 0; p < 2; ++p) {
    const PhaseSafety& phase = safety[p];
    ASSERT_TRUE(phase.available);
    EXPECT_EQ(phase.trials, 5);
    ASSERT_EQ(phase.threat_clearance.size(), 2u);
    ASSERT_EQ(phase.final_gaps.size(), 3u);
    std::vector<double> separation, clearance1, reached, waypoint;
    for (std::int64_t n = 0; n < 6; ++n) {
      if (n == 4) continue;
      TrialRecord record;
      file.read_trial(n, record);
      separation.push_back(record.min_uav_separation[p]);
      clearance1.push_back(record.min_threat_clearance[2 * p + 1]);
      const std::int32_t w = record.waypoints_to_min_range[p];
      reached.push_back(w >= 0 ? 1.0 : 0.0);
      if (w >= 0) waypoint.push_back(w);
      EXPECT_EQ(phase.uav_separation.per_trial[static_cast<std::size_t>(n)], record.min_uav_separation[p]);
    }
    EXPECT_TRUE(std::isnan(phase.uav_separation.per_trial[4])) << "a trial not run has no value";
    const Estimate mean = mean_estimate(separation);
    EXPECT_EQ(phase.uav_separation.mean.value, mean.value);
    EXPECT_EQ(phase.uav_separation.mean.standard_error, mean.standard_error);
    EXPECT_GT(mean.standard_error, 0.0);
    EXPECT_EQ(phase.uav_separation.smallest, *std::ranges::min_element(separation));
    EXPECT_EQ(phase.threat_clearance[1].smallest, *std::ranges::min_element(clearance1));
    EXPECT_EQ(phase.threat_clearance[1].mean.value, mean_estimate(clearance1).value);
    EXPECT_EQ(phase.reaches_min_range.mean.value, mean_estimate(reached).value);
    EXPECT_EQ(std::isnan(phase.waypoints_to_min_range.mean.value), waypoint.empty());
    double gap_sum = 0.0;
    for (const SafetyMetric& gap : phase.final_gaps) gap_sum += gap.mean.value;
    EXPECT_NEAR(gap_sum, 360.0, 1e-9) << "the mean gaps of every trial's 360 degrees";
    EXPECT_LE(phase.final_gaps[0].mean.value, phase.final_gaps[2].mean.value);
    // What a ranking ranks of the threats: each trial's closest approach to any of them.
    for (std::size_t n = 0; n < phase.nearest_threat_clearance.per_trial.size(); ++n) {
      const double nearest = phase.nearest_threat_clearance.per_trial[n];
      if (std::isnan(phase.threat_clearance[0].per_trial[n])) {
        EXPECT_TRUE(std::isnan(nearest));
        continue;
      }
      EXPECT_EQ(nearest, std::min(phase.threat_clearance[0].per_trial[n], phase.threat_clearance[1].per_trial[n]));
    }
  }
  // The first three trials only.
  const std::vector<PhaseSafety> limited = safety_confidence(file, 3);
  EXPECT_EQ(limited[0].trials, 3);
  EXPECT_TRUE(std::isnan(limited[0].uav_separation.per_trial[3]));
  EXPECT_EQ(limited[0].uav_separation.per_trial[2], safety[0].uav_separation.per_trial[2]);
}

TEST_F(SafetyConfidenceTest, SummaryCsvHasEveryMetricWithItsInterval) {
  const CampaignFile file = CampaignFile::open(synthetic_file(), false);
  const std::vector<PhaseConfidence> confidence = phase_confidence(file);
  std::ostringstream csv;
  write_confidence_csv({"c"}, confidence, csv);
  const std::string text = csv.str();
  const auto row = [&](int phase, const std::string& metric) {
    const std::string start = "\"c\"," + std::to_string(phase) + "," + metric + ",";
    const std::size_t at = text.find(start);
    return at == std::string::npos ? std::string() : text.substr(at, text.find('\n', at) - at);
  };
  for (int phase = 0; phase < 2; ++phase) {
    const PhaseSafety& safety = confidence[static_cast<std::size_t>(phase)].safety;
    for (const std::string metric : {"min_threat_clearance_m_threat0", "min_threat_clearance_m_threat1",
                                     "min_uav_separation_m", "fraction_reaching_min_range", "final_gap_deg_0",
                                     "final_gap_deg_2"}) {
      const std::string line = row(phase, metric);
      ASSERT_FALSE(line.empty()) << metric << "\n" << text;
      // value, standard error and both ends of the interval: no empty field.
      EXPECT_EQ(line.find(",,"), std::string::npos) << line;
      EXPECT_NE(line.back(), ',') << line;
    }
    std::ostringstream expected;
    write_csv_row(expected, {"c"}, phase, "smallest_min_uav_separation_m",
                  Estimate{safety.uav_separation.smallest, kNaN, kNaN, kNaN});
    EXPECT_EQ(row(phase, "smallest_min_uav_separation_m") + "\n", expected.str());
    EXPECT_FALSE(row(phase, "waypoints_to_min_range").empty());
  }
  std::ostringstream report;
  print_campaign_report(file, confidence, report);
  EXPECT_NE(report.str().find("mission metrics over 5 trials"), std::string::npos) << report.str();
  EXPECT_NE(report.str().find("threat clearance, m: threat 0 "), std::string::npos) << report.str();
  EXPECT_NE(report.str().find(", smallest "), std::string::npos) << report.str();
}

// A format-7 file (main's binary: mix-all-four, 3 trials of 4 + 3
// waypoints, seed 5) still reads: with its trajectories, its metrics are
// computed from them as format 8 stores them; without (--store summary),
// it has none, and `summary` says so. Reading writes nothing.
TEST_F(SafetyConfidenceTest, FormatSevenFilesGiveMetricsFromTheirTrajectoriesOnly) {
  const fs::path full_path = fixture("campaign-format7.h5");
  const fs::path summary_path = fixture("campaign-format7-summary.h5");
  const std::string full_bytes = file_bytes(full_path);
  const std::string summary_bytes = file_bytes(summary_path);
  {
    const CampaignFile full = CampaignFile::open(full_path, false);
    ASSERT_EQ(full.header().format_version, 7);
    EXPECT_TRUE(full.has_mission_metrics());
    const ConfigLoadResult loaded = parse_mission_config(full.header().config_yaml, "config");
    ASSERT_TRUE(loaded.ok());
    const MissionGeometry geometry = MissionGeometry::from_config(*loaded.config);
    for (std::int64_t n = 0; n < 3; ++n) {
      TrialRecord record, metrics;
      full.read_trial(n, record);
      full.read_mission_metrics(n, metrics);
      for (int phase = 0; phase < 2; ++phase) {
        const auto p = static_cast<std::size_t>(phase);
        EXPECT_EQ(record.min_uav_separation[p], min_pairwise_distance(geometry, record, phase));
        EXPECT_EQ(record.min_threat_clearance[2 * p], min_threat_clearance(geometry, record, phase, geometry.threats[0]));
        EXPECT_TRUE(std::isfinite(record.min_uav_separation[p]));
      }
      EXPECT_EQ(metrics.min_uav_separation, record.min_uav_separation);
      EXPECT_EQ(metrics.final_gaps, record.final_gaps);
      EXPECT_EQ(metrics.waypoints_to_min_range, record.waypoints_to_min_range);
    }
    EXPECT_TRUE(safety_confidence(full)[1].available);

    const CampaignFile summary = CampaignFile::open(summary_path, false);
    EXPECT_FALSE(summary.has_mission_metrics());
    TrialRecord record;
    summary.read_trial(1, record);
    EXPECT_TRUE(std::ranges::all_of(record.min_uav_separation, [](double d) { return std::isnan(d); }));
    EXPECT_EQ(record.waypoints_to_min_range, (std::vector<std::int32_t>{-1, -1}));
    EXPECT_FALSE(safety_confidence(summary)[0].available);
    // compare's geometric rows: "(summary store)" only here.
    const std::vector<CampaignComparison> campaigns{compare_campaign(full), compare_campaign(summary)};
    EXPECT_TRUE(campaigns[0].has_trajectories);
    EXPECT_FALSE(campaigns[1].has_trajectories);
    std::ostringstream table;
    print_comparison(campaigns, table);
    const std::string text = table.str();
    const std::size_t row = text.find("min UAV separation (m)");
    ASSERT_NE(row, std::string::npos) << text;
    const std::string line = text.substr(row, text.find('\n', row) - row);
    EXPECT_NE(line.find("(summary store)"), std::string::npos) << line;
    EXPECT_NE(line.find("(mean "), std::string::npos) << line;
  }
  const auto summary_of = [&](const fs::path& path) {
    const fs::path csv = directory_ / (path.stem().string() + ".csv");
    const testing::ProcessResult run = testing::run_process(
        {UAVGEO_EXECUTABLE, "summary", path.string(), "--csv", csv.string()}, directory_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return std::make_pair(run.out, file_bytes(csv));
  };
  const auto [full_out, full_csv] = summary_of(full_path);
  EXPECT_NE(full_out.find("mission metrics over 3 trials"), std::string::npos) << full_out;
  EXPECT_NE(full_csv.find(",1,min_uav_separation_m,"), std::string::npos) << full_csv;
  const auto [summary_out, summary_csv] = summary_of(summary_path);
  EXPECT_NE(summary_out.find("mission metrics: n/a (summary store"), std::string::npos) << summary_out;
  EXPECT_EQ(summary_csv.find("min_uav_separation"), std::string::npos) << summary_csv;
  EXPECT_EQ(file_bytes(full_path), full_bytes);
  EXPECT_EQ(file_bytes(summary_path), summary_bytes);
}

}  // namespace
}  // namespace uavgeo
