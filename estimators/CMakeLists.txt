# uavgeo::estimators — the maximum-likelihood emitter estimator on Ceres.
add_library(uavgeo_estimators
  src/emitter_cost.cpp
  src/emitter_cost_passes.cpp
  src/emitter_cost_grid.cpp
  src/mle_estimator.cpp
)
add_library(uavgeo::estimators ALIAS uavgeo_estimators)
target_include_directories(uavgeo_estimators PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavgeo_estimators PUBLIC uavgeo::core Ceres::ceres PRIVATE uavgeo_build_flags)
# The seeding grid's loops wrap angles with comparisons, which GCC vectorizes
# only when it may assume that floating-point operations do not trap; the
# weighting loops take square roots, which it vectorizes only when errno need
# not be set for a negative argument (none occurs). Values are unchanged: no
# trap is ever enabled, and nothing reads errno.
set_source_files_properties(src/emitter_cost.cpp src/emitter_cost_passes.cpp src/emitter_cost_grid.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")
