// `uavgeo replay` (SPEC §17): every trial of real campaigns, run at one and
// two threads and with every sensor kind, re-runs and re-estimates equal to
// what was stored; a copy with one stored value changed is caught, naming
// the dataset and element, by the mode that checks that dataset; files and
// trials that cannot be replayed are refused with status 2.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "support/h5_edit.hpp"
#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/core/trial_record.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/replay.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::ProcessResult;
using testing::run_process;
using testing::set_element;

constexpr int kTrials = 4;
// Every per-trial dataset (kTrialFields), in file order.
const std::vector<std::string> kAllDatasets = [] {
  std::vector<std::string> paths;
  for (const TrialField& field : kTrialFields) paths.push_back("/trials/" + std::string(field.name));
  return paths;
}();
// What a re-estimate starts from rather than recomputes.
const std::vector<std::string> kReestimationInputs{"/trials/uav_positions", "/trials/measurements",
                                                   "/trials/projected"};
// What a re-estimate recomputes, and all a --store summary file keeps: the rest.
const std::vector<std::string> kComputedDatasets = [] {
  std::vector<std::string> paths;
  for (const std::string& path : kAllDatasets)
    if (std::ranges::find(kReestimationInputs, path) == kReestimationInputs.end()) paths.push_back(path);
  return paths;
}();

std::string joined(const std::vector<std::string>& paths) {
  std::string text;
  for (const std::string& path : paths) text += (text.empty() ? "" : ", ") + path;
  return text;
}

std::string text_of(double value) {
  std::array<char, 40> digits{};
  std::snprintf(digits.data(), digits.size(), "%.17g", value);
  return digits.data();
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Short missions (10 + 10 waypoints), so that replaying every trial is quick.
class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = testing::fresh_process_directory("uavgeo_replay_shared");
    const auto campaign = [](const char* config, const fs::path& out, int threads, std::vector<std::string> extra) {
      std::vector<std::string> argv{UAVGEO_EXECUTABLE, "campaign", std::string(UAVGEO_CONFIGS_DIR) + "/" + config,
                                    "--trials", std::to_string(kTrials), "--seed", "11", "--out", out.string(),
                                    "--threads", std::to_string(threads), "--set", "emitters[0].waypoints=10",
                                    "--set", "emitters[1].waypoints=10"};
      argv.insert(argv.end(), extra.begin(), extra.end());
      const ProcessResult result = run_process(argv, shared_);
      if (result.exit_code != 0) setup_error_ += out.string() + ": " + result.err;
    };
    campaign("fig7a.yaml", one_thread(), 1, {});
    campaign("fig7a.yaml", two_threads(), 2, {});
    // Every kind, FDOA's velocities among them, and the cumulative-FIM planner.
    campaign("mix-all-four.yaml", mix(), 2, {"--set", "planner.fim=cumulative"});
    campaign("fig7a.yaml", summary_store(), 2, {"--store", "summary"});
  }
  static void TearDownTestSuite() { fs::remove_all(shared_); }
  static fs::path one_thread() { return shared_ / "fig7a-1.h5"; }
  static fs::path two_threads() { return shared_ / "fig7a-2.h5"; }
  static fs::path mix() { return shared_ / "mix.h5"; }
  static fs::path summary_store() { return shared_ / "summary.h5"; }

  void SetUp() override {
    ASSERT_EQ(setup_error_, "");
    directory_ = testing::fresh_test_directory("uavgeo_replay");
  }
  void TearDown() override { fs::remove_all(directory_); }

  ProcessResult replay(const fs::path& file, const std::string& trial, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{UAVGEO_EXECUTABLE, "replay", file.string(), "--trial", trial};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run_process(argv, directory_);
  }

  // A copy of the two-thread campaign in this test's directory.
  fs::path copy_of_campaign(const char* name) {
    const fs::path copy = directory_ / name;
    fs::copy_file(two_threads(), copy);
    return copy;
  }

  inline static fs::path shared_;
  inline static std::string setup_error_;
  fs::path directory_;
};

