#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "support/reference_cases.hpp"
#include "uavgeo/core/fim.hpp"
#include "uavgeo/core/information_criterion.hpp"
#include "uavgeo/core/planner.hpp"

namespace uavgeo {
namespace {

constexpr SensorSet kAoa{SensorKind::aoa};
constexpr SensorSet kScan{SensorKind::scan};
constexpr SensorSet kHybrid{SensorKind::aoa, SensorKind::scan};

// The paper's sensors on `layout`, both noise laws with range exponent γ.
SensorSuite paper_suite(std::vector<SensorSet> layout, int repeats = 1, double range_exponent = 1.0) {
  SensorParameters parameters{.omega = kPi, .beam_sign = 1.0};
  parameters.of(SensorKind::aoa) = {
      .sigma_ref = deg_to_rad(2.5), .reference_range = 50e3, .range_exponent = range_exponent};
  parameters.of(SensorKind::scan) = {.sigma_ref = 0.010, .reference_range = 50e3, .range_exponent = range_exponent};
  return SensorSuite(std::move(layout), parameters, repeats);
}

struct SensorMix {
  std::string name;
  std::vector<SensorSet> layout;
};

// AOA and hybrid teams of 2, 3 and 5 UAVs, scan teams of 3, 4 and 6 (two
// TOIs give one angle: a singular FIM), and the paper's figure-3 mix.
std::vector<SensorMix> sensor_mixes() {
  std::vector<SensorMix> mixes;
  for (const int uavs : {2, 3, 5}) {
    mixes.push_back({"aoa" + std::to_string(uavs), std::vector<SensorSet>(uavs, kAoa)});
    mixes.push_back({"scan" + std::to_string(uavs + 1), std::vector<SensorSet>(uavs + 1, kScan)});
    mixes.push_back({"hybrid" + std::to_string(uavs), std::vector<SensorSet>(uavs, kHybrid)});
  }
  mixes.push_back({"figure3", {kScan, kScan, kHybrid}});
  return mixes;
}

PlannerOptions options_with(std::vector<ThreatConfig> threats,
                            PlannerCriterion criterion = PlannerCriterion::d_optimal,
                            GradientMethod method = GradientMethod::analytic) {
  PlannerOptions options;
  options.threats = std::move(threats);
  options.criterion = criterion;
  options.gradient = method;
  return options;
}

std::string name_of(PlannerCriterion criterion) { return std::string(to_string(criterion)); }

Vec2 polar(double range, double angle) { return range * Vec2(std::cos(angle), std::sin(angle)); }

std::vector<Vec2> random_uavs(std::mt19937_64& engine, const Vec2& estimate, std::size_t count, double min_range,
                              double max_range) {
  std::uniform_real_distribution<double> range(min_range, max_range), angle(-kPi, kPi);
  std::vector<Vec2> uavs;
  for (std::size_t i = 0; i < count; ++i) uavs.push_back(estimate + polar(range(engine), angle(engine)));
  return uavs;
}

// The cumulative FIM of a few past epochs of one repeat each at the
// estimate, as the mission passes it for planner.fim = cumulative.
Mat2 past_epochs_fim(std::mt19937_64& engine, const Vec2& estimate, const SensorSuite& sensors, int epochs) {
  const SensorSuite once(sensors.layout(), sensors.parameters(), 1);
  Mat2 prior = Mat2::Zero();
  for (int k = 0; k < epochs; ++k) {
    const std::vector<Vec2> past = random_uavs(engine, estimate, sensors.layout().size(), 5e3, 80e3);
    prior += epoch_fim(estimate, past, {}, once);
  }
  return prior;
}

// The smallest length over which UAV i's terms of log J_c vary: its range to
// the estimate and its distance to every threat.
double length_scale(const Vec2& uav, const Vec2& estimate, const std::vector<ThreatConfig>& threats) {
  double scale = (uav - estimate).norm();
  for (const ThreatConfig& threat : threats) scale = std::min(scale, (uav - threat.position).norm());
  return scale;
}

// 4 det Φ / tr(Φ)² in (0, 1]: 1 for information alike in every direction,
// → 0 as the team's bearings about the estimate collapse onto one line; its
// square root is about the angular spread that keeps det Φ off zero.
double isotropy(const Mat2& fim) {
  const double trace = fim.trace();
  return 4.0 * (fim(0, 0) * fim(1, 1) - fim(0, 1) * fim(1, 0)) / (trace * trace);
}

// Central-difference steps of 1e-3 of each UAV's length scale: the shortest
// of its range shrunk by √isotropy (the distance over which it changes the
// team's angular spread by its own size), its range over 1 + β (eq. 15's
// shares d_i^β / Σ d^β vary that fast) and its distance to a threat.
// Truncation error ≈ 1e-6/6 of the gradient.
std::vector<double> central_steps(const Planner& planner, const std::vector<Vec2>& uavs, const Vec2& estimate,
                                  double beta, const Mat2& fim) {
  std::vector<double> steps;
  for (const Vec2& uav : uavs) {
    const double range = (uav - estimate).norm();
    double scale = range * std::min(std::sqrt(isotropy(fim)), 1.0 / (1.0 + beta));
    for (const ThreatConfig& threat : planner.options().threats)
      scale = std::min(scale, (uav - threat.position).norm());
    steps.push_back(1e-3 * scale);
  }
  return steps;
}

// What extrapolated_gradient with these steps cannot resolve: rounding of
// log J_c, ≈ 1e-16 |log J_c| per evaluation and up to ~1e-13/isotropy in
// log det Φ, over 2h, times 3 for the extrapolation, with a margin of 10. It
// only matters for a UAV whose block is all but zero (a far UAV with range
// exponent 2).
std::vector<double> rounding_floors(const std::vector<double>& steps, double log_objective, const Mat2& fim) {
  std::vector<double> floors;
  for (const double h : steps)
    floors.push_back(30.0 * (1e-16 * std::abs(log_objective) + 1e-13 / isotropy(fim)) / (2.0 * h));
  return floors;
}

std::vector<Vec2> central_difference_gradient(const Planner& planner, const std::vector<Vec2>& uavs,
                                              const Vec2& estimate, double beta, const Mat2& prior,
                                              const std::vector<double>& steps) {
  std::vector<Vec2> gradient(uavs.size());
  std::vector<Vec2> shifted = uavs;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      shifted[i][axis] = uavs[i][axis] + steps[i];
      const double forward = planner.log_objective(shifted, {}, estimate, beta, prior);
      shifted[i][axis] = uavs[i][axis] - steps[i];
      const double backward = planner.log_objective(shifted, {}, estimate, beta, prior);
      shifted[i][axis] = uavs[i][axis];
      gradient[i][axis] = (forward - backward) / (2.0 * steps[i]);
    }
  }
  return gradient;
}

