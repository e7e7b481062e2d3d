// `uavgeo campaign` and `uavgeo summary` end to end, on the real mission and
// estimator with a short fig7a (20 + 20 waypoints): identical datasets at any
// thread or MPI rank count, Ctrl-C and resume, bad input, the summary, and
// replaying a trial from its stored measurements.
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "montecarlo/h5_compare.hpp"
#include "support/test_files.hpp"
#include "support/run_process.hpp"
#include "uavgeo/analysis/campaign_confidence.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"
#include "uavgeo/montecarlo/replay.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::compare_h5_files;
using testing::ProcessResult;
using testing::run_process;
using testing::sorted_listing;
using testing::SignalWhen;

const std::string kConfig = std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml";

std::vector<std::string> campaign_command(const fs::path& out, int trials, int threads,
                                          const std::vector<std::string>& extra = {}) {
  return testing::short_campaign_command(out, trials, "2024", threads, extra);
}

#ifdef UAVGEO_WITH_MPI
// `command` under mpirun. Open MPI's plugins leak by design at MPI_Finalize:
// keep LeakSanitizer (the sanitize preset) to our own code.
std::vector<std::string> on_two_ranks(const std::vector<std::string>& command) {
  std::vector<std::string> argv{UAVGEO_MPIEXEC, "--oversubscribe", "--allow-run-as-root", "-np", "2",
                                "-x", "ASAN_OPTIONS=detect_leaks=0"};
  argv.insert(argv.end(), command.begin(), command.end());
  return argv;
}
#endif

constexpr int kTrials = 24;

// One reference campaign for the whole suite, at two threads.
class CampaignCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Per process: ctest runs each test in its own process, maybe in parallel.
    shared_ = testing::fresh_process_directory("uavgeo_cli_shared");
    reference_result_ = run_process(campaign_command(reference(), kTrials, 2), shared_);
  }
  static void TearDownTestSuite() { fs::remove_all(shared_); }
  static fs::path reference() { return shared_ / "reference.h5"; }

  void SetUp() override {
    ASSERT_EQ(reference_result_.exit_code, 0) << reference_result_.err;
    directory_ = testing::fresh_test_directory("uavgeo_cli");
  }
  void TearDown() override { fs::remove_all(directory_); }

  ProcessResult run(const std::vector<std::string>& argv, const std::optional<SignalWhen>& when = std::nullopt) {
    return run_process(argv, directory_, when);
  }

  inline static fs::path shared_;
  inline static ProcessResult reference_result_;
  fs::path directory_;
};

TEST_F(CampaignCliTest, ReportsProgressAndAClosingLine) {
  // stderr is a file here, so plain lines rather than a redrawn bar.
  EXPECT_NE(reference_result_.err.find("progress: "), std::string::npos) << reference_result_.err;
  EXPECT_EQ(reference_result_.err.find('\r'), std::string::npos);
  EXPECT_NE(reference_result_.err.find("campaign: 24 trials in "), std::string::npos) << reference_result_.err;
  EXPECT_NE(reference_result_.err.find("trials/s"), std::string::npos);
  EXPECT_TRUE(fs::exists(reference()));
  EXPECT_FALSE(fs::exists(shared_ / "reference.h5.partial"));
}

// A suspicious value is run, not refused, but the user is told at once (issue 11).
TEST_F(CampaignCliTest, ConfigWarningsArePrintedAndTheCampaignRuns) {
  const fs::path out = directory_ / "warned.h5";
  const ProcessResult result = run(campaign_command(out, 2, 1, {"--set", "sensors.aoa.sigma_deg=0.04"}));
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("--set:1:23: warning: sensors.aoa.sigma_deg: "), std::string::npos) << result.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_EQ(reference_result_.err.find("warning"), std::string::npos) << reference_result_.err;
}

