// MleSummary: why each epoch of MleEstimator ended, what it took, and where
// its answer lies against the search region; a constructed case for each
// termination, checked against what the data independently show. The
// robustness tests of test_mle_estimator.cpp reach the others: collinear
// bearings (singular_information), a malformed epoch (invalid_input) and an
// emitter far outside the region (no_fixed_point_in_region).
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimator_test_support.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/mission.hpp"

namespace uavgeo::estimator_tests {
namespace {

double edge_distance(const Vec2& point, const SearchRegion& region) {
  return std::min({point.x() - region.xmin, region.xmax - point.x(), point.y() - region.ymin, region.ymax - point.y()});
}

TEST(MleSummary, InsufficientDataThenAGlobalSearch) {
  const std::vector<SensorSet> layout{sensors(true, false)};
  const EstimatorSetup setup{.sensors = SensorSuite(layout, paper_noise(), 1),
                             .search_region = box_around(Vec2::Zero(), 200e3)};
  Trial trial;
  trial.emitter = Vec2(40e3, 30e3);
  trial.positions = {{Vec2(0, 0)}, {Vec2(0, 900)}};
  measure(trial, noiseless(layout), TrialNoise(16, 0));
  MleEstimator estimator(setup);

  const EstimateResult first = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
  const MleSummary& summary = estimator.last_summary();
  expect_consistent(first, summary);
  EXPECT_EQ(summary.termination, EstimatorTermination::insufficient_data);
  EXPECT_EQ(summary.residuals, 1);
  EXPECT_FALSE(summary.global_search);
  EXPECT_EQ(summary.cost_evaluations, 0);

  const EstimateResult second = estimator.add_epoch(trial.positions[1], {}, trial.view(1));
  expect_consistent(second, summary);
  ASSERT_EQ(second.status, EstimatorStatus::converged);
  EXPECT_EQ(summary.termination, EstimatorTermination::converged);
  EXPECT_EQ(summary.residuals, 2);
  EXPECT_TRUE(summary.global_search);
  EXPECT_FALSE(summary.warm_start);  // nothing to start from
  EXPECT_GE(summary.global_rounds, 1);
  EXPECT_GE(summary.reweighting_passes, 1);
  EXPECT_GT(summary.solver_iterations, 0);
  // The grid alone evaluates the cost at hundreds of points.
  EXPECT_GT(summary.cost_evaluations, MleOptions{}.grid_bearings);
  EXPECT_EQ(summary.summarized_epochs, 0);  // exact mode
}

// Once well conditioned, an epoch warm-starts and needs no global round; in
// incremental mode the epochs before the exact window are summarized.
TEST(MleSummary, AWellConditionedEstimateWarmStarts) {
  for (const EstimatorMode mode : {EstimatorMode::exact, EstimatorMode::incremental}) {
    EstimatorSetup setup = setup_for(Mix::hybrid);
    setup.mode = mode;
    testing::TestRandom rng(23, 0);
    Trial trial = random_geometry(rng, 10e3, 20e3, 5e3, 10e3, 10);
    measure(trial, setup.sensors, TrialNoise(23, 0));
    MleEstimator estimator(setup, MleOptions{.incremental_exact_epochs = 2});
    int warm = 0;
    for (int k = 0; k < trial.epochs(); ++k) {
      const EstimateResult result =
          estimator.add_epoch(trial.positions[static_cast<std::size_t>(k)], {}, trial.view(k));
      const MleSummary& summary = estimator.last_summary();
      expect_consistent(result, summary);
      ASSERT_EQ(summary.termination, EstimatorTermination::converged) << "epoch " << k;
      if (k == 0) {
        EXPECT_FALSE(summary.warm_start);
      }
      if (!summary.warm_start || summary.global_search) continue;
      ++warm;
      EXPECT_EQ(summary.global_rounds, 0);
      EXPECT_LT(summary.relative_uncertainty, MleOptions{}.warm_start_max_relative_uncertainty);
      EXPECT_EQ(summary.summarized_epochs, mode == EstimatorMode::incremental ? k + 1 - 2 : 0) << "epoch " << k;
    }
    EXPECT_GT(warm, 5) << to_string(mode);
  }
}

// One reweighting pass allowed: the noisy data's weights at the first pass's
// estimate differ from those it was solved with, so it is no fixed point.
TEST(MleSummary, ExhaustedPassesLeaveTheLastPassEstimate) {
  const EstimatorSetup setup = setup_for(Mix::hybrid);
  Trial trial;
  trial.emitter = Vec2(20e3, 25e3);
  trial.positions = {{Vec2(-2000, 0), Vec2(1000, 1500), Vec2(2000, -1000)}};
  measure(trial, setup.sensors, TrialNoise(21, 0));
  MleEstimator estimator(setup, MleOptions{.max_reweighting_passes = 1});
  const EstimateResult result = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
  const MleSummary& summary = estimator.last_summary();
  expect_consistent(result, summary);
  EXPECT_EQ(summary.termination, EstimatorTermination::max_reweighting_passes);
  EXPECT_EQ(result.status, EstimatorStatus::not_converged);
  EXPECT_EQ(summary.reweighting_passes, 1);
  // With every pass it needs, the same data reach a fixed point.
  MleEstimator patient(setup);
  patient.add_epoch(trial.positions[0], {}, trial.view(0));
  EXPECT_EQ(patient.last_summary().termination, EstimatorTermination::converged);
  EXPECT_GT(patient.last_summary().reweighting_passes, 1);
}

// Geometry 29 of a far family drawn for this test: a 1–5 km team, the
// emitter 79 km out and outside a 40 km box, whose cost over the box falls
// towards its edge. The estimator finds fixed points inside, each beaten by
// a point from which the descent leaves the box: the minimum inside the box
// is on its edge, and a fine grid of the independent ReferenceCost agrees.
TEST(MleSummary, AMinimumOnTheRegionsEdgeIsToldFromNoFixedPoint) {
  EstimatorSetup setup = setup_for(Mix::hybrid);
  setup.search_region = box_around(Vec2::Zero(), 40e3);
  testing::TestRandom rng(31, static_cast<std::uint64_t>(Mix::hybrid));
  for (int geometry = 0; geometry < 29; ++geometry) random_geometry(rng, 30e3, 100e3, 1e3, 5e3, 3);
  Trial trial = random_geometry(rng, 30e3, 100e3, 1e3, 5e3, 3);
  measure(trial, setup.sensors, TrialNoise(31, 29));
  ASSERT_FALSE(in_region(trial.emitter, setup.search_region));
  MleEstimator estimator(setup);
  EstimateResult result;
  for (int k = 0; k < trial.epochs(); ++k)
    result = estimator.add_epoch(trial.positions[static_cast<std::size_t>(k)], {}, trial.view(k));
  const MleSummary& summary = estimator.last_summary();
  expect_consistent(result, summary);
  EXPECT_EQ(result.status, EstimatorStatus::solver_failure);
  ASSERT_EQ(summary.termination, EstimatorTermination::minimum_on_region_edge) << to_string(summary.termination);
  EXPECT_TRUE(summary.on_region_edge);
  EXPECT_GE(summary.global_rounds, 1);

  constexpr double kSpacing = 1000.0;
  const SearchRegion& region = setup.search_region;
  const ReferenceCost reference(setup, trial, trial.epochs(), trial.emitter);
  Vec2 lowest = Vec2::Zero();
  double lowest_cost = std::numeric_limits<double>::infinity();
  for (double x = region.xmin; x <= region.xmax; x += kSpacing) {
    for (double y = region.ymin; y <= region.ymax; y += kSpacing) {
      const double cost = reference.cost(Vec2(x, y));
      if (cost < lowest_cost) lowest = Vec2(x, y), lowest_cost = cost;
    }
  }
  EXPECT_LE(edge_distance(lowest, region), kSpacing) << "lowest grid point " << lowest.transpose();
}

// An estimate no farther from the edge than its own standard deviation lies
// on it: the region, not the data, cuts off part of its uncertainty. Exact
// measurements put the estimate on the emitter, 500 m inside the edge, and
// its deviation is the CRLB's there; a region 100 deviations wider does not
// touch it.
TEST(MleSummary, AnEstimateWithinItsDeviationOfTheEdgeLiesOnIt) {
  EstimatorSetup setup = setup_for(Mix::aoa);
  Trial trial;
  trial.emitter = Vec2(40e3, 30e3);
  trial.positions = {{Vec2(-2000, 0), Vec2(1000, 1500), Vec2(2000, -1000)}};
  measure(trial, noiseless(setup.sensors.layout()), TrialNoise(22, 0));
  const double deviation =
      std::sqrt(crlb_from_fim(epoch_fim(trial.emitter, trial.positions[0], {}, setup.sensors)).trace());
  ASSERT_GT(deviation, 500.0);
  for (const double margin : {500.0, 100.0 * deviation}) {
    setup.search_region = {.xmin = -100e3, .xmax = trial.emitter.x() + margin, .ymin = -100e3, .ymax = 100e3};
    MleEstimator estimator(setup);
    const EstimateResult result = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
    const MleSummary& summary = estimator.last_summary();
    expect_consistent(result, summary);
    ASSERT_EQ(summary.termination, EstimatorTermination::converged) << "margin " << margin;
    EXPECT_LT((result.estimate - trial.emitter).norm(), 1e-3);
    EXPECT_EQ(summary.on_region_edge, margin < deviation) << "margin " << margin << " m, deviation " << deviation;
  }
}

// Keeps each epoch's summary of the estimator a mission drives.
class SummaryRecorder final : public EmitterEstimator {
 public:
  explicit SummaryRecorder(const MissionConfig& config) : inner_(EstimatorSetup::from_config(config)) {}
  void reset() override { inner_.reset(); }
  EstimateResult add_epoch(std::span<const Vec2> positions, std::span<const Vec2> velocities,
                           const EpochMeasurementsView& measured) override {
    const EstimateResult result = inner_.add_epoch(positions, velocities, measured);
    summaries.push_back(inner_.last_summary());
    return result;
  }
  std::vector<MleSummary> summaries;

