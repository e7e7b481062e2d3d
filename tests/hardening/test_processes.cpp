// Issue 11, families 1, 2 and 9, with real processes: two campaigns (and a
// reader) on one output, the signals that used to kill a campaign without
// keeping its trials (SIGHUP, SIGPIPE, SIGXFSZ), and a stop that must not
// wait for a long trial to end. In every case the completed trials survive:
// whatever a file claims read back bit for bit as an uninterrupted run.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "montecarlo/h5_compare.hpp"
#include "support/test_files.hpp"
#include "support/run_process.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::ChildOptions;
using testing::ChildProcess;
using testing::compare_h5_files;
using testing::ProcessResult;
using testing::run_process;

const std::string kConfig = std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml";
constexpr int kTrials = 400;
// Enough short trials (half a minute) that a campaign is still running when
// the test acts.
constexpr int kManyTrials = 100'000;

std::vector<std::string> campaign_command(const fs::path& out, int trials = kTrials,
                                          const std::vector<std::string>& extra = {}) {
  return testing::short_campaign_command(out, trials, "77", 2, extra);
}

std::string host_name() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

class ProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::fresh_test_directory("uavgeo_processes");
  }
  void TearDown() override { fs::remove_all(root_); }

  ProcessResult run(const std::vector<std::string>& argv) const { return run_process(argv, root_); }

  // The uninterrupted campaign that every surviving trial must equal.
  fs::path make_reference() const {
    const fs::path reference = root_ / "reference.h5";
    const ProcessResult made = run(campaign_command(reference));
    EXPECT_EQ(made.exit_code, 0) << made.err;
    return reference;
  }

  // Resumes `out` (without limits) and requires the uninterrupted result.
  void expect_resume_gives(const fs::path& out, const fs::path& reference) const {
    const ProcessResult resumed = run(campaign_command(out, kTrials, {"--resume"}));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(compare_h5_files(reference.string(), out.string()), "");
  }

  fs::path root_;
};

// Family 1: the running campaign keeps its file; the second writer, with or
// without --force or --resume, and a reader are told who has it.
TEST_F(ProcessTest, ASecondCampaignOnARunningOutputIsRefusedAndTheFirstKeepsItsFile) {
  const fs::path out = root_ / "c.h5";
  ASSERT_EQ(run(campaign_command(out, 3)).exit_code, 0);  // a finished OUT, which the first replaces
  ChildProcess first(campaign_command(out, kManyTrials, {"--force"}), root_, "first");
  ASSERT_TRUE(first.wait_for_stderr("running ")) << first.err_so_far();
  const std::string in_use = "in use by process " + std::to_string(first.pid()) + " on " + host_name();
  for (const std::vector<std::string>& flags : {std::vector<std::string>{}, {"--force"}, {"--resume"},
                                                {"--resume", "--force"}}) {
    const ProcessResult second = run(campaign_command(out, kManyTrials, flags));
    EXPECT_EQ(second.exit_code, 2) << second.err;
    EXPECT_NE(second.err.find(in_use), std::string::npos) << second.err;
    EXPECT_EQ(second.err.find("--force discards"), std::string::npos) << second.err;
  }
  const ProcessResult summary = run({UAVGEO_EXECUTABLE, "summary", partial_path(out).string()});
  EXPECT_EQ(summary.exit_code, 2) << summary.err;
  EXPECT_NE(summary.err.find(in_use), std::string::npos) << summary.err;
  // The finished file is not being written (the rename at the end replaces it): it stays readable.
  const ProcessResult finished = run({UAVGEO_EXECUTABLE, "summary", out.string()});
  EXPECT_EQ(finished.exit_code, 0) << finished.err;
  EXPECT_NE(finished.out.find("3 of 3 trials"), std::string::npos) << finished.out;
  ASSERT_TRUE(first.wait_for_stderr("progress: ")) << first.err_so_far();
  first.signal(SIGINT);
  const ProcessResult stopped = first.wait();
  EXPECT_EQ(stopped.exit_code, 130) << stopped.err;
  // Its file was never truncated: every trial it reports is in it.
  const std::vector<std::uint8_t> completed = CampaignFile::open(partial_path(out), false).completed();
  const auto kept = std::count(completed.begin(), completed.end(), 1);
  EXPECT_GT(kept, 0);
  EXPECT_NE(stopped.err.find(std::to_string(kept) + " of " + std::to_string(kManyTrials) + " trials are kept"),
            std::string::npos)
      << stopped.err;
  EXPECT_FALSE(fs::exists(lock_path(out)));
  EXPECT_EQ(run({UAVGEO_EXECUTABLE, "summary", partial_path(out).string()}).exit_code, 0);
}

