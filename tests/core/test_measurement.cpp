#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "support/reference_cases.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {
namespace {

using Jet2 = ceres::Jet<double, 2>;

// Random emitter/UAV pairs 1–150 km apart in every direction.
std::vector<std::pair<Vec2, Vec2>> random_geometries(int count, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> coordinate(-100e3, 100e3);
  std::uniform_real_distribution<double> range(1e3, 150e3);
  std::uniform_real_distribution<double> direction(-kPi, kPi);
  std::vector<std::pair<Vec2, Vec2>> pairs;
  for (int i = 0; i < count; ++i) {
    const Vec2 emitter(coordinate(engine), coordinate(engine));
    const double a = direction(engine);
    pairs.emplace_back(emitter, emitter + range(engine) * Vec2(std::cos(a), std::sin(a)));
  }
  return pairs;
}

// Central difference of a bearing, wrapped so that it is exact across ±π.
template <typename Bearing>
Vec2 numerical_bearing_gradient(Bearing bearing, const Vec2& emitter, const Vec2& uav, double step) {
  Vec2 gradient;
  for (int axis = 0; axis < 2; ++axis) {
    Vec2 plus = emitter, minus = emitter;
    plus[axis] += step;
    minus[axis] -= step;
    gradient[axis] = wrap_angle(bearing(plus, uav) - bearing(minus, uav)) / (2.0 * step);
  }
  return gradient;
}

TEST(BearingGradient, MatchesCentralDifferencesForAoaAndBeamBearing) {
  for (const auto& [emitter, uav] : random_geometries(2000, 11)) {
    const Vec2 analytic = bearing_gradient<double>(emitter, uav);
    const double step = 1e-4 * (emitter - uav).norm();
    EXPECT_TRUE(testing::matrices_near(
        numerical_bearing_gradient([](const Vec2& p, const Vec2& r) { return aoa_bearing<double>(p, r); }, emitter,
                                   uav, step),
        analytic, 1e-7));
    EXPECT_TRUE(testing::matrices_near(
        numerical_bearing_gradient([](const Vec2& p, const Vec2& r) { return beam_bearing<double>(p, r); }, emitter,
                                   uav, step),
        analytic, 1e-7));
  }
}

TEST(BearingGradient, HoldsAcrossTheWrapAtPlusMinusPi) {
  // The UAV due east of the emitter: the AOA is ±π, the beam bearing 0, and
  // the reverse. Both sides of the cut must give the same derivative.
  for (const double offset : {-1e-9, 0.0, 1e-9}) {
    const Vec2 uav(0.0, 0.0);
    const Vec2 emitter(-30e3, offset);
    const Vec2 numerical = numerical_bearing_gradient(
        [](const Vec2& p, const Vec2& r) { return aoa_bearing<double>(p, r); }, emitter, uav, 1.0);
    EXPECT_TRUE(testing::matrices_near(numerical, bearing_gradient<double>(emitter, uav), 1e-7));
  }
}

TEST(BearingGradient, AgreesWithAutomaticDifferentiationOnJets) {
  for (const auto& [emitter, uav] : random_geometries(200, 12)) {
    const Vec2T<Jet2> emitter_jet(Jet2(emitter.x(), 0), Jet2(emitter.y(), 1));
    const Vec2T<Jet2> uav_jet(Jet2(uav.x()), Jet2(uav.y()));
    const Jet2 theta = aoa_bearing<Jet2>(emitter_jet, uav_jet);
    const Jet2 phi = beam_bearing<Jet2>(emitter_jet, uav_jet);
    const Vec2 analytic = bearing_gradient<double>(emitter, uav);
    EXPECT_TRUE(testing::matrices_near(Vec2(theta.v[0], theta.v[1]), analytic, 1e-12));
    EXPECT_TRUE(testing::matrices_near(Vec2(phi.v[0], phi.v[1]), analytic, 1e-12));
    EXPECT_NEAR(std::cos(phi.a - theta.a), -1.0, 1e-12);
  }
}

TEST(NoiseSigma, ScalesAsRangeRatioToTheExponent) {
  const RangeNoiseConfig linear{.sigma_ref = 0.01, .reference_range = 50e3, .range_exponent = 1.0};
  const RangeNoiseConfig quadratic{.sigma_ref = 0.01, .reference_range = 50e3, .range_exponent = 2.0};
  const RangeNoiseConfig constant{.sigma_ref = 0.01, .reference_range = 50e3, .range_exponent = 0.0};
  for (const double d : {2e3, 25e3, 50e3, 100e3, 400e3}) {
    EXPECT_DOUBLE_EQ(noise_sigma(linear, d), 0.01 * d / 50e3);
    EXPECT_NEAR(noise_sigma(quadratic, d), 0.01 * (d / 50e3) * (d / 50e3), 1e-15);
    EXPECT_DOUBLE_EQ(noise_sigma(constant, d), 0.01);
    EXPECT_NEAR(noise_inverse_variance(linear, d), 1.0 / std::pow(0.01 * d / 50e3, 2), 1e-9 / std::pow(0.01 * d / 50e3, 2));
  }
}

TEST(NoiseSigma, ClampsRangeAtOneKilometre) {
  const RangeNoiseConfig linear{.sigma_ref = 0.01, .reference_range = 50e3, .range_exponent = 1.0};
  EXPECT_DOUBLE_EQ(noise_sigma(linear, 10.0), noise_sigma(linear, kMinNoiseRange));
  EXPECT_DOUBLE_EQ(noise_sigma(linear, 0.0), noise_sigma(linear, kMinNoiseRange));
  EXPECT_GT(noise_sigma(linear, 1001.0), noise_sigma(linear, kMinNoiseRange));
}

TEST(DifferenceCovariance, IsReferenceVariancePlusDiagonal) {
  const std::vector<double> sigmas{0.01, 0.02, 0.03};
  const Eigen::MatrixXd covariance = difference_covariance(sigmas);
  Eigen::Matrix2d expected;
  expected << 0.01 * 0.01 + 0.02 * 0.02, 0.01 * 0.01, 0.01 * 0.01, 0.01 * 0.01 + 0.03 * 0.03;
  EXPECT_TRUE(testing::matrices_near(covariance, expected, 1e-15));
}

// The paper's noise, the beam turning clockwise (s = −1 of SPEC §3.3).
SensorParameters clockwise_paper_parameters() {
  SensorParameters parameters{.omega = kPi, .beam_sign = -1.0};
  parameters.of(SensorKind::aoa) = {.sigma_ref = deg_to_rad(2.5), .reference_range = 50e3, .range_exponent = 1.0};
  parameters.of(SensorKind::scan) = {.sigma_ref = 0.010, .reference_range = 50e3, .range_exponent = 1.0};
  return parameters;
}

// AOA and scan on UAVs 0 and 2, scan only on UAV 1: AOA is slot 0, scan slot 1.
struct SimulatorFixture {
  std::vector<SensorSet> layout{
      {SensorKind::aoa, SensorKind::scan}, {SensorKind::scan}, {SensorKind::aoa, SensorKind::scan}};
  std::vector<Vec2> uavs{Vec2(-30e3, 5e3), Vec2(20e3, 40e3), Vec2(10e3, -60e3)};
  Vec2 emitter{1e3, 2e3};
  SensorParameters parameters = clockwise_paper_parameters();

