// `uavgeo campaign --shard I/N` and `uavgeo merge` end to end (SPEC §17,
// issue 15 item 1), on a short fig7a (20 + 20 waypoints): four shards of
// uneven size merged equal a single run dataset by dataset, /summary
// included; every refusal of merge names its files and writes nothing; an
// interrupted shard resumes to the uninterrupted shard.
#include <algorithm>
#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "montecarlo/h5_compare.hpp"
#include "support/test_files.hpp"
#include "support/h5_edit.hpp"
#include "support/run_process.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::compare_h5_files;
using testing::ProcessResult;
using testing::run_process;
using testing::SignalWhen;
using testing::sorted_listing;

// 23 trials in 4 shards: trials 0-4, 5-10, 11-16, 17-22 (floor(I*23/4)).
constexpr int kTrials = 23;
constexpr int kShards = 4;

std::vector<std::string> campaign_command(const fs::path& out, int trials, const std::vector<std::string>& extra = {},
                                          int threads = 2) {
  return testing::short_campaign_command(out, trials, "2024", threads, extra);
}

std::vector<std::string> shard_command(const fs::path& out, int index, int count, std::vector<std::string> extra = {},
                                       int threads = 2) {
  extra.insert(extra.begin(), {"--shard", std::to_string(index) + "/" + std::to_string(count)});
  return campaign_command(out, kTrials, extra, threads);
}

std::vector<std::string> merge_command(const fs::path& out, const std::vector<fs::path>& shards,
                                       std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{UAVGEO_EXECUTABLE, "merge", out.string()};
  for (const fs::path& shard : shards) argv.push_back(shard.string());
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

// A single run and its four shards (at other thread counts) for the suite.
class ShardsCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = testing::fresh_process_directory("uavgeo_shards_shared");
    setup_ = run_process(campaign_command(reference(), kTrials), shared_);
    for (int i = 0; i < kShards && setup_.exit_code == 0; ++i) {
      setup_ = run_process(shard_command(shard(i), i, kShards, {}, 1 + i % 2), shared_);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(shared_); }
  static fs::path reference() { return shared_ / "reference.h5"; }
  static fs::path shard(int i) { return shared_ / ("shard-" + std::to_string(i) + ".h5"); }
  static std::vector<fs::path> all_shards() { return {shard(2), shard(0), shard(3), shard(1)}; }  // any order

  void SetUp() override {
    ASSERT_EQ(setup_.exit_code, 0) << setup_.err;
    directory_ = testing::fresh_test_directory("uavgeo_shards");
  }
  void TearDown() override { fs::remove_all(directory_); }

  ProcessResult run(const std::vector<std::string>& argv, const std::optional<SignalWhen>& when = std::nullopt) {
    return run_process(argv, directory_, when);
  }

  // A refused merge: status 2, `message` on stderr, nothing written.
  void expect_refused(const std::vector<fs::path>& shards, const std::string& message,
                      std::vector<std::string> extra = {}) {
    const std::vector<std::string> before = sorted_listing(directory_);
    const fs::path out = directory_ / "merged.h5";
    const ProcessResult result = run(merge_command(out, shards, extra));
    EXPECT_EQ(result.exit_code, 2) << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
    EXPECT_EQ(sorted_listing(directory_), before);
  }

  inline static fs::path shared_;
  inline static ProcessResult setup_;
  fs::path directory_;
};

