# uavgeo::montecarlo — campaigns: random streams, threads, MPI, HDF5 files.
# libdeflate: the per-trial chunks are deflated by hand, on the threads (chunk_filter.hpp).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# Boost.Math (headers only): the χ² quantiles of the NEES band (SPEC §16).
find_package(Boost 1.74 REQUIRED)
add_library(uavgeo_montecarlo
  src/h5.cpp
  src/campaign_file.cpp
  src/campaign_file_layout.cpp
  src/campaign_file_checks.cpp
  src/campaign_file_header.cpp
  src/campaign_file_trials.cpp
  src/campaign_file_summary.cpp
  src/campaign_file_compare.cpp
  src/campaign_statistics.cpp
  src/campaign.cpp
  src/campaign_checks.cpp
  src/campaign_output.cpp
  src/campaign_lock.cpp
  src/trial_worker.cpp
  src/replay.cpp
  src/merge.cpp
  src/trial_codec.cpp
  src/chunk_filter.cpp
  src/progress.cpp
  src/interrupt.cpp
  src/mpi_session.cpp
)
add_library(uavgeo::montecarlo ALIAS uavgeo_montecarlo)
target_include_directories(uavgeo_montecarlo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavgeo_montecarlo
  PUBLIC uavgeo::core uavgeo::config
  PRIVATE uavgeo::estimators HDF5::HDF5 ${HDF5_HL_LIBRARIES} PkgConfig::LIBDEFLATE Boost::headers OpenMP::OpenMP_CXX uavgeo_build_flags)
# Provenance attributes of every campaign file (SPEC §11).
target_compile_definitions(uavgeo_montecarlo PRIVATE
  UAVGEO_VERSION="${PROJECT_VERSION}" UAVGEO_GIT_REVISION="${UAVGEO_GIT_REVISION}")
if(UAVGEO_WITH_MPI)
  target_link_libraries(uavgeo_montecarlo PRIVATE MPI::MPI_CXX)
  target_compile_definitions(uavgeo_montecarlo PRIVATE UAVGEO_WITH_MPI)
endif()
