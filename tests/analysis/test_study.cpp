// `uavgeo study` (SPEC §16) end to end: the grid run as campaign files,
// study.csv against a recomputation from those files, reuse, resume after
// an interruption, and the command line's refusals.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/analysis/study.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

struct CsvRow {
  std::vector<std::string> fields;
};

// RFC 4180 fields, as write_csv_row quotes them.
std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(split_csv_line(line));
  return rows;
}

// Per trial, the squared error at each phase's last epoch, NaN without an
// estimate: from /trials/estimate and the truth, not from the code under test.
std::vector<std::vector<double>> final_squared_errors(const fs::path& path) {
  const CampaignFile file = CampaignFile::open(path, false);
  const CampaignHeader& header = file.header();
  std::vector<Vec2> estimates;
  file.read_estimates(0, header.trials, estimates);
  const int epochs = header.num_epochs();
  std::vector<std::vector<double>> errors;
  for (int k = 0; k < epochs; ++k) {
    const int phase = header.epochs.phase[static_cast<std::size_t>(k)];
    if (k + 1 < epochs && header.epochs.phase[static_cast<std::size_t>(k + 1)] == phase) continue;
    std::vector<double> phase_errors;
    for (std::int64_t n = 0; n < header.trials; ++n) {
      const Vec2 e = estimates[static_cast<std::size_t>(n * epochs + k)] - header.emitters[static_cast<std::size_t>(phase)];
      phase_errors.push_back(e.squaredNorm());
    }
    errors.push_back(phase_errors);
  }
  return errors;
}

double mean_of_finite(const std::vector<double>& values) {
  double sum = 0.0;
  int count = 0;
  for (const double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++count;
    }
  }
  return sum / count;
}

class StudyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = testing::fresh_test_directory("uavgeo_study");
    // Two phases of 8 waypoints: every path a study takes, in seconds.
    testing::write_small_study(scratch_, 6);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  fs::path study_file() const { return scratch_ / "small.yaml"; }

  Study load() const {
    StudyLoadResult loaded = load_study(study_file().string(), kMaxTrials);
    EXPECT_TRUE(loaded.study.has_value()) << (loaded.errors.empty() ? "" : loaded.errors[0].format());
    return std::move(*loaded.study);
  }

  StudyOptions options(const fs::path& out) const {
    StudyOptions o;
    o.out_dir = out;
    o.trials = 6;
    o.seed = 3;
    o.threads = 2;
    o.plotter.script = UAVGEO_PLOTTER;
    return o;
  }

  testing::ProcessResult uavgeo(std::vector<std::string> arguments,
                                const std::optional<testing::SignalWhen>& signal = std::nullopt) {
    arguments.insert(arguments.begin(), UAVGEO_EXECUTABLE);
    return testing::run_process(arguments, scratch_, signal);
  }

  fs::path scratch_;
};

TEST_F(StudyTest, BaselineIsTheTwinAtTheFactorsFirstLevel) {
  const Study study = load();
  ASSERT_EQ(study.points.size(), 4u);  // (aoa_only, hybrid) x (0, 10)
  EXPECT_EQ(baseline_point(study, 3, 0), 1u);  // hybrid,10 -> aoa_only,10
  EXPECT_EQ(baseline_point(study, 3, 1), 2u);  // hybrid,10 -> hybrid,0
  EXPECT_EQ(baseline_point(study, 1, 1), 0u);
  EXPECT_EQ(baseline_point(study, 2, 0), 0u);
}