// Richardson's extrapolation of central differences with steps h and h/2,
// (4 D(h/2) − D(h)) / 3, which cancels their O(h²) error. That error is
// 1e-6/6 of a block only where the block is as large as its length scale
// makes it; where its terms all but cancel (it happens under A-optimal, whose
// log det Φ and log trace Φ pull the same UAV both ways) the block is far
// smaller and plain differences miss 1e-5 of it. Rounding grows threefold.
std::vector<Vec2> extrapolated_gradient(const Planner& planner, const std::vector<Vec2>& uavs, const Vec2& estimate,
                                        double beta, const Mat2& prior, const std::vector<double>& steps) {
  std::vector<double> half_steps = steps;
  for (double& h : half_steps) h /= 2.0;
  const std::vector<Vec2> coarse = central_difference_gradient(planner, uavs, estimate, beta, prior, steps);
  const std::vector<Vec2> fine = central_difference_gradient(planner, uavs, estimate, beta, prior, half_steps);
  std::vector<Vec2> gradient(uavs.size());
  for (std::size_t i = 0; i < uavs.size(); ++i) gradient[i] = (4.0 * fine[i] - coarse[i]) / 3.0;
  return gradient;
}

std::vector<Vec2> planner_gradient(const Planner& planner, const std::vector<Vec2>& uavs, const Vec2& estimate,
                                   double beta, const Mat2& prior) {
  std::vector<Vec2> gradient(uavs.size(), Vec2::Zero());
  planner.gradient(uavs, {}, estimate, beta, prior, gradient);
  return gradient;
}

// Block i agrees to `relative_tolerance` of its norm, or to floors[i] where
// given and larger.
::testing::AssertionResult blocks_near(const std::vector<Vec2>& actual, const std::vector<Vec2>& expected,
                                       double relative_tolerance, const std::vector<double>& floors = {}) {
  for (std::size_t i = 0; i < actual.size(); ++i) {
    const double tolerance = std::max(relative_tolerance, floors.empty() ? 0.0 : floors[i] / expected[i].norm());
    ::testing::AssertionResult block = testing::matrices_near(actual[i], expected[i], tolerance);
    if (!block) return block << "\nUAV " << i;
  }
  return ::testing::AssertionSuccess();
}

