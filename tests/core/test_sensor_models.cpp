// Every sensor model of the list (SPEC §13), one typed suite: a kind added to
// SensorModels is covered here without a line more. Each model's Jacobian is
// checked against central differences of its own value and against
// ceres::Jet, its FIM block against Jᵀ Σ⁻¹ J formed explicitly from its
// measurement vector (the differences against a reference UAV, for a
// difference kind, with the reference-independence that implies), and its
// simulator against the moments the model claims.
#include <cmath>
#include <tuple>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "support/test_random.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {
namespace {

template <typename Tuple>
struct AsTestTypes;
template <typename... Models>
struct AsTestTypes<std::tuple<Models...>> {
  using type = ::testing::Types<Models...>;
};

template <typename Model>
class SensorModelTest : public ::testing::Test {};
TYPED_TEST_SUITE(SensorModelTest, typename AsTestTypes<SensorModels>::type);

// Parameters unlike the defaults, so that a model reading the wrong field fails.
SensorParameters test_parameters() {
  SensorParameters parameters;
  parameters.of(SensorKind::aoa) = {.sigma_ref = deg_to_rad(1.5), .reference_range = 30e3, .range_exponent = 1.0};
  parameters.of(SensorKind::scan) = {.sigma_ref = 0.004, .reference_range = 40e3, .range_exponent = 2.0};
  parameters.of(SensorKind::tdoa) = {.sigma_ref = 5e-8, .reference_range = 20e3, .range_exponent = 1.0};
  parameters.of(SensorKind::fdoa) = {.sigma_ref = 0.3, .reference_range = 60e3, .range_exponent = 0.5};
  parameters.omega = kTwoPi / 3.5;
  parameters.beam_sign = -1.0;
  parameters.carrier_hz = 2.4e9;
  return parameters;
}

struct Geometry {
  Vec2 emitter;
  std::vector<Vec2> uavs;
  std::vector<Vec2> velocities;
};

// `count` UAVs 5 to 80 km from an emitter within 40 km of the origin, each
// flying 10 to 60 m/s on its own heading.
Geometry random_geometry(testing::TestRandom& rng, int count) {
  const auto between = [&](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
  const auto unit = [](double angle) { return Vec2(std::cos(angle), std::sin(angle)); };
  Geometry geometry{.emitter = Vec2(between(-40e3, 40e3), between(-40e3, 40e3)), .uavs = {}, .velocities = {}};
  for (int i = 0; i < count; ++i) {
    geometry.uavs.push_back(geometry.emitter + between(5e3, 80e3) * unit(between(-kPi, kPi)));
    geometry.velocities.push_back(between(10.0, 60.0) * unit(between(-kPi, kPi)));
  }
  return geometry;
}

template <typename Model>
SensorSuite suite_of(int uavs) {
  return SensorSuite(std::vector<SensorSet>(static_cast<std::size_t>(uavs), SensorSet{Model::kKind}),
                     test_parameters(), 1);
}

// A difference of two values of the model: angles differ modulo 2π.
template <typename Model>
double value_difference(double a, double b) {
  return Model::kAngle ? wrap_angle(a - b) : a - b;
}

TYPED_TEST(SensorModelTest, JacobianMatchesCentralDifferences) {
  using Model = TypeParam;
  const SensorParameters parameters = test_parameters();
  testing::TestRandom rng(21, index_of(Model::kKind));
  for (int trial = 0; trial < 200; ++trial) {
    const Geometry g = random_geometry(rng, 1);
    const Vec2 jacobian = Model::template jacobian<double>(g.emitter, g.uavs[0], g.velocities[0], parameters);
    // 1 m at 5 km or more: the step's O(h²/d²) error is 4e-8 of the
    // gradient, its rounding far below.
    constexpr double kStep = 1.0;
    Vec2 differences;
    for (int axis = 0; axis < 2; ++axis) {
      Vec2 ahead = g.emitter, behind = g.emitter;
      ahead[axis] += kStep;
      behind[axis] -= kStep;
      const double up = Model::template predict<double>(ahead, g.uavs[0], g.velocities[0], parameters, nullptr);
      const double down = Model::template predict<double>(behind, g.uavs[0], g.velocities[0], parameters, nullptr);
      differences[axis] = value_difference<Model>(up, down) / (2.0 * kStep);
    }
    EXPECT_LT((jacobian - differences).norm(), 1e-6 * jacobian.norm()) << "trial " << trial;
  }
}

TYPED_TEST(SensorModelTest, JetDerivativesAreTheJacobianAndValueAndJacobianAgree) {
  using Model = TypeParam;
  using Jet = ceres::Jet<double, 2>;
  const SensorParameters parameters = test_parameters();
  testing::TestRandom rng(22, index_of(Model::kKind));
  for (int trial = 0; trial < 100; ++trial) {
    const Geometry g = random_geometry(rng, 1);
    const Vec2T<Jet> emitter(Jet(g.emitter.x(), 0), Jet(g.emitter.y(), 1));
    const Jet value =
        Model::template predict<Jet>(emitter, g.uavs[0].cast<Jet>(), g.velocities[0], parameters, nullptr);
    Vec2 jacobian;
    const double plain = Model::template predict<double>(g.emitter, g.uavs[0], g.velocities[0], parameters, &jacobian);
    EXPECT_DOUBLE_EQ(value.a, plain);  // Jet divides by multiplying with the reciprocal
    EXPECT_LT((value.v - jacobian).norm(), 1e-12 * jacobian.norm()) << "trial " << trial;
    EXPECT_EQ(jacobian, Model::template jacobian<double>(g.emitter, g.uavs[0], g.velocities[0], parameters));
  }
}

// Jᵀ Σ⁻¹ J of the model's measurement vector: each UAV's value for an
// independent kind; for a difference kind the M−1 differences against UAV
// `reference`, with the covariance D Σ_raw Dᵀ that the differencing gives.
template <typename Model>
Mat2 explicit_fim(const Geometry& g, const SensorParameters& parameters, std::size_t reference) {
  const auto count = static_cast<Eigen::Index>(g.uavs.size());
  const RangeNoiseConfig& noise = parameters.of(Model::kKind);
  Eigen::MatrixXd jacobian(count, 2);
  Eigen::VectorXd variance(count);
  for (Eigen::Index i = 0; i < count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    jacobian.row(i) = Model::template jacobian<double>(g.emitter, g.uavs[u], g.velocities[u], parameters).transpose();
    const double sigma = Model::noise_scale(parameters) * noise_sigma(noise, (g.emitter - g.uavs[u]).norm());
    variance[i] = sigma * sigma;
  }
  const Eigen::MatrixXd raw_covariance = variance.asDiagonal();
  if (!info(Model::kKind).difference) return jacobian.transpose() * raw_covariance.inverse() * jacobian;
  Eigen::MatrixXd differencing = Eigen::MatrixXd::Zero(count - 1, count);
  for (Eigen::Index j = 0, row = 0; j < count; ++j) {
    if (j == static_cast<Eigen::Index>(reference)) continue;
    differencing(row, j) = 1.0;
    differencing(row, static_cast<Eigen::Index>(reference)) = -1.0;
    ++row;
  }
  const Eigen::MatrixXd measured = differencing * jacobian;
  const Eigen::MatrixXd covariance = differencing * raw_covariance * differencing.transpose();
  return measured.transpose() * covariance.llt().solve(measured);
}

double relative_difference(const Mat2& a, const Mat2& b) { return (a - b).norm() / b.norm(); }

TYPED_TEST(SensorModelTest, FimIsJtSigmaInverseJOfItsMeasurements) {
  using Model = TypeParam;
  testing::TestRandom rng(23, index_of(Model::kKind));
  for (int trial = 0; trial < 100; ++trial) {
    const int count = 2 + trial % 4;
    const Geometry g = random_geometry(rng, count);
    const SensorSuite suite = suite_of<Model>(count);
    const Mat2 fim = kind_fim<Model, double>(g.emitter, g.uavs, g.velocities, suite);
    EXPECT_LT(relative_difference(fim, explicit_fim<Model>(g, suite.parameters(), 0)), 1e-10) << "trial " << trial;
    EXPECT_EQ(fim, epoch_fim(g.emitter, g.uavs, g.velocities, suite)) << "one kind: the epoch FIM is its block";
  }
}

TYPED_TEST(SensorModelTest, DifferenceFimIsTheSameForEveryReferenceUav) {
  using Model = TypeParam;
  if (!info(Model::kKind).difference) GTEST_SKIP() << to_string(Model::kKind) << " measures no differences";
  testing::TestRandom rng(24, index_of(Model::kKind));
  for (int trial = 0; trial < 50; ++trial) {
    const int count = 3 + trial % 3;
    const Geometry g = random_geometry(rng, count);
    const SensorParameters parameters = test_parameters();
    const Mat2 first = explicit_fim<Model>(g, parameters, 0);
    for (std::size_t reference = 1; reference < g.uavs.size(); ++reference)
      EXPECT_LT(relative_difference(explicit_fim<Model>(g, parameters, reference), first), 1e-10);
  }
}

TYPED_TEST(SensorModelTest, DifferenceKindOnOneUavMeasuresNothing) {
  using Model = TypeParam;
  testing::TestRandom rng(25, index_of(Model::kKind));
  const Geometry g = random_geometry(rng, 1);
  const SensorSuite suite = suite_of<Model>(1);
  const Mat2 fim = epoch_fim(g.emitter, g.uavs, g.velocities, suite);
  if (info(Model::kKind).difference) {
    EXPECT_TRUE(suite.uavs_with(Model::kKind).empty());
    EXPECT_EQ(fim, Mat2::Zero());
    EXPECT_EQ(suite.independent_measurements(), 0);
  } else {
    EXPECT_GT(fim.trace(), 0.0);
    EXPECT_EQ(suite.independent_measurements(), 1);
  }
}

// The simulator draws what the model says: the measured values (or their
// differences against the first UAV) scatter about the model's prediction
// with the model's covariance. Tolerances are 5 standard errors of the
// sample mean and covariance of 20 000 draws.
TYPED_TEST(SensorModelTest, SimulatorDrawsTheModelsMeanAndCovariance) {
  using Model = TypeParam;
  testing::TestRandom rng(26, index_of(Model::kKind));
  const Geometry g = random_geometry(rng, 3);
  const TrialNoise noise(26, index_of(Model::kKind));
  const SensorSuite suite = suite_of<Model>(3);
  const SensorParameters& parameters = suite.parameters();
  const MeasurementSimulator simulator(suite);
  const bool difference = info(Model::kKind).difference;
  const Eigen::Index rows = difference ? 2 : 3;
  std::vector<double> predicted, sigma;
  for (std::size_t i = 0; i < 3; ++i) {
    predicted.push_back(Model::template predict<double>(g.emitter, g.uavs[i], g.velocities[i], parameters, nullptr));
    sigma.push_back(Model::noise_scale(parameters) *
                    noise_sigma(parameters.of(Model::kKind), (g.emitter - g.uavs[i]).norm()));
  }
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(rows, rows);
  for (Eigen::Index j = 0; j < rows; ++j) {
    const auto uav = static_cast<std::size_t>(difference ? j + 1 : j);
    expected(j, j) = sigma[uav] * sigma[uav];
  }
  if (difference) expected.array() += sigma[0] * sigma[0];

  constexpr int kDraws = 20000;
  std::vector<double> out(simulator.epoch_size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(rows);
  Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(rows, rows);
  for (int draw = 0; draw < kDraws; ++draw) {
    simulator.draw(g.emitter, g.uavs, g.velocities, noise.epoch(0, draw), out);
    Eigen::VectorXd error(rows);
    for (Eigen::Index j = 0; j < rows; ++j) {
      const auto uav = static_cast<std::size_t>(difference ? j + 1 : j);
      error[j] = difference ? value_difference<Model>(value_difference<Model>(out[uav], out[0]),
                                                      predicted[uav] - predicted[0])
                            : value_difference<Model>(out[uav], predicted[uav]);
    }
    sum += error;
    outer += error * error.transpose();
  }
  const Eigen::VectorXd mean = sum / kDraws;
  const Eigen::MatrixXd covariance = outer / kDraws - mean * mean.transpose();
  for (Eigen::Index j = 0; j < rows; ++j) {
    EXPECT_LT(std::abs(mean[j]), 5.0 * std::sqrt(expected(j, j) / kDraws)) << "mean of measurement " << j;
    for (Eigen::Index m = 0; m < rows; ++m) {
      // Var of a sample covariance of Gaussians: (Σ_jm² + Σ_jj Σ_mm)/n.
      const double standard_error =
          std::sqrt((expected(j, m) * expected(j, m) + expected(j, j) * expected(m, m)) / kDraws);
      EXPECT_NEAR(covariance(j, m), expected(j, m), 5.0 * standard_error) << "covariance (" << j << ", " << m << ")";
    }
  }
}

// The estimator's σ² from d² and the models' σ(d) are one law (SPEC §3.1).
TEST(RangeNoise, VarianceFromTheSquaredRangeIsSigmaSquared) {
  for (const double exponent : {0.0, 0.5, 1.0, 2.0, 3.0}) {
    const RangeNoiseConfig config{.sigma_ref = 0.01, .reference_range = 50e3, .range_exponent = exponent};
    const RangeNoise noise(config);
    for (const double range : {0.0, 10.0, 999.0, 1000.0, 4321.0, 50e3, 2e5}) {
      const double sigma = noise.sigma(range);
      EXPECT_NEAR(noise.variance_at_squared_range(range * range), sigma * sigma, 1e-14 * sigma * sigma)
          << "exponent " << exponent << " range " << range;
      EXPECT_EQ(noise_sigma(config, range), sigma);
      // Within 1 km the range is clamped (SPEC §2).
      if (exponent > 0.0 && range < kMinNoiseRange) {
        EXPECT_EQ(sigma, noise.sigma(kMinNoiseRange));
      }
    }
  }
}

TEST(SensorModels, FollowTheKindList) {
  std::vector<SensorKind> kinds;
  for_each_model([&](auto model) { kinds.push_back(decltype(model)::kKind); });
  EXPECT_EQ(kinds, std::vector<SensorKind>(kSensorKinds.begin(), kSensorKinds.end()));
  for (const SensorKind kind : kSensorKinds) {
    EXPECT_EQ(visit_model(kind, [](auto model) { return decltype(model)::kKind; }), kind);
    EXPECT_EQ(sensor_kind_from_string(to_string(kind)), kind);
  }
  EXPECT_EQ(sensor_kind_from_string("radar"), std::nullopt);
}

TEST(SensorSuite, SlotsAreTheKindsPresentInListOrder) {
  const SensorSuite suite({{SensorKind::fdoa, SensorKind::aoa}, {SensorKind::fdoa}, {SensorKind::tdoa}},
                          SensorParameters{}, 2);
  EXPECT_EQ(std::vector<SensorKind>(suite.slots().begin(), suite.slots().end()),
            (std::vector<SensorKind>{SensorKind::aoa, SensorKind::tdoa, SensorKind::fdoa}));
  EXPECT_EQ(suite.slot_of(SensorKind::aoa), 0);
  EXPECT_EQ(suite.slot_of(SensorKind::scan), -1);
  EXPECT_EQ(suite.slot_of(SensorKind::fdoa), 2);
  // One TDOA UAV measures nothing, but still has its slot.
  EXPECT_TRUE(suite.uavs_with(SensorKind::tdoa).empty());
  EXPECT_EQ(std::vector<int>(suite.uavs_with(SensorKind::fdoa).begin(), suite.uavs_with(SensorKind::fdoa).end()),
            (std::vector<int>{0, 1}));
  EXPECT_EQ(suite.independent_measurements(), 1 + 0 + 1);
  EXPECT_TRUE(suite.needs_velocities());
  EXPECT_EQ(MeasurementSimulator(suite).epoch_size(), 2u * 3u * 3u);
}

// SPEC §13: `speed` along heading_deg at s(0); then along the last move, kept
// when a UAV did not move.
TEST(UavVelocity, FollowsTheHeadingThenTheLastMove) {
  const UavConfig uav{.position = Vec2::Zero(), .sensors = {SensorKind::fdoa}, .heading_deg = 90.0};
  const Vec2 initial = initial_velocity(uav, 30.0);
  EXPECT_NEAR(initial.x(), 0.0, 1e-14);
  EXPECT_EQ(initial.y(), 30.0);
  const Vec2 moved = next_velocity(initial, Vec2(0, 0), Vec2(600, 800), 30.0, 1000.0);
  EXPECT_NEAR((moved - Vec2(18.0, 24.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(next_velocity(moved, Vec2(5, 5), Vec2(5, 5), 30.0, 1000.0), moved);
  // A move of rounding size (a UAV pushed back onto the d_min circle) is no move.
  EXPECT_EQ(next_velocity(moved, Vec2(5, 5), Vec2(5, 5 + 1e-7), 30.0, 1000.0), moved);
}

}  // namespace
}  // namespace uavgeo