TEST_F(ReplayTest, EveryTrialRerunsAndReestimatesEqual) {
  for (const fs::path& path : {one_thread(), two_threads(), mix()}) {
    const CampaignFile file = CampaignFile::open(path, false);
    for (std::int64_t n = 0; n < kTrials; ++n) {
      const ReplayResult rerun = replay_trial(file, {.trial = n, .mode = ReplayMode::rerun});
      EXPECT_TRUE(rerun.equal()) << path << " trial " << n << ": " << rerun.comparison.first->dataset << " "
                                 << rerun.comparison.first->element;
      EXPECT_EQ(rerun.compared, kAllDatasets);
      EXPECT_TRUE(rerun.taken.empty());
      const ReplayResult reestimated = replay_trial(file, {.trial = n, .mode = ReplayMode::re_estimate});
      EXPECT_TRUE(reestimated.equal()) << path << " trial " << n << ": " << reestimated.comparison.first->dataset
                                       << " " << reestimated.comparison.first->element;
      EXPECT_EQ(reestimated.compared, kComputedDatasets);
      EXPECT_EQ(reestimated.taken, kReestimationInputs);
    }
  }
}

// The mission metrics the trial worker stored are mission_metrics.hpp's on
// the positions the file holds (what `compare` computed from the
// trajectories before format 8), and a --store summary file of the same
// seed holds the same bits without the positions.
TEST_F(ReplayTest, MissionMetricsAreStoredInBothModesAsComputedFromThePositions) {
  const CampaignFile full = CampaignFile::open(two_threads(), false);
  const CampaignFile summary = CampaignFile::open(summary_store(), false);
  ASSERT_TRUE(summary.has_mission_metrics());
  const ConfigLoadResult loaded = parse_mission_config(full.header().config_yaml, "config");
  ASSERT_TRUE(loaded.ok());
  const MissionGeometry geometry = MissionGeometry::from_config(*loaded.config);
  ASSERT_EQ(geometry.threats.size(), 2u);
  for (std::int64_t n = 0; n < kTrials; ++n) {
    TrialRecord record, kept;
    full.read_trial(n, record);
    summary.read_mission_metrics(n, kept);
    for (int phase = 0; phase < geometry.num_phases(); ++phase) {
      const auto p = static_cast<std::size_t>(phase);
      for (std::size_t t = 0; t < geometry.threats.size(); ++t) {
        EXPECT_EQ(record.min_threat_clearance[2 * p + t],
                  min_threat_clearance(geometry, record, phase, geometry.threats[t]));
      }
      EXPECT_EQ(record.min_uav_separation[p], min_pairwise_distance(geometry, record, phase));
      EXPECT_GT(record.min_uav_separation[p], 0.0);
      const std::optional<int> waypoint = waypoints_to_min_range(geometry, record, phase);
      EXPECT_EQ(record.waypoints_to_min_range[p], waypoint.value_or(-1));
      const std::vector<double> gaps = final_angular_gaps_deg(geometry, record, phase);
      EXPECT_EQ(std::vector<double>(record.final_gaps.begin() + 3 * phase, record.final_gaps.begin() + 3 * phase + 3),
                gaps);
    }
    EXPECT_EQ(kept.min_threat_clearance, record.min_threat_clearance) << "trial " << n;
    EXPECT_EQ(kept.min_uav_separation, record.min_uav_separation) << "trial " << n;
    EXPECT_EQ(kept.waypoints_to_min_range, record.waypoints_to_min_range) << "trial " << n;
    EXPECT_EQ(kept.final_gaps, record.final_gaps) << "trial " << n;
  }
}