TEST_F(CampaignCliTest, DatasetsAreIdenticalAtOneAndFourThreads) {
  for (int threads : {1, 4}) {
    const fs::path out = directory_ / (std::to_string(threads) + ".h5");
    const ProcessResult result = run(campaign_command(out, kTrials, threads));
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "") << threads << " threads";
  }
}

#ifdef UAVGEO_WITH_MPI
TEST_F(CampaignCliTest, DatasetsAreIdenticalOnTwoMpiRanks) {
  const fs::path out = directory_ / "mpi.h5";
  const ProcessResult result = run(on_two_ranks(campaign_command(out, kTrials, 1)));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("1 thread x 2 ranks"), std::string::npos) << result.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
}
#endif

// Issue 14 item 6: `--resume --trials N` grows a finished campaign into the
// fresh campaign of N trials, at any thread or rank count.
TEST_F(CampaignCliTest, ResumeWithMoreTrialsGrowsTheCampaignIntoAFreshRun) {
  const fs::path out = directory_ / "grown.h5";
  ASSERT_EQ(run(campaign_command(out, 10, 1)).exit_code, 0);
  const ProcessResult grown = run(campaign_command(out, kTrials, 2, {"--resume"}));
  ASSERT_EQ(grown.exit_code, 0) << grown.err;
  EXPECT_NE(grown.err.find("growing " + out.string() + " from 10 to 24 trials: 14 to run"), std::string::npos)
      << grown.err;
  EXPECT_NE(grown.err.find("campaign: 14 trials in"), std::string::npos) << grown.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
  EXPECT_EQ(sorted_listing(directory_), std::vector<std::string>{"grown.h5"});

  const auto before = fs::last_write_time(out);
  const ProcessResult shrunk = run(campaign_command(out, 10, 1, {"--resume"}));
  EXPECT_EQ(shrunk.exit_code, 2) << shrunk.err;
  EXPECT_NE(shrunk.err.find("holds 24 trials, more than --trials 10"), std::string::npos) << shrunk.err;
  EXPECT_EQ(fs::last_write_time(out), before);
  const ProcessResult again = run(campaign_command(out, kTrials, 1, {"--resume"}));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("already complete"), std::string::npos) << again.err;
}

#ifdef UAVGEO_WITH_MPI
TEST_F(CampaignCliTest, ACampaignGrowsOnTwoMpiRanks) {
  const fs::path out = directory_ / "mpi.h5";
  ASSERT_EQ(run(campaign_command(out, 10, 1)).exit_code, 0);
  const ProcessResult result = run(on_two_ranks(campaign_command(out, kTrials, 1, {"--resume"})));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("growing " + out.string() + " from 10 to 24 trials: 14 to run"), std::string::npos)
      << result.err;
  EXPECT_NE(result.err.find("1 thread x 2 ranks"), std::string::npos) << result.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
}
#endif

