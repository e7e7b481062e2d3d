// The campaign driver with synthetic trials (no mission engine): identical
// datasets at any thread count, interruption and resume, the output-file
// rules and failures, all in-process.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <utility>
#include <variant>

#include <sys/stat.h>

#include <unistd.h>

#include <gtest/gtest.h>

#include "montecarlo/h5_compare.hpp"
#include "montecarlo/synthetic_trials.hpp"
#include "support/test_files.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"
#include "support/run_process.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::compare_h5_files;
using testing::small_mission_config;
using testing::StopAfterTrials;
using testing::synthetic_workers;

constexpr std::int64_t kTrials = 60;

class CampaignRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = testing::fresh_test_directory("uavgeo_run");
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

  // run(), with what it said on the progress stream.
  std::pair<CampaignResult, std::string> run_noted(CampaignOptions o, const TrialWorkerFactory& workers) const {
    char* text = nullptr;
    std::size_t size = 0;
    o.progress = open_memstream(&text, &size);
    const CampaignResult result = run(o, workers);
    std::fclose(o.progress);
    std::string said(text, size);
    std::free(text);
    return {result, std::move(said)};
  }

  // A finished campaign of `trials` trials at `name`.
  void finish(const std::string& name, std::int64_t trials, int threads = 2) const {
    CampaignOptions o = options(name, threads);
    o.trials = trials;
    const CampaignResult result = run(o, synthetic_workers(config_));
    ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
  }

  // --resume --trials `trials` on `name`.
  CampaignOptions growth(const std::string& name, std::int64_t trials, int threads = 2) const {
    CampaignOptions o = options(name, threads);
    o.trials = trials;
    o.resume = true;
    return o;
  }

  std::string same_as(const std::string& a, const std::string& b) const {
    return compare_h5_files((directory_ / a).string(), (directory_ / b).string());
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

  StopAfterTrials stop(20);
  CampaignOptions stopped = options("split.h5", 4);
  stopped.stop = stop.source.token();
  const CampaignResult interrupted = run(stopped, synthetic_workers(config_, &stop));
  ASSERT_EQ(interrupted.status, CampaignStatus::interrupted) << interrupted.message;
  EXPECT_EQ(interrupted.signal, SIGINT);
  EXPECT_EQ(exit_status(interrupted), 130);
  // The trials running when the stop came may finish; no new one starts.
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
  StopAfterTrials stop(5);
  CampaignOptions stopped = options("c.h5");
  stopped.stop = stop.source.token();
  ASSERT_EQ(run(stopped, synthetic_workers(config_, &stop)).status, CampaignStatus::interrupted);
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
  trials.trials = kTrials - 1;
  refused = run(trials, synthetic_workers(config_));
  EXPECT_EQ(refused.status, CampaignStatus::bad_input);
  EXPECT_NE(refused.message.find("cannot resume from"), std::string::npos) << refused.message;
  EXPECT_NE(refused.message.find("holds 60 trials, more than --trials 59"), std::string::npos) << refused.message;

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

// Issue 14 item 6: trial n depends on (seed, n) only, so a finished campaign
// grown with --resume --trials is, dataset for dataset and /summary too, the
// fresh campaign of that many trials, here at another thread count.
TEST_F(CampaignRunTest, AGrownCampaignEqualsAFreshRun) {
  finish("fresh.h5", 80);
  finish("grown.h5", 30, 1);
  const std::string created = CampaignFile::open(directory_ / "grown.h5", false).header().created;

  const auto [result, said] = run_noted(growth("grown.h5", 80), synthetic_workers(config_));
  ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
  EXPECT_EQ(result.trials_done, 80);
  EXPECT_EQ(result.trials_run, 50);
  EXPECT_NE(said.find("growing " + (directory_ / "grown.h5").string() + " from 30 to 80 trials: 50 to run"),
            std::string::npos)
      << said;
  EXPECT_EQ(files(), (std::vector<std::string>{"fresh.h5", "grown.h5"}));
  EXPECT_EQ(same_as("fresh.h5", "grown.h5"), "");
  const CampaignFile grown = CampaignFile::open(directory_ / "grown.h5", false);
  EXPECT_EQ(grown.header().trials, 80);
  // Provenance is the first run's, as a resume keeps it.
  EXPECT_EQ(grown.header().created, created);

  // With --force as well: grown, not replaced.
  finish("fresh90.h5", 90);
  CampaignOptions forced = growth("grown.h5", 90);
  forced.force = true;
  const CampaignResult again = run(forced, synthetic_workers(config_));
  ASSERT_EQ(again.status, CampaignStatus::completed) << again.message;
  EXPECT_EQ(again.trials_run, 10);
  EXPECT_EQ(same_as("fresh90.h5", "grown.h5"), "");
}

TEST_F(CampaignRunTest, ASummaryStoreCampaignGrowsToo) {
  CampaignOptions fresh = options("fresh.h5");
  fresh.trials = 50;
  fresh.store = StoreMode::summary;
  ASSERT_EQ(run(fresh, synthetic_workers(config_)).status, CampaignStatus::completed);
  CampaignOptions small = fresh;
  small.trials = 20;
  small.output = directory_ / "grown.h5";
  ASSERT_EQ(run(small, synthetic_workers(config_)).status, CampaignStatus::completed);
  CampaignOptions grow = growth("grown.h5", 50);
  grow.store = StoreMode::summary;
  const CampaignResult result = run(grow, synthetic_workers(config_));
  ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
  EXPECT_EQ(result.trials_run, 30);
  EXPECT_EQ(same_as("fresh.h5", "grown.h5"), "");
}

TEST_F(CampaignRunTest, AnInterruptedCampaignGrowsFromItsPartialFile) {
  finish("fresh.h5", 80);
  StopAfterTrials stop(10);
  CampaignOptions small = options("grown.h5");
  small.trials = 30;
  small.stop = stop.source.token();
  const CampaignResult interrupted = run(small, synthetic_workers(config_, &stop));
  ASSERT_EQ(interrupted.status, CampaignStatus::interrupted) << interrupted.message;

  const auto [result, said] = run_noted(growth("grown.h5", 80, 3), synthetic_workers(config_));
  ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
  EXPECT_EQ(result.trials_run, 80 - interrupted.trials_done);
  EXPECT_NE(said.find("growing " + partial_path(directory_ / "grown.h5").string() + " from 30 to 80 trials: " +
                      std::to_string(80 - interrupted.trials_done) + " to run"),
            std::string::npos)
      << said;
  EXPECT_EQ(files(), (std::vector<std::string>{"fresh.h5", "grown.h5"}));
  EXPECT_EQ(same_as("fresh.h5", "grown.h5"), "");
}

// Until the grown campaign is complete, OUT is the campaign it grows; an
// interrupted growth is resumed (or grown further) like any campaign.
TEST_F(CampaignRunTest, AnInterruptedGrowthKeepsTheFinishedFileAndResumesToAFreshRun) {
  finish("fresh80.h5", 80);
  finish("fresh100.h5", 100);
  finish("grown.h5", 30);
  const fs::path out = directory_ / "grown.h5";
  const std::string bytes = testing::read_text(out);
  const auto written = fs::last_write_time(out);

  StopAfterTrials stop(15);
  CampaignOptions grow = growth("grown.h5", 80);
  grow.stop = stop.source.token();
  const CampaignResult interrupted = run(grow, synthetic_workers(config_, &stop));
  ASSERT_EQ(interrupted.status, CampaignStatus::interrupted) << interrupted.message;
  EXPECT_GE(interrupted.trials_done, 30 + 15);
  EXPECT_EQ(testing::read_text(out), bytes);
  EXPECT_EQ(fs::last_write_time(out), written);
  EXPECT_EQ(CampaignFile::open(partial_path(out), false).header().trials, 80);

  const auto [resumed, said] = run_noted(growth("grown.h5", 80), synthetic_workers(config_));
  ASSERT_EQ(resumed.status, CampaignStatus::completed) << resumed.message;
  EXPECT_EQ(resumed.trials_run, 80 - interrupted.trials_done);
  EXPECT_NE(said.find("growing " + out.string() + " from 30 to 80 trials: " +
                      std::to_string(80 - interrupted.trials_done) + " to run"),
            std::string::npos)
      << said;
  EXPECT_EQ(same_as("fresh80.h5", "grown.h5"), "");

  // Interrupted again, and grown further from that partial file.
  StopAfterTrials again(5);
  grow = growth("grown.h5", 90);
  grow.stop = again.source.token();
  ASSERT_EQ(run(grow, synthetic_workers(config_, &again)).status, CampaignStatus::interrupted);
  ASSERT_EQ(run(growth("grown.h5", 100), synthetic_workers(config_)).status, CampaignStatus::completed);
  EXPECT_EQ(same_as("fresh100.h5", "grown.h5"), "");
  EXPECT_EQ(files(), (std::vector<std::string>{"fresh100.h5", "fresh80.h5", "grown.h5"}));
}

// Only the same campaign grows, and none shrinks; a refusal changes no file.
TEST_F(CampaignRunTest, GrowingRefusesFewerTrialsAndAnotherCampaign) {
  finish("c.h5", 30);
  const fs::path out = directory_ / "c.h5";
  const std::string bytes = testing::read_text(out);
  const auto written = fs::last_write_time(out);
  const auto expect_refused = [&](const CampaignResult& refused, const std::string& why) {
    EXPECT_EQ(refused.status, CampaignStatus::bad_input);
    EXPECT_EQ(exit_status(refused), 2);
    EXPECT_NE(refused.message.find(why), std::string::npos) << refused.message;
    EXPECT_EQ(testing::read_text(out), bytes);
    EXPECT_EQ(fs::last_write_time(out), written);
    EXPECT_EQ(files(), std::vector<std::string>{"c.h5"});
  };

  const CampaignResult fewer = run(growth("c.h5", 20), synthetic_workers(config_));
  expect_refused(fewer, "holds 30 trials, more than --trials 20, and a campaign is never shrunk");
  EXPECT_NE(fewer.message.find("a fresh --trials 20 run with the same seed into another --out gives its first 20"),
            std::string::npos)
      << fewer.message;

  CampaignOptions seed = growth("c.h5", 80);
  seed.seed = 12;
  expect_refused(run(seed, synthetic_workers(config_)), "it was started with --seed 11, not 12");
  CampaignOptions store = growth("c.h5", 80);
  store.store = StoreMode::summary;
  expect_refused(run(store, synthetic_workers(config_)), "it was started with --store full, not summary");
  MissionConfig changed = config_;
  changed.planner.min_range = 4000.0;
  expect_refused(run_campaign(changed, growth("c.h5", 80), synthetic_workers(changed), mpi_),
                 "different configuration");
  // Without --resume an existing OUT is refused as ever.
  CampaignOptions plain = growth("c.h5", 80);
  plain.resume = false;
  expect_refused(run(plain, synthetic_workers(config_)), "exists; --force replaces it");

  // --force asks for the replacement that the refusal names.
  CampaignOptions forced = growth("c.h5", 20);
  forced.force = true;
  ASSERT_EQ(run(forced, synthetic_workers(config_)).status, CampaignStatus::completed);
  EXPECT_EQ(CampaignFile::open(out, false).header().trials, 20);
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
    bool run(const TrialNoise& noise, TrialRecord& record, StopToken) override {
      if (++calls_ == 10) throw std::runtime_error("estimator exploded");
      testing::fill_synthetic_trial(config_, noise, record);
      return true;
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

// A stop that arrives inside a trial ends it unfinished: it is not kept, the
// ones before it are, and a resume runs it again to the uninterrupted result.
TEST_F(CampaignRunTest, ATrialStoppedMidwayIsNotKept) {
  ASSERT_EQ(run(options("whole.h5", 1), synthetic_workers(config_)).status, CampaignStatus::completed);
  StopSource stop;
  class HaltingWorker final : public TrialWorker {
   public:
    HaltingWorker(const MissionConfig& c, StopSource& s) : config_(c), stop_(s) {}
    bool run(const TrialNoise& noise, TrialRecord& record, StopToken token) override {
      testing::fill_synthetic_trial(config_, noise, record);
      if (++started_ == 7) stop_.request_stop(SIGTERM);  // halfway through the 7th trial
      return !token.stop_requested();
    }

   private:
    const MissionConfig& config_;
    StopSource& stop_;
    int started_ = 0;
  };
  CampaignOptions halted = options("split.h5", 1);
  halted.stop = stop.token();
  const CampaignResult result =
      run(halted, [&]() -> std::unique_ptr<TrialWorker> { return std::make_unique<HaltingWorker>(config_, stop); });
  ASSERT_EQ(result.status, CampaignStatus::interrupted) << result.message;
  EXPECT_EQ(exit_status(result), 128 + SIGTERM);
  EXPECT_EQ(result.trials_done, 6);
  const std::vector<std::uint8_t> completed = CampaignFile::open(directory_ / "split.h5.partial", false).completed();
  EXPECT_EQ(std::count(completed.begin(), completed.end(), 1), 6);
  EXPECT_EQ(completed[6], 0);

  CampaignOptions resume = options("split.h5", 2);
  resume.resume = true;
  ASSERT_EQ(run(resume, synthetic_workers(config_)).status, CampaignStatus::completed);
  EXPECT_EQ(compare_h5_files((directory_ / "whole.h5").string(), (directory_ / "split.h5").string()), "");
}

TEST_F(CampaignRunTest, ThreadsBeyondTheTrialsToRunAreNotStartedAndTheNoteSaysSo) {
  CampaignOptions few = options("few.h5", 64);
  few.trials = 3;
  std::atomic<int> workers_made{0};
  const TrialWorkerFactory counting = [&]() -> std::unique_ptr<TrialWorker> {
    ++workers_made;
    return synthetic_workers(config_)();
  };
  const auto [result, said] = run_noted(few, counting);
  ASSERT_EQ(result.status, CampaignStatus::completed) << result.message;
  EXPECT_EQ(workers_made.load(), 3);
  EXPECT_NE(said.find("using 3 threads, one per trial to run (--threads 64)"), std::string::npos) << said;
}

// Another writer holds the campaign: refused whatever the flags, and its
// partial file is neither truncated nor resumed.
TEST_F(CampaignRunTest, ACampaignInUseIsRefusedEvenWithForce) {
  StopAfterTrials stop(5);
  CampaignOptions stopped = options("c.h5");
  stopped.stop = stop.source.token();
  ASSERT_EQ(run(stopped, synthetic_workers(config_, &stop)).status, CampaignStatus::interrupted);
  const fs::path partial = directory_ / "c.h5.partial";
  const auto size = fs::file_size(partial);
  const auto written = fs::last_write_time(partial);

  auto held = CampaignLock::acquire(directory_ / "c.h5");
  ASSERT_TRUE(std::holds_alternative<CampaignLock>(held)) << std::get<std::string>(held);
  for (const auto& [resume, force] : {std::pair{false, false}, {false, true}, {true, false}, {true, true}}) {
    CampaignOptions again = options("c.h5");
    again.resume = resume;
    again.force = force;
    const CampaignResult refused = run(again, synthetic_workers(config_));
    EXPECT_EQ(refused.status, CampaignStatus::bad_input) << "resume " << resume << " force " << force;
    EXPECT_NE(refused.message.find("in use by process " + std::to_string(getpid()) + " on "), std::string::npos)
        << refused.message;
  }
  EXPECT_EQ(fs::file_size(partial), size);
  EXPECT_EQ(fs::last_write_time(partial), written);
  // A second lock of the same campaign is refused as well, and the lock goes with its holder.
  EXPECT_TRUE(std::holds_alternative<std::string>(CampaignLock::acquire(directory_ / "c.h5")));
  held = std::string("released");
  EXPECT_FALSE(fs::exists(lock_path(directory_ / "c.h5")));
  CampaignOptions resume = options("c.h5");
  resume.resume = true;
  EXPECT_EQ(run(resume, synthetic_workers(config_)).status, CampaignStatus::completed);
  EXPECT_EQ(files(), std::vector<std::string>{"c.h5"});
}

TEST_F(CampaignRunTest, OutputsThatAreNotRegularFilesOrAreTheInputAreRefusedEvenWithForce) {
  const fs::path fifo = directory_ / "fifo.h5";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const fs::path config = directory_ / "mission.yaml";
  std::ofstream(config) << "name: x\n";
  for (const bool force : {false, true}) {
    CampaignOptions to_fifo = options("fifo.h5");
    to_fifo.force = force;
    const CampaignResult refused = run(to_fifo, synthetic_workers(config_));
    EXPECT_EQ(refused.status, CampaignStatus::bad_input);
    EXPECT_NE(refused.message.find("is a FIFO"), std::string::npos) << refused.message;
    EXPECT_TRUE(fs::is_fifo(fifo));

    CampaignOptions onto_config = options("mission.yaml");
    onto_config.inputs = {config};
    onto_config.force = force;
    const CampaignResult kept = run(onto_config, synthetic_workers(config_));
    EXPECT_EQ(kept.status, CampaignStatus::bad_input);
    EXPECT_NE(kept.message.find("is the input"), std::string::npos) << kept.message;
    EXPECT_EQ(testing::read_text(config), "name: x\n");
  }
  EXPECT_EQ(files(), (std::vector<std::string>{"fifo.h5", "mission.yaml"}));
}

// The writer's memory grows with the trials (HDF5's chunk index); a count
// that cannot fit is refused before anything is written, not run into
// std::bad_alloc with a partial file of gigabytes left behind.
TEST_F(CampaignRunTest, TrialsBeyondThisMachinesMemoryAreRefusedBeforeAnythingIsWritten) {
  CampaignOptions huge = options("huge.h5");
  huge.trials = kMaxTrials;
  const CampaignResult refused = run(huge, synthetic_workers(config_));
  EXPECT_EQ(refused.status, CampaignStatus::bad_input);
  EXPECT_NE(refused.message.find("of memory"), std::string::npos) << refused.message;
  EXPECT_TRUE(files().empty());
  huge.trials = kMaxTrials + 1;
  EXPECT_NE(run(huge, synthetic_workers(config_)).message.find("--trials must be from 1 to"), std::string::npos);
}

}  // namespace
}  // namespace uavgeo
