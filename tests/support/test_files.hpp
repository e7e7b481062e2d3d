// Test helpers for suites that work with files: a directory of the running
// test's (or process's) own, the sorted listing that shows what a command
// left there, and the short real campaign and study that the suites running
// the executable run.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

namespace uavgeo::testing {

// <temporary directory>/<name>_<pid>, made empty: ctest runs each test in
// its own process, maybe in parallel with the others. For what a whole suite
// shares (made in SetUpTestSuite).
inline std::filesystem::path fresh_process_directory(std::string_view name) {
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() / (std::string(name) + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  return directory;
}

// <temporary directory>/<prefix>_<test name>_<pid>, made empty: the running
// test's own.
inline std::filesystem::path fresh_test_directory(std::string_view prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return fresh_process_directory(std::string(prefix) + "_" + info->name());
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

// Writes `directory`/small.yaml, a study of fig7a cut to two phases of 8
// waypoints (`directory`/base.yaml) over two sensor mixes and two β_max,
// `trials` trials a point; returns its path.
inline std::filesystem::path write_small_study(const std::filesystem::path& directory, int trials) {
  std::ifstream in(std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml");
  std::string base{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  for (std::size_t at; (at = base.find("waypoints: 250")) != std::string::npos;) base.replace(at, 14, "waypoints: 8");
  std::ofstream(directory / "base.yaml") << base;
  const std::filesystem::path study = directory / "small.yaml";
  std::ofstream(study) << "name: small\nbase: base.yaml\ntrials: " << trials << R"(
seed: 3
factors:
  - name: mix
    variants:
      - {name: aoa_only, set: {"uavs[0].sensors": [aoa], "uavs[1].sensors": [aoa], "uavs[2].sensors": [aoa]}}
      - {name: hybrid, set: {"uavs[0].sensors": [aoa, scan], "uavs[1].sensors": [aoa, scan], "uavs[2].sensors": [aoa, scan]}}
  - {key: planner.beta_max, name: beta, values: [0, 10]}
)";
  return study;
}
#endif

}  // namespace uavgeo::testing
