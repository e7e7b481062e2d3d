# Google Benchmark targets.
add_executable(bench_mission bench_mission.cpp)
target_link_libraries(bench_mission PRIVATE uavgeo::estimators uavgeo::config benchmark::benchmark uavgeo_build_flags)
target_compile_definitions(bench_mission PRIVATE UAVGEO_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
add_executable(bench_estimator bench_estimator.cpp)
target_link_libraries(bench_estimator PRIVATE uavgeo::estimators uavgeo::config benchmark::benchmark uavgeo_build_flags)
