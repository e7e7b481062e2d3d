include(GoogleTest)
# zlib: test_hardening_corrupt_files inflates the writer's chunks as HDF5 does.
find_package(ZLIB REQUIRED)

# uavgeo_add_test(NAME SOURCES... LIBS ... [LABELS ...]): one GoogleTest
# executable, each TEST registered with ctest; UAVGEO_TEST_DATA_DIR points at
# tests/data. LABELS "slow" keeps a test out of scripts/run-sanitized-tests.
function(uavgeo_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # A unity build (the sanitize preset's) batches the libraries' files; test
  # files are one to four an executable and share helper names, so they stay
  # one translation unit each.
  set_target_properties(${name} PROPERTIES UNITY_BUILD OFF)
  # HDF5's high-level library: h5_compare.hpp reads dimension scales (H5DS).
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} ${HDF5_HL_LIBRARIES} GTest::gtest_main nlohmann_json::nlohmann_json
                        uavgeo_test_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    UAVGEO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    UAVGEO_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs"
    UAVGEO_EXECUTABLE="$<TARGET_FILE:uavgeo>")
  set(labels "")
  if(ARG_LABELS)
    set(labels PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 ${labels})
endfunction()

uavgeo_add_test(test_core_models SOURCES core/test_angles.cpp core/test_measurement.cpp core/test_noise_purposes.cpp
                core/test_fim.cpp LIBS uavgeo::core Ceres::ceres Random123::Random123)
# Issue #12: every sensor model of the list, and the new kinds against
# independent reference values.
uavgeo_add_test(test_core_sensors SOURCES core/test_sensor_models.cpp core/test_sensor_reference.cpp
  core/test_bearing_lanes.cpp
  LIBS uavgeo::core Ceres::ceres)
uavgeo_add_test(test_config SOURCES config/test_config.cpp config/test_config_limits.cpp config/test_study_file.cpp
  LIBS uavgeo::config)
add_dependencies(test_config uavgeo)  # its end-to-end tests run the executable
uavgeo_add_test(test_core_planner SOURCES core/test_planner.cpp core/test_planner_constraints.cpp LIBS uavgeo::core)
# One file per class under test. The cost and the solver's problem are the
# library's internals (estimators/src), which these tests and test_mission read.
uavgeo_add_test(test_estimators SOURCES estimators/test_emitter_cost.cpp estimators/test_square_root_problem.cpp
  estimators/test_mle_estimator.cpp estimators/test_mle_summary.cpp estimators/test_estimator_interface.cpp
  LIBS uavgeo::estimators uavgeo::config)
target_include_directories(test_estimators PRIVATE ${PROJECT_SOURCE_DIR}/estimators/src)
# Its report tests print what `summary` does, which analysis/ holds.
uavgeo_add_test(test_montecarlo_file SOURCES montecarlo/test_campaign_file.cpp LIBS uavgeo::analysis HDF5::HDF5)
uavgeo_add_test(test_montecarlo_epoch_statistics SOURCES montecarlo/test_epoch_statistics.cpp LIBS uavgeo::montecarlo)
uavgeo_add_test(test_montecarlo_run SOURCES montecarlo/test_campaign_run.cpp LIBS uavgeo::montecarlo HDF5::HDF5)
uavgeo_add_test(test_mission SOURCES mission/test_mission.cpp LIBS uavgeo::analysis uavgeo::estimators)
target_include_directories(test_mission PRIVATE ${PROJECT_SOURCE_DIR}/estimators/src)
uavgeo_add_test(test_mission_sensor_mixes SOURCES mission/test_sensor_mix_efficiency.cpp
  LIBS uavgeo::analysis uavgeo::estimators LABELS slow)
