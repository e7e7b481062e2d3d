// The campaign driver with synthetic trials (no mission engine): identical
// datasets at any thread count, interruption and resume, the output-file
// rules and failures, all in-process.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "montecarlo/h5_compare.hpp"
#include "montecarlo/synthetic_trials.hpp"
#include "uavgeo/montecarlo/campaign.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::compare_h5_files;
using testing::small_mission_config;
using testing::synthetic_workers;

constexpr std::int64_t kTrials = 60;

class CampaignRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = fs::temp_directory_path() / (std::string("uavgeo_run_") + info->name() + "_" + std::to_string(getpid()));
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  CampaignOptions options(const std::string& name, int threads = 2) const {
    CampaignOptions o;
    o.seed = 11;
    o.trials = kTrials;
    o.threads = threads;
    o.output = directory_ / name;
    return o;
  }

  CampaignResult run(const CampaignOptions& o, const TrialWorkerFactory& workers) const {
    return run_campaign(config_, o, workers, mpi_);
  }

  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  MissionConfig config_ = small_mission_config();
  MpiSession mpi_;
  fs::path directory_;
};

TEST_F(CampaignRunTest, DatasetsAreIdenticalAtAnyThreadCount) {
  for (int threads : {1, 2, 4}) {
    const CampaignResult result = run(options(std::string("t").append(std::to_string(threads)).append(".h5"), threads), synthetic_workers(config_));
    ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
    EXPECT_EQ(result.trials_done, kTrials);
    EXPECT_EQ(result.trials_run, kTrials);
  }
  EXPECT_EQ(files(), (std::vector<std::string>{"t1.h5", "t2.h5", "t4.h5"}));  // no partial file left
  EXPECT_EQ(compare_h5_files((directory_ / "t1.h5").string(), (directory_ / "t2.h5").string()), "");
  EXPECT_EQ(compare_h5_files((directory_ / "t1.h5").string(), (directory_ / "t4.h5").string()), "");
  // A different seed gives different trials: the comparison can fail.
  CampaignOptions other = options("seed12.h5");
  other.seed = 12;
  ASSERT_EQ(run(other, synthetic_workers(config_)).status, CampaignStatus::completed);
  EXPECT_NE(compare_h5_files((directory_ / "t1.h5").string(), (directory_ / "seed12.h5").string()), "");
}

TEST_F(CampaignRunTest, InterruptedCampaignResumesToTheUninterruptedResult) {
  ASSERT_EQ(run(options("whole.h5"), synthetic_workers(config_)).status, CampaignStatus::completed);

  std::atomic<int> trials_run{0};
  const CampaignResult interrupted = run(options("split.h5", 4), synthetic_workers(config_, &trials_run, 20));
  ASSERT_EQ(interrupted.status, CampaignStatus::interrupted) << interrupted.message;
  EXPECT_EQ(interrupted.signal, SIGINT);
  EXPECT_EQ(exit_status(interrupted), 130);
  // The trials running when the signal came finish; no new one starts.
  EXPECT_GE(interrupted.trials_done, 20);
  EXPECT_LE(interrupted.trials_done, 20 + 3);
  EXPECT_NE(interrupted.message.find("--resume"), std::string::npos) << interrupted.message;
  EXPECT_FALSE(fs::exists(directory_ / "split.h5"));
  ASSERT_TRUE(fs::exists(directory_ / "split.h5.partial"));

  // Resuming without --resume is refused, so that no work is lost by accident.
  EXPECT_EQ(run(options("split.h5"), synthetic_workers(config_)).status, CampaignStatus::bad_input);

  CampaignOptions resume = options("split.h5", 3);
  resume.resume = true;
  const CampaignResult resumed = run(resume, synthetic_workers(config_));
  ASSERT_EQ(resumed.status, CampaignStatus::completed) << resumed.message;
  EXPECT_EQ(resumed.trials_run, kTrials - interrupted.trials_done);
  EXPECT_FALSE(fs::exists(directory_ / "split.h5.partial"));
  EXPECT_EQ(compare_h5_files((directory_ / "whole.h5").string(), (directory_ / "split.h5").string()), "");

  // Resuming a finished campaign has nothing to do.
  const CampaignResult again = run(resume, synthetic_workers(config_));
  EXPECT_EQ(again.status, CampaignStatus::completed);
  EXPECT_EQ(again.trials_run, 0);
  EXPECT_NE(again.message.find("already complete"), std::string::npos) << again.message;
}