TEST_F(ShardsCliTest, AShardFileHoldsItsRangeAndSaysWhichShardItIs) {
  const CampaignFile file = CampaignFile::open(shard(1), false);
  ASSERT_TRUE(file.header().shard.has_value());
  EXPECT_EQ(*file.header().shard, (Shard{.index = 1, .count = 4}));
  EXPECT_EQ(file.header().trials, kTrials);
  EXPECT_EQ(file.header().trial_range().first, 5);
  EXPECT_EQ(file.header().trial_range().end, 11);
  const std::vector<std::uint8_t> completed = file.completed();
  for (int n = 0; n < kTrials; ++n) EXPECT_EQ(completed[static_cast<std::size_t>(n)], n >= 5 && n < 11) << n;
  EXPECT_FALSE(file.statistics().has_value()) << "a shard's /summary would be of its trials only";
  const ProcessResult summary = run({UAVGEO_EXECUTABLE, "summary", shard(1).string()});
  EXPECT_EQ(summary.exit_code, 0) << summary.err;
  EXPECT_NE(summary.out.find(", 6 of 23 trials, seed 2024"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("shard 1/4 (trials 5 to 10): statistics over its completed trials only"),
            std::string::npos)
      << summary.out;
  // Each of its trials is the single run's, bit for bit.
  const CampaignFile whole = CampaignFile::open(reference(), false);
  TrialRecord a, b;
  for (int n = 5; n < 11; ++n) {
    file.read_trial(n, a);
    whole.read_trial(n, b);
    const TrialComparison comparison = compare_trial_rows(file.header(), n, a, b, stored_trial_datasets(file.header()));
    EXPECT_FALSE(comparison.first.has_value()) << "trial " << n << ": " << comparison.first->dataset;
  }
}

TEST_F(ShardsCliTest, FourUnevenShardsMergeIntoTheSingleRunsFile) {
  const fs::path out = directory_ / "merged.h5";
  const ProcessResult result = run(merge_command(out, all_shards()));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("merge: 23 trials in"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("4 shards into " + out.string()), std::string::npos) << result.err;
  // Every dataset and attribute but `created`, /summary included.
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
  EXPECT_EQ(sorted_listing(directory_), std::vector<std::string>{"merged.h5"});
  const CampaignFile merged = CampaignFile::open(out, false);
  EXPECT_FALSE(merged.header().shard.has_value());
  // compare_h5_files covered the mission metrics: the merge copied them.
  const std::vector<std::string> datasets = stored_trial_datasets(merged.header());
  EXPECT_NE(std::ranges::find(datasets, "/trials/min_uav_separation"), datasets.end());
  EXPECT_NE(std::ranges::find(datasets, "/trials/final_gaps"), datasets.end());
  // How it was made: by the merge, from shards of the single run's overrides.
  EXPECT_NE(merged.header().command_line.find(" merge " + out.string() + " "), std::string::npos)
      << merged.header().command_line;
  EXPECT_EQ(merged.header().overrides, CampaignFile::open(reference(), false).header().overrides);
  EXPECT_NE(merged.header().overrides.find("emitters[0].waypoints=20"), std::string::npos);
  ASSERT_TRUE(merged.statistics().has_value());
  EXPECT_EQ(merged.statistics()->mse, CampaignFile::open(reference(), false).statistics()->mse);
}

// Ranges tile the trials whatever N each shard was run with: a slow shard 1/4
// (trials 5-10) re-run as shards 2/8 and 3/8 (trials 5-7, 8-10).
TEST_F(ShardsCliTest, ShardsOfAnotherCountJoinWhenTheirRangesTile) {
  const fs::path a = directory_ / "a.h5", b = directory_ / "b.h5", out = directory_ / "merged.h5";
  ASSERT_EQ(run(shard_command(a, 2, 8)).exit_code, 0);
  ASSERT_EQ(run(shard_command(b, 3, 8)).exit_code, 0);
  const ProcessResult result = run(merge_command(out, {shard(0), a, b, shard(2), shard(3)}));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
}

TEST_F(ShardsCliTest, GapsAreRefusedWithTheMissingTrialsAndShards) {
  expect_refused({shard(0), shard(1), shard(3)},
                 "the shards leave trials 11 to 16 of the 23-trial campaign out: no file given holds them "
                 "(missing: shard 2/4)");
  expect_refused({shard(1), shard(3)}, "the shards leave trials 0 to 4, trials 11 to 16 of the 23-trial campaign out");
  expect_refused({shard(1), shard(3)}, "(missing: shards 0/4, 2/4)");
}

TEST_F(ShardsCliTest, OverlapsAndRepeatsAreRefused) {
  const fs::path half = directory_ / "half.h5";  // shard 0/2: trials 0-10
  ASSERT_EQ(run(shard_command(half, 0, 2)).exit_code, 0);
  expect_refused({half, shard(1), shard(2), shard(3)},
                 half.string() + " (shard 0/2, trials 0 to 10) and " + shard(1).string() +
                     " (shard 1/4, trials 5 to 10) overlap in trials 5 to 10");
  expect_refused({shard(0), shard(1), shard(2), shard(3), shard(1)}, shard(1).string() + " is given twice");
}

TEST_F(ShardsCliTest, ShardsOfAnotherCampaignAreRefusedNamingBothFiles) {
  const fs::path other = directory_ / "other.h5";
  const auto refused_with = [&](std::vector<std::string> command, const std::string& why) {
    fs::remove(other);
    ASSERT_EQ(run(command).exit_code, 0);
    expect_refused({shard(0), other, shard(2), shard(3)},
                   other.string() + " is not a shard of " + shard(0).string() + "'s campaign: " + why);
  };
  std::vector<std::string> seed = shard_command(other, 1, 4);
  seed[std::find(seed.begin(), seed.end(), "--seed") - seed.begin() + 1] = "7";
  refused_with(seed, "it was started with --seed 7, not 2024");
  refused_with(shard_command(other, 1, 4, {"--store", "summary"}), "it was started with --store summary, not full");
  refused_with(shard_command(other, 1, 4, {"--set", "planner.beta_max=20"}),
               "it was started with a different configuration (line ");

  fs::remove(other);
  std::vector<std::string> trials = shard_command(other, 1, 4);
  trials[std::find(trials.begin(), trials.end(), "--trials") - trials.begin() + 1] = "24";
  ASSERT_EQ(run(trials).exit_code, 0);
  expect_refused({shard(0), other, shard(2), shard(3)},
                 other.string() + " is a shard of a 24-trial campaign, " + shard(0).string() + " of a 23-trial one");
}

TEST_F(ShardsCliTest, AFileThatIsNoShardOrOfAnotherFormatIsRefused) {
  expect_refused({reference()}, reference().string() + " is not a shard: it was written without --shard");
  const fs::path old = directory_ / "old.h5";
  fs::copy_file(shard(1), old);
  {
    const testing::RawFile file(old);
    const hid_t attribute = H5Aopen(file.id(), "format_version", H5P_DEFAULT);
    const std::int32_t five = 5;
    testing::require(H5Awrite(attribute, H5T_NATIVE_INT32, &five), "write format_version");
    H5Aclose(attribute);
  }
  expect_refused({shard(0), old, shard(2), shard(3)},
                 old.string() + " is a shard of campaign format 5 (written by uavgeo ");
}

TEST_F(ShardsCliTest, AnIncompleteShardIsRefusedWithItsMissingTrials) {
  const fs::path cut = directory_ / "cut.h5";
  fs::copy_file(shard(2), cut);
  testing::set_element<std::uint8_t>(cut, "/trials/completed", {13}, 0);
  expect_refused({shard(0), shard(1), cut, shard(3)},
                 cut.string() + " (shard 2/4, trials 11 to 16) is incomplete (interrupted): it lacks trial 13");
}

TEST_F(ShardsCliTest, AnExistingOutputNeedsForceAndAShardIsNeverTheOutput) {
  const fs::path out = directory_ / "merged.h5";
  ASSERT_EQ(run(merge_command(out, all_shards())).exit_code, 0);
  const auto written = fs::last_write_time(out);
  ProcessResult result = run(merge_command(out, all_shards()));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find(out.string() + " exists; --force replaces it"), std::string::npos) << result.err;
  EXPECT_EQ(fs::last_write_time(out), written);
  result = run(merge_command(out, all_shards(), {"--force"}));
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");

  const fs::path copy = directory_ / "shard-0.h5";
  fs::copy_file(shard(0), copy);
  result = run(merge_command(copy, {copy, shard(1), shard(2), shard(3)}, {"--force"}));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find(copy.string() + " is the input " + copy.string()), std::string::npos) << result.err;
  EXPECT_EQ(compare_h5_files(shard(0).string(), copy.string()), "");
}

