// The MLE of SPEC §5: exact on noiseless data, the global minimizer of its own
// fixed-point cost, efficient (MSE = trace CRLB), robust, and allocation-free
// once warm. Data come from core's MeasurementSimulator.
#include "uavgeo/estimators/mle_estimator.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "emitter_cost.hpp"
#include "estimator_test_support.hpp"
#include "uavgeo/core/fim.hpp"

// Counts every heap allocation of the test executable, so that the steady
// state of the estimator can be shown to allocate nothing.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC pairs the inlined free() below with the new-expressions of the whole
// file and warns; the pairing is right by construction.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
// The nothrow form too (std::stable_sort's buffer, in the config loader some
// tests use): every operator new of the executable must come from malloc, or
// the deletes below free what another allocator gave.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
void operator delete(void* memory, const std::nothrow_t&) noexcept { std::free(memory); }
#pragma GCC diagnostic pop

namespace uavgeo::estimator_tests {
namespace {

// ---------------------------------------------------------------------------
// The estimator.

// Every mix in both modes of SPEC §18. Incremental mode keeps a single epoch
// exact, so that the summary carries all the others in these short trials.
class EveryMix : public ::testing::TestWithParam<std::tuple<Mix, EstimatorMode>> {
 protected:
  static Mix mix() { return std::get<0>(GetParam()); }
  static EstimatorSetup setup(const Vec2& centre = Vec2::Zero()) {
    EstimatorSetup setup = setup_for(mix(), centre);
    setup.mode = std::get<1>(GetParam());
    return setup;
  }
};
INSTANTIATE_TEST_SUITE_P(Mixes, EveryMix,
                         ::testing::Combine(::testing::Values(Mix::aoa, Mix::scan, Mix::hybrid, Mix::tdoa,
                                                              Mix::aoa_fdoa, Mix::all_four),
                                            ::testing::Values(EstimatorMode::exact, EstimatorMode::incremental)),
                         [](const auto& info) {
                           return name_of(std::get<0>(info.param)) + "_" +
                                  std::string(to_string(std::get<1>(info.param)));
                         });

MleOptions options_for(const EstimatorSetup& setup) {
  MleOptions options;
  if (setup.mode == EstimatorMode::incremental) options.incremental_exact_epochs = 1;
  return options;
}

// Exact measurements: the cost is zero at the truth and only there, so the
// global minimizer is the truth, from the first epoch on and at any range.
// One exception, that of three TDOA UAVs' first epoch: its two differences
// are two hyperbolas, which cross twice, and either crossing fits exactly.
// The estimator may take either, but must not take it for well conditioned
// (it would warm-start from the wrong one ever after): the next epoch, which
// tells them apart, searches globally again and finds the truth.
TEST_P(EveryMix, NoiselessMeasurementsGiveTheTruth) {
  testing::TestRandom rng(11, static_cast<std::uint64_t>(mix()));
  const EstimatorSetup setup = EveryMix::setup();
  MleEstimator estimator(setup, options_for(setup));
  int other_crossings = 0;
  for (int geometry = 0; geometry < 40; ++geometry) {
    Trial trial = random_geometry(rng, 5e3, 100e3, 1e3, 20e3, 3);
    measure(trial, noiseless(layout_of(mix())), TrialNoise(11, static_cast<std::uint64_t>(geometry)));
    estimator.reset();
    bool at_other_crossing = false;
    for (int k = 0; k < trial.epochs(); ++k) {
      const EstimateResult result =
          estimator.add_epoch(trial.positions[static_cast<std::size_t>(k)], trial.velocities_at(k), trial.view(k));
      expect_well_formed(result);
      ASSERT_EQ(result.status, EstimatorStatus::converged) << "geometry " << geometry << " epoch " << k;
      const double range = mean_range(result.estimate, trial.positions[static_cast<std::size_t>(k)]);
      const double error = (result.estimate - trial.emitter).norm();
      const std::string where = "geometry " + std::to_string(geometry) + " epoch " + std::to_string(k);
      if (mix() == Mix::tdoa && k == 0) {
        const ReferenceCost reference(setup, trial, 1, result.estimate);
        // A crossing fits exactly, to the solver's tolerance (residuals of
        // 1e-4 σ and below); any other stationary point costs of order 1.
        EXPECT_LT(reference.cost(result.estimate), 1e-6) << where << ": not a crossing of the hyperbolas";
        at_other_crossing = error >= 1e-6 * range;
        other_crossings += at_other_crossing ? 1 : 0;
        continue;
      }
      if (k == 1 && at_other_crossing) {
        EXPECT_TRUE(estimator.last_summary().global_search) << where << ": warm-started from the other crossing";
      }
      EXPECT_LT(error, 1e-6 * range) << where << " emitter " << trial.emitter.transpose() << " estimate "
                                     << result.estimate.transpose();
    }
  }
  // Otherwise the geometries would not show the two crossings.
  if (mix() == Mix::tdoa) {
    EXPECT_GT(other_crossings, 0);
  }
}

struct Minimum {
  double cost = std::numeric_limits<double>::infinity();
  Vec2 point = Vec2::Zero();
};

// Brute force: a grid over the region (2 km, finer than and unlike the
// estimator's polar grid), its lowest points polished by Levenberg–Marquardt
// on the reference cost; the lowest polished point inside the region.
Minimum brute_force_minimum(const ReferenceCost& reference, const SearchRegion& region) {
  constexpr double kSpacing = 2000.0;
  constexpr std::size_t kPolished = 25;
  std::vector<std::pair<double, Vec2>> grid;
  for (double x = region.xmin; x <= region.xmax; x += kSpacing)
    for (double y = region.ymin; y <= region.ymax; y += kSpacing)
      grid.emplace_back(reference.cost(Vec2(x, y)), Vec2(x, y));
  std::partial_sort(grid.begin(), grid.begin() + kPolished, grid.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  // The grid points themselves count: where the cost falls towards the
  // region's edge, the minimum inside the region is on that edge.
  Minimum best{grid.front().first, grid.front().second};
  for (std::size_t m = 0; m < kPolished; ++m) {
    const Vec2 polished = reference.polish(grid[m].second);
    const double cost = reference.cost(polished);
    if (in_region(polished, region) && cost < best.cost) best = {cost, polished};
  }
  return best;
}

// SPEC §5: the estimate minimizes, over the whole region, the cost with the
// weights at the estimate itself. Two families of geometry: the far emitter
// seen from a short baseline (a long, nearly flat valley whose minimum often
// lies beyond the region), and the near emitter amid widely spaced UAVs,
// whose hybrid cost has spurious minima by the UAVs that trap a local solve.
// Each family's geometries are drawn in turn from one stream per mix, with
// 1 … max_epochs epochs.
struct Family {
  double min_range, max_range, min_baseline, max_baseline;
  int max_epochs;
};
constexpr std::array<Family, 2> kFamilies{{{30e3, 100e3, 1e3, 5e3, 4}, {5e3, 30e3, 5e3, 20e3, 3}}};

struct FamilyGeometries {
  FamilyGeometries(std::size_t family_index, Mix mix, const SensorSuite& suite)
      : family(kFamilies[family_index]),
        suite(suite),
        rng(12 + family_index, static_cast<std::uint64_t>(mix)),
        noise_seed(1000 * (12 + family_index) + static_cast<std::uint64_t>(mix)) {}
  // The next geometry and its measurements.
  Trial next() {
    const int epochs = 1 + drawn++ % family.max_epochs;
    Trial trial =
        random_geometry(rng, family.min_range, family.max_range, family.min_baseline, family.max_baseline, epochs);
    measure(trial, suite, TrialNoise(noise_seed, static_cast<std::uint64_t>(drawn)));
    return trial;
  }
  const Family& family;
  const SensorSuite& suite;
  testing::TestRandom rng;
  std::uint64_t noise_seed;
  int drawn = 0;
};

// The estimate after every epoch of `trial`, checked against the brute-force
// minimum of its own cost. When the estimator finds no fixed point, an
// independent search must not find one either: reweighting from the
// brute-force minimum (weights at the truth to start) either leaves the
// region or ends at a point that some other point beats under its own
// weights. Returns whether there is an estimate; counts the local solves
// from the UAVs that end in a higher minimum.
bool check_global_minimum(const EstimatorSetup& setup, const Trial& trial, const std::string& where,
                          int& trapped_local_solves) {
  const SearchRegion& region = setup.search_region;
  const int epochs = trial.epochs();
  MleEstimator estimator(setup, options_for(setup));
  EstimateResult result;
  for (int k = 0; k < epochs; ++k)
    result = estimator.add_epoch(trial.positions[static_cast<std::size_t>(k)], trial.velocities_at(k), trial.view(k));
  expect_well_formed(result);
  if (has_estimate(result.status)) {
    const ReferenceCost reference(setup, trial, epochs, result.estimate);
    const Minimum best = brute_force_minimum(reference, region);
    const double estimate_cost = reference.cost(result.estimate);
    // 1e-9 of the cost, or of its scale (half the residual count, the
    // expected cost at the truth) where the data fit exactly; or the
    // brute-force minimum itself, to within what the reweighting resolves
    // (SPEC §5: 1e-6 of the range). TDOA's cost is so steep across its
    // valley that a fraction of a millimetre there is more than 1e-9 of it.
    // Incremental mode stands in for the exact estimate to within SPEC §18's
    // 1e-3 · sqrt(trace CRLB), here that of the epochs at the estimate.
    double resolution = MleOptions{}.reweighting_tolerance * mean_range(result.estimate, trial.positions.back());
    if (setup.mode == EstimatorMode::incremental) {
      Mat2 fim = Mat2::Zero();
      for (int k = 0; k < epochs; ++k)
        fim += epoch_fim(result.estimate, trial.positions[static_cast<std::size_t>(k)], trial.velocities_at(k),
                         setup.sensors);
      resolution += 1e-3 * std::sqrt(crlb_from_fim(fim).trace());
    }
    const double distance = (result.estimate - best.point).norm();
    EXPECT_TRUE(estimate_cost <= best.cost + 1e-9 * std::max(best.cost, 0.5 * reference.NumResiduals()) ||
                distance <= resolution)
        << where << ": estimate " << result.estimate.transpose() << " (cost " << estimate_cost
        << "), brute-force minimum " << best.point.transpose() << " (cost " << best.cost << ", " << distance
        << " m away), truth " << trial.emitter.transpose();
    // What a local solve started by the UAVs would have given.
    for (const Vec2& uav : trial.positions.back()) {
      const Vec2 local = reference.polish(uav + Vec2(50.0, 50.0));
      if (in_region(local, region) && reference.cost(local) > estimate_cost * (1.0 + 1e-6) + 1e-6)
        ++trapped_local_solves;
    }
    return true;
  }
  EXPECT_EQ(result.status, EstimatorStatus::solver_failure) << where << ": " << to_string(result.status);
  Vec2 point = brute_force_minimum(ReferenceCost(setup, trial, epochs, trial.emitter), region).point;
  for (int pass = 0; pass < 20 && in_region(point, region); ++pass) {
    const Vec2 next = ReferenceCost(setup, trial, epochs, point).polish(point);
    const bool fixed = (next - point).norm() < 1e-6 * mean_range(next, trial.positions.back());
    point = next;
    if (fixed) break;
  }
  if (!in_region(point, region)) return false;
  const ReferenceCost at_fixed_point(setup, trial, epochs, point);
  const Minimum best = brute_force_minimum(at_fixed_point, region);
  EXPECT_LT(best.cost, at_fixed_point.cost(point) * (1.0 - 1e-9))
      << where << ": no estimate, but " << point.transpose()
      << " is a fixed point and the global minimum of its cost; truth " << trial.emitter.transpose();
  return false;
}

// Part I's mixes keep their 8 geometries per family; SPEC §13's take 20,
// enough to meet TDOA's two crossings of its first epoch (geometries 10 and
// 17 of the TDOA mix's far family ended at the wrong one, warm-started from
// it, when the estimator took such an estimate for well conditioned).
TEST_P(EveryMix, EstimateIsTheGlobalMinimum) {
  const bool part_one = mix() == Mix::aoa || mix() == Mix::scan || mix() == Mix::hybrid;
  const int geometries = part_one ? 8 : 20;
  const EstimatorSetup setup = EveryMix::setup();
  int without_estimate = 0, trapped_local_solves = 0;
  for (std::size_t f = 0; f < kFamilies.size(); ++f) {
    FamilyGeometries family(f, mix(), setup.sensors);
    for (int geometry = 0; geometry < geometries; ++geometry) {
      const Trial trial = family.next();
      const std::string where = "family " + std::to_string(f) + ", geometry " + std::to_string(geometry) + ", " +
                                std::to_string(trial.epochs()) + " epochs";
      if (!check_global_minimum(setup, trial, where, trapped_local_solves)) ++without_estimate;
    }
  }
  EXPECT_LT(without_estimate, geometries);
  // Otherwise these geometries would not tell a global estimator from a local one.
  if (mix() == Mix::hybrid) {
    EXPECT_GT(trapped_local_solves, 0);
  }
}

// Geometry 51 of the AOA+FDOA mix's far family: a long, flat valley (the
// estimate's relative uncertainty is 0.5) in which every polish of the fixed
// point under its own weights stops a centimetre further along, at a cost
// lower by ~1e-8. The global search once took each such copy for a better
// minimum, ran out of rounds and reported no estimate although the fixed
// point is the global minimum of its cost.
TEST(MleEstimator, AFixedPointInAFlatValleyIsNotBeatenByItsOwnCopies) {
  const EstimatorSetup setup = setup_for(Mix::aoa_fdoa);
  FamilyGeometries family(0, Mix::aoa_fdoa, setup.sensors);
  for (int geometry = 0; geometry < 51; ++geometry) family.next();
  const Trial trial = family.next();
  ASSERT_EQ(trial.epochs(), 4);
  int trapped_local_solves = 0;
  EXPECT_TRUE(check_global_minimum(setup, trial, "far family, geometry 51", trapped_local_solves));
}

// UAVs fixed on a circle about the emitter: after many epochs the MLE is
// efficient, so its MSE over independent trials estimates trace CRLB (SPEC §4,
// core crlb_from_fim of the summed epoch FIMs at the truth). The bound is 4
// standard errors of the sample MSE.
TEST_P(EveryMix, MseMatchesCrlbOnAFixedCircle) {
  constexpr int kTrials = 1000;
  constexpr int kEpochs = 20;
  const Vec2 emitter(2000.0, -1000.0);
  // FDOA sees the UAVs circling the emitter counter-clockwise at 30 m/s:
  // their velocities are tangential, where the Doppler shift varies fastest
  // with the emitter's position.
  std::vector<Vec2> circle, velocities;
  for (const double degrees : {10.0, 140.0, 250.0}) {
    const Vec2 radial(std::cos(deg_to_rad(degrees)), std::sin(deg_to_rad(degrees)));
    circle.push_back(emitter + 20e3 * radial);
    velocities.push_back(30.0 * Vec2(-radial.y(), radial.x()));
  }
  const EstimatorSetup setup = EveryMix::setup((circle[0] + circle[1] + circle[2]) / 3.0);
  const Mat2 crlb = crlb_from_fim(kEpochs * epoch_fim(emitter, circle, velocities, setup.sensors));
  const MeasurementSimulator simulator(setup.sensors);
  std::vector<double> measured(simulator.epoch_size());
  MleEstimator estimator(setup, options_for(setup));
  std::vector<double> squared_errors;
  for (int n = 0; n < kTrials; ++n) {
    const TrialNoise noise(13, static_cast<std::uint64_t>(n));
    estimator.reset();
    EstimateResult result;
    for (int k = 0; k < kEpochs; ++k) {
      simulator.draw(emitter, circle, velocities, noise.epoch(0, k), measured);
      result = estimator.add_epoch(circle, velocities, EpochMeasurementsView(measured, 3, setup.sensors.num_slots()));
    }
    ASSERT_EQ(result.status, EstimatorStatus::converged) << "trial " << n;
    squared_errors.push_back((result.estimate - emitter).squaredNorm());
  }
  const double mse = std::accumulate(squared_errors.begin(), squared_errors.end(), 0.0) / kTrials;
  double variance = 0.0;
  for (const double e : squared_errors) variance += (e - mse) * (e - mse);
  const double standard_error = std::sqrt(variance / (kTrials - 1) / kTrials);
  EXPECT_NEAR(mse, crlb.trace(), 4.0 * standard_error)
      << "MSE " << mse << " m², trace CRLB " << crlb.trace() << " m², standard error " << standard_error;
}

// Once the estimate is well conditioned every epoch warm-starts, reweights
// to its fixed point and allocates nothing.
TEST_P(EveryMix, SteadyStateWarmStartsWithoutAllocating) {
  const Vec2 emitter(5000.0, 3000.0);
  const EstimatorSetup setup = EveryMix::setup();
  const MeasurementSimulator simulator(setup.sensors);
  std::vector<double> measured(simulator.epoch_size());
  std::vector<Vec2> positions(3), velocities(3);
  const TrialNoise noise(14, 0);
  MleEstimator estimator(setup, options_for(setup));
  int warm_epochs = 0;
  for (int k = 0; k < 200; ++k) {
    for (std::size_t i = 0; i < 3; ++i) {
      const double angle = kTwoPi * static_cast<double>(i) / 3.0 + 0.01 * k;
      positions[i] = emitter + 25e3 * Vec2(std::cos(angle), std::sin(angle));
      velocities[i] = 30.0 * Vec2(-std::sin(angle), std::cos(angle));  // circling, 250 m per epoch
    }
    simulator.draw(emitter, positions, velocities, noise.epoch(0, k), measured);
    const long before = g_allocations.load();
    const EstimateResult result =
        estimator.add_epoch(positions, velocities, EpochMeasurementsView(measured, 3, setup.sensors.num_slots()));
    const long allocations = g_allocations.load() - before;
    ASSERT_EQ(result.status, EstimatorStatus::converged) << "epoch " << k;
    if (k >= 10) {
      EXPECT_FALSE(estimator.last_summary().global_search) << "epoch " << k;
      EXPECT_LE(estimator.last_summary().reweighting_passes, 3) << "epoch " << k;
      EXPECT_EQ(allocations, 0) << "epoch " << k;
      ++warm_epochs;
    }
  }
  EXPECT_EQ(warm_epochs, 190);
}

// SPEC §5's warning, shown: with σ ∝ d inside the cost (weights varying with
// the parameter) the cost falls without bound as the estimate runs away from
// the UAVs, and a solver started at the reweighted MLE follows it out of the
// region; the reweighted estimate stays put.
struct RangeWeightedBearing {
  Vec2 uav;
  double measured;
  RangeNoiseConfig noise;
  template <typename T>
  bool operator()(const T* parameters, T* residual) const {
    const Vec2T<T> p(parameters[0], parameters[1]);
    const Vec2T<T> r = uav.cast<T>();
    residual[0] = wrap_angle<T>(T(measured) - aoa_bearing<T>(p, r)) / noise_sigma<T>(noise, (p - r).norm());
    return true;
  }
};

TEST(MleEstimator, ParameterDependentWeightsRunAwayReweightingDoesNot) {
  const EstimatorSetup setup = setup_for(Mix::aoa);
  // A 1.5 km team 56 km out: so long and thin an error ellipse that some
  // noise draws put the estimate outside the search region (solver_failure,
  // SPEC §5). The first of ten draws that converges is the test's.
  Trial trial;
  EstimateResult result;
  Mat2 fim = Mat2::Zero();
  int converged = 0;
  for (std::uint64_t draw = 0; draw < 10; ++draw) {
    Trial candidate;
    candidate.emitter = Vec2(52e3, 21e3);
    for (int k = 0; k < 4; ++k)
      candidate.positions.push_back({Vec2(0, 300.0 * k), Vec2(1500, -800), Vec2(-700, 1400 + 200.0 * k)});
    measure(candidate, setup.sensors, TrialNoise(15, draw));
    MleEstimator estimator(setup);
    EstimateResult last;
    for (int k = 0; k < candidate.epochs(); ++k) {
      last = estimator.add_epoch(candidate.positions[static_cast<std::size_t>(k)], {}, candidate.view(k));
    }
    if (last.status != EstimatorStatus::converged) continue;
    if (converged++ > 0) continue;
    trial = candidate;
    result = last;
    for (int k = 0; k < trial.epochs(); ++k) {
      fim += epoch_fim(trial.emitter, trial.positions[static_cast<std::size_t>(k)], {}, setup.sensors);
    }
  }
  ASSERT_GE(converged, 8);
  EXPECT_LT((result.estimate - trial.emitter).norm(), 4.0 * std::sqrt(crlb_from_fim(fim).trace()));

  ceres::Problem problem;
  Eigen::Vector2d p = result.estimate;
  for (int k = 0; k < trial.epochs(); ++k) {
    for (int i = 0; i < 3; ++i) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RangeWeightedBearing, 1, 2>(new RangeWeightedBearing{
                                   trial.positions[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)],
                                   trial.view(k).value(0, i, setup.sensors.slot_of(SensorKind::aoa)),
                                   setup.sensors.parameters().of(SensorKind::aoa)}),
                               nullptr, p.data());
    }
  }
  const auto cost_at = [&](const Vec2& point) {
    const Eigen::Vector2d saved = p;
    p = point;
    double cost = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions{}, &cost, nullptr, nullptr, nullptr);
    p = saved;
    return cost;
  };
  // Along the estimated bearing the cost keeps falling towards zero.
  const Vec2 centroid = (trial.positions.back()[0] + trial.positions.back()[1] + trial.positions.back()[2]) / 3.0;
  const Vec2 direction = (result.estimate - centroid).normalized();
  const double estimate_range = (result.estimate - centroid).norm();
  double previous = cost_at(result.estimate);
  for (const double factor : {2.0, 4.0, 8.0, 16.0, 64.0}) {
    const double cost = cost_at(centroid + factor * estimate_range * direction);
    EXPECT_LT(cost, previous) << "at " << factor << " times the range";
    previous = cost;
  }
  EXPECT_LT(previous, 0.2 * cost_at(result.estimate));

  ceres::Solver::Options options;
  options.max_num_iterations = 200;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const SearchRegion& region = setup.search_region;
  const bool inside = p.x() >= region.xmin && p.x() <= region.xmax && p.y() >= region.ymin && p.y() <= region.ymax;
  EXPECT_FALSE(inside) << "the parameter-dependent solve stopped at " << p.transpose() << " (" << summary.BriefReport()
                       << ")";
  EXPECT_GT((p - trial.emitter).norm(), 3.0 * (trial.emitter - centroid).norm());
}

