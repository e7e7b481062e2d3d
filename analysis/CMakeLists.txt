# uavgeo::analysis — what `uavgeo summary`, `compare`, the figures and
# studies report, computed from campaign files, with its uncertainty; and the
# figures pipeline.
add_library(uavgeo_analysis
  src/campaign_report.cpp
  src/campaign_confidence.cpp
  src/campaign_cache.cpp
  src/comparison.cpp
  src/figures.cpp
  src/plotter.cpp
  src/safety_confidence.cpp
  src/study.cpp
)
add_library(uavgeo::analysis ALIAS uavgeo_analysis)
target_include_directories(uavgeo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavgeo_analysis PUBLIC uavgeo::montecarlo PRIVATE uavgeo_build_flags)
