// What the tests of estimators/ share: the sensor mixes, trials of random
// geometry with their simulated measurements, an independent reference cost
// written out from the models, and a fixture for the cost function.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "emitter_cost.hpp"  // estimators/src: the library's own cost, which these tests check
#include "support/test_random.hpp"
#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/estimators/mle_estimator.hpp"

namespace uavgeo::estimator_tests {

// Part I's mixes (SPEC §3) and SPEC §13's: TDOA alone, AOA with FDOA, and
// every kind on every UAV.
enum class Mix { aoa, scan, hybrid, tdoa, aoa_fdoa, all_four };

inline std::string name_of(Mix mix) {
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
inline SensorSet sensors(bool aoa, bool scan) {
  SensorSet set;
  if (aoa) set.add(SensorKind::aoa);
  if (scan) set.add(SensorKind::scan);
  return set;
}

// The sensors every UAV of a mix carries.
inline SensorSet kinds_of(Mix mix) {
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

inline std::vector<SensorSet> layout_of(Mix mix, int uavs = 3) {
  return std::vector<SensorSet>(static_cast<std::size_t>(uavs), kinds_of(mix));
}

// The paper's sensors (section 8): AOA 2.5° and TOI 10 ms at 50 km, ω = π;
// TDOA and FDOA at SPEC §13's defaults (20 ns and 1 Hz at 50 km, f₀ = 1 GHz).
inline SensorParameters paper_noise() {
  SensorParameters parameters;
  parameters.of(SensorKind::aoa) = {.sigma_ref = deg_to_rad(2.5)};
  parameters.of(SensorKind::scan) = {.sigma_ref = 0.010};
  parameters.omega = kPi;
  parameters.beam_sign = 1.0;
  return parameters;
}

// Exact measurements: the simulator with zero noise, of every kind.
inline SensorSuite noiseless(std::vector<SensorSet> layout) {
  SensorParameters parameters = paper_noise();
  for (const SensorKind kind : kSensorKinds) parameters.of(kind).sigma_ref = 0.0;
  return SensorSuite(std::move(layout), parameters, 1);
}

inline SearchRegion box_around(const Vec2& centre, double half_width) {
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
inline void measure(Trial& trial, const SensorSuite& suite, const TrialNoise& noise) {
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
inline Trial random_geometry(testing::TestRandom& rng, double min_range, double max_range, double min_baseline, double max_baseline,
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

inline bool in_region(const Vec2& point, const SearchRegion& region) {
  return point.x() >= region.xmin && point.x() <= region.xmax && point.y() >= region.ymin && point.y() <= region.ymax;
}

inline double mean_range(const Vec2& point, const std::vector<Vec2>& uavs) {
  double sum = 0.0;
  for (const Vec2& uav : uavs) sum += (point - uav).norm();
  return sum / static_cast<double>(uavs.size());
}

// Everything an estimate must satisfy whatever its status.
inline void expect_well_formed(const EstimateResult& result) {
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

// The summary of an epoch agrees with its result.
inline void expect_consistent(const EstimateResult& result, const MleSummary& summary) {
  expect_well_formed(result);
  EXPECT_EQ(summary.solver_iterations, result.iterations);
  EXPECT_EQ(result.termination, summary.termination) << "the result reports the summary's termination";
  EXPECT_EQ(has_estimate(result.status), std::isfinite(summary.relative_uncertainty)) << to_string(summary.termination);
  EXPECT_LE(summary.global_rounds, MleOptions{}.max_global_rounds);
  if (!summary.global_search) {
    EXPECT_EQ(summary.global_rounds, 0);
  }
}

inline EstimatorSetup setup_for(Mix mix, const Vec2& centre = Vec2::Zero(), int repeats = 1) {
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

}  // namespace uavgeo::estimator_tests