// ---------------------------------------------------------------------------
// Robustness: statuses, never exceptions or non-finite estimates.

TEST(MleEstimator, OneAoaUavFirstEpochIsInsufficientThenMotionLocalizes) {
  const std::vector<SensorSet> layout{sensors(true, false)};
  const EstimatorSetup setup{.sensors = SensorSuite(layout, paper_noise(), 1),
                             .search_region = box_around(Vec2::Zero(), 200e3)};
  Trial trial;
  trial.emitter = Vec2(40e3, 30e3);
  trial.positions = {{Vec2(0, 0)}, {Vec2(0, 900)}, {Vec2(0, 1800)}};
  measure(trial, noiseless(layout), TrialNoise(16, 0));
  MleEstimator estimator(setup);
  const EstimateResult first = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
  expect_well_formed(first);
  EXPECT_EQ(first.status, EstimatorStatus::insufficient_data);
  EXPECT_EQ(first.iterations, 0);
  // Two bearings from two positions cross at the emitter.
  const EstimateResult second = estimator.add_epoch(trial.positions[1], {}, trial.view(1));
  expect_well_formed(second);
  ASSERT_EQ(second.status, EstimatorStatus::converged);
  EXPECT_LT((second.estimate - trial.emitter).norm(), 1e-6 * trial.emitter.norm());
}

