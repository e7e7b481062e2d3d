// `uavgeo figures` end to end, and the plotting script's refusal of bad files.
#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "support/run_process.hpp"
#include "uavgeo/analysis/figures.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

class FiguresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() /
               ("uavgeo-figures-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
                std::to_string(getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  testing::ProcessResult uavgeo(std::vector<std::string> arguments) {
    arguments.insert(arguments.begin(), UAVGEO_EXECUTABLE);
    return testing::run_process(arguments, scratch_);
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
  const auto run = uavgeo({"campaign", std::string(UAVGEO_CONFIGS_DIR) + "/fig4a.yaml", "--trials", "2", "--seed", "3",
                           "--out", (campaigns / "fig4a.h5").string(), "--set", "emitters[0].waypoints=10", "--set",
                           "emitters[1].waypoints=10"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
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

}  // namespace
}  // namespace uavgeo