  SensorSuite suite(int repeats) const { return SensorSuite(layout, parameters, repeats); }
};

constexpr int kAoaSlot = 0;
constexpr int kScanSlot = 1;

TEST(MeasurementSimulator, MarksMissingSensorsWithNan) {
  SimulatorFixture f;
  MeasurementSimulator simulator(f.suite(2));
  ASSERT_EQ(simulator.suite().slot_of(SensorKind::aoa), kAoaSlot);
  ASSERT_EQ(simulator.suite().slot_of(SensorKind::scan), kScanSlot);
  std::vector<double> out(simulator.epoch_size());
  RandomStream rng = RandomStream::for_trial(1, 0);
  simulator.draw(f.emitter, f.uavs, {}, rng, out);
  const EpochMeasurementsView view(out, 3, 2);
  ASSERT_EQ(view.repeats(), 2);
  for (int m = 0; m < 2; ++m) {
    EXPECT_TRUE(std::isfinite(view.value(m, 0, kAoaSlot)));
    EXPECT_TRUE(std::isnan(view.value(m, 1, kAoaSlot)));
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(view.value(m, i, kScanSlot)));
  }
}

TEST(MeasurementSimulator, IsDeterministicForAStream) {
  SimulatorFixture f;
  MeasurementSimulator simulator(f.suite(1));
  std::vector<double> a(simulator.epoch_size()), b(simulator.epoch_size()), c(simulator.epoch_size());
  RandomStream first = RandomStream::for_trial(42, 3), second = RandomStream::for_trial(42, 3),
               other = RandomStream::for_trial(42, 4);
  simulator.draw(f.emitter, f.uavs, {}, first, a);
  simulator.draw(f.emitter, f.uavs, {}, second, b);
  simulator.draw(f.emitter, f.uavs, {}, other, c);
  // Bitwise, so that the NaN of a missing sensor compares too.
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0);
}