TEST(MleEstimator, CollinearBearingsAreSingular) {
  const EstimatorSetup setup = setup_for(Mix::aoa);
  Trial trial;
  trial.emitter = Vec2(60e3, 0.0);
  trial.positions = {{Vec2(-2000, 0), Vec2(0, 0), Vec2(3000, 0)}};
  measure(trial, noiseless(setup.sensors.layout()), TrialNoise(17, 0));
  MleEstimator estimator(setup);
  const EstimateResult result = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
  expect_consistent(result, estimator.last_summary());
  EXPECT_EQ(result.status, EstimatorStatus::singular_geometry) << to_string(result.status);
  EXPECT_EQ(estimator.last_summary().termination, EstimatorTermination::singular_information);
  EXPECT_FALSE(estimator.last_summary().on_region_edge);
}

// The emitter 85 km out, the region a 40 km box about the UAVs: every
// reweighting follows the bearings out of it. No solution, and nothing on
// the edge either; a region that holds no grid point has no seed at all.
TEST(MleEstimator, EmitterOutsideTheRegionIsASolverFailure) {
  EstimatorSetup setup = setup_for(Mix::hybrid);
  setup.search_region = box_around(Vec2::Zero(), 20e3);
  Trial trial;
  trial.emitter = Vec2(80e3, 30e3);
  trial.positions = {{Vec2(-2000, 0), Vec2(1000, 1500), Vec2(2000, -1000)}};
  measure(trial, noiseless(setup.sensors.layout()), TrialNoise(18, 0));
  for (const SearchRegion& region : {setup.search_region, box_around(Vec2(100e3, 100e3), 5.0)}) {
    setup.search_region = region;
    MleEstimator estimator(setup);
    const EstimateResult result = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
    const MleSummary& summary = estimator.last_summary();
    expect_consistent(result, summary);
    EXPECT_EQ(result.status, EstimatorStatus::solver_failure) << to_string(result.status);
    EXPECT_EQ(summary.termination, EstimatorTermination::no_fixed_point_in_region) << to_string(summary.termination);
    EXPECT_FALSE(summary.on_region_edge);
    EXPECT_TRUE(summary.global_search);
  }
}

