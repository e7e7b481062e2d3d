// Issue 24, "nothing lost, nothing wrong", with the executable: an output
// never replaces an input however its path is spelled; configs come from
// pipes and standard input; a --set value with a control character is
// refused; Ctrl-C while a study plots ends it with 130 and no traceback.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/run_process.hpp"
#include "support/test_files.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::ProcessResult;
using testing::read_text;
using testing::run_process;

const std::string kFig7a = std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml";

class InputsAndOutputsTest : public ::testing::Test {
 protected:
  // One short campaign the refusals read, made once.
  static void SetUpTestSuite() {
    shared_ = testing::fresh_process_directory("uavgeo_inputs_outputs");
    const ProcessResult made =
        run_process(testing::short_campaign_command(shared_ / "a.h5", 3, "5", 1, {"--store", "full"}), shared_);
    ASSERT_EQ(made.exit_code, 0) << made.err;
  }
  static void TearDownTestSuite() { fs::remove_all(shared_); }

  void SetUp() override {
    root_ = testing::fresh_test_directory("uavgeo_inputs_outputs");
    campaign_ = root_ / "a.h5";
    fs::copy_file(shared_ / "a.h5", campaign_);
  }
  void TearDown() override { fs::remove_all(root_); }

  ProcessResult run(const std::vector<std::string>& argv) const { return run_process(argv, root_); }
  ProcessResult shell(const std::string& script) const { return run({"/bin/bash", "-c", script}); }

  // Runs `argv`, which must be refused with status 2 naming `output` and
  // `input`, leaving `input`'s bytes as they were and no OUTPUT.partial.
  void expect_refused(const std::vector<std::string>& argv, const fs::path& output, const fs::path& input) const {
    const std::string before = read_text(input);
    const ProcessResult result = run(argv);
    EXPECT_EQ(result.exit_code, 2) << result.err;
    EXPECT_NE(result.err.find(output.string()), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("the input " + input.string()), std::string::npos) << result.err;
    EXPECT_EQ(result.out, "") << "refused before anything is computed";
    EXPECT_EQ(read_text(input), before);
    EXPECT_FALSE(fs::exists(output.string() + ".partial"));
  }

  static fs::path shared_;
  fs::path root_;
  fs::path campaign_;
};

fs::path InputsAndOutputsTest::shared_;

TEST_F(InputsAndOutputsTest, SummaryCsvOntoItsCampaignIsRefusedHoweverSpelled) {
  const fs::path symlink = root_ / "link.csv";
  fs::create_symlink(campaign_, symlink);
  const fs::path hard_link = root_ / "hard.csv";
  fs::create_hard_link(campaign_, hard_link);
  fs::create_directory(root_ / "sub");
  for (const fs::path& output : {campaign_, root_ / "." / "a.h5", root_ / "sub" / ".." / "a.h5", symlink, hard_link}) {
    SCOPED_TRACE(output.string());
    expect_refused({UAVGEO_EXECUTABLE, "summary", campaign_.string(), "--csv", output.string()}, output, campaign_);
  }
}

// write_file_atomically writes OUTPUT.partial first: `--csv a.h5` of the
// partial campaign a.h5.partial would truncate it.
TEST_F(InputsAndOutputsTest, SummaryCsvWrittenThroughItsPartialInputIsRefused) {
  const fs::path partial = root_ / "b.h5.partial";
  fs::copy_file(campaign_, partial);
  const fs::path output = root_ / "b.h5";
  const std::string before = read_text(partial);
  const ProcessResult result = run({UAVGEO_EXECUTABLE, "summary", partial.string(), "--csv", output.string()});
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find("--csv " + output.string() + " is written through " + partial.string() +
                            ", which is the input " + partial.string()),
            std::string::npos)
      << result.err;
  EXPECT_EQ(read_text(partial), before);
  EXPECT_FALSE(fs::exists(output));
}

