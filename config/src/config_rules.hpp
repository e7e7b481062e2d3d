// The rules of SPEC §9 that span keys, the geometries nothing can localize
// from, and the legal values that earn a warning (docs/config.md). Each
// judges a config whose keys were read one by one, at the nodes the reader
// noted.
#pragma once

#include "config_reader.hpp"

namespace uavgeo::config_yaml {

// The sensor-count rules (SPEC §3.3, §6, §13), once every sensor list is
// read; `fim_ok` when planner.fim was absent or read.
void check_sensor_counts(Reader& reader, const MissionConfig& config, bool fim_ok);

// These weigh values against each other, so only for values read as given.
void check_record_size(Reader& reader, const MissionConfig& config);
void check_geometry(Reader& reader, const MissionConfig& config);
void check_planner_constraints(Reader& reader, const MissionConfig& config);

// For a config without errors.
void warn_suspicious(Reader& reader, const MissionConfig& config);

}  // namespace uavgeo::config_yaml
