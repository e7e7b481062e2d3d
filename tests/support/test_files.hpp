// Test helpers for suites that work with files: a directory of the running
// test's own, the sorted listing that shows what a command left there, and
// the short real campaign that the suites running the executable run.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

namespace uavgeo::testing {

// <temporary directory>/<prefix>_<test name>_<pid>, made empty: ctest runs
// each test in its own process, maybe in parallel with the others.
inline std::filesystem::path fresh_test_directory(std::string_view prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() /
      (std::string(prefix) + "_" + info->name() + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  return directory;
}

// The names of the entries of `directory`, sorted.
inline std::vector<std::string> sorted_listing(const std::filesystem::path& directory) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(directory))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

#if defined(UAVGEO_EXECUTABLE) && defined(UAVGEO_CONFIGS_DIR)
// `uavgeo campaign` of fig7a cut to 20 waypoints per emitter: a real mission
// of a few milliseconds, so that a test can run hundreds of trials.
inline std::vector<std::string> short_campaign_command(const std::filesystem::path& out, int trials,
                                                       std::string_view seed, int threads,
                                                       const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{UAVGEO_EXECUTABLE, "campaign", std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml",
                                "--trials", std::to_string(trials), "--seed", std::string(seed),
                                "--out", out.string(), "--threads", std::to_string(threads),
                                "--set", "emitters[0].waypoints=20", "--set", "emitters[1].waypoints=20"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}
#endif

}  // namespace uavgeo::testing
