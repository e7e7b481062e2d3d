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
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "support/test_random.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/estimators/square_root_problem.hpp"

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
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
#pragma GCC diagnostic pop

namespace uavgeo {
namespace {

// Part I's mixes (SPEC §3) and SPEC §13's: TDOA alone, AOA with FDOA, and
// every kind on every UAV.
enum class Mix { aoa, scan, hybrid, tdoa, aoa_fdoa, all_four };

std::string name_of(Mix mix) {
  switch (mix) {
    case Mix::aoa:
      return "aoa";
    case Mix::scan:
      return "scan";
    case Mix::hybrid:
      return "hybrid";
    case Mix::tdoa:
      return "tdoa";
    case Mix::aoa_fdoa:
      return "aoa_fdoa";
    case Mix::all_four:
      return "all_four";
  }
  return "";
}

// One UAV's sensors, AOA and/or scan.
SensorSet sensors(bool aoa, bool scan) {
  SensorSet set;
  if (aoa) set.add(SensorKind::aoa);
  if (scan) set.add(SensorKind::scan);
  return set;
}

// The sensors every UAV of a mix carries.
SensorSet kinds_of(Mix mix) {
  switch (mix) {
    case Mix::aoa:
      return sensors(true, false);
    case Mix::scan:
      return sensors(false, true);
    case Mix::hybrid:
      return sensors(true, true);
    case Mix::tdoa:
      return SensorSet{SensorKind::tdoa};
    case Mix::aoa_fdoa:
      return SensorSet{SensorKind::aoa, SensorKind::fdoa};
    case Mix::all_four:
      break;
  }
  return SensorSet{SensorKind::aoa, SensorKind::scan, SensorKind::tdoa, SensorKind::fdoa};
}

std::vector<SensorSet> layout_of(Mix mix, int uavs = 3) {
  return std::vector<SensorSet>(static_cast<std::size_t>(uavs), kinds_of(mix));
}

// The paper's sensors (section 8): AOA 2.5° and TOI 10 ms at 50 km, ω = π;
// TDOA and FDOA at SPEC §13's defaults (20 ns and 1 Hz at 50 km, f₀ = 1 GHz).
SensorParameters paper_noise() {
  SensorParameters parameters;
  parameters.of(SensorKind::aoa) = {.sigma_ref = deg_to_rad(2.5)};
  parameters.of(SensorKind::scan) = {.sigma_ref = 0.010};
  parameters.omega = kPi;
  parameters.beam_sign = 1.0;
  return parameters;
}

// Exact measurements: the simulator with zero noise, of every kind.
SensorSuite noiseless(std::vector<SensorSet> layout) {
  SensorParameters parameters = paper_noise();
  for (const SensorKind kind : kSensorKinds) parameters.of(kind).sigma_ref = 0.0;
  return SensorSuite(std::move(layout), parameters, 1);
}

SearchRegion box_around(const Vec2& centre, double half_width) {
  return {.xmin = centre.x() - half_width,
          .xmax = centre.x() + half_width,
          .ymin = centre.y() - half_width,
          .ymax = centre.y() + half_width};
}

// UAV positions (and velocities, which FDOA reads) of every epoch and what
// they measured, in `slots` slots.
struct Trial {
  Vec2 emitter = Vec2::Zero();
  std::vector<std::vector<Vec2>> positions;
  std::vector<std::vector<Vec2>> velocities;  // [epoch][uav], or empty where no sensor reads them
  std::vector<std::vector<double>> measurements;
  int slots = 0;
  int epochs() const { return static_cast<int>(positions.size()); }
  std::span<const Vec2> velocities_at(int epoch) const {
    if (velocities.empty()) return {};
    return velocities[static_cast<std::size_t>(epoch)];
  }
  EpochMeasurementsView view(int epoch) const {
    return {measurements[static_cast<std::size_t>(epoch)], static_cast<int>(positions.front().size()), slots};
  }
};

// Draws every epoch's measurements, with the trial's velocities (empty where
// no sensor reads them).
void measure(Trial& trial, const SensorSuite& suite, const TrialNoise& noise) {
  const MeasurementSimulator simulator(suite);
  trial.slots = suite.num_slots();
  trial.measurements.clear();
  for (int k = 0; k < trial.epochs(); ++k) {
    trial.measurements.emplace_back(simulator.epoch_size());
    simulator.draw(trial.emitter, trial.positions[static_cast<std::size_t>(k)], trial.velocities_at(k),
                   noise.epoch(0, k), trial.measurements.back());
  }
}

// Three UAVs within `baseline` of each other about the origin, each flying
// 900 m per epoch (30 m/s, 30 s per epoch) on its own random heading; the
// emitter `range` away on a random bearing. The velocities take no draws, so
// the geometries are those of the mixes without FDOA.
Trial random_geometry(testing::TestRandom& rng, double min_range, double max_range, double min_baseline, double max_baseline,
                      int epochs) {
  const auto between = [&](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
  const auto unit = [](double angle) { return Vec2(std::cos(angle), std::sin(angle)); };
  Trial trial;
  const double baseline = between(min_baseline, max_baseline);
  std::vector<Vec2> positions, headings;
  for (int i = 0; i < 3; ++i) {
    positions.push_back(0.5 * baseline * unit(kTwoPi * (i / 3.0) + between(-0.5, 0.5)));
    headings.push_back(unit(between(-kPi, kPi)));
  }
  trial.emitter = between(min_range, max_range) * unit(between(-kPi, kPi));
  std::vector<Vec2> velocities;
  for (const Vec2& heading : headings) velocities.push_back(30.0 * heading);
  for (int k = 0; k < epochs; ++k) {
    trial.positions.push_back(positions);
    trial.velocities.push_back(velocities);
    for (int i = 0; i < 3; ++i) positions[static_cast<std::size_t>(i)] += 900.0 * headings[static_cast<std::size_t>(i)];
  }
  return trial;
}

bool in_region(const Vec2& point, const SearchRegion& region) {
  return point.x() >= region.xmin && point.x() <= region.xmax && point.y() >= region.ymin && point.y() <= region.ymax;
}

double mean_range(const Vec2& point, const std::vector<Vec2>& uavs) {
  double sum = 0.0;
  for (const Vec2& uav : uavs) sum += (point - uav).norm();
  return sum / static_cast<double>(uavs.size());
}

// Everything an estimate must satisfy whatever its status.
void expect_well_formed(const EstimateResult& result) {
  EXPECT_GE(result.iterations, 0);
  if (has_estimate(result.status)) {
    EXPECT_TRUE(result.estimate.allFinite());
    EXPECT_TRUE(std::isfinite(result.final_cost));
  } else {
    EXPECT_TRUE(result.estimate.array().isNaN().all());
  }
}

// The cost of SPEC §5 and §13 written out from the models, independently of
// EmitterCost: every σ from core noise_sigma at `weight_point`; AOA residuals
// wrapped and divided by σ; for each difference kind (scan, TDOA, FDOA) the
// M−1 differences against the first UAV of that kind, predicted from the
// models' value<T> (angle differences wrapped), whitened by the Cholesky
// factor of κ² times core difference_covariance, κ the model's noise_scale
// (ω for scan). The velocities are those of the trial (zero without any).
// Templated for ceres::TinySolverAutoDiffFunction.
class ReferenceCost {
 public:
  ReferenceCost(const EstimatorSetup& setup, const Trial& trial, int epochs, const Vec2& weight_point) : setup_(setup) {
    const std::vector<SensorSet>& layout = setup.sensors.layout();
    const SensorParameters& parameters = setup.sensors.parameters();
    const std::size_t uavs = layout.size();
    const auto aoa_uavs = static_cast<int>(
        std::count_if(layout.begin(), layout.end(), [](const SensorSet& s) { return s.has(SensorKind::aoa); }));
    for (int e = 0; e < epochs; ++e) {
      Epoch epoch;
      epoch.uavs = trial.positions[static_cast<std::size_t>(e)];
      const std::span<const Vec2> velocities = trial.velocities_at(e);
      epoch.velocities.assign(uavs, Vec2::Zero());
      std::copy(velocities.begin(), velocities.end(), epoch.velocities.begin());
      for (std::size_t i = 0; i < uavs; ++i)
        epoch.aoa_sigma.push_back(noise_sigma(parameters.of(SensorKind::aoa), (weight_point - epoch.uavs[i]).norm()));
      int rows = aoa_uavs;
      for_each_model([&](auto model) {
        using Model = decltype(model);
        if constexpr (info(Model::kKind).difference) {
          Group group{.kind = Model::kKind,
                      .angle = Model::kAngle,
                      .slot = setup.sensors.slot_of(Model::kKind),
                      .uavs = {},
                      .whitening = {}};
          std::vector<double> sigmas;
          for (std::size_t i = 0; i < uavs; ++i) {
            if (!layout[i].has(Model::kKind)) continue;
            group.uavs.push_back(i);
            sigmas.push_back(noise_sigma(parameters.of(Model::kKind), (weight_point - epoch.uavs[i]).norm()));
          }
          if (group.uavs.size() < 2) return;  // one UAV of a difference kind measures nothing
          const double scale = Model::noise_scale(parameters);
          const Eigen::MatrixXd covariance = scale * scale * difference_covariance(sigmas);
          group.whitening =
              covariance.llt().matrixL().solve(Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols()));
          rows += static_cast<int>(group.whitening.rows());
          epoch.groups.push_back(std::move(group));
        }
      });
      epoch.measured = trial.measurements[static_cast<std::size_t>(e)];
      residuals_ += setup.sensors.repeats() * rows;
      epochs_.push_back(std::move(epoch));
    }
  }

  int NumResiduals() const { return residuals_; }

  // In EmitterCost::residuals' order: epoch, repeat, AOA UAVs, then each
  // difference kind's differences in list order.
  template <typename T>
  bool operator()(const T* parameters, T* residuals) const {
    const Vec2T<T> p(parameters[0], parameters[1]);
    const SensorSuite& suite = setup_.sensors;
    const SensorParameters& sensor_parameters = suite.parameters();
    const int aoa = suite.slot_of(SensorKind::aoa);
    int row = 0;
    for (const Epoch& epoch : epochs_) {
      const EpochMeasurementsView view(epoch.measured, static_cast<int>(epoch.uavs.size()), suite.num_slots());
      // h_i(p) of `kind`'s model at UAV i.
      const auto value = [&](SensorKind kind, std::size_t i) {
        return visit_model(kind, [&](auto model) {
          return decltype(model)::template value<T>(p, epoch.uavs[i].cast<T>(), epoch.velocities[i],
                                                    sensor_parameters);
        });
      };
      for (int repeat = 0; repeat < suite.repeats(); ++repeat) {
        for (std::size_t i = 0; i < epoch.uavs.size(); ++i) {
          if (!suite.layout()[i].has(SensorKind::aoa)) continue;
          residuals[row++] = wrap_angle<T>(T(view.value(repeat, static_cast<int>(i), aoa)) -
                                           value(SensorKind::aoa, i)) /
                             epoch.aoa_sigma[i];
        }
        for (const Group& group : epoch.groups) {
          const auto differences = static_cast<std::size_t>(group.whitening.rows());
          const std::size_t first = group.uavs.front();
          const double measured_first = view.value(repeat, static_cast<int>(first), group.slot);
          const T predicted_first = value(group.kind, first);
          std::array<T, 16> u;
          for (std::size_t j = 0; j < differences; ++j) {
            const std::size_t i = group.uavs[j + 1];
            const double measured = view.value(repeat, static_cast<int>(i), group.slot) - measured_first;
            const T predicted = value(group.kind, i) - predicted_first;
            u.at(j) = group.angle ? wrap_angle<T>(T(wrap_angle(measured)) - wrap_angle<T>(predicted))
                                  : T(measured) - predicted;
          }
          for (std::size_t j = 0; j < differences; ++j) {
            T whitened(0.0);
            for (std::size_t m = 0; m <= j; ++m)
              whitened += group.whitening(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(m)) * u[m];
            residuals[row++] = whitened;
          }
        }
      }
    }
    return true;
  }

  // B such that, with every bearing off by at most δ rad, the residual
  // vector moves by at most δ·B: an AOA residual by δ/σ_i, and an angle
  // difference kind's M−1 differences (of two bearings, each off by at most
  // 2δ) by ‖L⁻¹‖·2δ·√(M−1) once whitened.
  double bearing_sensitivity() const {
    double squared = 0.0;
    for (const Epoch& epoch : epochs_) {
      for (std::size_t i = 0; i < epoch.uavs.size(); ++i)
        if (setup_.sensors.layout()[i].has(SensorKind::aoa)) squared += 1.0 / (epoch.aoa_sigma[i] * epoch.aoa_sigma[i]);
      for (const Group& group : epoch.groups) {
        if (!group.angle) continue;
        const double gain = Eigen::JacobiSVD<Eigen::MatrixXd>(group.whitening).singularValues()(0);
        squared += gain * gain * 4.0 * static_cast<double>(group.whitening.rows());
      }
    }
    return std::sqrt(squared * setup_.sensors.repeats());
  }

  double cost(const Vec2& p) const {
    std::vector<double> r(static_cast<std::size_t>(residuals_));
    (*this)(p.data(), r.data());
    return 0.5 * std::inner_product(r.begin(), r.end(), r.begin(), 0.0);
  }

  // A local minimum of this cost from `start` (Levenberg–Marquardt, autodiff).
  Vec2 polish(const Vec2& start) const {
    using Function = ceres::TinySolverAutoDiffFunction<ReferenceCost, Eigen::Dynamic, 2>;
    Function function(*this);
    ceres::TinySolver<Function> solver;
    solver.options.max_num_iterations = 200;
    solver.options.function_tolerance = 1e-15;
    solver.options.gradient_tolerance = 0.0;
    solver.options.parameter_tolerance = 1e-12;
    Eigen::Vector2d x = start;
    solver.Solve(function, &x);
    return x;
  }

 private:
  // One difference kind's UAVs in one epoch; the first is the reference.
  struct Group {
    SensorKind kind;
    bool angle;
    int slot;
    std::vector<std::size_t> uavs;
    Eigen::MatrixXd whitening;  // L⁻¹
  };
  struct Epoch {
    std::vector<Vec2> uavs;
    std::vector<Vec2> velocities;
    std::vector<double> aoa_sigma;
    std::vector<Group> groups;
    std::vector<double> measured;
  };
  EstimatorSetup setup_;
  std::vector<Epoch> epochs_;
  int residuals_ = 0;
};

EstimatorSetup setup_for(Mix mix, const Vec2& centre = Vec2::Zero(), int repeats = 1) {
  return EstimatorSetup{.sensors = SensorSuite(layout_of(mix), paper_noise(), repeats),
                        .search_region = box_around(centre, 200e3)};
}

// ---------------------------------------------------------------------------
// The cost function.

// A hybrid setup with four scan UAVs at different ranges, two repeats and a
// clockwise beam: every branch of the residuals. With `every_kind`, TDOA and
// FDOA join on overlapping subsets of the UAVs (TDOA's reference UAV is not
// scan's), which fly.
struct CostFixture {
  EstimatorSetup setup;
  Trial trial;
  Vec2 weight_point{3000.0, -2000.0};