TEST_F(InputsAndOutputsTest, CompareOutputsOntoACampaignTheyReadAreRefused) {
  const fs::path second = root_ / "b.h5";
  fs::copy_file(campaign_, second);
  const fs::path png = root_ / "overlay.png";
  fs::create_symlink(second, png);
  const fs::path pdf = root_ / "paths.pdf";
  fs::create_hard_link(campaign_, pdf);
  const std::vector<std::string> files{UAVGEO_EXECUTABLE, "compare", campaign_.string(), second.string()};
  const auto with = [&](const std::string& option, const fs::path& output) {
    std::vector<std::string> argv = files;
    argv.insert(argv.end(), {option, output.string()});
    return argv;
  };
  expect_refused(with("--csv", root_ / "." / "b.h5"), root_ / "." / "b.h5", second);
  expect_refused(with("--plot", png), png, second);
  expect_refused(with("--paths", pdf), pdf, campaign_);
}

TEST_F(InputsAndOutputsTest, StudyOutputsOntoItsStudyOrBaseFileAreRefused) {
  const fs::path study = testing::write_small_study(root_, 1);
  const fs::path out = root_ / "out";
  fs::create_directory(out);
  fs::create_symlink(study, out / "report.txt");
  expect_refused({UAVGEO_EXECUTABLE, "study", study.string(), "--out", out.string()}, out / "report.txt", study);
  fs::remove(out / "report.txt");
  fs::create_hard_link(root_ / "base.yaml", out / "study.csv");
  expect_refused({UAVGEO_EXECUTABLE, "study", study.string(), "--out", out.string()}, out / "study.csv",
                 root_ / "base.yaml");
  EXPECT_FALSE(fs::exists(out / "points")) << "no point ran";
}

TEST_F(InputsAndOutputsTest, FiguresSummaryOntoAPanelConfigIsRefused) {
  const fs::path configs = root_ / "configs";
  fs::create_directory(configs);
  fs::copy_file(kFig7a, configs / "fig7a.yaml");
  const fs::path out = root_ / "figures";
  fs::create_directory(out);
  fs::create_symlink(configs / "fig7a.yaml", out / "summary.txt");
  expect_refused({UAVGEO_EXECUTABLE, "figures", "--out", out.string(), "--configs", configs.string(), "--panels",
                  "fig7a", "--trials", "1"},
                 out / "summary.txt", configs / "fig7a.yaml");
  EXPECT_FALSE(fs::exists(out / "campaigns"));
}

// ---------------------------------------------------------------------------
// Configs from pipes (issue 24): read with the file's 1 MiB cap.

TEST_F(InputsAndOutputsTest, ValidateReadsAProcessSubstitutionAndStandardInput) {
  const std::string uavgeo = std::string("'") + UAVGEO_EXECUTABLE + "'";
  const ProcessResult substituted = shell(uavgeo + " validate <(cat '" + kFig7a + "')");
  EXPECT_EQ(substituted.exit_code, 0) << substituted.err;
  EXPECT_NE(substituted.out.find(": ok"), std::string::npos) << substituted.out;
  const ProcessResult piped = shell("cat '" + kFig7a + "' | " + uavgeo + " validate -");
  EXPECT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.out, "<stdin>: ok\n");
  const ProcessResult bad = shell("printf 'uavs: 3\\n' | " + uavgeo + " validate -");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("<stdin>:1:7: error: uavs: expected a list"), std::string::npos) << bad.err;
  const ProcessResult endless = shell("head -c 2000000 /dev/zero | tr '\\0' '#' | " + uavgeo + " validate -");
  EXPECT_EQ(endless.exit_code, 2);
  EXPECT_EQ(endless.err.rfind("<stdin>: error: holds more than 1048576 bytes", 0), 0u) << endless.err;
  // A terminal or device on standard input is not waited on.
  const ProcessResult device = run({UAVGEO_EXECUTABLE, "validate", "-"});  // stdin is /dev/null
  EXPECT_EQ(device.exit_code, 2);
  EXPECT_NE(device.err.find("<stdin>: error: standard input is a terminal or device"), std::string::npos)
      << device.err;
}

