#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Random123/philox.h>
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
  simulator.draw(f.emitter, f.uavs, {}, TrialNoise(1, 0).epoch(0, 0), out);
  const EpochMeasurementsView view(out, 3, 2);
  ASSERT_EQ(view.repeats(), 2);
  for (int m = 0; m < 2; ++m) {
    EXPECT_TRUE(std::isfinite(view.value(m, 0, kAoaSlot)));
    EXPECT_TRUE(std::isnan(view.value(m, 1, kAoaSlot)));
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(view.value(m, i, kScanSlot)));
  }
}

// Bitwise, so that the NaN of a missing sensor compares too.
bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(MeasurementSimulator, IsAFunctionOfTheNoiseAddressAlone) {
  SimulatorFixture f;
  MeasurementSimulator simulator(f.suite(1));
  const auto draw = [&](std::uint64_t seed, std::uint64_t trial, int phase, int waypoint) {
    std::vector<double> out(simulator.epoch_size());
    simulator.draw(f.emitter, f.uavs, {}, TrialNoise(seed, trial).epoch(phase, waypoint), out);
    return out;
  };
  const std::vector<double> reference = draw(42, 3, 1, 7);
  EXPECT_TRUE(same_bytes(reference, draw(42, 3, 1, 7)));
  for (const auto& other : {draw(43, 3, 1, 7), draw(42, 4, 1, 7), draw(42, 3, 0, 7), draw(42, 3, 1, 8)}) {
    EXPECT_FALSE(same_bytes(reference, other));
  }
}

// The drawn AOA errors and scan angle differences have the model's mean and
// covariance, within 4 standard errors over a fixed-seed sample.
TEST(MeasurementSimulator, DrawsTheModelsNoiseStatistics) {
  SimulatorFixture f;
  MeasurementSimulator simulator(f.suite(1));
  std::vector<double> out(simulator.epoch_size());
  const TrialNoise noise(2024, 0);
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
    simulator.draw(f.emitter, f.uavs, {}, noise.epoch(0, n), out);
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

// SPEC §15: a sensor kind added to a UAV, or a UAV added after the last,
// leaves every other measurement of the epoch bit for bit as it was.
TEST(MeasurementSimulator, AddingASensorKindOrAUavAfterTheLastChangesNoOtherDraw) {
  SimulatorFixture f;
  const auto draw = [&](std::vector<SensorSet> layout, std::vector<Vec2> uavs, int repeats) {
    const MeasurementSimulator simulator(SensorSuite(std::move(layout), f.parameters, repeats));
    std::vector<double> out(simulator.epoch_size());
    simulator.draw(f.emitter, uavs, {}, TrialNoise(9, 2).epoch(1, 30), out);
    return std::pair{simulator, out};
  };
  const SensorSet aoa{SensorKind::aoa};
  const SensorSet aoa_tdoa{SensorKind::aoa, SensorKind::tdoa};
  const std::vector<Vec2> four{f.uavs[0], f.uavs[1], f.uavs[2], Vec2(50e3, 10e3)};
  for (const int repeats : {1, 3}) {
    SCOPED_TRACE("repeats " + std::to_string(repeats));
    const auto [alone_simulator, alone] = draw({aoa, aoa, aoa}, f.uavs, repeats);
    const auto [with_tdoa_simulator, with_tdoa] = draw({aoa_tdoa, aoa_tdoa, aoa}, f.uavs, repeats);
    const auto [four_simulator, with_fourth] = draw({aoa, aoa, aoa, aoa}, four, repeats);
    const EpochMeasurementsView a(alone, 3, 1), b(with_tdoa, 3, 2), c(with_fourth, 4, 1);
    const int tdoa_aoa_slot = with_tdoa_simulator.suite().slot_of(SensorKind::aoa);
    for (int m = 0; m < repeats; ++m) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(a.value(m, i, 0), b.value(m, i, tdoa_aoa_slot)) << "repeat " << m << " UAV " << i;
        EXPECT_EQ(a.value(m, i, 0), c.value(m, i, 0)) << "repeat " << m << " UAV " << i;
      }
    }
  }
}