TEST_F(CampaignCliTest, InterruptedCampaignResumesToTheUninterruptedResult) {
  // Long enough (200 trials) that the signal lands mid-campaign: it is sent
  // as soon as the first progress line (10 %) appears.
  const fs::path whole = directory_ / "whole.h5", split = directory_ / "split.h5";
  ASSERT_EQ(run(campaign_command(whole, 200, 2)).exit_code, 0);
  const ProcessResult interrupted = run(campaign_command(split, 200, 2), SignalWhen{SIGINT, "progress: "});
  ASSERT_TRUE(interrupted.signal_sent);
  ASSERT_EQ(interrupted.exit_code, 130) << interrupted.err;
  EXPECT_NE(interrupted.err.find("interrupted by SIGINT"), std::string::npos) << interrupted.err;
  EXPECT_NE(interrupted.err.find("--resume"), std::string::npos) << interrupted.err;
  EXPECT_FALSE(fs::exists(split));
  ASSERT_TRUE(fs::exists(directory_ / "split.h5.partial"));
  const std::vector<std::uint8_t> completed = CampaignFile::open(directory_ / "split.h5.partial", false).completed();
  const auto kept = std::count(completed.begin(), completed.end(), 1);
  EXPECT_GE(kept, 20);
  EXPECT_LT(kept, 200);

  const ProcessResult resumed = run(campaign_command(split, 200, 3, {"--resume"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("campaign: " + std::to_string(200 - kept) + " trials in"), std::string::npos)
      << resumed.err;
  EXPECT_EQ(compare_h5_files(whole.string(), split.string()), "");
  EXPECT_EQ(sorted_listing(directory_), (std::vector<std::string>{"split.h5", "whole.h5"}));
}

TEST_F(CampaignCliTest, SigtermStopsWithStatus143) {
  const fs::path out = directory_ / "term.h5";
  const ProcessResult result = run(campaign_command(out, 200, 2), SignalWhen{SIGTERM, "progress: "});
  ASSERT_TRUE(result.signal_sent);
  EXPECT_EQ(result.exit_code, 143) << result.err;
  EXPECT_NE(result.err.find("interrupted by SIGTERM"), std::string::npos) << result.err;
  EXPECT_TRUE(fs::exists(directory_ / "term.h5.partial"));
}

// Every bad input: status 2, a message on stderr, and no file written.
struct BadInput {
  const char* name;
  std::vector<std::string> argv;
  const char* message;
};

TEST_F(CampaignCliTest, BadInputIsRefusedWithStatus2AndNothingWritten) {
  const fs::path out = directory_ / "out.h5";
  std::ofstream(directory_ / "bad.yaml") << "uavs: []\nemitters: [{position: [0, 0]}]\nbogus_key: 1\n";
  const std::string bad = (directory_ / "bad.yaml").string();
  const std::vector<BadInput> cases{
      {"missing config", {UAVGEO_EXECUTABLE, "campaign", (directory_ / "absent.yaml").string(), "--trials", "2",
                          "--seed", "1", "--out", out.string()}, "absent.yaml"},
      {"invalid config", {UAVGEO_EXECUTABLE, "campaign", bad, "--trials", "2", "--seed", "1", "--out", out.string()},
       "bad.yaml:3:1"},
      {"invalid override", campaign_command(out, 2, 1, {"--set", "planner.beta_max=ten"}), "planner.beta_max"},
      {"no trials", campaign_command(out, 0, 1), "--trials: expected a whole number from 1 to 100000000, got \"0\""},
      {"negative trials", campaign_command(out, -3, 1), "--trials: expected a whole number from 1"},
      {"too many trials", campaign_command(out, 100000001, 1), "--trials: expected a whole number from 1"},
      {"trials beyond int64", {UAVGEO_EXECUTABLE, "campaign", kConfig, "--trials", "9223372036854775808", "--seed",
                               "1", "--out", out.string()}, "--trials: expected a whole number"},
      {"fractional trials", {UAVGEO_EXECUTABLE, "campaign", kConfig, "--trials", "2.5", "--seed", "1", "--out",
                             out.string()}, "--trials: expected a whole number"},
      {"no threads", campaign_command(out, 2, 0), "--threads: expected a whole number from 1 to 4096"},
      {"too many threads", campaign_command(out, 2, 5000), "--threads: expected a whole number from 1 to 4096"},
      {"negative seed", {UAVGEO_EXECUTABLE, "campaign", kConfig, "--trials", "2", "--seed", "-1", "--out",
                         out.string()}, "--seed: expected a whole number from 0 to 18446744073709551615, got \"-1\""},
      {"seed beyond 2^64-1", {UAVGEO_EXECUTABLE, "campaign", kConfig, "--trials", "2", "--seed",
                              "18446744073709551616", "--out", out.string()}, "--seed: expected a whole number"},
      {"unwritable output", campaign_command(directory_ / "no_dir" / "x.h5", 2, 1), "cannot create"},
      {"unknown store", campaign_command(out, 2, 1, {"--store", "some"}), "--store"},
      {"no flush interval", campaign_command(out, 2, 1, {"--flush-interval", "0"}),
       "--flush-interval must be a positive, finite number of seconds"},
      {"infinite flush interval", campaign_command(out, 2, 1, {"--flush-interval", "inf"}),
       "--flush-interval must be a positive, finite number of seconds"},
      {"unreadable flush interval", campaign_command(out, 2, 1, {"--flush-interval", "soon"}), "--flush-interval"},
      {"missing --seed", {UAVGEO_EXECUTABLE, "campaign", kConfig, "--trials", "2", "--out", out.string()}, "--seed"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.name);
    const ProcessResult result = run(c.argv);
    EXPECT_EQ(result.exit_code, 2) << result.err;
    EXPECT_NE(result.err.find(c.message), std::string::npos) << result.err;
    EXPECT_EQ(sorted_listing(directory_), std::vector<std::string>{"bad.yaml"});
  }
}

TEST_F(CampaignCliTest, ExistingOutputNeedsForceAndResumeNeedsTheSameCampaign) {
  const fs::path out = directory_ / "out.h5";
  fs::copy_file(reference(), out);
  const auto before = fs::last_write_time(out);
  ProcessResult refused = run(campaign_command(out, kTrials, 1));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
  refused = run(campaign_command(out, kTrials, 1, {"--resume", "--set", "planner.beta_max=5"}));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("different configuration"), std::string::npos) << refused.err;
  refused = run(campaign_command(out, kTrials - 1, 1, {"--resume"}));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("never shrunk"), std::string::npos) << refused.err;
  EXPECT_EQ(fs::last_write_time(out), before);
  EXPECT_EQ(sorted_listing(directory_), std::vector<std::string>{"out.h5"});

  const ProcessResult complete = run(campaign_command(out, kTrials, 1, {"--resume"}));
  EXPECT_EQ(complete.exit_code, 0) << complete.err;
  EXPECT_NE(complete.err.find("already complete"), std::string::npos) << complete.err;
  EXPECT_EQ(run(campaign_command(out, 3, 1, {"--force"})).exit_code, 0);
  EXPECT_EQ(CampaignFile::open(out, false).header().trials, 3);
}

