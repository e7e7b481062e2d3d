# libFuzzer targets (issue #7): every input path a user hands the program.
# Built only with clang and UAVGEO_BUILD_FUZZERS=ON; the libraries are then
# compiled with -fsanitize=fuzzer-no-link (top-level CMakeLists.txt) so that
# the fuzzer sees their coverage. scripts/run-fuzzers builds and runs them.
function(uavgeo_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} sanitizer_defaults.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} uavgeo_build_flags)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

uavgeo_add_fuzzer(fuzz_config SOURCES fuzz_config.cpp LIBS uavgeo::analysis)  # fuzz_targets.hpp names both
uavgeo_add_fuzzer(fuzz_campaign SOURCES fuzz_campaign.cpp LIBS uavgeo::analysis)
uavgeo_add_fuzzer(fuzz_study SOURCES fuzz_study.cpp LIBS uavgeo::analysis)
target_compile_definitions(fuzz_study PRIVATE UAVGEO_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
