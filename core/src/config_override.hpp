// `--set key.path=value` (SPEC §9): the value replaces the addressed node of
// the tree before validation, so it passes the same checks as the file.
#pragma once

#include <string>

#include "config_document.hpp"

namespace uavgeo::config_yaml {

// Applies one `key.path=value` argument to the tree, or reports why it cannot.
void apply_override(const std::string& text, Node& root, Diagnostics& diagnostics);

}  // namespace uavgeo::config_yaml