// Analytic vs central differences over random geometries: every criterion,
// every sensor mix, β from 0 to 20, range exponents 0–2 (the weights'
// derivative), with and without threats and a cumulative prior.
TEST(PlannerGradient, AnalyticMatchesCentralDifferences) {
  int checked = 0;
  for (const PlannerCriterion criterion : kPlannerCriteria) {
    // The same geometries for every criterion.
    std::mt19937_64 engine(20240611);
    std::uniform_real_distribution<double> coordinate(-20e3, 20e3);
    for (const double range_exponent : {0.0, 1.0, 2.0}) {
      for (const SensorMix& mix : sensor_mixes()) {
        for (const double beta : {0.0, 1.0, 5.0, 10.0, 20.0}) {
          for (const bool with_threats : {false, true}) {
            for (const bool with_prior : {false, true}) {
              const Vec2 estimate(coordinate(engine), coordinate(engine));
              std::vector<ThreatConfig> threats;
              if (with_threats) {
                threats.push_back({.position = estimate + polar(15e3, 2.0), .kappa = 1000.0});
                threats.push_back({.position = estimate + polar(25e3, -1.0), .kappa = 5000.0});
              }
              const int repeats = 1 + checked % 2;
              const SensorSuite sensors = paper_suite(mix.layout, repeats, range_exponent);
              const Planner planner(sensors, options_with(threats, criterion));
              const Mat2 prior = with_prior ? past_epochs_fim(engine, estimate, sensors, 5) : Mat2::Zero();
              // Nearly singular teams, where double differences cannot resolve
              // the gradient, are the collinear test's business.
              std::vector<Vec2> uavs;
              Mat2 fim;
              do {
                uavs = random_uavs(engine, estimate, mix.layout.size(), 2e3, 100e3);
                fim = prior + epoch_fim(estimate, uavs, {}, sensors);
              } while (isotropy(fim) < 1e-2);
              SCOPED_TRACE(name_of(criterion) + " " + mix.name + " gamma " + std::to_string(range_exponent) + " beta " +
                           std::to_string(beta) + (with_threats ? " threats" : "") + (with_prior ? " prior" : ""));
              const double value = planner.log_objective(uavs, {}, estimate, beta, prior);
              ASSERT_TRUE(std::isfinite(value));
              const std::vector<double> steps = central_steps(planner, uavs, estimate, beta, fim);
              EXPECT_TRUE(blocks_near(planner_gradient(planner, uavs, estimate, beta, prior),
                                      extrapolated_gradient(planner, uavs, estimate, beta, prior, steps), 1e-5,
                                      rounding_floors(steps, value, fim)));
              ++checked;
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, static_cast<int>(kPlannerCriteria.size()) * 3 * 10 * 5 * 2 * 2);
}

// A UAV from 1 m to 2 km from a threat, where eq. (16)'s factor runs from
// ≈ x to ≈ 1 and its log from about −7 to nearly 0.
TEST(PlannerGradient, AnalyticMatchesCentralDifferencesNearThreats) {
  const Vec2 estimate(1000.0, -2000.0);
  const Vec2 threat(-19e3, 18e3);
  for (const double kappa : {1000.0, 5000.0}) {
    const SensorSuite sensors = paper_suite({kHybrid, kScan, kAoa}, 2);
    const Planner planner(sensors, options_with({{.position = threat, .kappa = kappa}}));
    for (const double distance : {1.0, 10.0, 100.0, 1000.0, 2000.0}) {
      for (const double angle : {0.3, 2.5, -1.7}) {
        const std::vector<Vec2> uavs{threat + polar(distance, angle), Vec2(-42e3, 30e3), Vec2(-44e3, 33e3)};
        const Mat2 fim = epoch_fim(estimate, uavs, {}, sensors);
        SCOPED_TRACE("kappa " + std::to_string(kappa) + " distance " + std::to_string(distance));
        ASSERT_TRUE(std::isfinite(planner.log_objective(uavs, {}, estimate, 10.0, Mat2::Zero())));
        EXPECT_TRUE(blocks_near(planner_gradient(planner, uavs, estimate, 10.0, Mat2::Zero()),
                                central_difference_gradient(planner, uavs, estimate, 10.0, Mat2::Zero(),
                                                            central_steps(planner, uavs, estimate, 10.0, fim)),
                                1e-5));
      }
    }
  }
}

// Forward differences with step h err by (h/2)·∂²f/∂x_k² + O(h²) in each
// coordinate; the test allows twice that leading term, ∂²f/∂x_k² taken by
// central second differences over 1e-2 of the UAV's length scale.
TEST(PlannerGradient, FiniteDifferenceOptionAgreesWithAnalytic) {
  std::mt19937_64 engine(77);
  const std::vector<ThreatConfig> threats{{.position = Vec2(-19e3, 18e3), .kappa = 1000.0},
                                          {.position = Vec2(-25e3, 2e3), .kappa = 5000.0}};
  for (const PlannerCriterion criterion : kPlannerCriteria) {
    for (const SensorMix& mix : sensor_mixes()) {
      const Planner analytic(paper_suite(mix.layout), options_with(threats, criterion));
      const Planner forward(paper_suite(mix.layout),
                            options_with(threats, criterion, GradientMethod::finite_difference));
      const double h = forward.options().finite_difference_step;
      ASSERT_EQ(h, 1.0);
      for (const double beta : {0.0, 10.0, 20.0}) {
        const Vec2 estimate(0.0, 0.0);
        std::vector<Vec2> uavs = random_uavs(engine, estimate, mix.layout.size(), 5e3, 60e3);
        const std::vector<Vec2> exact = planner_gradient(analytic, uavs, estimate, beta, Mat2::Zero());
        const std::vector<Vec2> approximate = planner_gradient(forward, uavs, estimate, beta, Mat2::Zero());
        const double center = analytic.log_objective(uavs, {}, estimate, beta, Mat2::Zero());
        for (std::size_t i = 0; i < uavs.size(); ++i) {
          const double step = 1e-2 * length_scale(uavs[i], estimate, threats);
          for (int axis = 0; axis < 2; ++axis) {
            SCOPED_TRACE(name_of(criterion) + " " + mix.name + " beta " + std::to_string(beta) + " UAV " +
                         std::to_string(i));
            const double original = uavs[i][axis];
            uavs[i][axis] = original + step;
            const double ahead = analytic.log_objective(uavs, {}, estimate, beta, Mat2::Zero());
            uavs[i][axis] = original - step;
            const double behind = analytic.log_objective(uavs, {}, estimate, beta, Mat2::Zero());
            uavs[i][axis] = original;
            const double curvature = (ahead - 2.0 * center + behind) / (step * step);
            const double error = approximate[i][axis] - exact[i][axis];
            EXPECT_LE(std::abs(error), h * std::abs(curvature)) << "curvature " << curvature;
            // The method really is the forward difference, not the analytic one.
            EXPECT_NE(error, 0.0);
          }
        }
      }
    }
  }
}

bool all_finite(const std::vector<Vec2>& blocks) {
  return std::all_of(blocks.begin(), blocks.end(), [](const Vec2& g) { return g.allFinite(); });
}
bool none_finite(const std::vector<Vec2>& blocks) {
  return std::none_of(blocks.begin(), blocks.end(), [](const Vec2& g) { return g.allFinite(); });
}

// Stress geometries of SPEC §6: β = 20 at 100 km and more (d^β ≥ 1e100, det Φ
// about 1e-20 m⁻⁴), a UAV 1 m and 1 mm from a threat, a UAV 1 km from the
// estimate; with and without a prior.
TEST(PlannerObjective, FiniteInStressGeometries) {
  const Vec2 estimate(0.0, 0.0);
  const Vec2 threat(-19e3, 18e3);
  const std::vector<SensorSet> layout{kHybrid, kScan, kAoa};
  const Planner planner(paper_suite(layout), options_with({{.position = threat, .kappa = 1000.0}}));
  const std::vector<std::vector<Vec2>> geometries{
      {polar(100e3, 0.1), polar(100e3, 2.2), polar(100e3, -2.0)},
      {polar(400e3, 0.1), polar(350e3, 0.2), polar(380e3, 0.25)},
      {threat + Vec2(1.0, 0.0), polar(30e3, 1.0), polar(40e3, -1.0)},
      {threat + Vec2(0.0, 1e-3), polar(100e3, 1.0), polar(40e3, -1.0)},
      {polar(1e3, 0.0), polar(5e3, 2.0), polar(100e3, -2.0)},
  };
  for (const std::vector<Vec2>& uavs : geometries) {
    for (const double beta : {0.0, 20.0}) {
      for (const Mat2& prior : {Mat2(Mat2::Zero()), Mat2(epoch_fim(estimate, uavs, {}, paper_suite(layout, 3)))}) {
        SCOPED_TRACE("UAV 0 at " + std::to_string(uavs[0].x()) + ", " + std::to_string(uavs[0].y()) + " beta " +
                     std::to_string(beta));
        EXPECT_TRUE(std::isfinite(planner.log_objective(uavs, {}, estimate, beta, prior)));
        EXPECT_TRUE(all_finite(planner_gradient(planner, uavs, estimate, beta, prior)));
      }
    }
  }
}

// Eqs. (15)–(16) against their closed forms, where the naive forms fail:
// Σ d^β = 3·(1e5)^100 overflows a double, and a UAV 1 mm from a threat leaves
// 1 − e^{−x} with x = 1e-6.
TEST(PlannerObjective, RangeAndThreatTermsMatchClosedForms) {
  const SensorSuite sensors = paper_suite({kHybrid, kHybrid, kHybrid});
  const Vec2 estimate(2000.0, 1000.0);
  const double range = 100e3;
  const std::vector<Vec2> uavs{estimate + polar(range, 0.0), estimate + polar(range, 2.1),
                               estimate + polar(range, -2.0)};
  const Planner bare(sensors, PlannerOptions{});
  const Mat2 fim = epoch_fim(estimate, uavs, {}, sensors);
  const double log_det = std::log(fim(0, 0) * fim(1, 1) - fim(0, 1) * fim(1, 0));
  EXPECT_NEAR(bare.log_objective(uavs, {}, estimate, 0.0, Mat2::Zero()), log_det - std::log(3.0), 1e-12);
  const double beta = 100.0;
  EXPECT_NEAR(bare.log_objective(uavs, {}, estimate, beta, Mat2::Zero()),
              log_det - std::log(3.0) - beta * std::log(range), 1e-12 * beta * std::log(range));
  EXPECT_TRUE(all_finite(planner_gradient(bare, uavs, estimate, beta, Mat2::Zero())));

  const double kappa = 1000.0;
  const std::vector<ThreatConfig> threats{{.position = uavs[0] + Vec2(0.0, 1e-3), .kappa = kappa},
                                          {.position = uavs[1] + Vec2(700.0, 0.0), .kappa = kappa}};
  const Planner guarded(sensors, options_with(threats));
  long double expected = 0.0L;
  for (const ThreatConfig& threat : threats) {
    for (const Vec2& uav : uavs) {
      const long double x = static_cast<long double>((uav - threat.position).norm()) / kappa;
      expected += std::log(1.0L - std::exp(-x));
    }
  }
  EXPECT_NEAR(guarded.log_objective(uavs, {}, estimate, 0.0, Mat2::Zero()) -
                  bare.log_objective(uavs, {}, estimate, 0.0, Mat2::Zero()),
              static_cast<double>(expected), 1e-12 * std::abs(static_cast<double>(expected)));
}

// A-optimal (SPEC §14) against the CRLB it bounds, Φ⁻¹ taken by Eigen's
// inverse: exp(log J_T) = 1 / trace Φ⁻¹, so ordering FIMs by log J_T orders
// their CRLB traces the other way round. D-optimal is log det Φ (eq. 14).
TEST(InformationCriterion, AOptimalOrdersByTheCrlbTrace) {
  std::mt19937_64 engine(14);
  const SensorSuite sensors = paper_suite({kHybrid, kScan, kAoa});
  std::vector<Mat2> fims;
  for (int k = 0; k < 200; ++k) {
    fims.push_back(epoch_fim(Vec2::Zero(), random_uavs(engine, Vec2::Zero(), 3, 2e3, 100e3), {}, sensors));
    ASSERT_FALSE(is_singular_fim(fims.back()));
  }
  for (const Mat2& fim : fims) {
    const double a_optimal = log_information(PlannerCriterion::a_optimal, fim);
    EXPECT_NEAR(a_optimal, -std::log(crlb_from_fim(fim).trace()), 1e-12);
    EXPECT_NEAR(a_optimal, std::log(fim.determinant()) - std::log(fim.trace()), 1e-12);
    EXPECT_DOUBLE_EQ(log_information(PlannerCriterion::d_optimal, fim), std::log(fim.determinant()));
  }
  int disagreements = 0;
  for (const Mat2& first : fims) {
    for (const Mat2& second : fims) {
      const double first_trace = crlb_from_fim(first).trace();
      const double second_trace = crlb_from_fim(second).trace();
      if (std::abs(first_trace - second_trace) < 1e-9 * first_trace) continue;
      const bool a_prefers_first = log_information(PlannerCriterion::a_optimal, first) >
                                   log_information(PlannerCriterion::a_optimal, second);
      EXPECT_EQ(a_prefers_first, first_trace < second_trace);
      const bool d_prefers_first = log_information(PlannerCriterion::d_optimal, first) >
                                   log_information(PlannerCriterion::d_optimal, second);
      disagreements += a_prefers_first != d_prefers_first;
    }
  }
  // They are different criteria: an elongated ellipse of twice the
  // information volume (det 2 against 1) has the larger CRLB trace (50.01
  // against 2), and the random teams hold such pairs too.
  const Mat2 round = Mat2::Identity();
  const Mat2 elongated = Vec2(100.0, 0.02).asDiagonal();
  EXPECT_GT(log_information(PlannerCriterion::d_optimal, elongated),
            log_information(PlannerCriterion::d_optimal, round));
  EXPECT_LT(log_information(PlannerCriterion::a_optimal, elongated),
            log_information(PlannerCriterion::a_optimal, round));
  EXPECT_GT(disagreements, 0);
}

// A singular Φ is −∞ under every criterion, a zero one included, where
// log det Φ − log trace Φ would be −∞ − (−∞) = NaN; and no UAV gets a
// direction from it.
TEST(PlannerObjective, SingularFimIsMinusInfinityUnderEveryCriterion) {
  constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();
  const std::vector<Vec2> on_line{Vec2(10e3, 0.0), Vec2(20e3, 0.0), Vec2(35e3, 0.0)};
  for (const PlannerCriterion criterion : kPlannerCriteria) {
    SCOPED_TRACE(name_of(criterion));
    EXPECT_EQ(log_information(criterion, Mat2(Mat2::Zero())), kMinusInfinity);
    EXPECT_EQ(log_information(criterion, Mat2(Vec2(1.0, 2.0) * Vec2(1.0, 2.0).transpose())), kMinusInfinity);
    const Planner collinear(paper_suite({kAoa, kAoa, kAoa}), options_with({}, criterion));
    EXPECT_EQ(collinear.log_objective(on_line, {}, Vec2::Zero(), 0.0, Mat2::Zero()), kMinusInfinity);
    EXPECT_TRUE(none_finite(planner_gradient(collinear, on_line, Vec2::Zero(), 0.0, Mat2::Zero())));
    // A lone scan UAV measures nothing (SPEC §3.3): Φ = 0 exactly.
    const Planner lone_scan(paper_suite({kScan}), options_with({}, criterion));
    const std::vector<Vec2> lone{Vec2(10e3, 5e3)};
    EXPECT_EQ(lone_scan.log_objective(lone, {}, Vec2::Zero(), 0.0, Mat2::Zero()), kMinusInfinity);
    EXPECT_TRUE(none_finite(planner_gradient(lone_scan, lone, Vec2::Zero(), 0.0, Mat2::Zero())));
  }
}

// AOA UAVs on one line through the estimate: det Φ = 0 exactly, so log J_c is
// −∞ and no block has a direction. Moved off the line by a little, the
// objective is finite, the gradient finite, and it says the right thing: the
// off-line UAV leaves the line and the step raises the objective.
TEST(PlannerObjective, CollinearIsMinusInfinityOnlyOnTheLine) {
  const Planner planner(paper_suite({kAoa, kAoa, kAoa}), PlannerOptions{});
  const Vec2 estimate(3000.0, -4000.0);
  const Vec2 along = Vec2(0.6, 0.8);
  const Vec2 across = Vec2(-0.8, 0.6);
  const auto team = [&](double offset) {
    return std::vector<Vec2>{estimate + 10e3 * along, estimate + 20e3 * along + offset * across,
                             estimate + 35e3 * along};
  };
  const std::vector<Vec2> on_line{Vec2(10e3, 0.0), Vec2(20e3, 0.0), Vec2(35e3, 0.0)};
  EXPECT_EQ(planner.log_objective(on_line, {}, Vec2::Zero(), 0.0, Mat2::Zero()),
            -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(none_finite(planner_gradient(planner, on_line, Vec2::Zero(), 0.0, Mat2::Zero())));

  for (const double offset : {1e-3, 1.0, 10.0, 100.0}) {
    SCOPED_TRACE("offset " + std::to_string(offset));
    std::vector<Vec2> uavs = team(offset);
    const double before = planner.log_objective(uavs, {}, estimate, 0.0, Mat2::Zero());
    ASSERT_TRUE(std::isfinite(before));
    const std::vector<Vec2> gradient = planner_gradient(planner, uavs, estimate, 0.0, Mat2::Zero());
    ASSERT_TRUE(all_finite(gradient));
    EXPECT_GT(gradient[1].dot(across), 0.0);
    std::vector<Vec2> headings(3, Vec2::Zero());
    std::vector<std::uint8_t> projected(3);
    planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), projected);
    EXPECT_GT(planner.log_objective(uavs, {}, estimate, 0.0, Mat2::Zero()), before);
  }
  // The team spans an angle δ = offset / 20 km about the estimate, which UAV i
  // at range r_i covers in δ·r_i: central steps of 1e-3 of that (truncation
  // 2e-7). The entries of Φ carry rounding of ~1e-15 of their size, so the
  // double log det carries ~1e-15/δ², which these differences resolve to 1e-5
  // from δ ≈ 5e-3 (100 m) up; the dual numbers themselves stay accurate below
  // that (checked against long double while writing this test).
  for (const double offset : {100.0, 1000.0}) {
    const std::vector<Vec2> uavs = team(offset);
    std::vector<double> steps;
    for (const Vec2& uav : uavs) steps.push_back(1e-3 * offset * (uav - estimate).norm() / 20e3);
    EXPECT_TRUE(blocks_near(planner_gradient(planner, uavs, estimate, 0.0, Mat2::Zero()),
                            central_difference_gradient(planner, uavs, estimate, 0.0, Mat2::Zero(), steps), 1e-5))
        << "offset " << offset;
  }
}

// Golden steps from the independent reference (tests/data/REFERENCE.md).
TEST(PlannerStep, MatchesReferenceSteps) {
  const auto cases = testing::load_reference("planner_step.json");
  ASSERT_EQ(cases.size(), 18u);
  int projected_total = 0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto& reference = cases[c];
    SCOPED_TRACE("case " + std::to_string(c));
    PlannerOptions options;
    options.step_length = reference.at("speed").get<double>() * reference.at("update_interval").get<double>();
    options.min_range = reference.at("min_range").get<double>();
    for (const auto& threat : reference.at("threats"))
      options.threats.push_back({.position = testing::to_vec2(threat), .kappa = threat.at(2).get<double>()});
    const Planner planner(testing::to_suite(reference), options);
    std::vector<Vec2> uavs = testing::to_positions(reference.at("uav_positions"));
    std::vector<Vec2> headings(uavs.size(), Vec2::Zero());
    std::vector<std::uint8_t> projected(uavs.size(), 7);
    planner.step(uavs, headings, {}, testing::to_vec2(reference.at("emitter_estimate")),
                 reference.at("beta").get<double>(), Mat2::Zero(), projected);
    const std::vector<Vec2> expected = testing::to_positions(reference.at("next_uav_positions"));
    int projected_here = 0;
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      EXPECT_LT((uavs[i] - expected[i]).norm(), 1e-3) << "UAV " << i << " at\n" << uavs[i] << "\nexpected\n"
                                                     << expected[i];
      // Nothing but d_min constrains these steps, so the flag is bit 1 or none.
      EXPECT_EQ(projected[i], reference.at("projected").at(i).get<bool>() ? kFlagMinRange : 0) << "UAV " << i;
      projected_here += projected[i];
    }
    projected_total += projected_here;
  }
  EXPECT_GT(projected_total, 0);
}

// Eq. (13)'s normalization and eq. (17)'s projection over many steps of every
// sensor mix: a UAV moves exactly step_length, or ends exactly on the d_min
// circle; its heading is the unit direction of that move.
TEST(PlannerStep, EveryUavMovesStepLengthUnlessProjected) {
  std::mt19937_64 engine(5);
  const Planner planner_template(paper_suite({kAoa}), PlannerOptions{});
  const double step_length = planner_template.options().step_length;
  const double min_range = planner_template.options().min_range;
  ASSERT_EQ(step_length, 900.0);
  int projected_moves = 0;
  int free_moves = 0;
  for (const SensorMix& mix : sensor_mixes()) {
    const Planner planner(paper_suite(mix.layout), options_with({{.position = Vec2(-19e3, 18e3), .kappa = 1000.0}}));
    for (const double beta : {0.0, 10.0, 20.0}) {
      const Vec2 estimate(-2e3, 1e3);
      std::vector<Vec2> uavs = random_uavs(engine, estimate, mix.layout.size(), 3e3, 15e3);
      std::vector<Vec2> headings(uavs.size(), Vec2::Zero());
      std::vector<std::uint8_t> projected(uavs.size());
      for (int k = 0; k < 12; ++k) {
        const std::vector<Vec2> before = uavs;
        planner.step(uavs, headings, {}, estimate, beta, Mat2::Zero(), projected);
        for (std::size_t i = 0; i < uavs.size(); ++i) {
          SCOPED_TRACE(mix.name + " beta " + std::to_string(beta) + " step " + std::to_string(k) + " UAV " +
                       std::to_string(i));
          const Vec2 moved = uavs[i] - before[i];
          if (projected[i]) {
            EXPECT_NEAR((uavs[i] - estimate).norm(), min_range, 1e-9 * min_range);
            ++projected_moves;
          } else {
            EXPECT_NEAR(moved.norm(), step_length, 1e-9 * step_length);
            EXPECT_GE((uavs[i] - estimate).norm(), min_range);
            ++free_moves;
          }
          EXPECT_NEAR(headings[i].norm(), 1.0, 1e-12);
          EXPECT_TRUE(testing::matrices_near(headings[i], moved.normalized(), 1e-12));
        }
      }
    }
  }
  EXPECT_GT(projected_moves, 100);
  EXPECT_GT(free_moves, 100);
}

// planner.fim = cumulative: the past epochs' information changes where the
// next epoch is most useful. The cumulative step is first-order optimal for
// log det(prior + Φ), so it gains more of it than the instantaneous step does.
TEST(PlannerStep, CumulativePriorChangesTheStep) {
  const SensorSuite sensors = paper_suite({kScan, kScan, kHybrid});
  const Planner planner(sensors, PlannerOptions{});
  const Vec2 estimate(0.0, 0.0);
  const std::vector<Vec2> start{Vec2(-45e3, 25e3), Vec2(-42e3, 30e3), Vec2(-44e3, 33e3)};
  // Thirty past epochs from a team due south of the estimate.
  const std::vector<Vec2> south{Vec2(-3e3, -20e3), Vec2(0.0, -22e3), Vec2(3e3, -20e3)};
  const Mat2 prior = 30.0 * epoch_fim(estimate, south, {}, sensors);

  const auto step_from_start = [&](const Mat2& p) {
    std::vector<Vec2> uavs = start;
    std::vector<Vec2> headings(3, Vec2::Zero());
    std::vector<std::uint8_t> projected(3);
    planner.step(uavs, headings, {}, estimate, 0.0, p, projected);
    return uavs;
  };
  const std::vector<Vec2> instantaneous = step_from_start(Mat2::Zero());
  const std::vector<Vec2> cumulative = step_from_start(prior);
  double largest_difference = 0.0;
  for (std::size_t i = 0; i < 3; ++i) largest_difference = std::max(largest_difference, (cumulative[i] - instantaneous[i]).norm());
  EXPECT_GT(largest_difference, 100.0);
  EXPECT_GT(planner.log_objective(cumulative, {}, estimate, 0.0, prior),
            planner.log_objective(instantaneous, {}, estimate, 0.0, prior));
}

// Each UAV's step is along its own block of its criterion's gradient, which
// (Cauchy–Schwarz, block by block) gains that criterion at least as much to
// first order as any other step of the same lengths. From the paper's start,
// whose bearings span 20° and whose error ellipse is long, the A-optimal step
// so leaves the smaller CRLB trace and the D-optimal step the larger det Φ.
TEST(PlannerStep, EachCriterionsStepGainsItsOwnCriterionMost) {
  const SensorSuite sensors = paper_suite({kAoa, kAoa, kAoa});
  const Vec2 estimate(0.0, 0.0);
  const std::vector<Vec2> start{Vec2(-45e3, 25e3), Vec2(-42e3, 30e3), Vec2(-44e3, 33e3)};
  const auto step_under = [&](PlannerCriterion criterion) {
    const Planner planner(sensors, options_with({}, criterion));
    std::vector<Vec2> uavs = start;
    std::vector<Vec2> headings(3, Vec2::Zero());
    std::vector<std::uint8_t> projected(3);
    planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), projected);
    return epoch_fim(estimate, uavs, {}, sensors);
  };
  const Mat2 d_optimal = step_under(PlannerCriterion::d_optimal);
  const Mat2 a_optimal = step_under(PlannerCriterion::a_optimal);
  EXPECT_LT(crlb_from_fim(a_optimal).trace(), crlb_from_fim(d_optimal).trace());
  EXPECT_GT(d_optimal.determinant(), a_optimal.determinant());
}

