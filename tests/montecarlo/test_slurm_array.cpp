// scripts/slurm-array.sh (SPEC §17, issue 15 item 1) without a scheduler:
// its per-task commands and its merge run one after the other give the
// single run's file; `submit` through a stand-in sbatch that runs each job at
// once gives the same, with the array and the afterok dependency Slurm is
// asked for; and `uavgeo study --slurm` emits the array of all its points,
// whose last job writes the study.csv a study run here writes. Issue 24: the
// thread count print-task shows is the one a task runs; memory, log and
// array-size options reach sbatch; submit without sbatch is refused; and the
// README's Slurm commands run as written.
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

// Runs each job as soon as it is submitted (unless SBATCH_RUN=0), each array
// index in turn with SLURM_ARRAY_TASK_ID set, logs its arguments and answers
// as --parsable does: job ids 4242, 4243, ...
constexpr const char* kFakeSbatch = R"(#!/bin/bash
array="" wrap=""
for argument in "$@"; do
  case $argument in
    --array=*) array=${argument#--array=} ;;
    --wrap=*) wrap=${argument#--wrap=} ;;
  esac
done
array=${array%\%*}  # a throttle limits how many run at once, not which
printf '%s\n' "$*" >>"$SBATCH_LOG"
job=$((4242 + $(wc -l <"$SBATCH_LOG") - 1))
if [[ ${SBATCH_RUN:-1} == 0 ]]; then
  echo $job
  exit 0
fi
if [[ -n $array ]]; then
  for ((i = ${array%-*}; i <= ${array#*-}; ++i)); do
    SLURM_ARRAY_TASK_ID=$i bash -c "$wrap" >>"$SBATCH_LOG.jobs" 2>&1 || exit 1
  done
else
  bash -c "$wrap" >>"$SBATCH_LOG.jobs" 2>&1 || exit 1
fi
echo $job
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
  ProcessResult script(const std::vector<std::string>& variables, const std::vector<std::string>& arguments,
                       const std::string& path = {}) {
    const std::string search = path.empty() ? (directory_ / "bin").string() + ":/usr/bin:/bin" : path;
    std::vector<std::string> argv{"/usr/bin/env", "PATH=" + search,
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
  EXPECT_EQ(submitted.out, "submitted array job 4242 (4 tasks) and merge job 4243\n");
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
  EXPECT_EQ(submitted.out, "submitted array job 4242 (8 tasks) and merge job 4243\n");
  EXPECT_EQ(read_text(array / "study.csv"), read_text(here / "study.csv"));
  for (const auto& entry : fs::directory_iterator(here / "points")) {
    EXPECT_EQ(compare_h5_files(entry.path().string(), (array / "points" / entry.path().filename()).string()), "")
        << entry.path().filename();
  }
}

TEST_F(SlurmArrayTest, PrintTaskShowsTheThreadsATaskRuns) {
  // On the login node, before submitting: what submit asks Slurm for per task.
  std::vector<std::string> variables = campaign_variables();
  variables.push_back("CPUS_PER_TASK=5");
  const ProcessResult before = script(variables, {"print-task", "1"});
  ASSERT_EQ(before.exit_code, 0) << before.err;
  EXPECT_NE(before.out.find(" --threads 5 --resume\n"), std::string::npos) << before.out;
  // In the task, what Slurm gave it; THREADS over both.
  variables.push_back("SLURM_CPUS_PER_TASK=5");
  EXPECT_NE(script(variables, {"print-task", "1"}).out.find(" --threads 5 --resume\n"), std::string::npos);
  variables.push_back("THREADS=2");
  EXPECT_NE(script(variables, {"print-task", "1"}).out.find(" --threads 2 --resume\n"), std::string::npos);
  const ProcessResult defaulted = script(campaign_variables(), {"print-task", "1"});
  EXPECT_NE(defaulted.out.find(" --threads 1 --resume\n"), std::string::npos) << defaulted.out;
  for (const std::string bad : {"CPUS_PER_TASK=0", "THREADS=two", "MAX_ARRAY_SIZE=-1", "THROTTLE=0"}) {
    std::vector<std::string> refused = campaign_variables();
    refused.push_back(bad);
    const ProcessResult result = script(refused, {"print-task", "1"});
    EXPECT_EQ(result.exit_code, 2) << bad;
    EXPECT_NE(result.err.find(bad.substr(0, bad.find('=')) + " must be a whole number >= 1"), std::string::npos)
        << result.err;
  }
}

TEST_F(SlurmArrayTest, PrintSubmitShowsTheSbatchLinesWithMemoryLogsAndSbatchArgs) {
  std::vector<std::string> variables = campaign_variables();
  const fs::path logs = directory_ / "logs";
  variables.insert(variables.end(), {"CPUS_PER_TASK=2", "MEM=3G", "LOG_DIR=" + logs.string(),
                                     "SBATCH_ARGS=--partition=short --time=0:30:00"});
  const ProcessResult printed = script(variables, {"print-submit"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  const std::string again = std::string(UAVGEO_SLURM_SCRIPT);
  const std::string common = "sbatch --parsable --export=ALL --partition=short --time=0:30:00 --mem=3G ";
  EXPECT_EQ(printed.out, common + "--output=" + logs.string() + "/%x-%A_%a.out --error=" + logs.string() +
                             "/%x-%A_%a.err --job-name=uavgeo-shards --array=0-3 --cpus-per-task=2 --wrap=" + again +
                             "\\ task\\ \n" + common + "--output=" + logs.string() + "/%x-%j.out --error=" +
                             logs.string() + "/%x-%j.err --job-name=uavgeo-merge --dependency=afterok:JOB1 --wrap=" +
                             again + "\\ merge\\ \n");
  EXPECT_FALSE(fs::exists(directory_ / "sbatch.log")) << "print-submit submits nothing";
  EXPECT_FALSE(fs::exists(logs)) << "nor makes the log folder";

  // Submitted, both jobs get the options, and the log folder exists for Slurm to write into.
  variables.push_back("SBATCH_RUN=0");
  const ProcessResult submitted = script(variables, {"submit"});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  EXPECT_EQ(submitted.out, "submitted array job 4242 (4 tasks) and merge job 4243\n");
  const std::string log = read_text(directory_ / "sbatch.log");
  EXPECT_NE(log.find("--partition=short --time=0:30:00 --mem=3G --output=" + logs.string() + "/%x-%A_%a.out"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("--partition=short --time=0:30:00 --mem=3G --output=" + logs.string() + "/%x-%j.out"),
            std::string::npos)
      << log;
  EXPECT_TRUE(fs::is_directory(logs));
}

TEST_F(SlurmArrayTest, MoreTasksThanTheArraySizeLimitAreSeveralArraysTheMergeWaitsFor) {
  std::vector<std::string> variables = campaign_variables();
  variables.insert(variables.end(), {"MAX_ARRAY_SIZE=3", "THROTTLE=2"});
  const ProcessResult submitted = script(variables, {"submit"});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err << read_text(directory_ / "sbatch.log.jobs");
  EXPECT_EQ(submitted.out,
            "submitted 2 array jobs 4242 4243 (4 tasks, at most 3 each) and merge job 4244\n");
  const std::string log = read_text(directory_ / "sbatch.log");
  EXPECT_NE(log.find("--array=0-2%2 --cpus-per-task=1 --wrap=" + std::string(UAVGEO_SLURM_SCRIPT)), std::string::npos)
      << log;
  EXPECT_NE(log.find("--array=0-0%2 --cpus-per-task=1 --wrap=TASK_OFFSET=3 " + std::string(UAVGEO_SLURM_SCRIPT)),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("--dependency=afterok:4242:4243 --wrap="), std::string::npos) << log;
  // Task 3 ran once, as the second array's index 0: the merged file is the single run's.
  EXPECT_EQ(compare_h5_files(single_run().string(), (directory_ / "out" / "fig7a.h5").string()), "");
}

TEST_F(SlurmArrayTest, SubmitWithoutSbatchSaysSoWithStatus2) {
  const ProcessResult refused = script(campaign_variables(), {"submit"}, "/usr/bin:/bin");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("slurm-array.sh: error: submit needs Slurm's sbatch, which is not on the PATH; "
                             "without a scheduler run 'task I' for each of the 4 tasks, then 'merge'"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(refused.out, "");
  EXPECT_FALSE(fs::exists(directory_ / "out"));
}

// The ```sh blocks of the README's Slurm part, run as written (each block one
// bash script, as a reader pastes it) from a folder laid out as the
// repository, with an sbatch that records what it is asked and runs nothing.
std::vector<std::string> readme_slurm_blocks(const fs::path& readme) {
  const std::string text = read_text(readme);
  const std::size_t start = text.find("On a Slurm cluster");
  const std::size_t end = text.find("\n## ", start);
  std::vector<std::string> blocks;
  for (std::size_t open = text.find("```sh\n", start); open < end; open = text.find("```sh\n", open)) {
    const std::size_t close = text.find("```\n", open + 6);
    blocks.push_back(text.substr(open + 6, close - open - 6));
    open = close + 4;
  }
  return blocks;
}

TEST_F(SlurmArrayTest, TheReadmesSlurmCommandsRunAsWritten) {
  const fs::path source = fs::path(UAVGEO_SLURM_SCRIPT).parent_path().parent_path();
  const fs::path repository = directory_ / "repository";
  fs::create_directories(repository / "build" / "release" / "app");
  fs::create_directory_symlink(source / "configs", repository / "configs");
  fs::create_directory_symlink(source / "scripts", repository / "scripts");
  fs::create_symlink(UAVGEO_EXECUTABLE, repository / "build" / "release" / "app" / "uavgeo");
  fs::create_symlink(UAVGEO_EXECUTABLE, directory_ / "bin" / "uavgeo");
  const std::vector<std::string> blocks = readme_slurm_blocks(source / "README.md");
  ASSERT_EQ(blocks.size(), 2u);
  std::string printed;
  for (const std::string& block : blocks) {
    const ProcessResult run = run_process(
        {"/usr/bin/env", "PATH=" + (directory_ / "bin").string() + ":/usr/bin:/bin",
         "SBATCH_LOG=" + (directory_ / "sbatch.log").string(), "SBATCH_RUN=0", "PWD=" + repository.string(),
         "bash", "-euo", "pipefail", "-c", "cd " + repository.string() + " && " + block},
        directory_);
    ASSERT_EQ(run.exit_code, 0) << block << run.err;
    printed += run.out;
  }
  // print-task 7 shows the 8 threads the task asks Slurm for.
  EXPECT_NE(printed.find("--shard 7/50 --out " + (repository / "out" / "shards").string() +
                         "/fig7a.shard-7-of-50.h5 --threads 8 --resume\n"),
            std::string::npos)
      << printed;
  EXPECT_NE(printed.find("submitted array job 4242 (50 tasks) and merge job 4243"), std::string::npos) << printed;
  EXPECT_NE(printed.find("submitted array job 4244 ("), std::string::npos) << printed;
  const std::string log = read_text(directory_ / "sbatch.log");
  EXPECT_NE(log.find("--time=1:00:00 --mem=4G --output=" + (repository / "out" / "logs").string()), std::string::npos)
      << log;
  EXPECT_TRUE(fs::exists(repository / "out" / "study-mix" / "slurm" / "settings.sh"));
}

}  // namespace
}  // namespace uavgeo
