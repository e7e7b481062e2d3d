#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "support/reference_cases.hpp"
#include "uavgeo/core/fim.hpp"

namespace uavgeo {
namespace {

constexpr SensorSet kAoa{SensorKind::aoa};
constexpr SensorSet kScan{SensorKind::scan};
constexpr SensorSet kHybrid{SensorKind::aoa, SensorKind::scan};

SensorParameters paper_parameters(double range_exponent = 1.0) {
  SensorParameters parameters{.omega = kPi, .beam_sign = 1.0};
  parameters.of(SensorKind::aoa) = {
      .sigma_ref = deg_to_rad(2.5), .reference_range = 50e3, .range_exponent = range_exponent};
  parameters.of(SensorKind::scan) = {.sigma_ref = 0.010, .reference_range = 50e3, .range_exponent = range_exponent};
  return parameters;
}

// `uavs` UAVs carrying `set`, one repeat per epoch.
SensorSuite uniform_suite(int uavs, SensorSet set, const SensorParameters& parameters) {
  return SensorSuite(std::vector<SensorSet>(uavs, set), parameters, 1);
}

std::vector<Vec2> random_uavs(std::mt19937_64& engine, const Vec2& emitter, int count) {
  std::uniform_real_distribution<double> range(3e3, 120e3), direction(-kPi, kPi);
  std::vector<Vec2> uavs;
  for (int i = 0; i < count; ++i) {
    const double a = direction(engine);
    uavs.push_back(emitter + range(engine) * Vec2(std::cos(a), std::sin(a)));
  }
  return uavs;
}

// Independent formulation 1: Jᵀ Σ⁻¹ J of the M−1 correlated angle
// differences α_0j of SPEC §3.3, with `reference` as UAV 0.
Mat2 angle_difference_fim(const Vec2& emitter, const std::vector<Vec2>& uavs, const SensorParameters& parameters,
                          std::size_t reference) {
  std::vector<std::size_t> order{reference};
  for (std::size_t i = 0; i < uavs.size(); ++i)
    if (i != reference) order.push_back(i);
  std::vector<double> sigmas;
  for (const std::size_t i : order)
    sigmas.push_back(noise_sigma(parameters.of(SensorKind::scan), (emitter - uavs[i]).norm()));
  // TOI differences in s, turned into angle differences by ω.
  const Eigen::MatrixXd covariance = parameters.omega * parameters.omega * difference_covariance(sigmas);
  Eigen::MatrixXd jacobian(static_cast<Eigen::Index>(uavs.size()) - 1, 2);
  const Vec2 g0 = bearing_gradient<double>(emitter, uavs[reference]);
  for (std::size_t j = 1; j < order.size(); ++j)
    jacobian.row(static_cast<Eigen::Index>(j) - 1) = (bearing_gradient<double>(emitter, uavs[order[j]]) - g0).transpose();
  return jacobian.transpose() * covariance.ldlt().solve(jacobian);
}

// Independent formulation 2: the FIM of the raw TOIs over (p, t_0), t_0
// eliminated by an explicit Schur complement of the 3×3 matrix.
Mat2 toi_schur_fim(const Vec2& emitter, const std::vector<Vec2>& uavs, const SensorParameters& parameters) {
  Eigen::Matrix3d full = Eigen::Matrix3d::Zero();
  for (const Vec2& uav : uavs) {
    Eigen::Vector3d row;
    row.head<2>() = parameters.beam_sign * bearing_gradient<double>(emitter, uav) / parameters.omega;
    row[2] = 1.0;
    const double sigma = noise_sigma(parameters.of(SensorKind::scan), (emitter - uav).norm());
    full += row * row.transpose() / (sigma * sigma);
  }
  return full.topLeftCorner<2, 2>() - full.topRightCorner<2, 1>() * full.bottomLeftCorner<1, 2>() / full(2, 2);
}

TEST(ScanFim, EqualsCorrelatedAngleDifferenceModelForEveryReference) {
  std::mt19937_64 engine(3);
  for (int trial = 0; trial < 300; ++trial) {
    const int count = 2 + trial % 5;
    const Vec2 emitter(1e3 * (trial % 7), -2e3 * (trial % 5));
    const auto uavs = random_uavs(engine, emitter, count);
    const SensorParameters parameters = paper_parameters(trial % 3);
    const Mat2 fim = kind_fim<ScanModel, double>(emitter, uavs, {}, uniform_suite(count, kScan, parameters));
    for (int reference = 0; reference < count; ++reference)
      EXPECT_TRUE(testing::matrices_near(angle_difference_fim(emitter, uavs, parameters, reference), fim, 1e-9));
  }
}

TEST(ScanFim, EqualsToiFimWithStartTimeEliminatedAndIgnoresBeamDirection) {
  std::mt19937_64 engine(4);
  for (int trial = 0; trial < 300; ++trial) {
    const int count = 2 + trial % 4;
    const Vec2 emitter(0.0, 0.0);
    const auto uavs = random_uavs(engine, emitter, count);
    SensorParameters parameters = paper_parameters(1.0);
    parameters.beam_sign = trial % 2 == 0 ? 1.0 : -1.0;
    const Mat2 fim = kind_fim<ScanModel, double>(emitter, uavs, {}, uniform_suite(count, kScan, parameters));
    EXPECT_TRUE(testing::matrices_near(fim, toi_schur_fim(emitter, uavs, parameters), 1e-9));
  }
}

TEST(ScanFim, OneScanUavCarriesNoInformation) {
  const std::vector<Vec2> uavs{Vec2(10e3, 0.0), Vec2(0.0, 10e3)};
  const SensorSuite suite({kHybrid, kAoa}, paper_parameters(), 1);
  EXPECT_EQ((kind_fim<ScanModel, double>(Vec2::Zero(), uavs, {}, suite)), Mat2::Zero());
}

TEST(AoaFim, MatchesClosedFormDeterminantAtEqualRanges) {
  std::mt19937_64 engine(5);
  std::uniform_real_distribution<double> direction(-kPi, kPi), range(5e3, 100e3);
  for (int trial = 0; trial < 300; ++trial) {
    const int count = 2 + trial % 5;
    const double d = range(engine);
    std::vector<Vec2> uavs;
    std::vector<double> theta;
    for (int i = 0; i < count; ++i) {
      const double a = direction(engine);
      uavs.push_back(d * Vec2(std::cos(a), std::sin(a)));
      theta.push_back(aoa_bearing<double>(Vec2::Zero(), uavs.back()));
    }
    const SensorParameters parameters = paper_parameters(trial % 3);
    const double sigma = noise_sigma(parameters.of(SensorKind::aoa), d);
    double expected = 0.0;
    for (int i = 0; i < count; ++i)
      for (int j = i + 1; j < count; ++j) expected += std::pow(std::sin(theta[i] - theta[j]), 2);
    expected /= std::pow(sigma, 4) * std::pow(d, 4);
    const Mat2 fim = kind_fim<AoaModel, double>(Vec2::Zero(), uavs, {}, uniform_suite(count, kAoa, parameters));
    EXPECT_NEAR(fim.determinant(), expected, 1e-9 * expected);
  }
}

TEST(EpochFim, HybridIsTheSumOfItsPartsAndScalesWithRepeats) {
  std::mt19937_64 engine(6);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec2 emitter(3e3, -4e3);
    const auto uavs = random_uavs(engine, emitter, 3);
    const SensorParameters parameters = paper_parameters(1.0);
    const std::vector<SensorSet> hybrid(3, kHybrid);
    const Mat2 aoa_only = epoch_fim(emitter, uavs, {}, uniform_suite(3, kAoa, parameters));
    const Mat2 scan_only = epoch_fim(emitter, uavs, {}, uniform_suite(3, kScan, parameters));
    EXPECT_TRUE(testing::matrices_near(epoch_fim(emitter, uavs, {}, SensorSuite(hybrid, parameters, 1)),
                                       aoa_only + scan_only, 1e-12));
    EXPECT_TRUE(testing::matrices_near(epoch_fim(emitter, uavs, {}, SensorSuite(hybrid, parameters, 4)),
                                       4.0 * (aoa_only + scan_only), 1e-12));
  }
}

TEST(EpochFim, ReproducesReferenceValues) {
  const auto cases = testing::load_reference("fim_epoch.json");
  ASSERT_EQ(cases.size(), 24u);
  for (const auto& c : cases) {
    const Vec2 emitter = testing::to_vec2(c.at("emitter"));
    const auto uavs = testing::to_positions(c.at("uav_positions"));
    const Mat2 fim = epoch_fim(emitter, uavs, {}, testing::to_suite(c));
    EXPECT_TRUE(testing::matrices_near(fim, testing::to_mat2(c.at("fim")), 1e-9)) << c.dump();
    const double log_det = c.at("log_det_fim").get<double>();
    EXPECT_NEAR(std::log(fim.determinant()), log_det, 1e-9 * std::abs(log_det));
  }
}

TEST(CumulativeFim, ReproducesReferenceCrlbAlongAPath) {
  const auto reference = testing::load_reference("crlb_path.json");
  const Vec2 emitter = testing::to_vec2(reference.at("emitter"));
  const SensorSuite suite = testing::to_suite(reference);
  const auto& path = reference.at("uav_positions");
  const auto& crlb = reference.at("crlb");
  ASSERT_EQ(path.size(), crlb.size());
  CumulativeFim cumulative;
  for (std::size_t k = 0; k < path.size(); ++k) {
    cumulative.add_epoch(epoch_fim(emitter, testing::to_positions(path[k]), {}, suite));
    EXPECT_TRUE(testing::matrices_near(cumulative.crlb(), testing::to_mat2(crlb[k]), 1e-9)) << "epoch " << k;
  }
}

TEST(Crlb, IsNanForCollinearAoaUavsAndTheInverseOtherwise) {
  const std::vector<Vec2> collinear{Vec2(10e3, 0.0), Vec2(20e3, 0.0), Vec2(-30e3, 0.0)};
  const Mat2 singular = epoch_fim(Vec2::Zero(), collinear, {}, uniform_suite(3, kAoa, paper_parameters()));
  EXPECT_TRUE(is_singular_fim(singular));
  EXPECT_TRUE(crlb_from_fim(singular).array().isNaN().all());
  EXPECT_TRUE(std::isinf(error_ellipse_area(singular)));
  EXPECT_TRUE(crlb_from_fim(Mat2::Zero()).array().isNaN().all());

  const std::vector<Vec2> spread{Vec2(10e3, 0.0), Vec2(0.0, 20e3), Vec2(-30e3, -5e3)};
  const Mat2 fim = epoch_fim(Vec2::Zero(), spread, {}, uniform_suite(3, kHybrid, paper_parameters()));
  EXPECT_FALSE(is_singular_fim(fim));
  EXPECT_TRUE(testing::matrices_near(crlb_from_fim(fim) * fim, Mat2::Identity(), 1e-12));
  EXPECT_NEAR(error_ellipse_area(fim), kPi / std::sqrt(fim.determinant()), 1e-12 * error_ellipse_area(fim));
}

// A_1σ of eq. (11) is π times the product of the CRLB ellipse's semi-axes.
TEST(Crlb, EllipseAreaIsPiTimesTheSemiAxesProduct) {
  const std::vector<Vec2> spread{Vec2(15e3, 3e3), Vec2(-2e3, 25e3), Vec2(-30e3, -5e3)};
  const Mat2 fim = epoch_fim(Vec2::Zero(), spread, {}, uniform_suite(3, kAoa, paper_parameters()));
  const Eigen::SelfAdjointEigenSolver<Mat2> eigen(crlb_from_fim(fim));
  const double semi_axes_product = std::sqrt(eigen.eigenvalues()[0] * eigen.eigenvalues()[1]);
  EXPECT_NEAR(error_ellipse_area(fim), kPi * semi_axes_product, 1e-9 * kPi * semi_axes_product);
}

}  // namespace
}  // namespace uavgeo