// A UAV sitting exactly on a threat has log J_c = −∞ through its own factor of
// eq. (16) only: its block is non-finite, the others stay usable.
TEST(PlannerStep, NonFiniteBlockKeepsHeading) {
  const Vec2 threat(-19e3, 18e3);
  const Planner planner(paper_suite({kHybrid, kHybrid, kHybrid}),
                        options_with({{.position = threat, .kappa = 1000.0}}));
  const Vec2 estimate(0.0, 0.0);
  const std::vector<Vec2> start{threat, Vec2(-42e3, 30e3), Vec2(-44e3, 33e3)};
  const std::vector<Vec2> gradient = planner_gradient(planner, start, estimate, 5.0, Mat2::Zero());
  ASSERT_FALSE(gradient[0].allFinite());
  ASSERT_TRUE(gradient[1].allFinite() && gradient[2].allFinite());

  for (const Vec2& previous_heading : {Vec2(0.6, -0.8), Vec2(Vec2::Zero())}) {
    std::vector<Vec2> uavs = start;
    std::vector<Vec2> headings{previous_heading, Vec2::Zero(), Vec2::Zero()};
    std::vector<std::uint8_t> projected(3);
    planner.step(uavs, headings, {}, estimate, 5.0, Mat2::Zero(), projected);
    EXPECT_TRUE(testing::matrices_near(uavs[0], threat + 900.0 * previous_heading, 1e-15));
    EXPECT_EQ(headings[0], previous_heading);
    for (std::size_t i = 1; i < 3; ++i) {
      EXPECT_TRUE(testing::matrices_near(uavs[i], start[i] + 900.0 * gradient[i].normalized(), 1e-14));
      EXPECT_TRUE(testing::matrices_near(headings[i], gradient[i].normalized(), 1e-12));
    }
  }
}

