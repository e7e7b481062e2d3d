// Time of one MleEstimator::add_epoch against the number of epochs already
// held and the sensor mix. The estimator's state after k epochs is built once
// and restored by copy-assignment before each timed add_epoch of epoch k+1;
// the copy reuses the buffers of the working estimator, so the timed call
// sees exactly the steady state of a trial.
//
//   BM_WarmUpdate: UAVs on a circle of 25 km about the emitter, each moving
//     900 m per epoch: well conditioned from the first epochs, so every timed
//     update warm-starts from p̂(k) (counter `global` = 0).
//   BM_ColdUpdate: the paper's start (section 8), three UAVs 5 km apart 50 km
//     from the emitter: the estimate stays poorly conditioned for its first
//     10–25 epochs, whose updates seed from the global search (`global` = 1).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <benchmark/benchmark.h>

#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo {
namespace {

enum class Geometry { circle, paper_start };

struct Scenario {
  EstimatorSetup setup;
  std::vector<std::vector<Vec2>> positions;       // [epoch][uav]
  std::vector<std::vector<Vec2>> velocities;      // [epoch][uav]
  std::vector<std::vector<double>> measurements;  // [epoch]
};

// The sensor mixes benchmarked, by the `mix` argument.
constexpr std::array<std::string_view, 5> kMixNames{"aoa", "scan", "hybrid", "tdoa", "all-four"};

SensorSet mix_sensors(int mix) {
  switch (mix) {
    case 0:
      return {SensorKind::aoa};
    case 1:
      return {SensorKind::scan};
    case 2:
      return {SensorKind::aoa, SensorKind::scan};
    case 3:
      return {SensorKind::tdoa};
    default:
      return {SensorKind::aoa, SensorKind::scan, SensorKind::tdoa, SensorKind::fdoa};
  }
}

Scenario make_scenario(int mix, Geometry geometry, int epochs) {
  Scenario scenario;
  const std::vector<SensorSet> layout(3, mix_sensors(mix));
  const Vec2 emitter = geometry == Geometry::circle ? Vec2(3000.0, -2000.0) : Vec2(0.0, 0.0);
  const std::vector<Vec2> paper_start{{-45e3, 25e3}, {-42e3, 30e3}, {-44e3, 33e3}};
  const std::vector<Vec2> paper_heading{Vec2(0.9, -0.4).normalized(), Vec2(1.0, 0.0), Vec2(0.6, 0.8).normalized()};
  for (int k = 0; k < epochs; ++k) {
    std::vector<Vec2> positions(3), velocities(3);
    for (std::size_t i = 0; i < 3; ++i) {
      if (geometry == Geometry::circle) {
        const double angle = kTwoPi * static_cast<double>(i) / 3.0 + 0.036 * k;
        positions[i] = emitter + 25e3 * Vec2(std::cos(angle), std::sin(angle));
        velocities[i] = 30.0 * Vec2(-std::sin(angle), std::cos(angle));
      } else {
        positions[i] = paper_start[i] + 900.0 * k * paper_heading[i];
        velocities[i] = 30.0 * paper_heading[i];
      }
    }
    scenario.positions.push_back(positions);
    scenario.velocities.push_back(velocities);
  }
  Vec2 centroid = Vec2::Zero();
  for (const Vec2& uav : scenario.positions.front()) centroid += uav / 3.0;
  scenario.setup.search_region = {centroid.x() - 200e3, centroid.x() + 200e3, centroid.y() - 200e3,
                                  centroid.y() + 200e3};
  scenario.setup.sensors = SensorSuite(layout, SensorParameters{}, 1);
  const MeasurementSimulator simulator(scenario.setup.sensors);
  const TrialNoise noise(2024, static_cast<std::uint64_t>(mix));
  for (std::size_t k = 0; k < scenario.positions.size(); ++k) {
    scenario.measurements.emplace_back(simulator.epoch_size());
    simulator.draw(emitter, scenario.positions[k], scenario.velocities[k], noise.epoch(0, static_cast<int>(k)),
                   scenario.measurements.back());
  }
  return scenario;
}

void time_update(benchmark::State& state, Geometry geometry) {
  const int mix = static_cast<int>(state.range(0));
  const int held = static_cast<int>(state.range(1));
  const Scenario scenario = make_scenario(mix, geometry, held + 1);
  const MleOptions options{.reserve_epochs = 512};
  MleEstimator snapshot(scenario.setup, options);
  const int slots = scenario.setup.sensors.num_slots();
  for (int k = 0; k < held; ++k) {
    const auto epoch = static_cast<std::size_t>(k);
    snapshot.add_epoch(scenario.positions[epoch], scenario.velocities[epoch],
                       EpochMeasurementsView(scenario.measurements[epoch], 3, slots));
  }
  MleEstimator work(scenario.setup, options);
  const auto& positions = scenario.positions.back();
  const auto& velocities = scenario.velocities.back();
  const EpochMeasurementsView measured(scenario.measurements.back(), 3, slots);
  EstimateResult result;
  for (auto _ : state) {
    work = snapshot;
    const auto start = std::chrono::steady_clock::now();
    result = work.add_epoch(positions, velocities, measured);
    const auto stop = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(result);
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
  }
  const MleSummary& info = work.last_summary();
  state.counters["residuals"] = info.residuals;
  state.counters["global"] = info.global_search;
  state.counters["passes"] = info.reweighting_passes;
  state.counters["evaluations"] = info.cost_evaluations;
  state.counters["iterations"] = result.iterations;
  state.counters["converged"] = result.status == EstimatorStatus::converged;
  state.SetLabel(std::string(kMixNames[static_cast<std::size_t>(mix)]));
}

void BM_WarmUpdate(benchmark::State& state) { time_update(state, Geometry::circle); }
void BM_ColdUpdate(benchmark::State& state) { time_update(state, Geometry::paper_start); }

// On a shared machine, preemption only ever adds time: with
// --benchmark_repetitions the minimum is the figure to quote.
double minimum(const std::vector<double>& values) { return *std::min_element(values.begin(), values.end()); }

BENCHMARK(BM_WarmUpdate)
    ->ArgNames({"mix", "epochs"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 2, 5, 10, 20, 50, 100, 150, 200, 300}})
    ->UseManualTime()
    ->ComputeStatistics("min", minimum)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColdUpdate)
    ->ArgNames({"mix", "epochs"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 2, 5, 10, 20}})
    ->UseManualTime()
    ->ComputeStatistics("min", minimum)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace uavgeo

BENCHMARK_MAIN();
