// The schema of SPEC §9: the document tree read into a MissionConfig row by
// row of config_keys() (config_keys.hpp), each value checked against its
// range (config_reader.hpp), then the rules that span keys and the warnings
// of docs/config.md (config_rules.hpp). Implemented in config_schema.cpp,
// the scalar parsers in config_scalars.cpp.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

#include "config_document.hpp"

namespace uavgeo::config_yaml {

// Every problem goes to `diagnostics`, and reading goes on past each, so one
// bad value never hides another; the config only when there is none.
std::optional<MissionConfig> read_mission(const Node& root, Diagnostics& diagnostics);

// The number a scalar is under YAML 1.2's core schema (plain or tagged !!int
// or !!float, never quoted; may be infinite or NaN), or nullopt.
std::optional<double> parse_number(const Node& node);

// The offset of the first byte that starts no Unicode character in
// well-formed UTF-8, or a noncharacter; nullopt for good text.
std::optional<std::size_t> first_non_character(std::string_view text);

}  // namespace uavgeo::config_yaml