TEST(MleEstimator, MalformedEpochIsRejectedAndLaterEpochsStillWork) {
  const EstimatorSetup setup = setup_for(Mix::hybrid);
  Trial trial;
  trial.emitter = Vec2(20e3, 25e3);
  trial.positions = {{Vec2(-2000, 0), Vec2(1000, 1500), Vec2(2000, -1000)}};
  measure(trial, noiseless(setup.sensors.layout()), TrialNoise(19, 0));
  MleEstimator estimator(setup);

  std::vector<double> nan_measurement = trial.measurements[0];
  nan_measurement[2] = std::numeric_limits<double>::quiet_NaN();  // UAV 1's AOA
  EXPECT_EQ(estimator.add_epoch(trial.positions[0], {}, EpochMeasurementsView(nan_measurement, 3, trial.slots)).status,
            EstimatorStatus::invalid_input);
  std::vector<Vec2> nan_position = trial.positions[0];
  nan_position[1].x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(estimator.add_epoch(nan_position, {}, trial.view(0)).status, EstimatorStatus::invalid_input);
  const std::vector<Vec2> too_few(trial.positions[0].begin(), trial.positions[0].begin() + 2);
  EXPECT_EQ(estimator.add_epoch(too_few, {}, trial.view(0)).status, EstimatorStatus::invalid_input);
  const std::span<const double> short_data(trial.measurements[0].data(), 4);
  EXPECT_EQ(estimator.add_epoch(trial.positions[0], {}, EpochMeasurementsView(short_data, 2, trial.slots)).status,
            EstimatorStatus::invalid_input);
  EXPECT_EQ(estimator.last_summary().termination, EstimatorTermination::invalid_input);
  EXPECT_EQ(estimator.last_summary().residuals, 0);

  EXPECT_EQ(estimator.cost().num_epochs(), 0);

  const EstimateResult result = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
  expect_well_formed(result);
  ASSERT_EQ(result.status, EstimatorStatus::converged);
  EXPECT_EQ(estimator.cost().num_epochs(), 1);
  EXPECT_LT((result.estimate - trial.emitter).norm(), 1e-6 * trial.emitter.norm());
}