TEST_F(ShardsCliTest, ABadShardIsRefusedBeforeAnythingRuns) {
  for (const char* text : {"4/4", "5/3", "-1/4", "1/", "one/4", "1/4x", "24/24"}) {
    std::vector<std::string> command = shard_command(directory_ / "x.h5", 0, 1);
    command[std::find(command.begin(), command.end(), "--shard") - command.begin() + 1] = text;
    const ProcessResult result = run(command);
    EXPECT_EQ(result.exit_code, 2) << text;
    EXPECT_NE(result.err.find("--shard"), std::string::npos) << text << ": " << result.err;
  }
  // More shards than trials would leave some empty: refused, with the rule.
  const ProcessResult result = run(shard_command(directory_ / "x.h5", 3, 30));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("--shard 3/30: a shard I/N has 0 <= I < N, and N at most --trials 23"), std::string::npos)
      << result.err;
  EXPECT_TRUE(sorted_listing(directory_).empty());
}

// Resume works per shard: an interrupted shard goes on to the shard an
// uninterrupted run writes; another shard's or trial count's --resume is
// refused, never grown.
TEST_F(ShardsCliTest, AnInterruptedShardResumesToTheUninterruptedShard) {
  const fs::path whole = directory_ / "whole.h5", split = directory_ / "split.h5";
  const auto big_shard = [&](const fs::path& out, std::vector<std::string> extra = {}) {
    extra.insert(extra.begin(), {"--shard", "1/2"});
    return campaign_command(out, 400, extra);  // trials 200-399
  };
  ASSERT_EQ(run(big_shard(whole)).exit_code, 0);
  const ProcessResult interrupted = run(big_shard(split), SignalWhen{SIGINT, "progress: "});
  ASSERT_TRUE(interrupted.signal_sent);
  ASSERT_EQ(interrupted.exit_code, 130) << interrupted.err;
  EXPECT_NE(interrupted.err.find(" of shard 1/2's 200 trials (200 to 399 of 400) are kept in"), std::string::npos)
      << interrupted.err;
  const fs::path partial = directory_ / "split.h5.partial";
  ASSERT_TRUE(fs::exists(partial));

  expect_refused({partial}, partial.string() + " (shard 1/2, trials 200 to 399) is incomplete (interrupted): it lacks ");
  for (const auto& [command, why] :
       {std::pair{campaign_command(split, 400, {"--shard", "0/2", "--resume"}),
                  "it is shard 1/2 of a 400-trial campaign, not shard 0/2 of a 400-trial campaign"},
        std::pair{campaign_command(split, 500, {"--shard", "1/2", "--resume"}),
                  "it is shard 1/2 of a 400-trial campaign, not shard 1/2 of a 500-trial campaign"},
        std::pair{campaign_command(split, 400, {"--resume"}), "it is shard 1/2 of a 400-trial campaign, not a whole "
                                                              "campaign"}}) {
    const ProcessResult refused = run(command);
    EXPECT_EQ(refused.exit_code, 2) << refused.err;
    EXPECT_NE(refused.err.find(why), std::string::npos) << refused.err;
  }

  const ProcessResult resumed = run(big_shard(split, {"--resume"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(compare_h5_files(whole.string(), split.string()), "");
  const ProcessResult again = run(big_shard(split, {"--resume"}));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("already complete"), std::string::npos) << again.err;
}

// Ctrl-C during a merge leaves neither OUT nor OUT.partial: a merge is
// quick to run again, and a half-written file would only need --force.
TEST_F(ShardsCliTest, AnInterruptedMergeLeavesNothing) {
  std::vector<fs::path> halves;
  for (int i = 0; i < 2; ++i) {
    halves.push_back(directory_ / ("half-" + std::to_string(i) + ".h5"));
    std::vector<std::string> command = campaign_command(halves.back(), 1000, {"--shard", std::to_string(i) + "/2"});
    ASSERT_EQ(run(command).exit_code, 0);
  }
  const std::vector<std::string> before = sorted_listing(directory_);
  const ProcessResult result = run(merge_command(directory_ / "merged.h5", halves), SignalWhen{SIGINT, "progress: "});
  ASSERT_TRUE(result.signal_sent);
  EXPECT_EQ(result.exit_code, 130) << result.err;
  EXPECT_NE(result.err.find("uavgeo merge: interrupted by SIGINT: nothing was written"), std::string::npos)
      << result.err;
  EXPECT_NE(result.err.find("uavgeo merge: stopping: nothing will be written"), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find("the running trials"), std::string::npos) << result.err;  // a campaign's words
  EXPECT_EQ(sorted_listing(directory_), before);
}

#ifdef UAVGEO_WITH_MPI
TEST_F(ShardsCliTest, AShardOnTwoMpiRanksEqualsOneOnOneProcess) {
  const fs::path out = directory_ / "mpi.h5";
  std::vector<std::string> argv{UAVGEO_MPIEXEC, "--oversubscribe", "--allow-run-as-root", "-np", "2",
                                "-x", "ASAN_OPTIONS=detect_leaks=0"};
  const std::vector<std::string> command = shard_command(out, 1, kShards, {}, 1);
  argv.insert(argv.end(), command.begin(), command.end());
  const ProcessResult result = run(argv);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("1 thread x 2 ranks"), std::string::npos) << result.err;
  EXPECT_EQ(compare_h5_files(shard(1).string(), out.string()), "");
}
#endif

}  // namespace
}  // namespace uavgeo
