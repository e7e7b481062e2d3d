// Reading and writing mission configs as YAML (SPEC §9). The loader checks
// the whole file and reports every problem it finds, each with file, line,
// column and key path, so a user fixes a config in one pass; a config it
// returns satisfies every invariant documented in config.hpp.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/core/config.hpp"

namespace uavgeo {

enum class Severity { error, warning };

struct ConfigDiagnostic {
  std::string source;  // file name, or "--set" for a command-line override
  int line = 0;        // 1-based; 0 when the problem has no position (unreadable file)
  int column = 0;      // 1-based; for an override, the position in its text
  std::string key;     // key path such as "planner.beta_max" or "uavs[1].sensors"; may be empty
  std::string message;
  Severity severity = Severity::error;

  // "configs/x.yaml:12:5: error: planner.beta_max: expected a number, got \"ten\"",
  // or "...: warning: ..." for a warning.
  std::string format() const;
};

struct ConfigLoadResult {
  std::optional<MissionConfig> config;   // set exactly when errors is empty
  std::vector<ConfigDiagnostic> errors;  // file order; overrides' errors after the file's
  // Legal but suspicious values of an accepted config (a unit mix-up, a
  // geometry that wastes the first epochs), in the same order. Only judged
  // once there are no errors: they weigh values against each other.
  std::vector<ConfigDiagnostic> warnings;

  bool ok() const { return config.has_value() && errors.empty(); }
};

// ---------------------------------------------------------------------------
// Admissible ranges (docs/config.md), made from the key rows of
// config/src/config_keys.cpp. Every number, list and string the loader reads
// is checked against its row here, found by key path, and a key without a
// row cannot be read at all: a new key comes with its range.

struct ConfigLimit {
  enum class Kind {
    real,   // a number in [min, max]
    whole,  // a whole number in [min, max]
    items,  // a list of min to max items
    text,   // a string of min to max bytes
  };
  std::string_view key;  // key path; "[]" stands for any list index
  Kind kind;
  std::string_view unit;  // empty when dimensionless
  // Both bounds inclusive, and positive lower bounds are well above the
  // denormals: an open bound at 0 would admit 5e-324.
  double min;
  double max;
  std::string_view why;

  bool admits(double value) const { return value >= min && value <= max; }
  // "[0.001, 10000]", as the diagnostics and docs/config.md write it.
  std::string range_text() const;
};

std::span<const ConfigLimit> config_limits();

// "uavs[2].position[0]" -> "uavs[].position[]", the form of ConfigLimit::key.
std::string key_pattern(std::string_view key_path);

// The row for a key path; std::logic_error for a key without one, which is a
// bug in the loader, not in a config.
const ConfigLimit& config_limit(std::string_view key_path);

// The key tables of docs/config.md, generated from the loader's rows, one
// row a key: the admissible ranges and the named choices. The page holds
// each between "<!-- generated: config limits -->" (or "config choices")
// and "<!-- end generated -->", and a test fails when they differ.
enum class ConfigReference { limits, choices };
std::string config_reference_markdown(ConfigReference table);

// Configs are a few kB (the paper's under 2 kB); a bigger file, or a device
// or pipe that never ends, is refused before any of it is parsed.
inline constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;

// Below this distance two points are one for the geometry checks: a UAV on
// an emitter, UAVs sharing a start, a search region without width.
inline constexpr double kMinSeparation = 1.0;  // m

// Reads and validates the mission config at `path`, after applying the
// `--set key.path=value` overrides in order (SPEC §9). `path` "-" is
// standard input, and a pipe (`<(cat x.yaml)`) is read like a file. An
// unreadable file, a directory or device, or more than kMaxConfigBytes is a
// diagnostic like any other.
ConfigLoadResult load_mission_config(const std::string& path, const std::vector<std::string>& overrides = {});

// How diagnostics name the config at `path`: "<stdin>" for "-".
std::string config_source_name(const std::string& path);

// As load_mission_config, from text; `source_name` names it in diagnostics.
ConfigLoadResult parse_mission_config(std::string_view yaml_text, std::string_view source_name,
                                      const std::vector<std::string>& overrides = {});

// The resolved config with every key and its value, defaults filled in, in the
// schema's layout. Doubles are written so that they read back bit for bit:
// parse_mission_config(to_yaml(c), ...) gives a config equal to c. Optional
// settings left unset (beta_ramp_waypoints, search_region) stay unset and are
// described in a comment. The text is ASCII, the name's other characters
// written as escapes, and the same for equal configs: resume compares it.
std::string to_yaml(const MissionConfig& config);

}  // namespace uavgeo