 private:
  MleEstimator inner_;
};

// fig7a with a 10 m search region 100 km from both emitters: the loader warns
// that each lies outside it, and the mission makes no estimate at all: no
// epoch finds a fixed point inside the region, none a minimum on its edge.
TEST(MleSummary, AMissionWhoseEmittersLieOutsideTheRegionHasNoFixedPointInsideIt) {
  const ConfigLoadResult loaded =
      load_mission_config(std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml",
                          {"emitters[0].waypoints=20", "emitters[1].waypoints=20",
                           "estimator.search_region=[100000, 100010, 100000, 100010]"});
  ASSERT_TRUE(loaded.ok());
  ASSERT_EQ(loaded.warnings.size(), 2u);
  for (const ConfigDiagnostic& warning : loaded.warnings)
    EXPECT_NE(warning.format().find("lies outside the search region"), std::string::npos) << warning.format();
  SummaryRecorder estimator(*loaded.config);
  MissionRunner runner(*loaded.config, estimator);
  TrialRecord record;
  ASSERT_TRUE(runner.run(TrialNoise(5, 0), record));
  ASSERT_EQ(estimator.summaries.size(), 40u);
  for (std::size_t k = 0; k < estimator.summaries.size(); ++k) {
    const MleSummary& summary = estimator.summaries[k];
    EXPECT_EQ(summary.termination, EstimatorTermination::no_fixed_point_in_region) << "epoch " << k;
    EXPECT_FALSE(summary.on_region_edge) << "epoch " << k;
    EXPECT_EQ(static_cast<EstimatorStatus>(record.estimator_status[k]), EstimatorStatus::solver_failure);
    EXPECT_EQ(static_cast<EstimatorTermination>(record.estimator_termination[k]),
              EstimatorTermination::no_fixed_point_in_region)
        << "the record keeps the termination, epoch " << k;
    EXPECT_FALSE(record.estimates[k].allFinite()) << "epoch " << k;
  }
}

TEST(MleSummary, TerminationNamesAreDistinct) {
  EXPECT_EQ(to_string(EstimatorTermination::minimum_on_region_edge), "minimum_on_region_edge");
  EXPECT_EQ(to_string(EstimatorTermination::no_fixed_point_in_region), "no_fixed_point_in_region");
  EXPECT_EQ(to_string(static_cast<EstimatorTermination>(100)), "unknown");
}

}  // namespace
}  // namespace uavgeo::estimator_tests