// The kernel releases the lock of a process that dies however it dies: a
// killed campaign never blocks the next one.
TEST_F(ProcessTest, AKilledCampaignLeavesNoLockBehind) {
  const fs::path out = root_ / "c.h5";
  ChildProcess killed(campaign_command(out, kManyTrials), root_, "killed");
  ASSERT_TRUE(killed.wait_for_stderr("running ")) << killed.err_so_far();
  killed.signal(SIGKILL);
  EXPECT_EQ(killed.wait().exit_code, 128 + SIGKILL);
  EXPECT_TRUE(fs::exists(lock_path(out)));  // the file stays; the lock does not
  EXPECT_EQ(campaign_in_use(partial_path(out)), "");
  const ProcessResult next = run(campaign_command(out, 3, {"--force"}));
  EXPECT_EQ(next.exit_code, 0) << next.err;
  EXPECT_FALSE(fs::exists(lock_path(out)));
}

// Family 6: --force replaces campaign files, never a device, a FIFO or the
// config the campaign reads.
TEST_F(ProcessTest, ForceNeverReplacesADeviceAFifoOrTheConfig) {
  const fs::path config = root_ / "mission.yaml";
  fs::copy_file(kConfig, config);
  const std::string text = testing::read_text(config);
  const fs::path fifo = root_ / "fifo.h5";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const std::vector<std::pair<fs::path, std::string>> cases{
      {config, "is the input"}, {fifo, "is a FIFO"}, {"/dev/null", "is a character device"}};
  for (const auto& [out, why] : cases) {
    std::vector<std::string> argv = campaign_command(out, 2, {"--force"});
    argv[2] = config.string();
    const ProcessResult refused = run(argv);
    EXPECT_EQ(refused.exit_code, 2) << refused.err;
    EXPECT_NE(refused.err.find(why), std::string::npos) << refused.err;
  }
  EXPECT_EQ(testing::read_text(config), text);
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

// Issue 14 item 6: a growth killed outright leaves OUT, the campaign it grows,
// byte for byte as it was, and OUT.partial holding the carried trials, which
// the same command grows into the fresh campaign; a smaller --trials is
// refused with status 2 and changes nothing.
TEST_F(ProcessTest, AGrowthKilledOutrightKeepsTheFinishedFileAndResumes) {
  const fs::path reference = make_reference();
  const fs::path out = root_ / "c.h5";
  ASSERT_EQ(run(campaign_command(out, kTrials / 4)).exit_code, 0);
  const std::string bytes = testing::read_text(out);
  // No flush is due after the carried trials: the kill finds them flushed
  // and the new ones not yet marked.
  ChildProcess growing(campaign_command(out, kTrials, {"--resume", "--flush-interval", "1e9"}), root_, "growing");
  ASSERT_TRUE(growing.wait_for_stderr("progress: ")) << growing.err_so_far();
  EXPECT_NE(growing.err_so_far().find("growing " + out.string() + " from 100 to 400 trials: 300 to run"),
            std::string::npos)
      << growing.err_so_far();
  growing.signal(SIGKILL);
  EXPECT_EQ(growing.wait().exit_code, 128 + SIGKILL);
  EXPECT_EQ(testing::read_text(out), bytes);
  const std::vector<std::uint8_t> carried = CampaignFile::open(partial_path(out), false).completed();
  EXPECT_EQ(std::count(carried.begin(), carried.end(), 1), kTrials / 4);

  const auto written = fs::last_write_time(partial_path(out));
  const ProcessResult shrunk = run(campaign_command(out, kTrials / 8, {"--resume"}));
  EXPECT_EQ(shrunk.exit_code, 2) << shrunk.err;
  EXPECT_NE(shrunk.err.find("never shrunk"), std::string::npos) << shrunk.err;
  EXPECT_EQ(testing::read_text(out), bytes);
  EXPECT_EQ(fs::last_write_time(partial_path(out)), written);
  expect_resume_gives(out, reference);
  EXPECT_FALSE(fs::exists(partial_path(out)));
}

// Family 2: a closed terminal stops the campaign as SIGTERM does.
TEST_F(ProcessTest, SighupKeepsTheCompletedTrialsForAResume) {
  const fs::path reference = make_reference();
  const fs::path out = root_ / "c.h5";
  ChildProcess campaign(campaign_command(out, kTrials, {"--flush-interval", "0.001"}), root_, "hup");
  ASSERT_TRUE(campaign.wait_for_stderr("progress: ")) << campaign.err_so_far();  // 10 % done
  campaign.signal(SIGHUP);
  const ProcessResult hung_up = campaign.wait();
  EXPECT_EQ(hung_up.exit_code, 128 + SIGHUP) << hung_up.err;
  EXPECT_NE(hung_up.err.find("interrupted by SIGHUP"), std::string::npos) << hung_up.err;
  ASSERT_TRUE(fs::exists(partial_path(out)));
  expect_resume_gives(out, reference);
}

// Under `nohup` SIGHUP is ignored before the campaign starts, and must stay so.
TEST_F(ProcessTest, SighupIgnoredByNohupStaysIgnored) {
  const fs::path reference = make_reference();
  const fs::path out = root_ / "c.h5";
  ChildOptions nohup;
  nohup.ignored_signals = {SIGHUP};
  ChildProcess campaign(campaign_command(out), root_, "nohup", nohup);
  ASSERT_TRUE(campaign.wait_for_stderr("running ")) << campaign.err_so_far();
  campaign.signal(SIGHUP);
  const ProcessResult finished = campaign.wait();
  EXPECT_EQ(finished.exit_code, 0) << finished.err;
  EXPECT_EQ(compare_h5_files(reference.string(), out.string()), "");
}

// Family 2: progress piped into a reader that goes away (`2>&1 | head -1`):
// the campaign finishes, silently, with the same file.
TEST_F(ProcessTest, AClosedProgressPipeDoesNotStopTheCampaign) {
  const fs::path reference = make_reference();
  const fs::path out = root_ / "c.h5";
  ChildOptions piped;
  piped.stderr_to_pipe = true;
  ChildProcess campaign(campaign_command(out, kTrials, {"--flush-interval", "0.001"}), root_, "piped", piped);
  char first_byte = 0;
  ASSERT_EQ(read(campaign.stderr_pipe(), &first_byte, 1), 1);
  campaign.close_stderr_pipe();
  const ProcessResult finished = campaign.wait();
  EXPECT_EQ(finished.exit_code, 0);
  EXPECT_EQ(compare_h5_files(reference.string(), out.string()), "");
}

// Family 2: the file-size limit (ulimit -f) is a full disk: status 1, the
// cause, and every trial the file claims intact for a resume.
TEST_F(ProcessTest, TheFileSizeLimitKeepsTheCompletedTrialsForAResume) {
  const fs::path reference = make_reference();
  const fs::path out = root_ / "c.h5";
  ChildOptions limited;
  limited.file_size_limit = fs::file_size(reference) / 3;
  ChildProcess campaign(campaign_command(out, kTrials, {"--flush-interval", "0.001"}), root_, "limited", limited);
  const ProcessResult failed = campaign.wait();
  EXPECT_EQ(failed.exit_code, 1) << failed.err;
  EXPECT_NE(failed.err.find("File too large"), std::string::npos) << failed.err;
  EXPECT_NE(failed.err.find("kept in " + partial_path(out).string()), std::string::npos) << failed.err;
  EXPECT_EQ(failed.err.find("HDF5-DIAG"), std::string::npos) << failed.err;
  ASSERT_TRUE(fs::exists(partial_path(out)));
  const std::vector<std::uint8_t> completed = CampaignFile::open(partial_path(out), false).completed();
  EXPECT_GT(std::count(completed.begin(), completed.end(), 1), 0);
  expect_resume_gives(out, reference);
}

// Family 9: a stop does not wait for a trial of 10^5 waypoints (minutes of
// work), and a repeated signal is answered rather than ignored.
TEST_F(ProcessTest, AStopEndsALongTrialWithinAnEpochAndARepeatedSignalIsAnswered) {
  const fs::path out = root_ / "long.h5";
  ChildProcess campaign({UAVGEO_EXECUTABLE, "campaign", kConfig, "--trials", "1", "--seed", "1", "--out", out.string(),
                         "--threads", "1", "--set", "emitters[0].waypoints=100000"},
                        root_, "long");
  ASSERT_TRUE(campaign.wait_for_stderr("running ")) << campaign.err_so_far();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // well inside the trial
  const auto signalled = std::chrono::steady_clock::now();
  campaign.signal(SIGINT);
  campaign.signal(SIGTERM);
  const ProcessResult stopped = campaign.wait();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  // Whichever of the two the process took first is the one it reports.
  EXPECT_TRUE(stopped.exit_code == 128 + SIGINT || stopped.exit_code == 128 + SIGTERM) << stopped.err;
  EXPECT_LT(seconds, 20.0);  // an epoch is milliseconds; the whole trial, minutes
  EXPECT_NE(stopped.err.find("uavgeo: stopping"), std::string::npos) << stopped.err;
  EXPECT_NE(stopped.err.find("uavgeo: already stopping"), std::string::npos) << stopped.err;
  // Nothing completed, so nothing is left to block the next run.
  EXPECT_NE(stopped.err.find("no trial had completed, so nothing was kept"), std::string::npos) << stopped.err;
  EXPECT_FALSE(fs::exists(partial_path(out)));
  EXPECT_FALSE(fs::exists(lock_path(out)));
}

}  // namespace
}  // namespace uavgeo
