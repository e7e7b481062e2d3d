# uavgeo::core — models, Fisher information, planner, mission, configuration.
# Knows Eigen, yaml-cpp, Random123 and SLEEF only: no Ceres, HDF5, OpenMP or MPI here.
add_library(uavgeo_core
  src/config.cpp
  src/config_yaml.cpp
  src/config_document.cpp
  src/config_override.cpp
  src/config_schema.cpp
  src/config_writer.cpp
  src/study_file.cpp
  src/measurement.cpp
  src/sensor_models.cpp
  src/fim.cpp
  src/random.cpp
  src/estimator.cpp
  src/planner.cpp
  src/mission.cpp
  src/trial_record.cpp
  src/mission_metrics.cpp
)
add_library(uavgeo::core ALIAS uavgeo_core)
target_include_directories(uavgeo_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavgeo_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp Random123::Random123 uavgeo_build_flags)
# The batched bearing kernel (sensors/bearing_lanes.hpp) is inline SLEEF in
# its users' code: the estimator's passes and the kernel's tests.
target_link_libraries(uavgeo_core INTERFACE PkgConfig::SLEEF)
