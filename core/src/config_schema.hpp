// The schema of SPEC §9: the document tree read into a MissionConfig, each
// value checked against its row of config_limits(), then the rules that span
// keys and the warnings of docs/config.md.
#pragma once

#include <optional>

#include "config_document.hpp"

namespace uavgeo::config_yaml {

// Every problem goes to `diagnostics`, and reading goes on past each, so one
// bad value never hides another; the config only when there is none.
std::optional<MissionConfig> read_mission(const Node& root, Diagnostics& diagnostics);

}  // namespace uavgeo::config_yaml