TEST_F(ReplayTest, ASummaryStoreFileRerunsEqualOnTheDatasetsItKeeps) {
  const CampaignFile file = CampaignFile::open(summary_store(), false);
  for (std::int64_t n = 0; n < kTrials; ++n) {
    const ReplayResult result = replay_trial(file, {.trial = n});
    EXPECT_TRUE(result.equal()) << "trial " << n;
    EXPECT_EQ(result.compared, kComputedDatasets);
  }
}

TEST_F(ReplayTest, TheCommandReportsEqualityWithStatus0AndWritesNothing) {
  const std::string before = file_bytes(two_threads());
  const ProcessResult rerun = replay(two_threads(), "3");
  EXPECT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_NE(rerun.out.find("trial 3 of " + two_threads().string() +
                           " re-run from its config and seed 11: equal to the stored datasets, bit for bit"),
            std::string::npos)
      << rerun.out;
  EXPECT_NE(rerun.out.find("compared: " + joined(kAllDatasets) + "\n"), std::string::npos)
      << rerun.out;
  const ProcessResult reestimated = replay(mix(), "1", {"--re-estimate"});
  EXPECT_EQ(reestimated.exit_code, 0) << reestimated.err;
  EXPECT_NE(reestimated.out.find("re-estimated from its stored measurements and UAV positions: equal"),
            std::string::npos)
      << reestimated.out;
  EXPECT_NE(reestimated.out.find("taken from the file: " + joined(kReestimationInputs) + "\n"), std::string::npos)
      << reestimated.out;
  EXPECT_EQ(file_bytes(two_threads()), before);
  EXPECT_TRUE(fs::is_empty(directory_));
}

// The epoch of trial `trial` whose estimate is the solve's own (converged),
// late in phase 0, so that a changed measurement there changes it.
int converged_epoch(const fs::path& path, std::int64_t trial) {
  TrialRecord record;
  CampaignFile::open(path, false).read_trial(trial, record);
  for (int k = 8; k > 0; --k)
    if (record.estimator_status[static_cast<std::size_t>(k)] == static_cast<std::int8_t>(EstimatorStatus::converged))
      return k;
  return -1;
}

TEST_F(ReplayTest, AChangedEstimateIsCaughtByBothModesNamingTheElement) {
  const fs::path copy = copy_of_campaign("estimate.h5");
  TrialRecord record;
  CampaignFile::open(copy, false).read_trial(2, record);
  const int k = 17;
  const double stored = record.estimates[k].x();
  ASSERT_TRUE(std::isfinite(stored));
  const double changed = std::nextafter(stored, std::numeric_limits<double>::infinity());  // one ulp
  set_element<double>(copy, "/trials/estimate", {2, static_cast<hsize_t>(k), 0}, changed);
  const std::string expected = "first difference: /trials/estimate[2, 17, 0] (trial 2, epoch 17, x): stored " +
                               text_of(changed) + ", replayed " + text_of(stored) + "\n";
  for (const std::vector<std::string>& mode : {std::vector<std::string>{}, std::vector<std::string>{"--re-estimate"}}) {
    const ProcessResult result = replay(copy, "2", mode);
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_NE(result.out.find("differs from the stored datasets"), std::string::npos) << result.out;
    EXPECT_NE(result.out.find(expected), std::string::npos) << result.out;
    EXPECT_NE(result.out.find("datasets that differ: /trials/estimate\n"), std::string::npos) << result.out;
  }
  EXPECT_EQ(replay(copy, "1").exit_code, 0);  // the other trials are untouched
}