// Benchmarks snapshot an estimator by copying it; the mission resets it per
// phase. Both must leave no trace of what came before.
TEST(MleEstimator, CopiesAndResetsAreExact) {
  const EstimatorSetup setup = setup_for(Mix::hybrid);
  testing::TestRandom rng(20, 0);
  Trial first = random_geometry(rng, 20e3, 60e3, 3e3, 10e3, 12);
  Trial second = random_geometry(rng, 20e3, 60e3, 3e3, 10e3, 12);
  measure(first, setup.sensors, TrialNoise(20, 0));
  measure(second, setup.sensors, TrialNoise(20, 1));
  const auto same = [](const EstimateResult& a, const EstimateResult& b) {
    return a.status == b.status && a.iterations == b.iterations && a.estimate == b.estimate &&
           a.final_cost == b.final_cost;
  };

  MleEstimator estimator(setup);
  for (int k = 0; k < 8; ++k) estimator.add_epoch(first.positions[static_cast<std::size_t>(k)], {}, first.view(k));
  MleEstimator copy = estimator;
  for (int k = 8; k < 12; ++k) {
    const EstimateResult a = estimator.add_epoch(first.positions[static_cast<std::size_t>(k)], {}, first.view(k));
    const EstimateResult b = copy.add_epoch(first.positions[static_cast<std::size_t>(k)], {}, first.view(k));
    EXPECT_TRUE(same(a, b)) << "epoch " << k;
  }

  MleEstimator fresh(setup);
  estimator.reset();
  for (int k = 0; k < 12; ++k) {
    const EstimateResult a = estimator.add_epoch(second.positions[static_cast<std::size_t>(k)], {}, second.view(k));
    const EstimateResult b = fresh.add_epoch(second.positions[static_cast<std::size_t>(k)], {}, second.view(k));
    EXPECT_TRUE(same(a, b)) << "epoch " << k;
  }
}