TEST_F(StudyTest, StudyCsvEqualsARecomputationFromThePointFiles) {
  const Study study = load();
  const StudyResult result = run_study(study, options(scratch_ / "out"), MpiSession());
  ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
  ASSERT_EQ(result.point_files.size(), 4u);
  for (const StudyPoint& point : study.points) EXPECT_TRUE(fs::exists(point_path(scratch_ / "out", point)));
  EXPECT_TRUE(fs::exists(scratch_ / "out" / "plots" / "mix.png"));
  EXPECT_TRUE(fs::exists(scratch_ / "out" / "plots" / "beta.png"));
  EXPECT_TRUE(fs::exists(scratch_ / "out" / "report.txt"));

  std::map<std::string, std::vector<std::vector<double>>> errors;  // point -> phase -> trial
  for (const StudyPoint& point : study.points) errors[point.name] = final_squared_errors(point_path(scratch_ / "out", point));

  const auto rows = read_csv(scratch_ / "out" / "study.csv");
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0], (std::vector<std::string>{"point", "mix", "beta", "versus", "phase", "metric", "value",
                                                "standard_error", "ci95_low", "ci95_high"}));
  int mse_rows = 0, paired_rows = 0;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const std::vector<std::string>& row = rows[r];
    ASSERT_EQ(row.size(), 10u);
    const std::string& point = row[0];
    const auto phase = static_cast<std::size_t>(std::stoi(row[4]));
    const std::string& metric = row[5];
    ASSERT_TRUE(errors.count(point)) << point;
    // The factor columns are the point's levels.
    EXPECT_EQ(point, "mix=" + row[1] + ",beta=" + row[2]);
    if (metric == "final_mse_m2") {
      ++mse_rows;
      EXPECT_TRUE(row[3].empty());
      EXPECT_NEAR(std::stod(row[6]), mean_of_finite(errors[point][phase]), 1e-12 * std::stod(row[6])) << point;
    }
    if (metric == "paired_diff_final_sq_error_m2") {
      ++paired_rows;
      const std::string& versus = row[3];
      ASSERT_TRUE(errors.count(versus)) << versus;
      std::vector<double> differences;
      for (std::size_t n = 0; n < errors[point][phase].size(); ++n)
        differences.push_back(errors[point][phase][n] - errors[versus][phase][n]);
      EXPECT_NEAR(std::stod(row[6]), mean_of_finite(differences), 1e-9 * std::abs(std::stod(row[6])) + 1e-15)
          << point << " vs " << versus;
      // The baseline differs in one factor, which is at its first level there.
      const bool mix_differs = versus.find("mix=" + row[1] + ",") == std::string::npos;
      const bool beta_differs = !versus.ends_with(",beta=" + row[2]);
      EXPECT_NE(mix_differs, beta_differs) << point << " vs " << versus;
      EXPECT_TRUE(!mix_differs || versus.starts_with("mix=aoa_only,")) << versus;
      EXPECT_TRUE(!beta_differs || versus.ends_with(",beta=0")) << versus;
    }
  }
  EXPECT_EQ(mse_rows, 4 * 2);  // 4 points x 2 phases
  // aoa_only,10 and hybrid,0 have one baseline each, hybrid,10 two: 4 pairs x 2 phases.
  EXPECT_EQ(paired_rows, 4 * 2);
}

TEST_F(StudyTest, ASecondRunReusesEveryPointFile) {
  const Study study = load();
  ASSERT_EQ(run_study(study, options(scratch_ / "out"), MpiSession()).status, CampaignStatus::completed);
  std::vector<fs::file_time_type> written;
  for (const StudyPoint& point : study.points) written.push_back(fs::last_write_time(point_path(scratch_ / "out", point)));
  const std::string table = testing::read_text(scratch_ / "out" / "study.csv");
  ASSERT_EQ(run_study(study, options(scratch_ / "out"), MpiSession()).status, CampaignStatus::completed);
  for (std::size_t p = 0; p < study.points.size(); ++p)
    EXPECT_EQ(fs::last_write_time(point_path(scratch_ / "out", study.points[p])), written[p]) << study.points[p].name;
  EXPECT_EQ(testing::read_text(scratch_ / "out" / "study.csv"), table);
}

