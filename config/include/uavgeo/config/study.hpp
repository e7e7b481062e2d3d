// Study files (SPEC §16): a base mission config and factors, each a key with
// values or a list of named variants (sets of overrides); the study is the
// full grid of their levels. Every point's config is resolved and checked
// when the study is loaded, so a typo in the last variant is reported before
// the first campaign runs, located in the study file like a config's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/config/config_yaml.hpp"

namespace uavgeo {

struct StudyLevel {
  std::string name;             // a variant's name, or a value as the study file wrote it ("2.5")
  std::optional<double> value;  // a key factor's value, when it is a number
};

struct StudyFactor {
  std::string name;  // a variant factor's name; a key factor's `name`, by default its key
  std::string key;   // a key factor's key path; empty for variants
  std::vector<StudyLevel> levels;

  // Every level has a value: the factor can be an axis of a plot.
  bool numeric() const;
};

struct StudyPoint {
  std::vector<std::size_t> levels;  // per factor, an index into its levels
  // "mix=hybrid,sensors.aoa.sigma_deg=2.5": factor=level in factor order.
  std::string name;
  // The campaign file's name under DIR/points, without ".h5": the name with
  // every character but letters, digits and ._=,+- replaced by '_'.
  std::string file_stem;
  MissionConfig config;
};

struct Study {
  std::string name;  // `name`, by default the study file's stem
  std::filesystem::path file;
  std::filesystem::path base;          // `base`, resolved against the study file's folder
  std::optional<std::int64_t> trials;  // per point
  std::optional<std::uint64_t> seed;
  std::vector<StudyFactor> factors;
  // The full grid, the first factor varying slowest.
  std::vector<StudyPoint> points;
};

// A study has at most this many points: a grid past it is a typo (a list of
// values where a range was meant), and its campaigns would run for days.
inline constexpr std::size_t kMaxStudyPoints = 10000;

struct StudyLoadResult {
  std::optional<Study> study;            // set exactly when errors is empty
  std::vector<ConfigDiagnostic> errors;  // each once, though several points share it
  std::vector<ConfigDiagnostic> warnings;
};

// Reads the study at `path` and resolves every point's config. `trials`
// must lie in [1, max_trials] (the campaign's bound).
StudyLoadResult load_study(const std::string& path, std::int64_t max_trials);

// As load_study, from the study's text; `path` names it in diagnostics and
// is where `base` is found relative to. Texts over kMaxConfigBytes are refused.
StudyLoadResult parse_study(std::string_view text, const std::string& path, std::int64_t max_trials);

}  // namespace uavgeo
