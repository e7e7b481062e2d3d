# uavgeo::core — models, Fisher information, planner, mission, and the
# MissionConfig they run from (config/ reads and writes it).
# Knows Eigen, Random123 and SLEEF only: no YAML, Ceres, HDF5, OpenMP or MPI here.
add_library(uavgeo_core
  src/config.cpp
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
target_link_libraries(uavgeo_core PUBLIC Eigen3::Eigen PRIVATE Random123::Random123 uavgeo_build_flags)
# The batched bearing kernel (sensors/bearing_lanes.hpp) is inline SLEEF in
# its users' code: the estimator's passes and the kernel's tests.
target_link_libraries(uavgeo_core INTERFACE PkgConfig::SLEEF)