// Random123's known-answer vectors for Philox4x32-10 (its kat_vectors file):
// the generator this build links is the one SPEC §15 names.
TEST(TrialNoise, PhiloxMatchesItsKnownAnswers) {
  using Philox = r123::Philox4x32;
  struct Vector {
    Philox::ctr_type counter;
    Philox::key_type key;
    std::array<std::uint32_t, 4> expected;
  };
  const std::array<Vector, 3> vectors{{
      {{{0, 0, 0, 0}}, {{0, 0}}, {0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}},
      {{{0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}}, {{0xffffffff, 0xffffffff}},
       {0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}},
      {{{0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}}, {{0xa4093822, 0x299f31d0}},
       {0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}},
  }};
  for (const Vector& v : vectors) {
    const Philox::ctr_type out = Philox()(v.counter, v.key);
    for (int w = 0; w < 4; ++w) EXPECT_EQ(out.v[w], v.expected[static_cast<std::size_t>(w)]);
  }
}

// The noise is part of the file format (SPEC §8: the same seed gives the same
// file on any machine): these values come from an independent Philox and
// the address layout and conversions of SPEC §15, written in Python
// (tests/data/generate_noise_reference.py), so that a change to either fails.
TEST(TrialNoise, DrawsEqualAnIndependentImplementation) {
  const auto cases = testing::load_reference("noise_reference.json");
  ASSERT_GE(cases.size(), 20u);
  for (const auto& c : cases) {
    const TrialNoise noise(c.at("seed").get<std::uint64_t>(), c.at("trial").get<std::uint64_t>());
    const EpochNoise epoch = noise.epoch(c.at("phase").get<int>(), c.at("waypoint").get<int>());
    const SensorKind kind = *sensor_kind_from_string(c.at("kind").get<std::string>());
    const int repeat = c.at("repeat").get<int>();
    SCOPED_TRACE(c.dump());
    EXPECT_EQ(epoch.measurement(kind, c.at("uav").get<int>(), repeat), c.at("normal").get<double>());
    // The reference gives every kind a per-repeat uniform at 4 + its index:
    // scan's is its beam start; the others' codes are drawn by nothing, but
    // their values pin the address of codes 4-7 all the same.
    const NoisePurpose per_repeat{"per-repeat draw", 4 + static_cast<std::uint32_t>(index_of(kind)), "reference"};
    EXPECT_EQ(epoch.uniform(per_repeat, 0, repeat), c.at("repeat_uniform").get<double>());
    if (info(kind).repeat_purpose) {
      EXPECT_EQ(epoch.repeat_uniform(kind, repeat), c.at("repeat_uniform").get<double>());
    }
  }
}

// Unit normals over many addresses, and no correlation between the draws of
// neighbouring addresses (kinds, UAVs, repeats, waypoints), within 4
// standard errors.
TEST(TrialNoise, NormalsHaveUnitVarianceAndNeighbouringAddressesAreUncorrelated) {
  const TrialNoise noise(5, 17);
  constexpr int kDraws = 50000;
  double sum = 0.0, sum_sq = 0.0, kinds = 0.0, uavs = 0.0, repeats = 0.0, waypoints = 0.0;
  double uniform_sum = 0.0;
  for (int n = 0; n < kDraws; ++n) {
    const EpochNoise epoch = noise.epoch(n % 7, n / 7);
    const double x = epoch.measurement(SensorKind::aoa, 2, 1);
    sum += x;
    sum_sq += x * x;
    kinds += x * epoch.measurement(SensorKind::tdoa, 2, 1);
    uavs += x * epoch.measurement(SensorKind::aoa, 3, 1);
    repeats += x * epoch.measurement(SensorKind::aoa, 2, 2);
    waypoints += x * noise.epoch(n % 7, n / 7 + 1).measurement(SensorKind::aoa, 2, 1);
    uniform_sum += epoch.repeat_uniform(SensorKind::scan, 1);
  }
  const double se = 1.0 / std::sqrt(kDraws);
  EXPECT_NEAR(sum / kDraws, 0.0, 4.0 * se);
  EXPECT_NEAR(sum_sq / kDraws, 1.0, 4.0 * std::sqrt(2.0) * se);
  for (const double products : {kinds, uavs, repeats, waypoints}) EXPECT_NEAR(products / kDraws, 0.0, 4.0 * se);
  EXPECT_NEAR(uniform_sum / kDraws, 0.5, 4.0 * se / std::sqrt(12.0));
}

}  // namespace
}  // namespace uavgeo
