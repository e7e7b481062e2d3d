# uavgeo::analysis — what `uavgeo summary`, `compare`, the figures and
# studies report, computed from campaign files, with its uncertainty; and the
# figures pipeline.
# Boost (headers only): Student's t of Welch's comparison (ranking.cpp) and the
# base64 iterators that embed the report's figures (html_report_page.cpp).
find_package(Boost 1.74 REQUIRED)
add_library(uavgeo_analysis
  src/campaign_report.cpp
  src/campaign_confidence.cpp
  src/campaign_cache.cpp
  src/comparison.cpp
  src/figures.cpp
  src/html_report.cpp
  src/html_report_page.cpp
  src/html_report_study.cpp
  src/html_report_tables.cpp
  src/plotter.cpp
  src/ranking.cpp
  src/safety_confidence.cpp
  src/study.cpp
  src/trial_table.cpp
)
add_library(uavgeo::analysis ALIAS uavgeo_analysis)
target_include_directories(uavgeo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavgeo_analysis PUBLIC uavgeo::montecarlo PRIVATE Boost::headers uavgeo_build_flags)
