cmake_minimum_required(VERSION 3.25)
project(uavgeo VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 test-compiles a C program

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(UAVGEO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UAVGEO_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(UAVGEO_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI)" OFF)
set(UAVGEO_SANITIZERS "" CACHE STRING "Semicolon list of -fsanitize= values, e.g. address;undefined")
option(UAVGEO_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(UAVGEO_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "UAVGEO_BUILD_FUZZERS needs clang (configure with CC=clang CXX=clang++)")
  endif()
  list(APPEND UAVGEO_SANITIZERS fuzzer-no-link)  # coverage of the libraries for libFuzzer
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)  # HL: dimension scales (H5DS)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
# SLEEF (vectorized elementary functions) has no CMake package in Debian.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SLEEF REQUIRED IMPORTED_TARGET sleef)
# Random123 (counter-based generators, SPEC §15) is header-only and has no
# CMake package or pkg-config file in Debian.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(Random123::Random123 INTERFACE IMPORTED)
target_include_directories(Random123::Random123 SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})
find_package(MPI COMPONENTS CXX)
include(CMakeDependentOption)
cmake_dependent_option(UAVGEO_WITH_MPI "Distribute campaigns over MPI ranks" ON "MPI_FOUND" OFF)

# One place for the flags every uavgeo target shares: uavgeo_test_flags for
# the test drivers, uavgeo_build_flags for the code they test (libraries,
# app, benchmarks, fuzz targets), which is compiled with every sanitizer.
# The test drivers are compiled with AddressSanitizer only: it changes how
# the headers they share with the libraries allocate (Eigen's aligned
# allocation differs under __SANITIZE_ADDRESS__, and drivers without it freed
# the libraries' matrices through the wrong path), while UBSan checks only the
# code it compiles, and on the GoogleTest-heavy test files it took most of
# the sanitized build (test_measurement.cpp: 24 s of CPU with it, 15 s
# without). Both are linked into everything.
add_library(uavgeo_test_flags INTERFACE)
target_compile_options(uavgeo_test_flags INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${UAVGEO_WARNINGS_AS_ERRORS}>:-Werror>)
add_library(uavgeo_build_flags INTERFACE)
target_link_libraries(uavgeo_build_flags INTERFACE uavgeo_test_flags)
if(UAVGEO_SANITIZERS)
  list(JOIN UAVGEO_SANITIZERS "," _uavgeo_sanitizers)
  target_link_options(uavgeo_test_flags INTERFACE -fsanitize=${_uavgeo_sanitizers})
  target_compile_options(uavgeo_test_flags INTERFACE -fno-omit-frame-pointer)
  if("address" IN_LIST UAVGEO_SANITIZERS)
    target_compile_options(uavgeo_test_flags INTERFACE -fsanitize=address)
  endif()
  target_compile_options(uavgeo_build_flags INTERFACE -fsanitize=${_uavgeo_sanitizers} -fno-sanitize-recover=all)
endif()

# Version and git revision end up in every campaign file's provenance.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE UAVGEO_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT UAVGEO_GIT_REVISION)
  set(UAVGEO_GIT_REVISION "unknown")
endif()
# Re-configure when a commit moves HEAD, so that the revision stamped into
# campaign files is never stale.
foreach(git_ref_file .git/HEAD .git/packed-refs)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${git_ref_file}")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${git_ref_file}")
  endif()
endforeach()
execute_process(COMMAND git symbolic-ref -q HEAD
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE _uavgeo_head_ref OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(_uavgeo_head_ref AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/.git/${_uavgeo_head_ref}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/.git/${_uavgeo_head_ref}")
endif()

add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(estimators)
add_subdirectory(montecarlo)
add_subdirectory(analysis)
add_subdirectory(app)

if(UAVGEO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_subdirectory(tests)
endif()
if(UAVGEO_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(UAVGEO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