TEST_F(CampaignCliTest, SummaryStoreKeepsTheStatisticsOfTheFullStore) {
  const fs::path out = directory_ / "summary.h5";
  ASSERT_EQ(run(campaign_command(out, kTrials, 2, {"--store", "summary"})).exit_code, 0);
  // It keeps 85 of the 184 bytes per trial and epoch of this mission (3
  // UAVs, 1 measurement per waypoint, 2 slots): the estimate, the CRLB, the
  // covariance, the status and the iterations, not the positions, the
  // measurements or the projections.
  EXPECT_LT(fs::file_size(out), 0.6 * static_cast<double>(fs::file_size(reference())));
  const std::optional<EpochStatistics> a = CampaignFile::open(reference(), false).statistics();
  const std::optional<EpochStatistics> b = CampaignFile::open(out, false).statistics();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(0, std::memcmp(a->mse.data(), b->mse.data(), a->mse.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a->crlb_trace.data(), b->crlb_trace.data(), a->crlb_trace.size() * sizeof(double)));
}

TEST_F(CampaignCliTest, StoredStatisticsEqualARecomputationFromTheTrials) {
  const CampaignFile file = CampaignFile::open(reference(), false);
  const CampaignHeader& header = file.header();
  const std::optional<EpochStatistics> stored = file.statistics();
  ASSERT_TRUE(stored);
  for (int k = 0; k < header.num_epochs(); ++k) {
    SCOPED_TRACE(k);
    const auto e = static_cast<std::size_t>(k);
    const Vec2& truth = header.emitters[static_cast<std::size_t>(header.epochs.phase[e])];
    double sum = 0.0, trace = 0.0;
    int count = 0;
    for (std::int64_t n = 0; n < header.trials; ++n) {
      TrialRecord record;
      file.read_trial(n, record);
      if (!record.estimates[e].allFinite()) continue;
      sum += (record.estimates[e] - truth).squaredNorm();
      trace += record.crlb[e].trace();
      ++count;
    }
    EXPECT_EQ(stored->trials_with_estimate[e], count);
    if (count == 0) continue;
    EXPECT_NEAR(stored->mse[e], sum / count, 1e-12 * sum / count);
    EXPECT_NEAR(stored->crlb_trace[e], trace / count, 1e-12 * trace / count);
  }
}

