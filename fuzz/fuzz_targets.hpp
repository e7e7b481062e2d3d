// What the fuzz targets check for one input, shared with the regression
// tests in tests/hardening, which replay every committed corpus file and
// every input the fuzzers ever crashed on through the same code. A broken
// contract aborts, which libFuzzer and ctest both report with the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/analysis/comparison.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/config/study.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo::fuzz {

// A config input: the YAML text, then, after a line holding only "---set",
// one `--set` override per line. Inputs without the marker are all YAML, so
// that the configs in configs/ are seeds as they are.
struct ConfigInput {
  std::string_view yaml;
  std::vector<std::string> overrides;
};

inline ConfigInput split_config_input(std::string_view data) {
  constexpr std::string_view kMarker = "\n---set\n";
  ConfigInput input{data, {}};
  const std::size_t marker = data.find(kMarker);
  if (marker == std::string_view::npos) return input;
  input.yaml = data.substr(0, marker + 1);
  std::string_view rest = data.substr(marker + kMarker.size());
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    input.overrides.emplace_back(rest.substr(0, end));
    rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
  }
  return input;
}

// Any text gives a config that satisfies config.hpp's invariants or
// diagnostics, never both or neither; an accepted config survives to_yaml
// (config_yaml.hpp's round-trip contract). Returns the loader's result.
inline ConfigLoadResult check_config_input(std::string_view data) {
  const ConfigInput input = split_config_input(data);
  ConfigLoadResult result = parse_mission_config(input.yaml, "fuzz", input.overrides);
  if (result.config.has_value() == !result.errors.empty()) std::abort();
  for (const ConfigDiagnostic& error : result.errors) {
    if (error.message.empty()) std::abort();
    (void)error.format();
  }
  if (result.ok()) {
    const ConfigLoadResult again = parse_mission_config(to_yaml(*result.config), "fuzz");
    if (!again.ok() || !(*again.config == *result.config)) std::abort();
  }
  return result;
}

// Any study text (SPEC §16), read as if it were configs/studies/fuzz.yaml so
// that `base: ../fig7a.yaml` finds a panel, gives a study or diagnostics,
// never both or neither; an accepted one is the full grid of its factors,
// its points named and filed apart, each config surviving to_yaml.
inline StudyLoadResult check_study_input(std::string_view data, const std::filesystem::path& configs_dir) {
  StudyLoadResult result = parse_study(data, (configs_dir / "studies" / "fuzz.yaml").string(), 1000);
  if (result.study.has_value() == !result.errors.empty()) std::abort();
  for (const ConfigDiagnostic& error : result.errors) {
    if (error.message.empty()) std::abort();
    (void)error.format();
  }
  if (!result.study) return result;
  std::size_t grid = 1;
  for (const StudyFactor& factor : result.study->factors) grid *= factor.levels.size();
  const std::vector<StudyPoint>& points = result.study->points;
  if (points.size() != grid || grid > kMaxStudyPoints) std::abort();
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (std::size_t q = 0; q < p; ++q)
      if (points[q].name == points[p].name || points[q].file_stem == points[p].file_stem) std::abort();
    const ConfigLoadResult again = parse_mission_config(to_yaml(points[p].config), "fuzz");
    if (!again.ok() || !(*again.config == points[p].config)) std::abort();
  }
  return result;
}

// Any file is refused with a std::runtime_error (the reader's contract for
// a file it cannot read) or reads consistently: as many completion flags as
// trials, rows of the header's sizes, and what `summary` and `compare` make
// of it. Returns the refusal, empty when read.
inline std::string check_campaign_file(const std::filesystem::path& path) {
  try {
    const CampaignFile file = CampaignFile::open(path, false);
    const CampaignHeader& header = file.header();
    if (static_cast<std::int64_t>(file.completed().size()) != header.trials) std::abort();
    (void)file.statistics();
    // The first and last rows reach every dataset's reader without spending
    // the time budget on files that claim millions of trials.
    TrialRecord record;
    for (const std::int64_t trial : {std::int64_t{0}, header.trials - 1}) {
      file.read_trial(trial, record);
      if (record.num_epochs != header.num_epochs() || record.num_uavs != header.num_uavs ||
          record.slots != static_cast<int>(header.slots.size()))
        std::abort();
    }
    // The report and the comparison read every trial: only for files of
    // the size of the seeds, for the same reason.
    constexpr std::int64_t kReadWhole = 1 << 14;  // trials × epochs
    if (header.trials * header.num_epochs() <= kReadWhole) {
      std::ostringstream report;
      print_campaign_report(file, report);
      const CampaignComparison comparison = compare_campaign(file);
      print_comparison(std::span(&comparison, 1), report);
    }
  } catch (const std::runtime_error& refusal) {
    return refusal.what();
  }
  return {};
}

}  // namespace uavgeo::fuzz
