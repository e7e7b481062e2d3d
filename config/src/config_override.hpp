// `--set key.path=value` (SPEC §9): the value replaces the addressed node of
// the tree before validation, so it passes the same checks as the file.
#pragma once

#include <string>
#include <string_view>

#include "config_document.hpp"

namespace uavgeo::config_yaml {

// Applies one `key.path=value` argument to the tree, or reports why it cannot.
void apply_override(const std::string& text, Node& root, Diagnostics& diagnostics);

// The same for a key path and a value read elsewhere (a study's `set:`
// entries, SPEC §16): `value` keeps its own locations, and errors in the
// path are placed from `key_at`.
void apply_override(std::string_view key_path, const Location& key_at, Node value, Node& root,
                    Diagnostics& diagnostics);

}  // namespace uavgeo::config_yaml