// One [K] or [K, 2] dataset of /summary as any HDF5 reader sees it.
std::vector<double> summary_dataset(const fs::path& path, const char* name) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dataset = H5Dopen2(file, (std::string("/summary/") + name).c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(dataset);
  std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  EXPECT_GE(H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0) << name;
  H5Sclose(space);
  H5Dclose(dataset);
  H5Fclose(file);
  return values;
}

// SPEC §16: /summary/nees and /summary/nees_crlb are the per-epoch means of
// eᵀP⁻¹e over the trials with an estimate, recomputed here with the
// closed-form inverse of /trials/covariance and /trials/crlb; the bands are
// those of the trials counted.
TEST_F(CampaignCliTest, StoredNeesEqualsARecomputationFromTheTrials) {
  const CampaignFile file = CampaignFile::open(reference(), false);
  const CampaignHeader& header = file.header();
  const auto epochs = static_cast<std::size_t>(header.num_epochs());
  std::vector<TrialRecord> records(static_cast<std::size_t>(header.trials));
  for (std::int64_t n = 0; n < header.trials; ++n) file.read_trial(n, records[static_cast<std::size_t>(n)]);
  const std::vector<double> nees = summary_dataset(reference(), "nees");
  const std::vector<double> nees_crlb = summary_dataset(reference(), "nees_crlb");
  const std::vector<double> band = summary_dataset(reference(), "nees_band");
  ASSERT_EQ(nees.size(), epochs);
  ASSERT_EQ(band.size(), 2 * epochs);
  const auto closed_form = [](const Vec2& e, const Mat2& p) {
    return (p(1, 1) * e.x() * e.x() - 2.0 * p(0, 1) * e.x() * e.y() + p(0, 0) * e.y() * e.y()) /
           (p(0, 0) * p(1, 1) - p(0, 1) * p(1, 0));
  };
  int final_epochs_checked = 0;
  for (std::size_t k = 0; k < epochs; ++k) {
    SCOPED_TRACE(k);
    const Vec2& truth = header.emitters[static_cast<std::size_t>(header.epochs.phase[k])];
    double own = 0.0, bound = 0.0;
    int own_count = 0, bound_count = 0;
    for (const TrialRecord& record : records) {
      if (!record.estimates[k].allFinite()) continue;
      const Vec2 e = record.estimates[k] - truth;
      if (record.covariance[k].allFinite()) {
        own += closed_form(e, record.covariance[k]);
        ++own_count;
      }
      if (record.crlb[k].allFinite()) {
        bound += closed_form(e, record.crlb[k]);
        ++bound_count;
      }
    }
    if (own_count == 0) {
      EXPECT_TRUE(std::isnan(nees[k]));
      continue;
    }
    EXPECT_NEAR(nees[k], own / own_count, 1e-9 * own / own_count);
    EXPECT_NEAR(nees_crlb[k], bound / bound_count, 1e-9 * bound / bound_count);
    EXPECT_EQ(band[2 * k], nees_band(own_count).low);
    EXPECT_EQ(band[2 * k + 1], nees_band(own_count).high);
    if (k + 1 == epochs || header.epochs.phase[k + 1] != header.epochs.phase[k]) {
      // Every trial has an estimate and a covariance at the end of a phase.
      EXPECT_EQ(own_count, header.trials);
      ++final_epochs_checked;
    }
  }
  EXPECT_EQ(final_epochs_checked, 2);
}

