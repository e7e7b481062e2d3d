# uavgeo::estimators — the maximum-likelihood emitter estimator on Ceres.
add_library(uavgeo_estimators
  src/emitter_cost.cpp
  src/mle_estimator.cpp
)
add_library(uavgeo::estimators ALIAS uavgeo_estimators)
target_include_directories(uavgeo_estimators PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavgeo_estimators PUBLIC uavgeo::core Ceres::ceres PRIVATE uavgeo_build_flags)