TEST_F(CampaignRunTest, ResumeRefusesADifferentCampaign) {
  std::atomic<int> trials_run{0};
  ASSERT_EQ(run(options("c.h5"), synthetic_workers(config_, &trials_run, 5)).status, CampaignStatus::interrupted);
  const auto before = fs::last_write_time(directory_ / "c.h5.partial");

  CampaignOptions seed = options("c.h5");
  seed.resume = true;
  seed.seed = 99;
  CampaignResult refused = run(seed, synthetic_workers(config_));
  EXPECT_EQ(refused.status, CampaignStatus::bad_input);
  EXPECT_EQ(exit_status(refused), 2);
  EXPECT_NE(refused.message.find("--seed 11"), std::string::npos) << refused.message;

  CampaignOptions trials = options("c.h5");
  trials.resume = true;
  trials.trials = kTrials + 1;
  EXPECT_EQ(run(trials, synthetic_workers(config_)).status, CampaignStatus::bad_input);

  MissionConfig changed = config_;
  changed.planner.min_range = 4000.0;
  CampaignOptions resume = options("c.h5");
  resume.resume = true;
  refused = run_campaign(changed, resume, synthetic_workers(changed), mpi_);
  EXPECT_EQ(refused.status, CampaignStatus::bad_input);
  EXPECT_NE(refused.message.find("different configuration"), std::string::npos) << refused.message;

  EXPECT_EQ(fs::last_write_time(directory_ / "c.h5.partial"), before);
  EXPECT_EQ(files(), std::vector<std::string>{"c.h5.partial"});
}

TEST_F(CampaignRunTest, ExistingOutputNeedsForce) {
  ASSERT_EQ(run(options("o.h5"), synthetic_workers(config_)).status, CampaignStatus::completed);
  const auto before = fs::last_write_time(directory_ / "o.h5");
  CampaignOptions again = options("o.h5");
  again.seed = 12;
  const CampaignResult refused = run(again, synthetic_workers(config_));
  EXPECT_EQ(refused.status, CampaignStatus::bad_input);
  EXPECT_NE(refused.message.find("--force"), std::string::npos) << refused.message;
  EXPECT_EQ(fs::last_write_time(directory_ / "o.h5"), before);
  EXPECT_EQ(files(), std::vector<std::string>{"o.h5"});

  again.force = true;
  EXPECT_EQ(run(again, synthetic_workers(config_)).status, CampaignStatus::completed);
  EXPECT_EQ(CampaignFile::open(directory_ / "o.h5", false).header().seed, 12u);
}

TEST_F(CampaignRunTest, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  CampaignOptions none = options("x.h5");
  none.trials = 0;
  EXPECT_EQ(run(none, synthetic_workers(config_)).status, CampaignStatus::bad_input);
  CampaignOptions threads = options("x.h5");
  threads.threads = 0;
  EXPECT_EQ(run(threads, synthetic_workers(config_)).status, CampaignStatus::bad_input);
  CampaignOptions unwritable = options("x.h5");
  unwritable.output = directory_ / "no_such_directory" / "x.h5";
  const CampaignResult refused = run(unwritable, synthetic_workers(config_));
  EXPECT_EQ(refused.status, CampaignStatus::bad_input);
  EXPECT_NE(refused.message.find("cannot create"), std::string::npos) << refused.message;
  CampaignOptions directory = options("x.h5");
  directory.output = directory_;
  EXPECT_EQ(run(directory, synthetic_workers(config_)).status, CampaignStatus::bad_input);
  EXPECT_TRUE(files().empty());
}

TEST_F(CampaignRunTest, AFailingTrialStopsTheCampaignAndKeepsTheCompletedOnes) {
  const MissionConfig& config = config_;
  std::atomic<int> calls{0};
  // Workers that run synthetic trials, except that the 10th trial overall throws.
  class Flaky final : public TrialWorker {
   public:
    Flaky(const MissionConfig& c, std::atomic<int>& n) : config_(c), calls_(n) {}
    void run(RandomStream& rng, TrialRecord& record) override {
      if (++calls_ == 10) throw std::runtime_error("estimator exploded");
      testing::fill_synthetic_trial(config_, rng, record);
    }

   private:
    const MissionConfig& config_;
    std::atomic<int>& calls_;
  };
  const CampaignResult result =
      run(options("f.h5", 1), [&]() -> std::unique_ptr<TrialWorker> { return std::make_unique<Flaky>(config, calls); });
  EXPECT_EQ(result.status, CampaignStatus::runtime_failure);
  EXPECT_EQ(exit_status(result), 1);
  EXPECT_NE(result.message.find("estimator exploded"), std::string::npos) << result.message;
  EXPECT_EQ(result.trials_done, 9);
  EXPECT_EQ(files(), std::vector<std::string>{"f.h5.partial"});
  const std::vector<std::uint8_t> completed = CampaignFile::open(directory_ / "f.h5.partial", false).completed();
  EXPECT_EQ(std::count(completed.begin(), completed.end(), 1), 9);
}

}  // namespace
}  // namespace uavgeo