// A lone scan sensor adds nothing to Φ (one TOI says nothing without the beam's
// start time, SPEC §3.3), so with β = 0 and no threats its UAV's block is
// exactly zero: it keeps its heading, or holds before its first move.
TEST(PlannerStep, ZeroBlockKeepsHeading) {
  const Planner planner(paper_suite({kAoa, kAoa, kScan}), PlannerOptions{});
  const Vec2 estimate(0.0, 0.0);
  const std::vector<Vec2> start{Vec2(-45e3, 25e3), Vec2(-42e3, 30e3), Vec2(-44e3, 33e3)};
  const std::vector<Vec2> gradient = planner_gradient(planner, start, estimate, 0.0, Mat2::Zero());
  ASSERT_EQ(gradient[2], Vec2::Zero());
  ASSERT_GT(gradient[0].norm(), 0.0);

  for (const Vec2& previous_heading : {Vec2(-1.0, 0.0), Vec2(Vec2::Zero())}) {
    std::vector<Vec2> uavs = start;
    std::vector<Vec2> headings{Vec2(0.0, 1.0), Vec2::Zero(), previous_heading};
    std::vector<std::uint8_t> projected(3);
    planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), projected);
    EXPECT_EQ(uavs[2], start[2] + 900.0 * previous_heading);
    EXPECT_EQ(headings[2], previous_heading);
    // A usable block overrides the previous heading.
    EXPECT_TRUE(testing::matrices_near(headings[0], gradient[0].normalized(), 1e-12));
  }
}