uavgeo_add_test(test_mission_incremental SOURCES mission/test_incremental_estimator.cpp LIBS uavgeo::estimators uavgeo::config)
uavgeo_add_test(test_montecarlo_cli SOURCES montecarlo/test_campaign_cli.cpp LIBS uavgeo::analysis HDF5::HDF5)
add_dependencies(test_montecarlo_cli uavgeo)  # runs the executable
if(UAVGEO_WITH_MPI)
  target_compile_definitions(test_montecarlo_cli PRIVATE UAVGEO_WITH_MPI UAVGEO_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
# Issue 15 item 1: campaign --shard, uavgeo merge, and the Slurm array script.
uavgeo_add_test(test_montecarlo_shards SOURCES montecarlo/test_shards_cli.cpp montecarlo/test_slurm_array.cpp
  LIBS uavgeo::montecarlo HDF5::HDF5)
add_dependencies(test_montecarlo_shards uavgeo)  # runs the executable
target_compile_definitions(test_montecarlo_shards PRIVATE UAVGEO_SLURM_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/slurm-array.sh")
if(UAVGEO_WITH_MPI)
  target_compile_definitions(test_montecarlo_shards PRIVATE UAVGEO_WITH_MPI UAVGEO_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
# Issue 15 item 4: `uavgeo replay` of real campaigns, and of damaged copies.
uavgeo_add_test(test_montecarlo_replay SOURCES montecarlo/test_replay.cpp LIBS uavgeo::montecarlo HDF5::HDF5)
add_dependencies(test_montecarlo_replay uavgeo)  # runs the executable
uavgeo_add_test(test_montecarlo_sensor_mixes SOURCES montecarlo/test_sensor_mix_cli.cpp
  LIBS uavgeo::montecarlo uavgeo::estimators HDF5::HDF5)
add_dependencies(test_montecarlo_sensor_mixes uavgeo)  # runs the executable
uavgeo_add_test(test_montecarlo_statistics SOURCES montecarlo/test_campaign_statistics.cpp LIBS uavgeo::montecarlo LABELS slow)
add_dependencies(test_montecarlo_statistics uavgeo)  # runs the executable
uavgeo_add_test(test_analysis SOURCES analysis/test_campaign_confidence.cpp analysis/test_comparison.cpp analysis/test_figures.cpp
  analysis/test_mission_metrics.cpp analysis/test_ranking.cpp analysis/test_safety_confidence.cpp
  analysis/test_study.cpp analysis/test_campaign_report.cpp LIBS uavgeo::analysis uavgeo::estimators HDF5::HDF5)
target_compile_definitions(test_analysis PRIVATE UAVGEO_PLOTTER="${PROJECT_SOURCE_DIR}/analysis/python/plot_figures.py")
add_dependencies(test_analysis uavgeo)
# Issue 24 (SPEC §23): `uavgeo report`'s HTML, and the page in headless
# Chromium (Debian chromium; the script fails without it).
uavgeo_add_test(test_analysis_report SOURCES analysis/test_html_report.cpp LIBS uavgeo::analysis HDF5::HDF5)
target_compile_definitions(test_analysis_report PRIVATE UAVGEO_PLOTTER="${PROJECT_SOURCE_DIR}/analysis/python/plot_figures.py")
add_dependencies(test_analysis_report uavgeo)  # runs the executable
add_test(NAME report_in_browser
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/analysis/test_report_in_browser.py $<TARGET_FILE:uavgeo>
          ${PROJECT_SOURCE_DIR}/configs ${CMAKE_CURRENT_BINARY_DIR}/report_in_browser)
# The page's code runs sanitized in test_analysis_report; a browser adds nothing there.
set_tests_properties(report_in_browser PROPERTIES LABELS slow)
# Issue 15 item 6: the Python reader against the files and statistics of the app.
uavgeo_add_test(test_python_reader SOURCES analysis/test_python_reader.cpp LIBS uavgeo::montecarlo HDF5::HDF5)
target_compile_definitions(test_python_reader PRIVATE
  UAVGEO_PYTHON_READER_TEST="${CMAKE_CURRENT_SOURCE_DIR}/analysis/test_uavgeo_io.py")
add_dependencies(test_python_reader uavgeo)  # runs the executable
# Issue #7: fault injection on the executable's files, numerical edge cases,
# and the fuzzers' findings replayed.
uavgeo_add_test(test_hardening_faults SOURCES hardening/test_fault_injection.cpp LIBS uavgeo::montecarlo HDF5::HDF5)
add_dependencies(test_hardening_faults uavgeo)  # runs the executable
uavgeo_add_test(test_hardening_numerics SOURCES hardening/test_numerical_faults.cpp LIBS uavgeo::config uavgeo::estimators)
# Issue #11: campaign files with a damaged index, shape or table.
uavgeo_add_test(test_hardening_corrupt_files SOURCES hardening/test_corrupt_files.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/sanitizer_defaults.cpp LIBS uavgeo::montecarlo HDF5::HDF5 ZLIB::ZLIB)
add_dependencies(test_hardening_corrupt_files uavgeo)  # runs summary and compare
uavgeo_add_test(test_hardening_fuzz_regressions SOURCES hardening/test_fuzz_regressions.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/sanitizer_defaults.cpp LIBS uavgeo::analysis)
target_include_directories(test_hardening_fuzz_regressions PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
target_compile_definitions(test_hardening_fuzz_regressions PRIVATE
  UAVGEO_FUZZ_DIR="${PROJECT_SOURCE_DIR}/fuzz" UAVGEO_HARDENING_DIR="${CMAKE_CURRENT_SOURCE_DIR}/hardening")
# Issue #11: concurrent writers and readers, signals and long trials, with
# real processes.
uavgeo_add_test(test_hardening_processes SOURCES hardening/test_processes.cpp LIBS uavgeo::montecarlo HDF5::HDF5)
add_dependencies(test_hardening_processes uavgeo)  # runs the executable
# Issue 24: outputs that would replace an input, configs from pipes, --set
# control characters, Ctrl-C while plotting.
uavgeo_add_test(test_hardening_inputs_outputs SOURCES hardening/test_inputs_and_outputs.cpp LIBS uavgeo::core)
add_dependencies(test_hardening_inputs_outputs uavgeo)  # runs the executable
# Issue 15 item 2 (SPEC §17): campaign files open in xarray with named
# dimensions and units everywhere; Debian's python3 with xarray and h5netcdf.
add_test(NAME netcdf_conventions
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/check_netcdf_conventions.py $<TARGET_FILE:uavgeo>
          ${PROJECT_SOURCE_DIR}/configs/mix-all-four.yaml ${CMAKE_CURRENT_BINARY_DIR}/netcdf_conventions)
# Issue 24: the README's notebook snippet, taken from README.md, runs as written.
add_test(NAME readme_notebook
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_readme_notebook.py $<TARGET_FILE:uavgeo>
          ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_BINARY_DIR}/readme_notebook)
# Issue 25: the layers include downward only, no production file is over 600
# lines without saying why (scripts/check-structure), and the check catches
# what it should.
add_test(NAME check_structure COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-structure ${PROJECT_SOURCE_DIR})
add_test(NAME check_structure_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-structure --self-test)