TEST_F(InputsAndOutputsTest, ACampaignRunsFromAConfigOnStandardInput) {
  const fs::path out = root_ / "stdin.h5";
  std::string command = "cat '" + kFig7a + "' | '" + UAVGEO_EXECUTABLE + "' campaign - --trials 2 --seed 5 --out '" +
                        out.string() + "' --set emitters[0].waypoints=20 --set emitters[1].waypoints=20";
  const ProcessResult piped = shell(command);
  EXPECT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(InputsAndOutputsTest, ACampaignFromANamedFifoIsRead) {
  const fs::path fifo = root_ / "config.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    std::ifstream in(kFig7a, std::ios::binary);
    std::ofstream(fifo, std::ios::binary) << in.rdbuf();
  });
  const ProcessResult result = run({UAVGEO_EXECUTABLE, "validate", fifo.string()});
  writer.join();
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out, fifo.string() + ": ok\n");
}

// ---------------------------------------------------------------------------
// `--set` with a control character: refused, so that the root attribute
// `overrides` (one override a line) always reads back what was applied.

TEST_F(InputsAndOutputsTest, ASetValueWithALineBreakIsRefusedBeforeAnythingIsWritten) {
  const fs::path out = root_ / "set.h5";
  const ProcessResult result =
      run(testing::short_campaign_command(out, 2, "5", 1, {"--set", "name=two\nlines"}));
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find("--set:1:9: error: control character \\x0a in --set"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("(from --set name=two\\x0alines)"), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find('\n'), result.err.size() - 1) << "one line, no raw line break: " << result.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

// ---------------------------------------------------------------------------
// A campaign in which every solve fails says so at the end, and why.

TEST_F(InputsAndOutputsTest, ACampaignWhoseEverySolveFailsEndsWithAWarningSayingWhatToChange) {
  const std::string every_solve_failed = "warning: every solve failed";
  // 3 trials of 2 phases of 20 epochs: every solve ends with no fixed point inside the box.
  const std::string no_estimate =
      every_solve_failed + " (no_fixed_point_in_region 120), so no trial has an estimate at any epoch";
  const fs::path out = root_ / "nowhere.h5";
  // A 10 m box 100 km from both emitters.
  const ProcessResult result = run(testing::short_campaign_command(
      out, 3, "5", 1, {"--set", "estimator.search_region=[100000, 100010, 100000, 100010]"}));
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("emitters[0].position: lies outside the search region [100000, 100010] x [100000, "
                            "100010]: the estimator searches only inside it, so its solves for this emitter fail"),
            std::string::npos)
      << result.err;
  EXPECT_NE(result.err.find("uavgeo campaign: " + no_estimate), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("make estimator.search_region hold every emitter"), std::string::npos) << result.err;
  EXPECT_TRUE(fs::exists(out));
  // The summary tells that solver_failure apart from the minimum on the box's edge, phase by phase.
  const ProcessResult summary = run({UAVGEO_EXECUTABLE, "summary", out.string()});
  EXPECT_EQ(summary.exit_code, 0) << summary.err;
  const std::string phase_solves = "solves converged 0, solver_failure 60 (no_fixed_point_in_region 60); ";
  const std::size_t first = summary.out.find(phase_solves);
  EXPECT_NE(first, std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find(phase_solves, first + 1), std::string::npos) << summary.out;
  const ProcessResult good = run(testing::short_campaign_command(root_ / "good.h5", 3, "5", 1));
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_EQ(good.err.find(every_solve_failed), std::string::npos) << good.err;
}

// ---------------------------------------------------------------------------
// Ctrl-C while a study plots: the terminal sends SIGINT to the whole
// foreground process group, uavgeo and its Python child alike.

