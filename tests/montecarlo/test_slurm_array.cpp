// scripts/slurm-array.sh (SPEC §17, issue 15 item 1) without a scheduler:
// its per-task commands and its merge run one after the other give the
// single run's file; `submit` through a stand-in sbatch that runs each job at
// once gives the same, with the array and the afterok dependency Slurm is
// asked for; and `uavgeo study --slurm` emits the array of all its points,
// whose last job writes the study.csv a study run here writes.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "montecarlo/h5_compare.hpp"
#include "support/test_files.hpp"
#include "support/run_process.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::compare_h5_files;
using testing::ProcessResult;
using testing::read_text;
using testing::run_process;

const std::string kConfig = std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml";

// Runs each job as soon as it is submitted, each array index in turn with
// SLURM_ARRAY_TASK_ID set, logs its arguments and answers as --parsable does.
constexpr const char* kFakeSbatch = R"(#!/bin/bash
array="" wrap=""
for argument in "$@"; do
  case $argument in
    --array=*) array=${argument#--array=} ;;
    --wrap=*) wrap=${argument#--wrap=} ;;
  esac
done
printf '%s\n' "$*" >>"$SBATCH_LOG"
if [[ -n $array ]]; then
  for ((i = ${array%-*}; i <= ${array#*-}; ++i)); do
    SLURM_ARRAY_TASK_ID=$i bash -c "$wrap" >>"$SBATCH_LOG.jobs" 2>&1 || exit 1
  done
else
  bash -c "$wrap" >>"$SBATCH_LOG.jobs" 2>&1 || exit 1
fi
echo 4242
)";

class SlurmArrayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = testing::fresh_test_directory("uavgeo_slurm");
    fs::create_directories(directory_ / "bin");
    std::ofstream(directory_ / "bin" / "sbatch") << kFakeSbatch;
    fs::permissions(directory_ / "bin" / "sbatch", fs::perms::owner_all);
  }
  void TearDown() override { fs::remove_all(directory_); }

  // The script with `variables` in its environment and the stand-in sbatch first on the PATH.
  ProcessResult script(const std::vector<std::string>& variables, const std::vector<std::string>& arguments) {
    std::vector<std::string> argv{"/usr/bin/env", "PATH=" + (directory_ / "bin").string() + ":/usr/bin:/bin",
                                  "SBATCH_LOG=" + (directory_ / "sbatch.log").string(),
                                  "UAVGEO=" + std::string(UAVGEO_EXECUTABLE)};
    argv.insert(argv.end(), variables.begin(), variables.end());
    argv.insert(argv.end(), {"bash", UAVGEO_SLURM_SCRIPT});
    argv.insert(argv.end(), arguments.begin(), arguments.end());
    return run_process(argv, directory_);
  }

  std::vector<std::string> campaign_variables() const {
    return {"CONFIG=" + kConfig, "TRIALS=23", "SHARDS=4", "SEED=2024", "OUT_DIR=" + (directory_ / "out").string(),
            "OVERRIDES=emitters[0].waypoints=20 emitters[1].waypoints=20"};
  }

  // The single run the array stands for.
  fs::path single_run() {
    const fs::path out = directory_ / "single.h5";
    const ProcessResult result = run_process(
        {UAVGEO_EXECUTABLE, "campaign", kConfig, "--trials", "23", "--seed", "2024", "--out", out.string(), "--set",
         "emitters[0].waypoints=20", "--set", "emitters[1].waypoints=20"},
        directory_);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return out;
  }

  fs::path directory_;
};

TEST_F(SlurmArrayTest, EachTaskThenTheMergeGiveTheSingleRunsFile) {
  const ProcessResult count = script(campaign_variables(), {"tasks"});
  ASSERT_EQ(count.exit_code, 0) << count.err;
  EXPECT_EQ(count.out, "4\n");
  std::vector<std::string> with_cpus = campaign_variables();
  with_cpus.push_back("SLURM_CPUS_PER_TASK=3");
  const ProcessResult printed = script(with_cpus, {"print-task", "2"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  EXPECT_NE(printed.out.find(" campaign " + kConfig + " --set emitters\\[0\\].waypoints=20 --set "
                             "emitters\\[1\\].waypoints=20 --trials 23 --seed 2024 --store full --shard 2/4 --out " +
                             (directory_ / "out" / "shards" / "fig7a.shard-2-of-4.h5").string() +
                             " --threads 3 --resume\n"),
            std::string::npos)
      << printed.out;
  const ProcessResult outside = script(campaign_variables(), {"task", "4"});
  EXPECT_EQ(outside.exit_code, 2);
  EXPECT_NE(outside.err.find("task 4: the array has 4 tasks (0 to 3)"), std::string::npos) << outside.err;

  for (int task = 3; task >= 0; --task) {
    const ProcessResult result = script(campaign_variables(), {"task", std::to_string(task)});
    ASSERT_EQ(result.exit_code, 0) << result.err;
  }
  const ProcessResult merged = script(campaign_variables(), {"merge"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(compare_h5_files(single_run().string(), (directory_ / "out" / "fig7a.h5").string()), "");
  // Submitted again, the merge refuses to replace what it wrote.
  EXPECT_EQ(script(campaign_variables(), {"merge"}).exit_code, 2);
}

TEST_F(SlurmArrayTest, SubmitAsksForTheArrayThenAMergeAfterIt) {
  const ProcessResult submitted = script(campaign_variables(), {"submit"});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err << read_text(directory_ / "sbatch.log.jobs");
  EXPECT_EQ(submitted.out, "submitted array job 4242 (4 tasks) and merge job 4242\n");
  const std::string log = read_text(directory_ / "sbatch.log");
  EXPECT_NE(log.find("--array=0-3 --cpus-per-task=1 --wrap="), std::string::npos) << log;
  EXPECT_NE(log.find("--dependency=afterok:4242 --wrap="), std::string::npos) << log;
  EXPECT_EQ(compare_h5_files(single_run().string(), (directory_ / "out" / "fig7a.h5").string()), "");
}

TEST_F(SlurmArrayTest, AStudyEmitsTheArrayOfAllItsPointsAndItsLastJobWritesTheStudy) {
  const fs::path study = testing::write_small_study(directory_, 5);
  const fs::path here = directory_ / "here", array = directory_ / "array";
  const ProcessResult direct = run_process({UAVGEO_EXECUTABLE, "study", study.string(), "--out", here.string()}, directory_);
  ASSERT_EQ(direct.exit_code, 0) << direct.err;

  const ProcessResult refused =
      run_process({UAVGEO_EXECUTABLE, "study", study.string(), "--out", array.string(), "--slurm", "6"}, directory_);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--slurm 6: a point's shards are at most its --trials 5"), std::string::npos)
      << refused.err;
  const ProcessResult emitted = run_process(
      {UAVGEO_EXECUTABLE, "study", study.string(), "--out", array.string(), "--slurm", "2", "--threads", "1"},
      directory_);
  ASSERT_EQ(emitted.exit_code, 0) << emitted.err;
  const fs::path settings = array / "slurm" / "settings.sh";
  EXPECT_NE(emitted.out.find("4 points x 2 shards = 8 tasks"), std::string::npos) << emitted.out;
  EXPECT_NE(emitted.out.find(std::string(UAVGEO_SLURM_SCRIPT) + " --settings " + settings.string() + " submit"),
            std::string::npos)
      << emitted.out;
  EXPECT_FALSE(fs::exists(array / "points")) << "--slurm runs nothing";

  const ProcessResult submitted = script({}, {"--settings", settings.string(), "submit"});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err << read_text(directory_ / "sbatch.log.jobs");
  EXPECT_EQ(submitted.out, "submitted array job 4242 (8 tasks) and merge job 4242\n");
  EXPECT_EQ(read_text(array / "study.csv"), read_text(here / "study.csv"));
  for (const auto& entry : fs::directory_iterator(here / "points")) {
    EXPECT_EQ(compare_h5_files(entry.path().string(), (array / "points" / entry.path().filename()).string()), "")
        << entry.path().filename();
  }
}

}  // namespace
}  // namespace uavgeo