// The drawn AOA errors and scan angle differences have the model's mean and
// covariance, within 4 standard errors over a fixed-seed sample.
TEST(MeasurementSimulator, DrawsTheModelsNoiseStatistics) {
  SimulatorFixture f;
  MeasurementSimulator simulator(f.suite(1));
  std::vector<double> out(simulator.epoch_size());
  RandomStream rng = RandomStream::for_trial(2024, 0);
  constexpr int kDraws = 20000;
  std::vector<double> toi_sigmas;
  for (const Vec2& uav : f.uavs)
    toi_sigmas.push_back(noise_sigma(f.parameters.of(SensorKind::scan), (f.emitter - uav).norm()));
  const Eigen::MatrixXd model_covariance = f.parameters.omega * f.parameters.omega * difference_covariance(toi_sigmas);
  const Vec2 predicted_alpha(wrap_angle(beam_bearing<double>(f.emitter, f.uavs[1]) - beam_bearing<double>(f.emitter, f.uavs[0])),
                             wrap_angle(beam_bearing<double>(f.emitter, f.uavs[2]) - beam_bearing<double>(f.emitter, f.uavs[0])));
  const double aoa_sigma = noise_sigma(f.parameters.of(SensorKind::aoa), (f.emitter - f.uavs[0]).norm());

  Eigen::Vector2d alpha_mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d alpha_second = Eigen::Matrix2d::Zero();
  double aoa_sum = 0.0, aoa_sum_sq = 0.0;
  for (int n = 0; n < kDraws; ++n) {
    simulator.draw(f.emitter, f.uavs, {}, rng, out);
    const EpochMeasurementsView view(out, 3, 2);
    const auto scan = [&](int uav) { return view.value(0, uav, kScanSlot); };
    const Eigen::Vector2d alpha_error(wrap_angle(wrap_angle(scan(1) - scan(0)) - predicted_alpha[0]),
                                      wrap_angle(wrap_angle(scan(2) - scan(0)) - predicted_alpha[1]));
    alpha_mean += alpha_error;
    alpha_second += alpha_error * alpha_error.transpose();
    const double aoa_error = wrap_angle(view.value(0, 0, kAoaSlot) - aoa_bearing<double>(f.emitter, f.uavs[0]));
    aoa_sum += aoa_error;
    aoa_sum_sq += aoa_error * aoa_error;
  }
  alpha_mean /= kDraws;
  const Eigen::Matrix2d alpha_covariance = alpha_second / kDraws;
  for (int j = 0; j < 2; ++j) {
    const double sd = std::sqrt(model_covariance(j, j));
    EXPECT_NEAR(alpha_mean[j], 0.0, 4.0 * sd / std::sqrt(kDraws));
    // Standard error of a Gaussian sample variance: σ²·sqrt(2/n).
    EXPECT_NEAR(alpha_covariance(j, j), model_covariance(j, j), 4.0 * model_covariance(j, j) * std::sqrt(2.0 / kDraws));
  }
  const double off_diagonal_se =
      std::sqrt((model_covariance(0, 0) * model_covariance(1, 1) + model_covariance(0, 1) * model_covariance(0, 1)) / kDraws);
  EXPECT_NEAR(alpha_covariance(0, 1), model_covariance(0, 1), 4.0 * off_diagonal_se);
  EXPECT_NEAR(aoa_sum / kDraws, 0.0, 4.0 * aoa_sigma / std::sqrt(kDraws));
  EXPECT_NEAR(aoa_sum_sq / kDraws, aoa_sigma * aoa_sigma, 4.0 * aoa_sigma * aoa_sigma * std::sqrt(2.0 / kDraws));
}

TEST(RandomStream, NormalDeviatesHaveUnitVarianceAndStreamsDiffer) {
  RandomStream rng = RandomStream::for_trial(5, 17);
  constexpr int kDraws = 100000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.normal();
    sum += x;
    sum_sq += x * x;
  }
  EXPECT_NEAR(sum / kDraws, 0.0, 4.0 / std::sqrt(kDraws));
  EXPECT_NEAR(sum_sq / kDraws, 1.0, 4.0 * std::sqrt(2.0 / kDraws));
  RandomStream a = RandomStream::for_trial(5, 1), b = RandomStream::for_trial(6, 0);
  RandomStream c = RandomStream::for_trial(5, 1ULL << 32);
  const double first = a.uniform();
  EXPECT_NE(first, b.uniform());
  EXPECT_NE(first, c.uniform());
}

// The stream is part of the file format (SPEC §8: the same seed gives the
// same file on any machine): these values, recorded when the algorithm was
// chosen (std::seed_seq + std::mt19937_64, 53-bit uniforms, polar method),
// make any change to it fail loudly.
TEST(RandomStream, IsPinnedToItsAlgorithm) {
  RandomStream rng = RandomStream::for_trial(12345, 6);
  EXPECT_EQ(rng.uniform(), 0x1.1da930440625p-1);
  EXPECT_EQ(rng.uniform(), 0x1.9411fd473c36p-2);
  EXPECT_EQ(rng.normal(), -0x1.f43a56a029912p-2);
  EXPECT_EQ(rng.normal(), -0x1.2432a31d7cff5p-2);
  EXPECT_EQ(rng.normal(), 0x1.f3d32c1441dd7p-4);
}

}  // namespace
}  // namespace uavgeo
