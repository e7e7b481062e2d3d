// Reading and writing mission configs as YAML (SPEC §9). The loader checks
// the whole file and reports every problem it finds, each with file, line,
// column and key path, so a user fixes a config in one pass; a config it
// returns satisfies every invariant documented in config.hpp.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/core/config.hpp"

namespace uavgeo {

struct ConfigDiagnostic {
  std::string source;  // file name, or "--set" for a command-line override
  int line = 0;        // 1-based; 0 when the problem has no position (unreadable file)
  int column = 0;      // 1-based; for an override, the position in its text
  std::string key;     // key path such as "planner.beta_max" or "uavs[1].sensors"; may be empty
  std::string message;

  // "configs/x.yaml:12:5: error: planner.beta_max: expected a number, got \"ten\""
  std::string format() const;
};

struct ConfigLoadResult {
  std::optional<MissionConfig> config;   // set exactly when errors is empty
  std::vector<ConfigDiagnostic> errors;  // file order; overrides' errors after the file's

  bool ok() const { return config.has_value() && errors.empty(); }
};

// Configs are a few kB (the paper's under 2 kB); a bigger file, or a device
// or pipe that never ends, is refused before any of it is parsed.
inline constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;

// Reads and validates the mission config at `path`, after applying the
// `--set key.path=value` overrides in order (SPEC §9). An unreadable file, one
// that is not a regular file, or one larger than kMaxConfigBytes is a
// diagnostic like any other.
ConfigLoadResult load_mission_config(const std::string& path, const std::vector<std::string>& overrides = {});

// As load_mission_config, from text; `source_name` names it in diagnostics.
ConfigLoadResult parse_mission_config(std::string_view yaml_text, std::string_view source_name,
                                      const std::vector<std::string>& overrides = {});

// The resolved config with every key and its value, defaults filled in, in the
// schema's layout. Doubles are written so that they read back bit for bit:
// parse_mission_config(to_yaml(c), ...) gives a config equal to c. Optional
// settings left unset (beta_ramp_waypoints, search_region) stay unset and are
// described in a comment.
std::string to_yaml(const MissionConfig& config);

}  // namespace uavgeo