TEST_F(StudyTest, MoreTrialsGrowThePointFilesIntoAFreshRunsResult) {
  const Study study = load();
  ASSERT_EQ(run_study(study, options(scratch_ / "grown"), MpiSession()).status, CampaignStatus::completed);
  StudyOptions more = options(scratch_ / "grown");
  more.trials = 9;
  ASSERT_EQ(run_study(study, more, MpiSession()).status, CampaignStatus::completed);
  more.out_dir = scratch_ / "fresh";
  ASSERT_EQ(run_study(study, more, MpiSession()).status, CampaignStatus::completed);
  EXPECT_EQ(CampaignFile::open(point_path(scratch_ / "grown", study.points[0]), false).header().trials, 9);
  EXPECT_EQ(testing::read_text(scratch_ / "grown" / "study.csv"), testing::read_text(scratch_ / "fresh" / "study.csv"));
}

TEST_F(StudyTest, AnInterruptedStudyGoesOnWhereItStoppedAndEqualsAnUninterruptedOne) {
  const auto whole = uavgeo({"study", study_file().string(), "--out", (scratch_ / "whole").string(), "--threads", "2"});
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.out.find("paired differences"), std::string::npos) << whole.out;

  const std::vector<std::string> again{"study", study_file().string(), "--out", (scratch_ / "cut").string(),
                                       "--threads", "2"};
  const auto cut = uavgeo(again, testing::SignalWhen{SIGINT, "point 3 of 4"});
  ASSERT_TRUE(cut.signal_sent);
  EXPECT_EQ(cut.exit_code, 130) << cut.err;
  EXPECT_FALSE(fs::exists(scratch_ / "cut" / "study.csv"));
  const Study study = load();
  const fs::path first = point_path(scratch_ / "cut", study.points[0]);
  ASSERT_TRUE(fs::exists(first));
  const fs::file_time_type first_written = fs::last_write_time(first);

  const auto finished = uavgeo(again);
  ASSERT_EQ(finished.exit_code, 0) << finished.err;
  EXPECT_EQ(fs::last_write_time(first), first_written);  // reused, not run again
  EXPECT_EQ(testing::read_text(scratch_ / "cut" / "study.csv"), testing::read_text(scratch_ / "whole" / "study.csv"));
}

TEST_F(StudyTest, TheCommandLineWinsOverTheStudyFile) {
  const auto run = uavgeo({"study", study_file().string(), "--out", (scratch_ / "out").string(), "--trials", "3",
                           "--seed", "9", "--threads", "1"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Study study = load();
  const CampaignFile file = CampaignFile::open(point_path(scratch_ / "out", study.points[0]), false);
  EXPECT_EQ(file.header().trials, 3);
  EXPECT_EQ(file.header().seed, 9u);
  EXPECT_NE(run.err.find("4 points of"), std::string::npos) << run.err;
}

TEST_F(StudyTest, BadInputExitsWithStatusTwoAndWritesNothing) {
  std::ofstream(scratch_ / "bad.yaml") << "base: base.yaml\nfactors:\n  - {key: planner.beta_max, values: [-3]}\n";
  const auto bad = uavgeo({"study", (scratch_ / "bad.yaml").string(), "--out", (scratch_ / "out").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find((scratch_ / "bad.yaml").string() + ":3:"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(scratch_ / "out"));
  for (const std::vector<std::string>& arguments :
       std::vector<std::vector<std::string>>{{"--trials", "0"}, {"--seed", "-1"}, {"--threads", "x"}}) {
    std::vector<std::string> command{"study", study_file().string(), "--out", (scratch_ / "out").string()};
    command.insert(command.end(), arguments.begin(), arguments.end());
    const auto run = uavgeo(command);
    EXPECT_EQ(run.exit_code, 2) << arguments[0];
    EXPECT_NE(run.err.find(arguments[0]), std::string::npos) << run.err;
  }
  EXPECT_FALSE(fs::exists(scratch_ / "out"));
}

}  // namespace
}  // namespace uavgeo