TEST_F(ReplayTest, AChangedMeasurementIsCaughtByTheRerunAndShowsInTheReestimate) {
  const fs::path copy = copy_of_campaign("measurement.h5");
  const int k = converged_epoch(copy, 1);
  ASSERT_GT(k, 0);
  TrialRecord record;
  CampaignFile::open(copy, false).read_trial(1, record);
  // Epoch k, repeat 0, UAV 2, slot 0 (aoa), 1 mrad off.
  const std::size_t at = (static_cast<std::size_t>(k) * 3 + 2) * 2;
  set_element<double>(copy, "/trials/measurements", {1, static_cast<hsize_t>(k), 0, 2, 0},
                      record.measurements[at] + 1e-3);
  const std::string epoch = std::to_string(k);

  const ProcessResult rerun = replay(copy, "1");
  EXPECT_EQ(rerun.exit_code, 1) << rerun.err;
  EXPECT_NE(rerun.out.find("first difference: /trials/measurements[1, " + epoch + ", 0, 2, 0] (trial 1, epoch " +
                           epoch + ", repeat 0, uav 2, aoa): stored "),
            std::string::npos)
      << rerun.out;
  // The re-estimate takes the measurement as stored: the estimate it gives
  // at that epoch is what differs.
  const ProcessResult reestimated = replay(copy, "1", {"--re-estimate"});
  EXPECT_EQ(reestimated.exit_code, 1) << reestimated.err;
  EXPECT_NE(reestimated.out.find("first difference: /trials/estimate[1, " + epoch + ", 0] (trial 1, epoch " + epoch +
                                 ", x): stored "),
            std::string::npos)
      << reestimated.out;
}

TEST_F(ReplayTest, EachModeCatchesTheDatasetsItChecks) {
  struct Case {
    const char* dataset;
    std::vector<hsize_t> element;
    const char* words;
    bool reestimate_catches;  // as a difference of its own or in the estimates
  };
  const std::vector<Case> cases{
      {"/trials/uav_positions", {0, 6, 1, 0}, "(trial 0, s(6), uav 1, x)", true},
      {"/trials/projected", {0, 4, 2}, "(trial 0, epoch 4, uav 2)", false},
      {"/trials/crlb", {0, 12, 0, 1}, "(trial 0, epoch 12, xy)", true},
      {"/trials/covariance", {0, 15, 1, 1}, "(trial 0, epoch 15, yy)", true},
      {"/trials/estimator_status", {0, 3}, "(trial 0, epoch 3)", true},
      {"/trials/estimator_iterations", {0, 9}, "(trial 0, epoch 9)", true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.dataset);
    const fs::path copy = copy_of_campaign((fs::path(c.dataset).filename().string() + ".h5").c_str());
    const std::string dataset = c.dataset;
    if (dataset == "/trials/uav_positions" || dataset == "/trials/crlb" || dataset == "/trials/covariance") {
      set_element<double>(copy, c.dataset, c.element, 1.5e4);
    } else if (dataset == "/trials/projected") {
      set_element<std::uint8_t>(copy, c.dataset, c.element, 4);
    } else if (dataset == "/trials/estimator_status") {
      set_element<std::int8_t>(copy, c.dataset, c.element, static_cast<std::int8_t>(EstimatorStatus::solver_failure));
    } else {
      set_element<std::int32_t>(copy, c.dataset, c.element, 123456);
    }
    const ProcessResult rerun = replay(copy, "0");
    EXPECT_EQ(rerun.exit_code, 1) << rerun.out;
    EXPECT_NE(rerun.out.find("first difference: " + dataset), std::string::npos) << rerun.out;
    EXPECT_NE(rerun.out.find(c.words), std::string::npos) << rerun.out;
    const ProcessResult reestimated = replay(copy, "0", {"--re-estimate"});
    EXPECT_EQ(reestimated.exit_code, c.reestimate_catches ? 1 : 0) << reestimated.out;
  }
}