  explicit CostFixture(bool every_kind = false) {
    SensorParameters clockwise = paper_noise();
    clockwise.beam_sign = -1.0;
    std::vector<SensorSet> layout{sensors(true, true), sensors(false, true), sensors(true, false), sensors(true, true),
                                  sensors(false, true)};
    if (every_kind) {
      for (const std::size_t i : {1, 3, 4}) layout[i].add(SensorKind::tdoa);
      for (const std::size_t i : {0, 2, 3, 4}) layout[i].add(SensorKind::fdoa);
    }
    setup.sensors = SensorSuite(std::move(layout), clockwise, 2);
    setup.search_region = box_around(Vec2::Zero(), 200e3);
    trial.emitter = Vec2(4000.0, 1500.0);
    for (int k = 0; k < 3; ++k) {
      trial.positions.push_back({Vec2(-30e3, 20e3 + 900.0 * k), Vec2(25e3, 10e3), Vec2(5e3 + 500.0 * k, -40e3),
                                 Vec2(-12e3, -9e3), Vec2(60e3, 45e3)});
      if (every_kind) {
        trial.velocities.push_back({Vec2(0.0, 30.0), Vec2(-20.0, 22.0), Vec2(16.7, 0.0), Vec2(-25.0, -10.0 * k),
                                    Vec2(5.0, 29.0)});
      }
    }
    measure(trial, setup.sensors, TrialNoise(7, 0));
  }