class ProcessGroupChild {
 public:
  ProcessGroupChild(const std::vector<std::string>& argv, const fs::path& err_path) {
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      const int null = open("/dev/null", O_RDWR);
      const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(null, STDIN_FILENO);
      dup2(null, STDOUT_FILENO);
      dup2(err, STDERR_FILENO);
      std::vector<char*> args;
      for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    setpgid(pid_, pid_);  // also here: the signal may be sent before the child runs
  }
  ProcessGroupChild(const ProcessGroupChild&) = delete;
  ProcessGroupChild& operator=(const ProcessGroupChild&) = delete;
  ~ProcessGroupChild() {
    if (!waited_) {
      kill(-pid_, SIGKILL);
      wait();
    }
  }
  bool running() {
    if (!waited_ && waitpid(pid_, &status_, WNOHANG) == pid_) waited_ = true;
    return !waited_;
  }
  void interrupt_group() const { kill(-pid_, SIGINT); }
  int wait() {
    if (!waited_) waitpid(pid_, &status_, 0);
    waited_ = true;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
  }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool waited_ = false;
};

TEST_F(InputsAndOutputsTest, AStudyStoppedInAPointSaysToRunTheSameCommandAgain) {
  const fs::path study = testing::write_small_study(root_, 100'000);
  testing::ChildProcess child({UAVGEO_EXECUTABLE, "study", study.string(), "--out", (root_ / "out").string()}, root_);
  ASSERT_TRUE(child.wait_for_stderr("progress: ")) << child.err_so_far();
  child.signal(SIGINT);
  const ProcessResult stopped = child.wait();
  EXPECT_EQ(stopped.exit_code, 130) << stopped.err;
  EXPECT_NE(stopped.err.find("uavgeo study: point mix=aoa_only,beta=0: interrupted by SIGINT ("), std::string::npos)
      << stopped.err;
  EXPECT_NE(stopped.err.find("of its trials completed and kept); run the same command again to go on"),
            std::string::npos)
      << stopped.err;
  EXPECT_EQ(stopped.err.find("--resume"), std::string::npos) << "study has no --resume: " << stopped.err;
}

TEST_F(InputsAndOutputsTest, CtrlCWhileAStudyPlotsExits130WithoutATraceback) {
  const fs::path study = testing::write_small_study(root_, 2);
  const fs::path err = root_ / "study.err";
  // Python's own import timing report (PYTHONPROFILEIMPORTTIME) on stderr
  // tells when the plotting script runs: matplotlib is imported past the
  // line that lets SIGINT end the script.
  setenv("PYTHONPROFILEIMPORTTIME", "1", 1);
  ProcessGroupChild child({UAVGEO_EXECUTABLE, "study", study.string(), "--out", (root_ / "out").string()}, err);
  unsetenv("PYTHONPROFILEIMPORTTIME");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  bool plotting = false;
  while (!plotting && child.running() && std::chrono::steady_clock::now() < deadline) {
    plotting = read_text(err).find("| matplotlib\n") != std::string::npos;
    if (!plotting) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(plotting) << read_text(err);
  child.interrupt_group();
  const int status = child.wait();
  const std::string text = read_text(err);
  EXPECT_EQ(status, 130) << text;
  EXPECT_EQ(text.find("Traceback (most recent call last)"), std::string::npos) << text;
  EXPECT_EQ(text.find("KeyboardInterrupt"), std::string::npos) << text;
  EXPECT_NE(text.find("interrupted by SIGINT while plotting; run the same command again"), std::string::npos)
      << text;
  EXPECT_EQ(text.find("--resume"), std::string::npos) << "study has no --resume: " << text;
  EXPECT_TRUE(fs::exists(root_ / "out" / "study.csv")) << "the tables are written before the plots";
}

}  // namespace
}  // namespace uavgeo