TEST_F(ReplayTest, ComparisonIsBitForBitAndReportsTheEarliestEpoch) {
  const CampaignFile file = CampaignFile::open(two_threads(), false);
  const CampaignHeader& header = file.header();
  TrialRecord a;
  file.read_trial(0, a);
  TrialRecord b = a;
  EXPECT_FALSE(compare_trial_rows(header, 0, a, b, kAllDatasets).first);

  // A NaN of other bits is another value; the texts alike, the bits tell them apart.
  a.estimates[0].x() = std::numeric_limits<double>::quiet_NaN();
  b.estimates[0].x() = std::bit_cast<double>(std::bit_cast<std::uint64_t>(a.estimates[0].x()) | 1);
  TrialComparison comparison = compare_trial_rows(header, 0, a, b, kAllDatasets);
  ASSERT_TRUE(comparison.first);
  EXPECT_EQ(comparison.first->dataset, "/trials/estimate");
  EXPECT_EQ(comparison.first->index, (std::vector<std::uint64_t>{0, 0, 0}));
  EXPECT_NE(comparison.first->a_value, comparison.first->b_value);
  EXPECT_NE(comparison.first->a_value.find("bits 0x7ff8"), std::string::npos) << comparison.first->a_value;
  b.estimates[0] = a.estimates[0];

  // 0 and -0 differ; the earlier epoch is reported though its dataset comes later in the file.
  a.crlb[2](1, 0) = 0.0;
  b.crlb[2](1, 0) = -0.0;
  b.uav_positions[3 * 5].y() += 1.0;  // s(5), UAV 0
  comparison = compare_trial_rows(header, 0, a, b, kAllDatasets);
  ASSERT_TRUE(comparison.first);
  EXPECT_EQ(comparison.first->dataset, "/trials/crlb");
  EXPECT_EQ(comparison.first->element, "trial 0, epoch 2, yx");
  EXPECT_EQ(comparison.differing, (std::vector<std::string>{"/trials/uav_positions", "/trials/crlb"}));
  // Only the datasets named are compared.
  comparison = compare_trial_rows(header, 0, a, b, std::vector<std::string>{"/trials/uav_positions"});
  ASSERT_TRUE(comparison.first);
  EXPECT_EQ(comparison.first->element, "trial 0, s(5), uav 0, y");
  EXPECT_THROW(compare_trial_rows(header, 0, a, b, std::vector<std::string>{"/trials/nothing"}),
               std::invalid_argument);

  // A metric of phase 0 (10 epochs) counts as of s(10), the last position
  // it is computed from: after an estimate of epoch 5, before one of 15.
  b = a;
  b.final_gaps[1] += 1.0;
  b.estimates[5].x() += 1.0;
  comparison = compare_trial_rows(header, 0, a, b, kAllDatasets);
  ASSERT_TRUE(comparison.first);
  EXPECT_EQ(comparison.first->dataset, "/trials/estimate");
  EXPECT_EQ(comparison.differing, (std::vector<std::string>{"/trials/estimate", "/trials/final_gaps"}));
  b.estimates[5] = a.estimates[5];
  b.estimates[15].x() += 1.0;
  comparison = compare_trial_rows(header, 0, a, b, kAllDatasets);
  ASSERT_TRUE(comparison.first);
  EXPECT_EQ(comparison.first->dataset, "/trials/final_gaps");
  EXPECT_EQ(comparison.first->element, "trial 0, phase 0, uav 1");
}

