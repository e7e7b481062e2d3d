// One whole mission of a paper panel, single-threaded: measure, estimate and
// plan at every one of its epochs (issue 16 target: fig7a, both phases of 250
// waypoints, <= 6 ms median in exact mode).
//
//   BM_Mission: the panels as configured (exact mode, the default).
//   BM_MissionScaling: fig7a with 250 … 2000 waypoints per emitter in either
//     estimator mode (SPEC §18): exact costs O(k) per epoch, incremental O(1);
//     the counter `per_epoch` is the figure to compare.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <benchmark/benchmark.h>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace {

uavgeo::MissionConfig load_panel(const std::string& panel) {
  const auto loaded = uavgeo::load_mission_config(std::string(UAVGEO_CONFIGS_DIR) + "/" + panel + ".yaml");
  if (!loaded.ok()) throw std::runtime_error("cannot load " + panel + ": " + loaded.errors.front().format());
  return *loaded.config;
}

void run_missions(benchmark::State& state, const uavgeo::MissionConfig& config) {
  uavgeo::MleEstimator estimator(uavgeo::EstimatorSetup::from_config(config));
  uavgeo::MissionRunner runner(config, estimator);
  uavgeo::TrialRecord record;
  std::uint64_t trial = 0;
  for (auto _ : state) {
    runner.run(uavgeo::TrialNoise(1, trial++), record);
    benchmark::DoNotOptimize(record.estimates.data());
  }
  state.counters["epochs"] = config.total_epochs();
  // Seconds per epoch, shown by Google Benchmark as a time.
  state.counters["per_epoch"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * config.total_epochs(),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Mission(benchmark::State& state, const std::string& panel) { run_missions(state, load_panel(panel)); }

void BM_MissionScaling(benchmark::State& state) {
  uavgeo::MissionConfig config = load_panel("fig7a");
  config.estimator.mode = static_cast<uavgeo::EstimatorMode>(state.range(0));
  for (uavgeo::EmitterConfig& emitter : config.emitters) emitter.waypoints = static_cast<int>(state.range(1));
  state.SetLabel(std::string(uavgeo::to_string(config.estimator.mode)));
  run_missions(state, config);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Mission, fig7a, std::string("fig7a"))->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Mission, fig4a, std::string("fig4a"))->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_Mission, fig6a, std::string("fig6a"))->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_MissionScaling)
    ->ArgNames({"mode", "waypoints"})
    ->ArgsProduct({{static_cast<int>(uavgeo::EstimatorMode::exact), static_cast<int>(uavgeo::EstimatorMode::incremental)},
                   {250, 500, 1000, 2000}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

BENCHMARK_MAIN();