TEST(MleEstimator, RejectsInvalidSetupAndOptions) {
  EXPECT_THROW(MleEstimator(EstimatorSetup{}), std::invalid_argument);
  EstimatorSetup bad_region = setup_for(Mix::aoa);
  bad_region.search_region.xmax = bad_region.search_region.xmin;
  EXPECT_THROW(MleEstimator{bad_region}, std::invalid_argument);
  EstimatorSetup bad_noise = setup_for(Mix::scan);
  SensorParameters exact_scan = paper_noise();
  exact_scan.of(SensorKind::scan).sigma_ref = 0.0;
  bad_noise.sensors = SensorSuite(layout_of(Mix::scan), exact_scan, 1);
  EXPECT_THROW(MleEstimator{bad_noise}, std::invalid_argument);

  std::string error;
  EXPECT_TRUE(MleOptions{}.is_valid(&error)) << error;
  EXPECT_FALSE((MleOptions{.reweighting_tolerance = 0.0}).is_valid(&error));
  EXPECT_FALSE((MleOptions{.max_reweighting_passes = 0}).is_valid(&error));
  EXPECT_FALSE((MleOptions{.step_tolerance = 1e-5}).is_valid(&error));
  EXPECT_FALSE((MleOptions{.grid_bearings = 2}).is_valid(&error));
  EXPECT_FALSE((MleOptions{.grid_seeds = 0}).is_valid(&error));
  EXPECT_FALSE(error.empty());
  EXPECT_THROW(MleEstimator(setup_for(Mix::aoa), MleOptions{.grid_ranges = 1}), std::invalid_argument);
}

}  // namespace
}  // namespace uavgeo::estimator_tests
