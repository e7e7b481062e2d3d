// `uavgeo figures` and `uavgeo compare --paths` end to end, and the plotting
// script's refusal of bad files.
#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/analysis/figures.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

class FiguresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = testing::fresh_test_directory("uavgeo_figures");
  }
  void TearDown() override { fs::remove_all(scratch_); }

  testing::ProcessResult uavgeo(std::vector<std::string> arguments) {
    arguments.insert(arguments.begin(), UAVGEO_EXECUTABLE);
    return testing::run_process(arguments, scratch_);
  }
  // A campaign of `panel` with two short phases, at `output`.
  void small_campaign(const std::string& panel, const fs::path& output, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> arguments{"campaign", std::string(UAVGEO_CONFIGS_DIR) + "/" + panel + ".yaml",
                                       "--trials", "2", "--seed", "3", "--out", output.string(), "--set",
                                       "emitters[0].waypoints=10", "--set", "emitters[1].waypoints=10"};
    arguments.insert(arguments.end(), extra.begin(), extra.end());
    const auto run = uavgeo(arguments);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  testing::ProcessResult plot(const fs::path& campaigns, const std::string& panels) {
    return testing::run_process({"/usr/bin/python3", UAVGEO_PLOTTER, "--campaigns", campaigns.string(), "--out",
                                 (scratch_ / "plots").string(), "--panels", panels},
                                scratch_);
  }

  fs::path scratch_;
};

std::vector<fs::path> expected_outputs(const fs::path& out) {
  std::vector<fs::path> files{out / "fig4c.png", out / "summary.txt"};
  for (const std::string& panel : kPaperPanels) {
    files.push_back(out / (panel + ".png"));
    files.push_back(out / (panel + "_mse.png"));
    files.push_back(out / "campaigns" / (panel + ".h5"));
  }
  return files;
}

TEST(FiguresPanels, NamedGroupsListTheirConfigsAndAllHoldsEachOnce) {
  std::string error;
  EXPECT_EQ(panels_from_text("paper", error), kPaperPanels);
  EXPECT_EQ(panels_from_text("mixes", error), kSensorMixPanels);
  EXPECT_EQ(panels_from_text("planners", error), kPlannerPanels);
  const std::vector<std::string> all = panels_from_text("all", error);
  std::set<std::string> expected(kPaperPanels.begin(), kPaperPanels.end());
  expected.insert(kSensorMixPanels.begin(), kSensorMixPanels.end());
  expected.insert(kPlannerPanels.begin(), kPlannerPanels.end());
  EXPECT_EQ(all.size(), expected.size());  // fig7a is both a paper and a planner panel
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()), expected);
  EXPECT_TRUE(error.empty());
  EXPECT_EQ(panels_from_text("fig7a,,fig7a-orbit", error), (std::vector<std::string>{"fig7a", "fig7a-orbit"}));
  EXPECT_TRUE(panels_from_text(",", error).empty());
  EXPECT_NE(error.find("paper, mixes, planners, all"), std::string::npos);
  // Every config a group names exists.
  for (const std::string& panel : all) EXPECT_TRUE(fs::exists(fs::path(UAVGEO_CONFIGS_DIR) / (panel + ".yaml"))) << panel;
}