// A singular FIM leaves no UAV a direction: each keeps its heading or holds.
TEST(PlannerStep, SingularFimKeepsEveryHeading) {
  const Planner planner(paper_suite({kAoa, kAoa, kAoa}), PlannerOptions{});
  std::vector<Vec2> uavs{Vec2(10e3, 0.0), Vec2(20e3, 0.0), Vec2(35e3, 0.0)};
  const std::vector<Vec2> start = uavs;
  std::vector<Vec2> headings{Vec2(0.0, 1.0), Vec2::Zero(), Vec2(-0.6, 0.8)};
  const std::vector<Vec2> start_headings = headings;
  std::vector<std::uint8_t> projected(3);
  planner.step(uavs, headings, {}, Vec2::Zero(), 10.0, Mat2::Zero(), projected);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(uavs[i], start[i] + 900.0 * start_headings[i]);
    EXPECT_EQ(headings[i], start_headings[i]);
  }
}

// The heading is the direction of the move actually made: a UAV projected by
// eq. (17) heads along the chord it flew, not along its gradient.
TEST(PlannerStep, ProjectedHeadingIsTheDirectionMoved) {
  const Planner planner(paper_suite({kScan, kScan, kScan}), PlannerOptions{});
  const Vec2 estimate(1000.0, 2000.0);
  std::vector<Vec2> uavs{estimate + polar(5200.0, 0.0), estimate + polar(30e3, 2.1), estimate + polar(30e3, -1.5)};
  const std::vector<Vec2> start = uavs;
  const std::vector<Vec2> gradient = planner_gradient(planner, uavs, estimate, 20.0, Mat2::Zero());
  std::vector<Vec2> headings(3, Vec2::Zero());
  std::vector<std::uint8_t> projected(3);
  planner.step(uavs, headings, {}, estimate, 20.0, Mat2::Zero(), projected);
  ASSERT_EQ(projected[0], kFlagMinRange);
  EXPECT_EQ(projected[1] | projected[2], 0);
  const Vec2 moved = uavs[0] - start[0];
  EXPECT_LT(moved.norm(), 900.0);
  EXPECT_TRUE(testing::matrices_near(headings[0], moved.normalized(), 1e-12));
  EXPECT_GT((headings[0] - gradient[0].normalized()).norm(), 1e-3);
}