TEST_F(ReplayTest, ATrialThatCannotBeReplayedIsRefusedWithStatus2) {
  // An interrupted campaign: trial 0 written and marked, trial 1 not.
  const fs::path partial = directory_ / "cut.h5.partial";
  {
    const CampaignFile source = CampaignFile::open(two_threads(), false);
    TrialRecord record;
    source.read_trial(0, record);
    CampaignFile cut = CampaignFile::create(partial, source.header(), false);
    cut.write_trial(0, record);
    cut.close();
  }
  const fs::path text = directory_ / "notes.h5";
  std::ofstream(text) << "not a campaign\n";
  const fs::path missing = directory_ / "missing.h5";

  struct Refusal {
    fs::path file;
    std::string trial;
    std::vector<std::string> extra;
    std::string message;
  };
  const std::vector<Refusal> refusals{
      {two_threads(), "4", {}, two_threads().string() + " has no trial 4: it holds 4 trials, 0 to 3"},
      {two_threads(), "-1", {}, "--trial: expected a whole number from 0"},
      {two_threads(), "two", {}, "--trial: expected a whole number from 0"},
      {partial, "1", {}, partial.string() + ": trial 1 is not completed (/trials/completed[1] = 0; 1 of 4 trials are)"},
      {summary_store(), "0", {"--re-estimate"},
       summary_store().string() + " was stored with --store summary, without /trials/measurements and "
                                  "/trials/uav_positions: --re-estimate needs a --store full campaign"},
      {text, "0", {}, text.string()},
      {missing, "0", {}, missing.string() + ": no such file"},
  };
  for (const Refusal& refusal : refusals) {
    const ProcessResult result = replay(refusal.file, refusal.trial, refusal.extra);
    EXPECT_EQ(result.exit_code, 2) << refusal.file << " --trial " << refusal.trial << ": " << result.err;
    EXPECT_NE(result.err.find("uavgeo replay: error: "), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(refusal.message), std::string::npos) << result.err;
    EXPECT_EQ(result.out, "");
  }
  const ProcessResult no_trial = run_process({UAVGEO_EXECUTABLE, "replay", two_threads().string()}, directory_);
  EXPECT_EQ(no_trial.exit_code, 2);
  // The completed trial of the interrupted campaign replays.
  EXPECT_EQ(replay(partial, "0").exit_code, 0);
}