TEST_F(FiguresTest, ProducesEveryFigureAndReusesMatchingCampaigns) {
  const fs::path out = scratch_ / "figures";
  const auto first = uavgeo({"figures", "--out", out.string(), "--trials", "3", "--threads", "2"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::map<fs::path, fs::file_time_type> written;
  for (const fs::path& file : expected_outputs(out)) {
    ASSERT_TRUE(fs::is_regular_file(file)) << file;
    EXPECT_GT(fs::file_size(file), 0u) << file;
    if (file.extension() == ".h5") written[file] = fs::last_write_time(file);
  }
  EXPECT_NE(testing::read_text(out / "summary.txt").find("final RMSE (m)"), std::string::npos);

  // Same config, seed and trials: the campaign files are reused untouched.
  const auto second = uavgeo({"figures", "--out", out.string(), "--trials", "3", "--threads", "2"});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  for (const auto& [file, time] : written) EXPECT_EQ(fs::last_write_time(file), time) << file << " was rewritten";
}

TEST_F(FiguresTest, RejectsBadArgumentsWithStatusTwoAndWritesNothing) {
  const fs::path out = scratch_ / "figures";
  for (const std::vector<std::string>& arguments :
       {std::vector<std::string>{"figures", "--out", out.string(), "--trials", "0"},
        std::vector<std::string>{"figures", "--out", out.string(), "--threads", "0"},
        std::vector<std::string>{"figures", "--out", out.string(), "--formats", "gif"},
        std::vector<std::string>{"figures", "--out", out.string(), "--configs", (scratch_ / "nowhere").string()},
        std::vector<std::string>{"figures"}}) {
    const auto result = uavgeo(arguments);
    EXPECT_EQ(result.exit_code, 2) << arguments.back() << "\n" << result.err;
    EXPECT_FALSE(result.err.empty());
    EXPECT_FALSE(fs::exists(out)) << arguments.back();
  }
}

TEST_F(FiguresTest, PlotterFailsLoudlyOnAFileThatIsNotHdf5) {
  const fs::path campaigns = scratch_ / "campaigns";
  fs::create_directories(campaigns);
  std::ofstream(campaigns / "fig4a.h5") << "not an HDF5 file\n";
  const auto result = plot(campaigns, "fig4a");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("fig4a.h5"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("not a readable HDF5 file"), std::string::npos) << result.err;
}

TEST_F(FiguresTest, PlotterFailsLoudlyOnACampaignFileMissingADataset) {
  const fs::path campaigns = scratch_ / "campaigns";
  fs::create_directories(campaigns);
  ASSERT_NO_FATAL_FAILURE(small_campaign("fig4a", campaigns / "fig4a.h5"));
  ASSERT_EQ(plot(campaigns, "fig4a").exit_code, 0) << "an intact file must plot";

  const hid_t file = H5Fopen((campaigns / "fig4a.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  ASSERT_GE(H5Ldelete(file, "/summary/crlb_trace", H5P_DEFAULT), 0);
  H5Fclose(file);
  const auto result = plot(campaigns, "fig4a");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("/summary/crlb_trace"), std::string::npos) << result.err;
}

TEST_F(FiguresTest, PlotterRefusesAnHdf5FileOfAnotherKind) {
  const fs::path campaigns = scratch_ / "campaigns";
  fs::create_directories(campaigns);
  const hid_t file = H5Fcreate((campaigns / "fig4a.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  H5Fclose(file);
  const auto result = plot(campaigns, "fig4a");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("not a uavgeo campaign file"), std::string::npos) << result.err;
}

// `compare --paths` refuses these first; the script, run on its own, must too.
TEST_F(FiguresTest, PlotterRefusesAPathOverlayOfPositionsTheFileDoesNotHold) {
  const fs::path full = scratch_ / "full.h5", summary = scratch_ / "summary.h5";
  ASSERT_NO_FATAL_FAILURE(small_campaign("fig4a", full));
  ASSERT_NO_FATAL_FAILURE(small_campaign("fig4a", summary, {"--store", "summary"}));
  const auto overlay = [&](const fs::path& file, const std::string& trial) {
    return testing::run_process({"/usr/bin/python3", UAVGEO_PLOTTER, "--paths", (scratch_ / "paths.png").string(),
                                 "--trial", trial, "--files", file.string()},
                                scratch_);
  };
  const auto no_trial = overlay(full, "2");
  EXPECT_NE(no_trial.exit_code, 0);
  EXPECT_NE(no_trial.err.find(full.string() + ": no completed trial 2 (the file holds 2 trials)"), std::string::npos)
      << no_trial.err;
  const auto no_positions = overlay(summary, "0");
  EXPECT_NE(no_positions.exit_code, 0);
  EXPECT_NE(no_positions.err.find(summary.string() + ": the path overlay needs /trials/uav_positions"),
            std::string::npos)
      << no_positions.err;
  EXPECT_FALSE(fs::exists(scratch_ / "paths.png"));
}

TEST_F(FiguresTest, ComparePathsOverlaysTheChosenTrialOfEveryCampaign) {
  const fs::path kappa1 = scratch_ / "fig5a.h5", kappa5 = scratch_ / "fig5b.h5";
  ASSERT_NO_FATAL_FAILURE(small_campaign("fig5a", kappa1));
  ASSERT_NO_FATAL_FAILURE(small_campaign("fig5b", kappa5));
  // The figure drawn into `name` in scratch_, its bytes.
  const auto draw = [&](const std::string& name, std::vector<std::string> arguments) {
    const fs::path output = scratch_ / name;
    arguments.insert(arguments.begin(), "compare");
    arguments.insert(arguments.end(), {"--paths", output.string()});
    const auto result = uavgeo(arguments);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    EXPECT_NE(result.out.find("min UAV separation (m)"), std::string::npos) << "the table comes first\n" << result.out;
    EXPECT_GT(fs::exists(output) ? fs::file_size(output) : 0u, 0u) << output;
    return testing::read_text(output);
  };
  const std::string both = draw("paths.png", {kappa1.string(), kappa5.string()});
  EXPECT_TRUE(both.starts_with("\x89PNG\r\n"));
  EXPECT_TRUE(draw("paths.pdf", {kappa1.string(), kappa5.string()}).starts_with("%PDF-"));
  // The same trial draws the same bytes; another trial (its own noise) or
  // one campaign less draws other paths. So the default is trial 0, --trial
  // reaches the figure and every campaign is in it. EXPECT_TRUE, because a
  // failing EXPECT_EQ would print both figures' bytes.
  EXPECT_TRUE(both == draw("trial0.png", {kappa1.string(), kappa5.string(), "--trial", "0"})) << "not deterministic";
  EXPECT_TRUE(both != draw("trial1.png", {kappa1.string(), kappa5.string(), "--trial", "1"})) << "--trial ignored";
  EXPECT_TRUE(both != draw("kappa1.png", {kappa1.string()})) << "the second campaign is not drawn";
}

TEST_F(FiguresTest, ComparePathsRefusesWhatItCannotDrawWithStatusTwo) {
  const fs::path full = scratch_ / "full.h5", summary = scratch_ / "summary.h5";
  ASSERT_NO_FATAL_FAILURE(small_campaign("fig7a", full));
  ASSERT_NO_FATAL_FAILURE(small_campaign("fig7a", summary, {"--store", "summary"}));
  const fs::path output = scratch_ / "paths.png";
  struct Case {
    std::vector<std::string> arguments;
    std::vector<std::string> messages;  // each in stderr
  };
  for (const Case& refused : {
           Case{{full.string(), summary.string()}, {summary.string(), "--store summary"}},
           Case{{full.string(), "--trial", "2"}, {full.string(), "no trial 2", "holds 2 trials (0 to 1)"}},
           Case{{full.string(), "--trial", "-1"}, {"--trial", "from 0 to"}},
       }) {
    SCOPED_TRACE(refused.messages.front());
    std::vector<std::string> arguments{"compare", "--paths", output.string()};
    arguments.insert(arguments.end(), refused.arguments.begin(), refused.arguments.end());
    const auto result = uavgeo(arguments);
    EXPECT_EQ(result.exit_code, 2) << result.err;
    for (const std::string& message : refused.messages)
      EXPECT_NE(result.err.find(message), std::string::npos) << message << "\n" << result.err;
    EXPECT_EQ(result.out, "") << "refused before the table";
    EXPECT_FALSE(fs::exists(output));
  }
  const auto without_paths = uavgeo({"compare", full.string(), "--trial", "1"});
  EXPECT_EQ(without_paths.exit_code, 2) << "--trial needs --paths";
  for (const char* option : {"--paths", "--plot"}) {
    const fs::path gif = scratch_ / "figure.gif";
    const auto result = uavgeo({"compare", full.string(), option, gif.string()});
    EXPECT_EQ(result.exit_code, 2) << option << "\n" << result.err;
    EXPECT_NE(result.err.find("expected a .png or .pdf file"), std::string::npos) << result.err;
    EXPECT_FALSE(fs::exists(gif)) << option;
  }
}

}  // namespace
}  // namespace uavgeo
