// The Python reader for notebooks (analysis/python/uavgeo_io.py, issue 15
// item 6) against campaign files the app writes and the statistics it
// computes from them: runs tests/analysis/test_uavgeo_io.py, whose
// docstring lists the files written here.
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/h5_edit.hpp"
#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

class PythonReader : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = testing::fresh_test_directory("uavgeo_python_reader");
    ASSERT_NO_FATAL_FAILURE(campaign("fig7a", "full.h5", {}));
    ASSERT_NO_FATAL_FAILURE(campaign("mix-aoa-tdoa", "summary.h5", {"--store", "summary"}));
    fs::copy_file(scratch_ / "full.h5", scratch_ / "masked.h5");
    // As an interrupted run leaves trials between flushes: rows written, not marked.
    for (const hsize_t trial : {1, 4}) {
      testing::set_element<std::uint8_t>(scratch_ / "masked.h5", "/trials/completed", {trial}, 0);
    }
    ASSERT_NO_FATAL_FAILURE(punch_holes(scratch_ / "holes.h5"));
    fs::copy_file(fs::path(UAVGEO_TEST_DATA_DIR) / "campaign-format1.h5", scratch_ / "format1.h5");
    ASSERT_NO_FATAL_FAILURE(campaign("mix-all-four", "mixed.h5", {}));
    fs::copy_file(fs::path(UAVGEO_TEST_DATA_DIR) / "campaign-format7.h5", scratch_ / "format7.h5");
    for (const std::string name : {"full", "summary", "masked", "holes", "format1"}) {
      ASSERT_NO_FATAL_FAILURE(uavgeo({"summary", (scratch_ / (name + ".h5")).string(), "--csv",
                                      (scratch_ / (name + ".csv")).string()}));
    }
  }
  // full.h5 with what the short missions never produce: epochs without an
  // estimate (at a phase's start and end), a failed last solve that carried
  // its estimate forward, a NaN CRLB, covariances that are not positive
  // definite; and the per-epoch statistics the app computes from it, in
  // holes.json (its /summary is full.h5's).
  void punch_holes(const fs::path& holes) {
    fs::copy_file(scratch_ / "full.h5", holes);
    const auto estimate_lost = [&](hsize_t trial, hsize_t epoch, std::int8_t status) {
      testing::set_element<double>(holes, "/trials/estimate", {trial, epoch, 0}, kNaN);
      testing::set_element<std::int8_t>(holes, "/trials/estimator_status", {trial, epoch}, status);
    };
    estimate_lost(0, 0, 1);
    estimate_lost(2, 0, 1);
    estimate_lost(2, 1, 1);
    estimate_lost(3, 9, 3);  // the last epoch of phase 0
    testing::set_element<std::int8_t>(holes, "/trials/estimator_status", {4, 19}, 3);  // estimate kept
    testing::set_element<double>(holes, "/trials/crlb", {1, 9, 0, 0}, kNaN);
    testing::set_element<double>(holes, "/trials/covariance", {5, 9, 1, 1}, -1.0);
    testing::set_element<double>(holes, "/trials/covariance", {0, 19, 0, 1}, kNaN);
    testing::set_element<double>(holes, "/trials/crlb", {5, 12, 0, 0}, 0.0);
    const EpochStatistics s = compute_epoch_statistics(CampaignFile::open(holes, false));
    const nlohmann::json json{{"mse", s.mse},
                              {"mse_stderr", s.mse_stderr},
                              {"crlb_trace", s.crlb_trace},
                              {"efficiency", s.efficiency},
                              {"rmse", s.rmse},
                              {"trials_with_estimate", s.trials_with_estimate},
                              {"trials_with_crlb", s.trials_with_crlb},
                              {"nees", s.nees},
                              {"nees_crlb", s.nees_crlb},
                              {"trials_with_nees", s.trials_with_nees},
                              {"trials_with_nees_crlb", s.trials_with_nees_crlb}};
    std::ofstream(scratch_ / "holes.json") << json.dump();
  }
  void TearDown() override { fs::remove_all(scratch_); }

  void uavgeo(std::vector<std::string> arguments) {
    arguments.insert(arguments.begin(), UAVGEO_EXECUTABLE);
    const testing::ProcessResult run = testing::run_process(arguments, scratch_);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  // Six trials of two 10-waypoint phases; every epoch of these has an
  // estimate and a finite CRLB, hence punch_holes().
  void campaign(const std::string& config, const std::string& out, const std::vector<std::string>& extra) {
    std::vector<std::string> arguments{"campaign", std::string(UAVGEO_CONFIGS_DIR) + "/" + config + ".yaml",
                                       "--trials", "6", "--seed", "3", "--out", (scratch_ / out).string(), "--set",
                                       "emitters[0].waypoints=10", "--set", "emitters[1].waypoints=10"};
    arguments.insert(arguments.end(), extra.begin(), extra.end());
    uavgeo(arguments);
  }

  fs::path scratch_;
};

// One run of the whole suite: importing xarray and SciPy costs more than
// every case together.
TEST_F(PythonReader, AgreesWithTheAppOnItsFiles) {
  const testing::ProcessResult run =
      testing::run_process({"/usr/bin/python3", UAVGEO_PYTHON_READER_TEST, scratch_.string(), UAVGEO_EXECUTABLE, "-v"},
                           scratch_);
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.err.find("Ran 11 tests"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace uavgeo