  EmitterCost make_cost() const {
    EmitterCost cost(setup.sensors);
    for (int e = 0; e < trial.epochs(); ++e)
      cost.add_epoch(trial.positions[static_cast<std::size_t>(e)], trial.velocities_at(e), trial.view(e));
    cost.set_reference(weight_point);
    return cost;
  }
};

TEST(EmitterCost, ResidualsMatchCholeskyWhitenedReference) {
  const CostFixture fixture;
  EmitterCost cost = fixture.make_cost();
  const ReferenceCost reference(fixture.setup, fixture.trial, fixture.trial.epochs(), fixture.weight_point);
  ASSERT_EQ(cost.num_residuals(), reference.NumResiduals());
  for (const Vec2& p : {Vec2(4000.0, 1500.0), Vec2(-70e3, 80e3), Vec2(10.0, -30e3)}) {
    Eigen::VectorXd residuals;
    cost.residuals(p, residuals, nullptr);
    Eigen::VectorXd expected(reference.NumResiduals());
    reference(p.data(), expected.data());
    // Both wrap; only the sign of a residual at exactly ±π could differ.
    EXPECT_LT((residuals - expected).cwiseAbs().maxCoeff(), 1e-12) << "at " << p.transpose();
    EXPECT_NEAR(cost.cost(p), reference.cost(p), 1e-12 * reference.cost(p));
  }
}

// The same with TDOA and FDOA: ReferenceCost's general whitening is
// EmitterCost's for every kind.
TEST(EmitterCost, ResidualsMatchCholeskyWhitenedReferenceForEveryKind) {
  const CostFixture fixture(true);
  ASSERT_EQ(fixture.setup.sensors.num_slots(), 4);
  EmitterCost cost = fixture.make_cost();
  const ReferenceCost reference(fixture.setup, fixture.trial, fixture.trial.epochs(), fixture.weight_point);
  ASSERT_EQ(cost.num_residuals(), reference.NumResiduals());
  for (const Vec2& p : {Vec2(4000.0, 1500.0), Vec2(4010.0, 1490.0), Vec2(-70e3, 80e3), Vec2(10.0, -30e3)}) {
    Eigen::VectorXd residuals;
    cost.residuals(p, residuals, nullptr);
    Eigen::VectorXd expected(reference.NumResiduals());
    reference(p.data(), expected.data());
    // TDOA residuals at a wrong point are ~1e5; relative to their size.
    for (Eigen::Index r = 0; r < residuals.size(); ++r) {
      EXPECT_NEAR(residuals[r], expected[r], 1e-9 * std::max(1.0, std::abs(expected[r])))
          << "residual " << r << " at " << p.transpose();
    }
    EXPECT_NEAR(cost.cost(p), reference.cost(p), 1e-12 * reference.cost(p));
  }
}

TEST(EmitterCost, JacobianMatchesFiniteDifferences) {
  const CostFixture fixture;
  EmitterCost cost = fixture.make_cost();
  const Vec2 p(-8000.0, 12000.0);
  Eigen::VectorXd residuals, plus, minus;
  Eigen::Matrix<double, Eigen::Dynamic, 2> jacobian;
  cost.residuals(p, residuals, &jacobian);
  const double step = 1e-3;  // m; residuals vary on the scale of the ranges (>= 10 km)
  for (int axis = 0; axis < 2; ++axis) {
    const Vec2 offset = step * Vec2::Unit(axis);
    cost.residuals(p + offset, plus, nullptr);
    cost.residuals(p - offset, minus, nullptr);
    const Eigen::VectorXd numeric = (plus - minus) / (2.0 * step);
    for (Eigen::Index r = 0; r < residuals.size(); ++r) {
      EXPECT_NEAR(jacobian(r, axis), numeric[r], 1e-6 * std::max(1.0, std::abs(numeric[r])) + 1e-9)
          << "residual " << r << " axis " << axis;
    }
  }
}

TEST(EmitterCost, NormalEquationsAreThoseOfTheResiduals) {
  const CostFixture fixture;
  EmitterCost cost = fixture.make_cost();
  const Vec2 p(-8000.0, 12000.0);
  Eigen::VectorXd residuals;
  Eigen::Matrix<double, Eigen::Dynamic, 2> jacobian;
  cost.residuals(p, residuals, &jacobian);
  NormalEquations normal;
  ASSERT_TRUE(cost.evaluate(p, normal));
  const Mat2 jtj = jacobian.transpose() * jacobian;
  const Vec2 jtr = jacobian.transpose() * residuals;
  EXPECT_LT((normal.jtj - jtj).norm(), 1e-12 * jtj.norm());
  EXPECT_LT((normal.jtr - jtr).norm(), 1e-12 * jtr.norm());
  EXPECT_NEAR(normal.squared_norm, residuals.squaredNorm(), 1e-12 * residuals.squaredNorm());
}

// The Gauss–Newton matrix at the truth with weights at the truth is the
// cumulative FIM of SPEC §4 (core epoch_fim), which ties the whitening to the
// scan model independently of ReferenceCost.
TEST(EmitterCost, GaussNewtonMatrixAtTheTruthIsTheFim) {
  const CostFixture fixture;
  EmitterCost cost = fixture.make_cost();
  cost.set_reference(fixture.trial.emitter);
  NormalEquations normal;
  ASSERT_TRUE(cost.evaluate(fixture.trial.emitter, normal));
  Mat2 fim = Mat2::Zero();
  for (const auto& positions : fixture.trial.positions)
    fim += epoch_fim(fixture.trial.emitter, positions, {}, fixture.setup.sensors);
  EXPECT_LT((normal.jtj - fim).norm(), 1e-10 * fim.norm()) << normal.jtj << "\nvs\n" << fim;
}

TEST(EmitterCost, GaussNewtonMatrixAtTheTruthIsTheFimForEveryKind) {
  const CostFixture fixture(true);
  EmitterCost cost = fixture.make_cost();
  cost.set_reference(fixture.trial.emitter);
  NormalEquations normal;
  ASSERT_TRUE(cost.evaluate(fixture.trial.emitter, normal));
  Mat2 fim = Mat2::Zero();
  for (int e = 0; e < fixture.trial.epochs(); ++e)
    fim += epoch_fim(fixture.trial.emitter, fixture.trial.positions[static_cast<std::size_t>(e)],
                     fixture.trial.velocities_at(e), fixture.setup.sensors);
  EXPECT_LT((normal.jtj - fim).norm(), 1e-10 * fim.norm()) << normal.jtj << "\nvs\n" << fim;
}

// Evaluations reuse and incrementally turn the cached bearings; the result
// must equal a fresh evaluation, along a path of solver-like small steps and
// after big jumps.
TEST(EmitterCost, CachedBearingsGiveTheExactCost) {
  const CostFixture fixture;
  EmitterCost walked = fixture.make_cost();
  Vec2 p(-8000.0, 12000.0);
  for (int step = 0; step < 200; ++step) {
    p += Vec2(37.0 * std::sin(step), -23.0 * std::cos(0.7 * step));
    if (step % 50 == 49) p += Vec2(20e3, -15e3);  // a jump: bearings recomputed
    NormalEquations normal, fresh_normal;
    ASSERT_TRUE(walked.evaluate(p, normal));
    EmitterCost fresh = fixture.make_cost();
    ASSERT_TRUE(fresh.evaluate(p, fresh_normal));
    EXPECT_NEAR(normal.squared_norm, fresh_normal.squared_norm, 1e-12 * fresh_normal.squared_norm) << step;
    EXPECT_LT((normal.jtr - fresh_normal.jtr).norm(), 1e-10 * fresh_normal.jtr.norm()) << step;
    EXPECT_NEAR(walked.cost(p), 0.5 * fresh_normal.squared_norm, 1e-12 * fresh_normal.squared_norm) << step;
  }
}

// The warm start's first evaluation adds only the new epoch to the sums of
// the last pass at the same point; it must equal a whole pass to the bit, and
// new weights must end the shortcut.
TEST(EmitterCost, EvaluationAfterANewEpochEqualsAWholePassExactly) {
  const CostFixture fixture;
  const Vec2 p(-8000.0, 12000.0);
  EmitterCost grown(fixture.setup.sensors);
  NormalEquations normal, whole;
  for (int e = 0; e < fixture.trial.epochs(); ++e) {
    grown.add_epoch(fixture.trial.positions[static_cast<std::size_t>(e)], {}, fixture.trial.view(e));
    if (e == 0) grown.set_reference(fixture.weight_point);
    ASSERT_TRUE(grown.evaluate(p, normal));
    EmitterCost fresh(fixture.setup.sensors);
    for (int f = 0; f <= e; ++f)
      fresh.add_epoch(fixture.trial.positions[static_cast<std::size_t>(f)], {}, fixture.trial.view(f));
    fresh.set_reference(fixture.weight_point);
    ASSERT_TRUE(fresh.evaluate(p, whole));
    EXPECT_EQ(normal.squared_norm, whole.squared_norm) << "epochs " << e + 1;
    EXPECT_EQ(normal.jtr, whole.jtr) << "epochs " << e + 1;
    EXPECT_EQ(normal.jtj, whole.jtj) << "epochs " << e + 1;
  }
  const Vec2 other_weights(-20e3, 35e3);
  grown.set_reference(other_weights);
  EmitterCost fresh = fixture.make_cost();
  fresh.set_reference(other_weights);
  ASSERT_TRUE(grown.evaluate(p, normal));
  ASSERT_TRUE(fresh.evaluate(p, whole));
  EXPECT_EQ(normal.squared_norm, whole.squared_norm);
  EXPECT_EQ(normal.jtj, whole.jtj);
}

// SPEC §18: the summarized epochs enter as the Gauss–Newton quadratic of
// their residuals linearized where they were folded, ‖r₀ + J₀(p − q)‖², each
// fold at its own point q and with the weights of its time; the epochs kept
// exact are evaluated as ever, and dropping the summary restores the exact
// cost to the bit.
TEST(EmitterCost, SummaryIsTheGaussNewtonQuadraticOfTheFoldedEpochs) {
  for (const bool every_kind : {false, true}) {
    const CostFixture fixture(every_kind);
    const Vec2 first_fold(-8000.0, 12000.0), second_fold(-7990.0, 12015.0), p(-7900.0, 11950.0);
    // The reference: the linearized residuals of epoch 0 at first_fold and of
    // epoch 1 at second_fold, from one-epoch costs at the same weights.
    const auto linearized = [&](int epoch, const Vec2& at) {
      EmitterCost single(fixture.setup.sensors);
      single.add_epoch(fixture.trial.positions[static_cast<std::size_t>(epoch)], fixture.trial.velocities_at(epoch),
                       fixture.trial.view(epoch));
      single.set_reference(fixture.weight_point);
      Eigen::VectorXd r;
      Eigen::Matrix<double, Eigen::Dynamic, 2> j;
      single.residuals(at, r, &j);
      const Eigen::VectorXd at_p = r + j * (p - at);
      return NormalEquations{.jtj = j.transpose() * j, .jtr = j.transpose() * at_p, .squared_norm = at_p.squaredNorm()};
    };
    const NormalEquations zero = linearized(0, first_fold), one = linearized(1, second_fold);
    EmitterCost last(fixture.setup.sensors);
    last.add_epoch(fixture.trial.positions[2], fixture.trial.velocities_at(2), fixture.trial.view(2));
    const Vec2 later_weights(-20e3, 35e3);
    last.set_reference(later_weights);
    NormalEquations exact_part;
    ASSERT_TRUE(last.evaluate(p, exact_part));

    EmitterCost cost = fixture.make_cost();
    NormalEquations before;
    ASSERT_TRUE(cost.evaluate(p, before));
    ASSERT_TRUE(cost.summarize(1, first_fold));
    ASSERT_TRUE(cost.summarize(2, second_fold));
    EXPECT_EQ(cost.summarized_epochs(), 2);
    EXPECT_EQ(cost.summary_anchor(), first_fold);
    // New weights reach only the exact epoch.
    cost.set_reference(later_weights);
    NormalEquations normal;
    ASSERT_TRUE(cost.evaluate(p, normal));
    const Mat2 jtj = zero.jtj + one.jtj + exact_part.jtj;
    const Vec2 jtr = zero.jtr + one.jtr + exact_part.jtr;
    const double squared_norm = zero.squared_norm + one.squared_norm + exact_part.squared_norm;
    EXPECT_LT((normal.jtj - jtj).norm(), 1e-12 * jtj.norm()) << every_kind;
    EXPECT_LT((normal.jtr - jtr).norm(), 1e-9 * jtr.norm()) << every_kind;
    EXPECT_NEAR(normal.squared_norm, squared_norm, 1e-10 * squared_norm) << every_kind;
    EXPECT_NEAR(cost.cost(p), 0.5 * squared_norm, 1e-10 * squared_norm) << every_kind;

    cost.set_reference(fixture.weight_point);
    cost.drop_summary();
    EXPECT_EQ(cost.summarized_epochs(), 0);
    NormalEquations after;
    ASSERT_TRUE(cost.evaluate(p, after));
    EXPECT_EQ(after.squared_norm, before.squared_norm);
    EXPECT_EQ(after.jtr, before.jtr);
    EXPECT_EQ(after.jtj, before.jtj);
  }
}

// A relinearization folds every epoch again at a new point, turning the
// bearings of the previous one instead of taking their atan2: its summary
// must equal that of a cost folded there from scratch, also after folds of
// single epochs at other points and after exact passes over every epoch (a
// global search), which overwrite the bearings it would turn.
TEST(EmitterCost, RelinearizedSummaryEqualsAFoldFromScratch) {
  for (const bool every_kind : {false, true}) {
    CostFixture fixture(every_kind);
    fixture.trial.positions.resize(23, fixture.trial.positions.front());
    if (every_kind) fixture.trial.velocities.resize(23, fixture.trial.velocities.front());
    for (int k = 0; k < 23; ++k)
      for (Vec2& uav : fixture.trial.positions[static_cast<std::size_t>(k)]) uav += Vec2(400.0 * k, 150.0 * k);
    measure(fixture.trial, fixture.setup.sensors, TrialNoise(11, 2));
    const Vec2 first(-8000.0, 12000.0), second(-7993.0, 12009.0), third(-8004.5, 11996.0), p(-7950.0, 12040.0);
    const auto from_scratch = [&](int end, const Vec2& at) {
      EmitterCost fresh = fixture.make_cost();
      EXPECT_TRUE(fresh.summarize(end, at));
      NormalEquations normal;
      EXPECT_TRUE(fresh.evaluate(p, normal));
      return normal;
    };
    const auto expect_equal = [&](EmitterCost& cost, const NormalEquations& expected, const char* when) {
      NormalEquations normal;
      ASSERT_TRUE(cost.evaluate(p, normal));
      EXPECT_LT((normal.jtj - expected.jtj).norm(), 1e-13 * expected.jtj.norm()) << when << every_kind;
      EXPECT_LT((normal.jtr - expected.jtr).norm(), 1e-10 * expected.jtr.norm()) << when << every_kind;
      EXPECT_NEAR(normal.squared_norm, expected.squared_norm, 1e-12 * expected.squared_norm) << when << every_kind;
    };

    EmitterCost cost = fixture.make_cost();
    ASSERT_TRUE(cost.summarize(17, first));
    cost.drop_summary();
    ASSERT_TRUE(cost.summarize(17, second));  // turned from `first`
    expect_equal(cost, from_scratch(17, second), "refold ");

    // Single epochs folded at other points, then a refold at a third.
    ASSERT_TRUE(cost.summarize(18, first));
    ASSERT_TRUE(cost.summarize(19, third));
    cost.drop_summary();
    ASSERT_TRUE(cost.summarize(19, third));
    expect_equal(cost, from_scratch(19, third), "after single folds ");

    // An exact pass over every epoch at a far point leaves no bearing to turn.
    cost.drop_summary();
    NormalEquations far;
    ASSERT_TRUE(cost.evaluate(Vec2(30e3, -40e3), far));
    ASSERT_TRUE(cost.summarize(19, second));
    expect_equal(cost, from_scratch(19, second), "after an exact pass ");
  }
}

TEST(EmitterCost, UavPositionHasNoCost) {
  const CostFixture fixture;
  EmitterCost cost = fixture.make_cost();
  NormalEquations normal;
  EXPECT_FALSE(cost.evaluate(fixture.trial.positions[1][2], normal));
  EXPECT_EQ(cost.cost(fixture.trial.positions[1][2]), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(cost.evaluate(Vec2::Constant(std::numeric_limits<double>::quiet_NaN()), normal));
}

// The grid's batch is the cost of the sampled epochs alone (every third of
// eleven, ending on the latest, for at most four), scaled to all eleven: the
// reference cost of a trial made of those epochs only. Its bearings are taken
// once; a new reference reweighs them.
TEST(EmitterCost, BatchCostsAreTheScaledCostsOfTheSampledEpochs) {
  CostFixture fixture;
  fixture.trial.positions.resize(11, fixture.trial.positions.front());
  for (int k = 0; k < 11; ++k)
    for (Vec2& uav : fixture.trial.positions[static_cast<std::size_t>(k)]) uav += Vec2(700.0 * k, -300.0 * k);
  measure(fixture.trial, fixture.setup.sensors, TrialNoise(7, 1));
  EmitterCost cost = fixture.make_cost();
  Trial sampled = fixture.trial;
  sampled.positions.clear();
  sampled.measurements.clear();
  for (const int e : {1, 4, 7, 10}) {
    sampled.positions.push_back(fixture.trial.positions[static_cast<std::size_t>(e)]);
    sampled.measurements.push_back(fixture.trial.measurements[static_cast<std::size_t>(e)]);
  }
  // An odd count (the last SIMD lane is padding), far and near points, and
  // one on a sampled UAV.
  const std::vector<Vec2> points{Vec2(4000.0, 1500.0), Vec2(-70e3, 80e3), Vec2(10.0, -30e3),
                                 sampled.positions[2][3], Vec2(150e3, -190e3)};
  // The grid's bearings are single precision, within 1e-6 rad (see
  // grid_bearings()): with the sampled cost C and bearing sensitivity B of
  // the reference, a batch cost lies within √(2C)·δB + ½(δB)² of it, scaled.
  const auto tolerance = [](const ReferenceCost& reference, double sampled_cost, double scale) {
    const double moved = 1e-6 * reference.bearing_sensitivity();
    return scale * (std::sqrt(2.0 * sampled_cost) * moved + 0.5 * moved * moved + 1e-12 * sampled_cost);
  };
  cost.set_batch(points, 4);
  for (const Vec2& weight_point : {fixture.weight_point, Vec2(-20e3, 35e3)}) {
    cost.set_reference(weight_point);
    std::vector<double> costs(points.size());
    cost.batch_costs(costs);
    const ReferenceCost reference(fixture.setup, sampled, sampled.epochs(), weight_point);
    for (std::size_t g = 0; g < points.size(); ++g) {
      if (g == 3) {
        EXPECT_EQ(costs[g], std::numeric_limits<double>::infinity());
        continue;
      }
      const double sampled_cost = reference.cost(points[g]);
      EXPECT_NEAR(costs[g], sampled_cost * 11.0 / 4.0, tolerance(reference, sampled_cost, 11.0 / 4.0))
          << "point " << g << " weights at " << weight_point.transpose();
    }
  }
  // With no more epochs than the limit, every epoch counts once.
  cost.set_batch(points, 11);
  std::vector<double> costs(points.size());
  cost.batch_costs(costs);
  const ReferenceCost every_epoch(fixture.setup, fixture.trial, 11, Vec2(-20e3, 35e3));
  EXPECT_NEAR(costs[1], cost.cost(points[1]), tolerance(every_epoch, cost.cost(points[1]), 1.0));
}

TEST(EmitterCost, PseudoLinearAoaIsExactOnExactBearings) {
  Trial trial;
  trial.emitter = Vec2(30e3, 41e3);
  trial.positions = {{Vec2(0, 0), Vec2(3000, 500), Vec2(-1000, 2500)}};
  measure(trial, noiseless(layout_of(Mix::aoa)), TrialNoise(1, 1));
  EmitterCost cost(SensorSuite(layout_of(Mix::aoa), paper_noise(), 1));
  cost.add_epoch(trial.positions[0], {}, trial.view(0));
  Vec2 estimate;
  ASSERT_TRUE(cost.pseudo_linear_aoa(estimate));
  EXPECT_LT((estimate - trial.emitter).norm(), 1e-6);
  EmitterCost scan_only(SensorSuite(layout_of(Mix::scan), paper_noise(), 1));
  scan_only.add_epoch(trial.positions[0], {}, trial.view(0));
  EXPECT_FALSE(scan_only.pseudo_linear_aoa(estimate));
}

// ---------------------------------------------------------------------------
// The problem handed to ceres::TinySolver.

// All N residuals and their Jacobian in the solver's parameters, for
// TinySolver: the plain formulation that SquareRootProblem compresses.
struct FullProblem {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 2 };
  EmitterCost* cost;
  Vec2 origin;
  double scale;
  int NumResiduals() const { return cost->num_residuals(); }
  bool operator()(const double* x, double* residuals, double* jacobian) const {
    Eigen::VectorXd r;
    Eigen::Matrix<double, Eigen::Dynamic, 2> j;
    cost->residuals(origin + scale * Vec2(x[0], x[1]), r, &j);
    Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
    if (jacobian) Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 2>>(jacobian, j.rows(), 2) = scale * j;
    return r.allFinite();
  }
};

void expect_same_normal_equations(EmitterCost& cost, const Vec2& p, double scale) {
  const SquareRootProblem problem(cost, p, scale);
  const Eigen::Vector2d x = SquareRootProblem::start();
  Eigen::Vector3d compressed, cost_only;
  Eigen::Matrix<double, 3, 2> compressed_jacobian;
  ASSERT_TRUE(problem(x.data(), compressed.data(), compressed_jacobian.data()));
  ASSERT_TRUE(problem(x.data(), cost_only.data(), nullptr));
  Eigen::VectorXd r;
  Eigen::Matrix<double, Eigen::Dynamic, 2> j;
  cost.residuals(problem.position(x), r, &j);
  j *= scale;
  const Mat2 jtj = j.transpose() * j;
  EXPECT_LT((compressed_jacobian.transpose() * compressed_jacobian - jtj).norm(), 1e-12 * jtj.norm());
  EXPECT_LT((compressed_jacobian.transpose() * compressed - j.transpose() * r).norm(),
            1e-9 * (j.transpose() * r).norm() + 1e-12 * std::sqrt(jtj.norm() * r.squaredNorm()));
  EXPECT_NEAR(compressed.squaredNorm(), r.squaredNorm(), 1e-12 * r.squaredNorm());
  EXPECT_NEAR(cost_only.squaredNorm(), r.squaredNorm(), 1e-12 * r.squaredNorm());
}

TEST(SquareRootProblem, HasTheNormalEquationsOfAllResiduals) {
  const CostFixture fixture;
  EmitterCost cost = fixture.make_cost();
  for (const Vec2& p : {Vec2(-8000.0, 12000.0), Vec2(4000.0, 1500.0), Vec2(90e3, -60e3)})
    expect_same_normal_equations(cost, p, cost.mean_range(p));
}

// One bearing: JᵀJ has rank one, and its null direction must get a zero row.
TEST(SquareRootProblem, HandlesRankDeficientInformation) {
  const SensorSuite suite({sensors(true, false)}, paper_noise(), 1);
  Trial trial;
  trial.emitter = Vec2(30e3, 20e3);
  trial.positions = {{Vec2(0, 0)}};
  measure(trial, suite, TrialNoise(3, 0));
  EmitterCost cost(suite);
  cost.add_epoch(trial.positions[0], {}, trial.view(0));
  cost.set_reference(trial.emitter);
  expect_same_normal_equations(cost, Vec2(25e3, 25e3), 35e3);
}

TEST(SquareRootProblem, TinySolverFollowsTheFullProblem) {
  const CostFixture fixture;
  EmitterCost cost = fixture.make_cost();
  const Vec2 start(-20e3, 35e3);
  const double scale = cost.mean_range(start);
  ceres::TinySolver<SquareRootProblem> compressed_solver;
  ceres::TinySolver<FullProblem> full_solver;
  const auto configure = [](auto& options) {
    options.gradient_tolerance = 0.0;
    options.function_tolerance = 0.0;
    options.parameter_tolerance = 1e-10;
  };
  configure(compressed_solver.options);
  configure(full_solver.options);
  const SquareRootProblem compressed(cost, start, scale);
  const FullProblem full{&cost, start - scale * Vec2::UnitX(), scale};
  Eigen::Vector2d x_compressed = SquareRootProblem::start(), x_full = SquareRootProblem::start();
  const auto& compressed_summary = compressed_solver.Solve(compressed, &x_compressed);
  const auto& full_summary = full_solver.Solve(full, &x_full);
  EXPECT_EQ(compressed_summary.iterations, full_summary.iterations);
  EXPECT_GT(compressed_summary.iterations, 2);
  EXPECT_LT((compressed.position(x_compressed) - (full.origin + scale * x_full)).norm(), 1e-6);
  EXPECT_NEAR(compressed_summary.final_cost, full_summary.final_cost, 1e-12 * full_summary.final_cost);
}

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
        EXPECT_TRUE(estimator.last_epoch_info().global_search) << where << ": warm-started from the other crossing";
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
      EXPECT_FALSE(estimator.last_epoch_info().global_search) << "epoch " << k;
      EXPECT_LE(estimator.last_epoch_info().reweighting_passes, 3) << "epoch " << k;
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
  expect_well_formed(result);
  EXPECT_EQ(result.status, EstimatorStatus::singular_geometry) << to_string(result.status);
}

TEST(MleEstimator, EmitterOutsideTheRegionIsASolverFailure) {
  EstimatorSetup setup = setup_for(Mix::hybrid);
  setup.search_region = box_around(Vec2::Zero(), 20e3);
  Trial trial;
  trial.emitter = Vec2(80e3, 30e3);
  trial.positions = {{Vec2(-2000, 0), Vec2(1000, 1500), Vec2(2000, -1000)}};
  measure(trial, noiseless(setup.sensors.layout()), TrialNoise(18, 0));
  MleEstimator estimator(setup);
  const EstimateResult result = estimator.add_epoch(trial.positions[0], {}, trial.view(0));
  expect_well_formed(result);
  EXPECT_EQ(result.status, EstimatorStatus::solver_failure) << to_string(result.status);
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

// ---------------------------------------------------------------------------
// core/estimator.hpp.

TEST(EstimatorSetup, FromConfigTakesEverythingButTheTruth) {
  MissionConfig config;
  config.uavs = {{.position = Vec2(-45e3, 25e3), .sensors = sensors(true, false)},
                 {.position = Vec2(-42e3, 30e3), .sensors = sensors(true, true)}};
  config.emitters = {{.position = Vec2(0, 0), .waypoints = 10}};
  config.emitter_scan = {.period_s = 4.0, .direction = BeamDirection::cw};
  config.measurements_per_waypoint = 3;
  const EstimatorSetup setup = EstimatorSetup::from_config(config);
  const std::vector<SensorSet>& layout = setup.sensors.layout();
  ASSERT_EQ(layout.size(), 2u);
  EXPECT_TRUE(layout[0].has(SensorKind::aoa) && !layout[0].has(SensorKind::scan) && layout[1].has(SensorKind::scan));
  EXPECT_EQ(setup.sensors.repeats(), 3);
  const SensorParameters& parameters = setup.sensors.parameters();
  EXPECT_DOUBLE_EQ(parameters.omega, kPi / 2.0);
  EXPECT_EQ(parameters.beam_sign, -1.0);
  EXPECT_DOUBLE_EQ(parameters.of(SensorKind::aoa).sigma_ref, config.noise(SensorKind::aoa).sigma_ref);
  const SearchRegion expected = config.resolved_search_region();
  EXPECT_EQ(setup.search_region.xmin, expected.xmin);
  EXPECT_EQ(setup.search_region.ymax, expected.ymax);
}

TEST(EstimatorStatus, NamesAreDistinct) {
  const std::vector<EstimatorStatus> all{EstimatorStatus::converged,         EstimatorStatus::insufficient_data,
                                         EstimatorStatus::singular_geometry, EstimatorStatus::solver_failure,
                                         EstimatorStatus::not_converged,     EstimatorStatus::invalid_input};
  std::vector<std::string> names;
  for (const EstimatorStatus status : all) names.emplace_back(to_string(status));
  EXPECT_EQ(names.front(), "converged");
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
  EXPECT_TRUE(has_estimate(EstimatorStatus::not_converged));
  EXPECT_FALSE(has_estimate(EstimatorStatus::invalid_input));
}

}  // namespace
}  // namespace uavgeo
