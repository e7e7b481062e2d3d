# uavgeo::config — the mission and study files (SPEC §9, §16): the YAML
# reader with its schema and limits, --set overrides, and the writer that
# gives a campaign file its resolved config. The only library that knows
# yaml-cpp; core holds the MissionConfig it fills.
add_library(uavgeo_config
  src/config_yaml.cpp
  src/config_document.cpp
  src/config_override.cpp
  src/config_keys.cpp
  src/config_reader.cpp
  src/config_reference.cpp
  src/config_rules.cpp
  src/config_scalars.cpp
  src/config_schema.cpp
  src/config_writer.cpp
  src/study_file.cpp
)
add_library(uavgeo::config ALIAS uavgeo_config)
target_include_directories(uavgeo_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavgeo_config PUBLIC uavgeo::core PRIVATE yaml-cpp uavgeo_build_flags)