TEST_F(CampaignCliTest, EveryTrialReplaysFromItsStoredMeasurements) {
  // SPEC §11: re-estimating from /trials/measurements at the stored UAV
  // positions gives the stored estimates (montecarlo/replay.hpp).
  const CampaignFile file = CampaignFile::open(reference(), false);
  for (std::int64_t n = 0; n < kTrials; ++n) {
    const ReplayResult result = replay_trial(file, {.trial = n, .mode = ReplayMode::re_estimate});
    EXPECT_TRUE(result.equal()) << "trial " << n << ": " << result.comparison.first->dataset << " "
                                << result.comparison.first->element;
  }
}

TEST_F(CampaignCliTest, SummaryCommandReportsEachPhase) {
  const ProcessResult result = run({UAVGEO_EXECUTABLE, "summary", reference().string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* text : {"phase 0: emitter (0, 0) m, 20 waypoints", "phase 1: emitter (-10000, 50000) m, 20 waypoints",
                           "final epoch, ", "MSE ", "efficiency", "RMSE < 1 km", "RMSE < 100 m", "24 of 24 trials",
                           " (own covariance), ", " (CRLB); 95 % band for 24 trials [1.28, 2.88]"}) {
    EXPECT_NE(result.out.find(text), std::string::npos) << text << "\n" << result.out;
  }
  const ProcessResult missing = run({UAVGEO_EXECUTABLE, "summary", (directory_ / "absent.h5").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("absent.h5"), std::string::npos) << missing.err;
}

// --csv: the tidy table of SPEC §16, with the numbers the report prints, and
// a file in a folder that does not exist refused before anything is done.
TEST_F(CampaignCliTest, SummaryCsvHoldsTheReportsNumbers) {
  const fs::path csv = directory_ / "summary.csv";
  const ProcessResult result = run({UAVGEO_EXECUTABLE, "summary", reference().string(), "--csv", csv.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "campaign,phase,metric,value,standard_error,ci95_low,ci95_high");
  const std::vector<PhaseConfidence> phases = phase_confidence(CampaignFile::open(reference(), false));
  int rows = 0;
  bool found_mse = false, found_nees = false, found_separation = false;
  while (std::getline(in, line)) {
    ++rows;
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    if (line.back() == ',') fields.emplace_back();
    ASSERT_EQ(fields.size(), 7u) << line;
    EXPECT_EQ(fields[0], "\"reference.h5\"");
    if (fields[1] == "1" && fields[2] == "final_mse_m2") {
      found_mse = true;
      EXPECT_EQ(std::stod(fields[3]), phases[1].mse.value);
      EXPECT_EQ(std::stod(fields[4]), phases[1].mse.standard_error);
      EXPECT_EQ(std::stod(fields[6]), phases[1].mse.high);
    }
    if (fields[1] == "0" && fields[2] == "final_nees") {
      found_nees = true;
      EXPECT_EQ(std::stod(fields[3]), phases[0].nees.value);
      EXPECT_EQ(std::stod(fields[4]), phases[0].nees.standard_error);
    }
    if (fields[1] == "1" && fields[2] == "min_uav_separation_m") {
      found_separation = true;
      EXPECT_EQ(std::stod(fields[3]), phases[1].safety.uav_separation.mean.value);
      EXPECT_EQ(std::stod(fields[6]), phases[1].safety.uav_separation.mean.high);
    }
    if (fields[1] == "0" && fields[2] == "final_nees_band") {
      EXPECT_EQ(std::stod(fields[3]), 2.0);
      EXPECT_TRUE(fields[4].empty());
      EXPECT_EQ(std::stod(fields[5]), nees_band(phases[0].trials_with_nees).low);
    }
  }
  EXPECT_TRUE(found_mse);
  EXPECT_TRUE(found_nees);
  EXPECT_TRUE(found_separation);
  // The mission metrics of fig7a's 2 threats and 3 UAVs: 2 clearances and
  // their smallest, the nearest of them, the separation and its smallest,
  // 2 of d_min, 3 gaps.
  constexpr int kMissionMetricRows = 2 * 2 + 1 + 2 + 2 + 3;
  EXPECT_EQ(rows, 2 * (10 + static_cast<int>(kEstimatorStatuses.size()) + 4 + kMissionMetricRows));
  EXPECT_FALSE(fs::exists(directory_ / "summary.csv.partial"));

  const ProcessResult refused =
      run({UAVGEO_EXECUTABLE, "summary", reference().string(), "--csv", (directory_ / "no" / "x.csv").string()});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("no folder"), std::string::npos) << refused.err;
  EXPECT_TRUE(refused.out.empty()) << refused.out;
}

// fig7a-orbit's solves fail both ways: with no fixed point inside the search
// region and with the cost's minimum on its edge. The file keeps which, every
// solver_failure epoch one of the three ways and no other epoch one of them,
// and the summary's breakdown of each phase sums to its solver_failure count.
TEST_F(CampaignCliTest, SolverFailuresAreBrokenDownByTheirTermination) {
  const fs::path out = directory_ / "orbit.h5";
  const ProcessResult result = run({UAVGEO_EXECUTABLE, "campaign", std::string(UAVGEO_CONFIGS_DIR) + "/fig7a-orbit.yaml",
                                    "--trials", "3", "--seed", "1", "--threads", "2", "--out", out.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const CampaignFile file = CampaignFile::open(out, false);
  std::vector<std::int8_t> statuses;
  std::vector<std::int8_t> terminations;
  file.read_statuses(0, 3, statuses);
  file.read_terminations(0, 3, terminations);
  ASSERT_EQ(statuses.size(), terminations.size());
  TerminationCounts failures{};
  for (std::size_t e = 0; e < statuses.size(); ++e) {
    const auto termination = static_cast<EstimatorTermination>(terminations[e]);
    const bool failure_termination = termination == EstimatorTermination::minimum_on_region_edge ||
                                     termination == EstimatorTermination::no_fixed_point_in_region ||
                                     termination == EstimatorTermination::no_global_minimizer;
    EXPECT_EQ(static_cast<EstimatorStatus>(statuses[e]) == EstimatorStatus::solver_failure, failure_termination)
        << "epoch " << e << ": " << to_string(termination);
    if (failure_termination) ++failures[static_cast<std::size_t>(termination)];
  }
  EXPECT_GT(failures[static_cast<std::size_t>(EstimatorTermination::minimum_on_region_edge)], 0);
  EXPECT_GT(failures[static_cast<std::size_t>(EstimatorTermination::no_fixed_point_in_region)], 0);

  const ProcessResult summary = run({UAVGEO_EXECUTABLE, "summary", out.string()});
  ASSERT_EQ(summary.exit_code, 0) << summary.err;
  std::int64_t reported_failures = 0;
  std::istringstream lines(summary.out);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t at = line.find("solver_failure ");
    if (at == std::string::npos) continue;
    std::istringstream counts(line.substr(at + std::strlen("solver_failure ")));
    std::int64_t total = 0;
    char open = 0;
    ASSERT_TRUE(counts >> total >> open) << line;
    ASSERT_EQ(open, '(') << line;
    std::int64_t sum = 0;
    for (std::string name; counts >> name;) {
      std::int64_t count = 0;
      ASSERT_TRUE(counts >> count) << line;
      sum += count;
      char separator = 0;
      ASSERT_TRUE(counts >> separator) << line;
      if (separator == ')') break;
    }
    EXPECT_EQ(sum, total) << line;
    reported_failures += total;
  }
  std::int64_t stored_failures = 0;
  for (const std::int64_t count : failures) stored_failures += count;
  EXPECT_EQ(reported_failures, stored_failures) << summary.out;
}

}  // namespace
}  // namespace uavgeo