TEST(PlannerCoast, MovesAlongHeadingsOrHolds) {
  const Planner planner(paper_suite({kAoa, kAoa, kAoa}), PlannerOptions{});
  std::vector<Vec2> uavs{Vec2(1.0, 2.0), Vec2(-3.0, 4.0), Vec2(5.0, -6.0)};
  const std::vector<Vec2> start_headings{Vec2(0.6, 0.8), Vec2::Zero(), Vec2(-1.0, 0.0)};
  std::vector<Vec2> headings = start_headings;
  std::vector<std::uint8_t> flags(3, 7);
  planner.coast(uavs, headings, flags);
  EXPECT_EQ(uavs[0], Vec2(1.0 + 540.0, 2.0 + 720.0));
  EXPECT_EQ(uavs[1], Vec2(-3.0, 4.0));
  EXPECT_EQ(uavs[2], Vec2(5.0 - 900.0, -6.0));
  // Straight on, bit for bit: a renormalized heading would drift in its last bits.
  EXPECT_EQ(headings, start_headings);
  EXPECT_EQ(flags, std::vector<std::uint8_t>(3, 0));
}

TEST(PlannerBeta, RampsLinearlyToBetaMaxThenStaysFlat) {
  PlannerConfig planner{.beta_max = 10.0, .beta_ramp_waypoints = 150};
  EXPECT_EQ(beta_at(planner, 0, 250), 0.0);
  EXPECT_DOUBLE_EQ(beta_at(planner, 75, 250), 10.0 * 75.0 / 149.0);
  EXPECT_EQ(beta_at(planner, 149, 250), 10.0);
  EXPECT_EQ(beta_at(planner, 249, 250), 10.0);
  double previous = -1.0;
  for (int w = 0; w < 250; ++w) {
    const double beta = beta_at(planner, w, 250);
    EXPECT_GE(beta, previous);
    previous = beta;
  }

  planner.beta_ramp_waypoints.reset();  // default: the phase's own length
  EXPECT_EQ(beta_at(planner, 0, 100), 0.0);
  EXPECT_DOUBLE_EQ(beta_at(planner, 33, 100), 10.0 * 33.0 / 99.0);
  EXPECT_LT(beta_at(planner, 98, 100), 10.0);
  EXPECT_EQ(beta_at(planner, 99, 100), 10.0);
  EXPECT_EQ(beta_at(planner, 0, 1), 10.0);

  planner.beta_ramp_waypoints = 1;
  EXPECT_EQ(beta_at(planner, 0, 250), 10.0);
  planner.beta_max = 0.0;
  EXPECT_EQ(beta_at(planner, 100, 250), 0.0);
}

TEST(PlannerOptionsTest, FromConfig) {
  MissionConfig config;
  EXPECT_EQ(PlannerOptions{}.criterion, PlannerCriterion::d_optimal);
  EXPECT_EQ(PlannerOptions::from_config(config).criterion, PlannerCriterion::d_optimal);
  config.planner.criterion = PlannerCriterion::a_optimal;
  config.platform = {.speed = 25.0, .update_interval = 40.0};
  config.planner.min_range = 3000.0;
  config.planner.gradient = GradientMethod::finite_difference;
  config.threats = {{.position = Vec2(1.0, 2.0), .kappa = 5000.0}};
  const PlannerOptions options = PlannerOptions::from_config(config);
  EXPECT_EQ(options.step_length, 1000.0);
  EXPECT_EQ(options.min_range, 3000.0);
  EXPECT_EQ(options.criterion, PlannerCriterion::a_optimal);
  EXPECT_EQ(options.gradient, GradientMethod::finite_difference);
  ASSERT_EQ(options.threats.size(), 1u);
  EXPECT_EQ(options.threats[0].position, Vec2(1.0, 2.0));
  EXPECT_EQ(options.threats[0].kappa, 5000.0);
}

}  // namespace
}  // namespace uavgeo
