// `uavgeo study` (SPEC §16, §23) end to end: the grid run as campaign
// files, study.csv (every pair, Holm, ranks) against a recomputation from
// those files, reuse (of more trials too), resume after an interruption, and
// the command line's refusals.
#include <algorithm>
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

// study_plots.py's documented rules: a logarithmic y axis for a decade, or
// for neighbours a linear axis would merge; differences from the best point
// read from either direction of a pair's row.
TEST_F(StudyTest, PlotsUseTheirLogAxisRuleAndDifferFromTheBest) {
  const std::string script = R"(
import sys
sys.path.insert(0, sys.argv[1])
from study_plots import uses_log_axis, differences_from_best, PAIRED
assert uses_log_axis([0.045, 0.047, 2.4])      # a decade: 4.5 and 4.7 cm beside 2.4 m
assert uses_log_axis([1.0, 1.01, 5.0])         # merged on a linear axis, apart on a log one
assert not uses_log_axis([1.0, 2.0, 3.0])
assert not uses_log_axis([-1.0, 5.0])          # not all positive
assert not uses_log_axis([2.0, 2.0])
row = lambda point, versus, value, low, high: {"phase": 0, "metric": PAIRED[0], "point": point,
                                               "versus": versus, "value": value, "low": low, "high": high}
table = [row("b", "a", 2.0, 1.0, 3.0), row("c", "b", -1.0, -1.5, -0.5), row("c", "a", 1.0, 0.5, 1.5)]
d = differences_from_best(table, 0, "b")
assert d["a"] == (-2.0, -3.0, -1.0), d
assert d["c"] == (-1.0, -1.5, -0.5), d
assert d["b"][0] == 0.0, d
print("ok")
)";
  const fs::path scripts = fs::path(UAVGEO_PLOTTER).parent_path();
  const auto run = testing::run_process({"/usr/bin/python3", "-c", script, scripts.string()}, scratch_);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "ok\n") << run.err;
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
  std::map<std::string, std::size_t> index_of;
  for (std::size_t p = 0; p < study.points.size(); ++p) index_of[study.points[p].name] = p;
  std::map<std::pair<std::size_t, std::string>, double> p_values, holm;  // (phase, "point|versus")
  std::map<std::size_t, std::map<std::string, int>> ranks, best_group;  // phase -> point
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
      // Each pair once: the point after versus in the study's order.
      EXPECT_LT(index_of.at(versus), index_of.at(point)) << point << " vs " << versus;
    }
    if (metric == "paired_p_value") p_values[{phase, point + "|" + row[3]}] = std::stod(row[6]);
    if (metric == "paired_p_holm") holm[{phase, point + "|" + row[3]}] = std::stod(row[6]);
    if (metric == "rank_final_sq_error_m2") {
      EXPECT_TRUE(row[3].empty());
      ranks[phase][point] = std::stoi(row[6]);
    }
    if (metric == "best_group_final_sq_error_m2") best_group[phase][point] = std::stoi(row[6]);
  }
  EXPECT_EQ(mse_rows, 4 * 2);  // 4 points x 2 phases
  EXPECT_EQ(paired_rows, 6 * 2);  // every pair of 4 points, 2 phases
  ASSERT_EQ(p_values.size(), 12u);
  ASSERT_EQ(holm.size(), 12u);
  for (std::size_t phase = 0; phase < 2; ++phase) {
    // Holm over the phase's 6 pairs, recomputed: the k-th smallest p times
    // (7 - k), never below the one before, at most 1.
    std::vector<std::pair<double, std::string>> sorted;
    for (const auto& [key, p] : p_values)
      if (key.first == phase) sorted.emplace_back(p, key.second);
    std::sort(sorted.begin(), sorted.end());
    double running = 0.0;
    for (std::size_t k = 0; k < sorted.size(); ++k) {
      running = std::max(running, std::min(1.0, static_cast<double>(6 - k) * sorted[k].first));
      EXPECT_NEAR((holm[{phase, sorted[k].second}]), running, 1e-12) << sorted[k].second;
    }
    // Ranks follow the MSE, lowest first; the best is in its own group.
    ASSERT_EQ(ranks[phase].size(), 4u);
    for (const auto& [a, rank_a] : ranks[phase]) {
      for (const auto& [b, rank_b] : ranks[phase]) {
        if (mean_of_finite(errors[a][phase]) < mean_of_finite(errors[b][phase])) {
          EXPECT_LT(rank_a, rank_b) << a << " " << b;
        }
      }
      if (rank_a == 1) {
        EXPECT_EQ(best_group[phase][a], 1) << a;
      }
    }
  }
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

// Nothing finished is thrown away: a study asked for fewer trials than its
// point files hold keeps them byte for byte and uses their first trials,
// which are exactly the smaller campaign's.
TEST_F(StudyTest, FewerTrialsReuseThePointFilesFirstTrialsAndKeepTheFiles) {
  const std::string study = study_file().string();
  const std::string kept = (scratch_ / "kept").string();
  ASSERT_EQ(uavgeo({"study", study, "--out", kept, "--trials", "30", "--threads", "2"}).exit_code, 0);
  const Study loaded = load();
  std::vector<std::string> bytes;
  for (const StudyPoint& point : loaded.points) bytes.push_back(testing::read_text(point_path(kept, point)));

  const auto fewer = uavgeo({"study", study, "--out", kept, "--trials", "20", "--threads", "2"});
  ASSERT_EQ(fewer.exit_code, 0) << fewer.err;
  EXPECT_NE(fewer.err.find("holds 30 trials of this campaign: kept as it is, reusing the first 20 of 30"),
            std::string::npos)
      << fewer.err;
  for (std::size_t p = 0; p < loaded.points.size(); ++p)
    EXPECT_EQ(testing::read_text(point_path(kept, loaded.points[p])), bytes[p]) << loaded.points[p].name;

  const std::string fresh = (scratch_ / "fresh").string();
  ASSERT_EQ(uavgeo({"study", study, "--out", fresh, "--trials", "20", "--threads", "2"}).exit_code, 0);
  EXPECT_EQ(testing::read_text(fs::path(kept) / "study.csv"), testing::read_text(fs::path(fresh) / "study.csv"));
  EXPECT_EQ(testing::read_text(fs::path(kept) / "report.txt"), testing::read_text(fs::path(fresh) / "report.txt"));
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
