// The fixture of the tests that write campaign files of the synthetic
// mission (synthetic_trials.hpp) in a directory of their own.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "montecarlo/synthetic_trials.hpp"
#include "support/test_files.hpp"

namespace uavgeo::testing {

class SyntheticCampaignTest : public ::testing::Test {
 protected:
  void SetUp() override { directory_ = fresh_test_directory("uavgeo_file"); }
  void TearDown() override { std::filesystem::remove_all(directory_); }

  std::filesystem::path file(const std::string& name) const { return directory_ / name; }

  TrialRecord synthetic_trial(std::int64_t n) const {
    TrialRecord record;
    fill_synthetic_trial(config_, TrialNoise(7, static_cast<std::uint64_t>(n)), record);
    return record;
  }

  MissionConfig config_ = small_mission_config();
  std::filesystem::path directory_;
};

// Bit-for-bit equality, so that NaN payloads and signed zeros count too.
template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace uavgeo::testing
