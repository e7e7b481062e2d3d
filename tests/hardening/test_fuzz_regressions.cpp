// Replays the fuzzers' seed corpus (fuzz/corpus) and every input they ever
// crashed on (tests/hardening/fuzz_regressions) through the fuzz targets' own
// checks (fuzz/fuzz_targets.hpp), so that the gcc and sanitizer builds guard
// the fixes without clang. A broken contract aborts the test.
#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz_targets.hpp"
#include "support/run_process.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(UAVGEO_FUZZ_DIR) / "corpus";
const fs::path kRegressions = fs::path(UAVGEO_HARDENING_DIR) / "fuzz_regressions";

std::vector<fs::path> files_in(const fs::path& directory) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(directory))
    if (entry.is_regular_file()) files.push_back(entry.path());  // configs/studies holds study files
  std::sort(files.begin(), files.end());
  return files;
}

std::string first_error(const ConfigLoadResult& result) {
  return result.errors.empty() ? std::string() : result.errors.front().format();
}

// The loader's diagnostic for a tree past its size bounds.
bool has_bound_error(const ConfigLoadResult& result) {
  return std::ranges::any_of(result.errors, [](const ConfigDiagnostic& error) {
    return error.message.find("recursive or repeated alias") != std::string::npos;
  });
}

TEST(FuzzRegressions, ConfigSeedsKeepTheLoaderContract) {
  const std::vector<fs::path> seeds = files_in(kCorpus / "config");
  ASSERT_GE(seeds.size(), 8U);
  for (const fs::path& seed : seeds) {
    SCOPED_TRACE(seed.filename().string());
    (void)fuzz::check_config_input(testing::read_text(seed));
  }
  // The paper's panels, seeds as they are, must load.
  for (const fs::path& panel : files_in(UAVGEO_CONFIGS_DIR)) {
    SCOPED_TRACE(panel.filename().string());
    const ConfigLoadResult result = fuzz::check_config_input(testing::read_text(panel));
    EXPECT_TRUE(result.ok()) << first_error(result);
  }
}

TEST(FuzzRegressions, ConfigCrashesAreRefusedWithAReason) {
  for (const fs::path& input : files_in(kRegressions / "config")) {
    SCOPED_TRACE(input.filename().string());
    const ConfigLoadResult result = fuzz::check_config_input(testing::read_text(input));
    EXPECT_FALSE(result.ok());
  }
}

TEST(FuzzRegressions, RecursiveAliasIsReportedNotRecursedInto) {
  // Found by fuzz_config: yaml-cpp resolves `*x` inside `&x` to a cycle,
  // which the loader recursed into until the stack overflowed.
  const ConfigLoadResult result =
      fuzz::check_config_input(testing::read_text(kRegressions / "config" / "recursive-alias.yaml"));
  EXPECT_TRUE(has_bound_error(result)) << first_error(result);
}

TEST(FuzzRegressions, AliasBombIsRefusedQuickly) {
  // Nine levels of ten aliases each: 10^9 values if expanded.
  std::string yaml = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    // Appended piece by piece: gcc 12 misreports `"..." + std::string` (-Wrestrict).
    std::string previous = "*a";
    previous += std::to_string(level - 1);
    const std::string name = std::to_string(level);
    yaml += "a";
    yaml += name;
    yaml += ": &a";
    yaml += name;
    yaml += " [";
    for (int i = 0; i < 10; ++i) {
      if (i > 0) yaml += ", ";
      yaml += previous;
    }
    yaml += "]\n";
  }
  const ConfigLoadResult result = fuzz::check_config_input(yaml);
  EXPECT_TRUE(has_bound_error(result)) << first_error(result);
}

// Seeds named refused-* are valid files with one dataset damaged
// (tests/hardening/test_corrupt_files.cpp made them), for the fuzzer to
// start next to the reader's checks.
bool must_be_refused(const fs::path& seed) { return seed.filename().string().starts_with("refused-"); }

TEST(FuzzRegressions, CampaignSeedsReadAndCrashesAreRefused) {
  const std::vector<fs::path> seeds = files_in(kCorpus / "campaign");
  ASSERT_GE(std::ranges::count_if(seeds, std::not_fn(must_be_refused)), 3);
  ASSERT_GE(std::ranges::count_if(seeds, must_be_refused), 10);
  for (const fs::path& seed : seeds) {
    SCOPED_TRACE(seed.filename().string());
    const std::string refusal = fuzz::check_campaign_file(seed);
    if (must_be_refused(seed)) {
      EXPECT_NE(refusal.find(": /"), std::string::npos) << "refused without naming a dataset: " << refusal;
    } else {
      EXPECT_EQ(refusal, "");
    }
  }
  for (const fs::path& input : files_in(kRegressions / "campaign")) {
    SCOPED_TRACE(input.filename().string());
    EXPECT_NE(fuzz::check_campaign_file(input), "");
  }
}

TEST(FuzzRegressions, StudySeedsKeepTheReaderContract) {
  const std::vector<fs::path> seeds = files_in(kCorpus / "study");
  ASSERT_GE(seeds.size(), 4U);
  for (const fs::path& seed : seeds) {
    SCOPED_TRACE(seed.filename().string());
    const StudyLoadResult result = fuzz::check_study_input(testing::read_text(seed), UAVGEO_CONFIGS_DIR);
    // The example studies load; errors.yaml is every kind of mistake at once.
    EXPECT_EQ(result.study.has_value(), seed.filename() != "errors.yaml");
  }
  if (fs::exists(kRegressions / "study")) {
    for (const fs::path& input : files_in(kRegressions / "study")) {
      SCOPED_TRACE(input.filename().string());
      (void)fuzz::check_study_input(testing::read_text(input), UAVGEO_CONFIGS_DIR);
    }
  }
}

}  // namespace
}  // namespace uavgeo