// replay --print and --plot (issue 24): the trial itself, not only the verdict.
std::vector<std::vector<std::string>> table_rows(const std::string& out, const std::string& header) {
  std::vector<std::vector<std::string>> rows;
  const std::size_t start = out.find(header + "\n");
  if (start == std::string::npos) return rows;
  std::istringstream lines(out.substr(start + header.size() + 1));
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> cells;
    std::istringstream fields(line);
    for (std::string cell; fields >> cell;) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST_F(ReplayTest, PrintShowsTheStoredTrialEpochByEpoch) {
  const std::string before = file_bytes(two_threads());
  const ProcessResult printed = replay(two_threads(), "2", {"--print"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  EXPECT_NE(printed.out.find("equal to the stored datasets, bit for bit"), std::string::npos) << printed.out;
  const std::vector<std::vector<std::string>> rows = table_rows(
      printed.out,
      "epoch phase waypoint     estimate_x_m     estimate_y_m        error_m sqrt_trace_crlb_m  status");
  ASSERT_EQ(rows.size(), 20u) << printed.out;
  const CampaignFile file = CampaignFile::open(two_threads(), false);
  TrialRecord record;
  file.read_trial(2, record);
  const Vec2 emitters[] = {file.header().emitters[0], file.header().emitters[1]};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::vector<std::string>& row = rows[k];
    ASSERT_EQ(row.size(), 8u) << k;
    const std::size_t phase = k < 10 ? 0 : 1;
    EXPECT_EQ(row[0], std::to_string(k));
    EXPECT_EQ(row[1], std::to_string(phase));
    EXPECT_EQ(row[2], std::to_string(k % 10));
    const Vec2 estimate(std::stod(row[3]), std::stod(row[4]));
    if (std::isnan(record.estimates[k].x())) {
      EXPECT_TRUE(std::isnan(estimate.x()) && std::isnan(std::stod(row[5]))) << k;
    } else {
      EXPECT_NEAR(estimate.x(), record.estimates[k].x(), 1e-9 * std::abs(record.estimates[k].x()) + 1e-6) << k;
      EXPECT_NEAR(estimate.y(), record.estimates[k].y(), 1e-9 * std::abs(record.estimates[k].y()) + 1e-6) << k;
      const double error = std::hypot(record.estimates[k].x() - emitters[phase].x(),
                                      record.estimates[k].y() - emitters[phase].y());
      EXPECT_NEAR(std::stod(row[5]), error, 1e-7 * error) << k;
    }
    const double bound = std::sqrt(record.crlb[k](0, 0) + record.crlb[k](1, 1));
    EXPECT_NEAR(std::stod(row[6]), bound, 1e-7 * bound) << k;
    EXPECT_EQ(row[7], to_string(static_cast<EstimatorStatus>(record.estimator_status[k]))) << k;
  }
  // The last epoch of each phase converged: these missions end close to the emitter.
  EXPECT_EQ(rows[9][7], "converged");
  EXPECT_LT(std::stod(rows[19][5]), 5.0 * std::stod(rows[19][6]) + 1.0);
  EXPECT_EQ(file_bytes(two_threads()), before);
  EXPECT_TRUE(fs::is_empty(directory_));
}

bool starts_with(const std::string& bytes, std::string_view magic) { return bytes.rfind(magic, 0) == 0; }

TEST_F(ReplayTest, PlotDrawsTheTrialsPathsEstimatesAndErrorAgainstTheBound) {
  const std::string before = file_bytes(two_threads());
  for (const char* name : {"trial.png", "trial.pdf"}) {
    const fs::path figure = directory_ / name;
    const ProcessResult drawn = replay(two_threads(), "1", {"--plot", figure.string()});
    ASSERT_EQ(drawn.exit_code, 0) << drawn.err;
    EXPECT_NE(drawn.out.find("equal to the stored datasets"), std::string::npos) << drawn.out;
    const std::string bytes = file_bytes(figure);
    EXPECT_TRUE(starts_with(bytes, name[6] == 'p' && name[7] == 'n' ? "\x89PNG" : "%PDF")) << name;
    EXPECT_GT(bytes.size(), 15000u) << name << ": a figure of paths and two curves, not an empty canvas";
  }
  EXPECT_EQ(file_bytes(two_threads()), before);
}

TEST_F(ReplayTest, APlotThatCannotBeDrawnIsRefusedWithStatus2AndNothingWritten) {
  const fs::path campaign = copy_of_campaign("campaign.h5");
  const fs::path summary = directory_ / "summary.h5";
  fs::copy_file(summary_store(), summary);
  fs::create_symlink(campaign, directory_ / "link.png");
  fs::create_hard_link(campaign, directory_ / "hard.pdf");
  // A campaign file named as a figure: the figure would replace it.
  fs::copy_file(two_threads(), directory_ / "itself.png");
  const std::string bytes = file_bytes(campaign);
  struct Refusal {
    fs::path file;
    std::string trial;
    std::string plot;
    std::string message;
  };
  const std::vector<Refusal> refusals{
      {campaign, "0", (directory_ / "trial.jpg").string(), "expected a .png or .pdf file"},
      {campaign, "0", (directory_ / "link.png").string(), "(the same file)"},
      {campaign, "0", (directory_ / "hard.pdf").string(), "(the same file)"},
      {directory_ / "itself.png", "0", (directory_ / "." / "itself.png").string(),
       "(the same file)"},
      {summary, "0", (directory_ / "summary.png").string(), "keeps no UAV positions to draw"},
      {campaign, "9", (directory_ / "late.png").string(), "no trial 9 to draw: the file holds 4 trials"},
  };
  const auto listing = [&] {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_)) names.push_back(entry.path().filename().string());
    std::ranges::sort(names);
    return names;
  };
  const std::vector<std::string> before = listing();
  for (const Refusal& refusal : refusals) {
    const ProcessResult result = replay(refusal.file, refusal.trial, {"--plot", refusal.plot});
    EXPECT_EQ(result.exit_code, 2) << refusal.plot << ": " << result.err;
    EXPECT_NE(result.err.find(refusal.message), std::string::npos) << result.err;
    EXPECT_EQ(result.out, "");
  }
  EXPECT_EQ(listing(), before);
  EXPECT_EQ(file_bytes(campaign), bytes);
  EXPECT_EQ(file_bytes(directory_ / "itself.png"), bytes);
}

}  // namespace
}  // namespace uavgeo
