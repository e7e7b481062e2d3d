// The planner's vehicle limits, separation, conflict rule and orbit baseline
// (SPEC §14), and the D-optimal geometries it reaches (Bishop et al.,
// Automatica 2010).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uavgeo/core/planner.hpp"

namespace uavgeo {
namespace {

constexpr SensorSet kAoa{SensorKind::aoa};

// Default noise laws (range exponent 1): UAVs at one range weigh alike.
SensorSuite suite_of(SensorSet kind, std::size_t uavs) {
  return SensorSuite(std::vector<SensorSet>(uavs, kind), SensorParameters{}, 1);
}

Vec2 polar(double range, double angle) { return range * Vec2(std::cos(angle), std::sin(angle)); }

double heading_turn(const Vec2& from, const Vec2& to) {
  return std::atan2(from.x() * to.y() - from.y() * to.x(), from.dot(to));
}

double min_pairwise_distance(const std::vector<Vec2>& uavs) {
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    for (std::size_t j = i + 1; j < uavs.size(); ++j) nearest = std::min(nearest, (uavs[i] - uavs[j]).norm());
  }
  return nearest;
}

// Starts each UAV heading straight away from the estimate, so that the
// criterion, which pulls it in, asks for a half turn.
TEST(PlannerTurnLimit, NoFreeStepTurnsMoreThanTheLimitAndTheLimitBinds) {
  PlannerOptions options;
  options.max_turn = deg_to_rad(15.0);
  const Planner planner(suite_of(kAoa, 3), options);
  const Vec2 estimate(1000.0, -2000.0);
  std::vector<Vec2> uavs{estimate + polar(40e3, 0.3), estimate + polar(45e3, 1.4), estimate + polar(50e3, 2.9)};
  std::vector<Vec2> headings;
  for (const Vec2& uav : uavs) headings.push_back((uav - estimate).normalized());
  std::vector<std::uint8_t> flags(3);
  int bound = 0;
  int free = 0;
  for (int k = 0; k < 120; ++k) {
    const std::vector<Vec2> before = headings;
    planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), flags);
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      SCOPED_TRACE("step " + std::to_string(k) + " UAV " + std::to_string(i));
      EXPECT_EQ(flags[i] & (kFlagSeparation | kFlagRelaxed), 0);
      if (flags[i] & kFlagMinRange) continue;  // eq. (17) may turn a move further
      const double turn = std::abs(heading_turn(before[i], headings[i]));
      EXPECT_LE(turn, options.max_turn + 1e-9);
      if (flags[i] & kFlagTurnLimit) {
        EXPECT_NEAR(turn, options.max_turn, 1e-9);  // rotated toward the heading until exactly at the limit
        ++bound;
      } else {
        ++free;
      }
    }
  }
  EXPECT_GE(bound, 3 * 10);  // a half turn takes 12 updates at 15°
  EXPECT_GT(free, 100);
}

TEST(PlannerTurnLimit, TheFirstHeadingIsFreeAndZeroFliesStraightOn) {
  PlannerOptions options;
  options.max_turn = 0.0;
  const Planner planner(suite_of(kAoa, 2), options);
  const Vec2 estimate(0.0, 0.0);
  std::vector<Vec2> uavs{Vec2(-30e3, 20e3), Vec2(-28e3, 26e3)};
  std::vector<Vec2> headings(2, Vec2::Zero());
  std::vector<std::uint8_t> flags(2);
  std::vector<Vec2> gradient(2);
  planner.gradient(uavs, {}, estimate, 0.0, Mat2::Zero(), gradient);
  const std::vector<Vec2> start = uavs;
  planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), flags);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(flags[i], 0);
    EXPECT_NEAR((headings[i] - gradient[i].normalized()).norm(), 0.0, 1e-12);
  }
  const std::vector<Vec2> first_headings = headings;
  for (int k = 0; k < 5; ++k) planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), flags);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(flags[i], kFlagTurnLimit);
    EXPECT_NEAR((uavs[i] - (start[i] + 6 * 900.0 * first_headings[i])).norm(), 0.0, 1e-6);
  }
}

// Teams of 4–6 starting in a tight line, all pulled toward one point: without
// the separation they close to within a few hundred metres.
TEST(PlannerSeparation, HoldsAfterEveryUpdateOfWholeMissionsOfFourToSixUavs) {
  for (const std::size_t n : {4u, 5u, 6u}) {
    for (const double beta : {0.0, 10.0}) {
      SCOPED_TRACE(std::to_string(n) + " UAVs, beta " + std::to_string(beta));
      const auto fly = [&](double separation) {
        PlannerOptions options;
        options.min_separation = separation;
        const Planner planner(suite_of(kAoa, n), options);
        std::vector<Vec2> uavs;
        for (std::size_t i = 0; i < n; ++i) uavs.push_back(Vec2(-45e3 + 1100.0 * static_cast<double>(i), 25e3));
        std::vector<Vec2> headings(n, Vec2::Zero());
        std::vector<std::uint8_t> flags(n);
        double closest = min_pairwise_distance(uavs);
        int turned = 0;
        for (int k = 0; k < 250; ++k) {
          planner.step(uavs, headings, {}, Vec2::Zero(), beta, Mat2::Zero(), flags);
          closest = std::min(closest, min_pairwise_distance(uavs));
          for (const std::uint8_t flag : flags) {
            EXPECT_EQ(flag & kFlagRelaxed, 0);
            turned += (flag & kFlagSeparation) != 0;
          }
        }
        return std::pair{closest, turned};
      };
      const auto [free_closest, free_turned] = fly(0.0);
      EXPECT_LT(free_closest, 500.0);
      EXPECT_EQ(free_turned, 0);
      const auto [closest, turned] = fly(1000.0);
      EXPECT_GE(closest, 1000.0);
      EXPECT_GT(turned, 0);
    }
  }
}

// Coasting: UAV 0 holds at the origin, UAV 1 flies straight at it from
// 1.5 km with a 15° turn limit and 1 km separation. No heading within the
// limit keeps 1 km (the best, 15°, lands 672 m away), so the rule gives up
// the turn limit, for the least turn that does: cos δ = (1500² + 900² −
// 1000²) / (2·1500·900), δ = 40.27°, counter-clockwise on the tie.
TEST(PlannerConflicts, TheTurnLimitGivesWayToTheSeparation) {
  PlannerOptions options;
  options.max_turn = deg_to_rad(15.0);
  options.min_separation = 1000.0;
  const Planner planner(suite_of(kAoa, 2), options);
  std::vector<Vec2> uavs{Vec2(0.0, 0.0), Vec2(-1500.0, 0.0)};
  std::vector<Vec2> headings{Vec2::Zero(), Vec2::UnitX()};
  std::vector<std::uint8_t> flags(2);
  planner.coast(uavs, headings, flags);
  EXPECT_EQ(flags[0], 0);
  EXPECT_EQ(flags[1], kFlagSeparation | kFlagRelaxed);
  const double expected = std::acos((1500.0 * 1500.0 + 900.0 * 900.0 - 1000.0 * 1000.0) / (2.0 * 1500.0 * 900.0));
  EXPECT_NEAR(std::atan2(headings[1].y(), headings[1].x()), expected, 1e-8);
  EXPECT_GE(uavs[1].norm(), 1000.0);
  EXPECT_NEAR(uavs[1].norm(), 1000.0, 1e-5);
  EXPECT_NEAR((uavs[1] - Vec2(-1500.0, 0.0)).norm(), 900.0, 1e-9);
}

// UAV 0, 500 m from UAV 1, cannot get 2 km from it within one step: the
// rule gives up the separation, for the direction straight away from it.
// UAV 1, holding, is then still in the way of UAV 0's new position, so it
// leaves too, away from it, and clears 2 km.
TEST(PlannerConflicts, WithNoAdmissibleHeadingTheSeparationGivesWayAndAHolderInTheWayLeaves) {
  PlannerOptions options;
  options.min_separation = 2000.0;
  const Planner planner(suite_of(kAoa, 2), options);
  std::vector<Vec2> uavs{Vec2(-500.0, 0.0), Vec2(0.0, 0.0)};
  std::vector<Vec2> headings{Vec2::UnitX(), Vec2::Zero()};
  std::vector<std::uint8_t> flags(2);
  planner.coast(uavs, headings, flags);
  EXPECT_EQ(flags[0], kFlagSeparation | kFlagRelaxed);
  // The 0.5° grid's best: within 900·(1 − cos 0.5°) of the 1400 m straight away.
  EXPECT_GT(uavs[0].norm(), 1400.0 - 0.04);
  EXPECT_LT(headings[0].x(), -0.9999);
  EXPECT_EQ(flags[1], kFlagSeparation);
  EXPECT_NEAR((uavs[1] - Vec2(900.0, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((headings[1] - Vec2::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_GE((uavs[1] - uavs[0]).norm(), 2000.0);
}

// Two UAVs orbiting on the d_min circle, the one ahead placed first: the one
// behind is squeezed between the circle and its neighbour. d_min holds by
// eq. (17), and since an admissible heading exists, so does the separation.
TEST(PlannerConflicts, AUavSqueezedBetweenTheCircleAndANeighbourKeepsBoth) {
  PlannerOptions options;
  options.kind = PlannerKind::orbit;
  options.min_separation = 1000.0;
  const Planner planner(suite_of(kAoa, 2), options);
  const Vec2 estimate(0.0, 0.0);
  std::vector<Vec2> uavs{polar(5000.0, deg_to_rad(10.0)), polar(5000.0, 0.0)};
  std::vector<Vec2> headings(2, Vec2::Zero());
  std::vector<std::uint8_t> flags(2);
  int squeezed = 0;
  for (int k = 0; k < 30; ++k) {
    planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), flags);
    SCOPED_TRACE("step " + std::to_string(k));
    EXPECT_EQ(flags[1] & kFlagRelaxed, 0);
    squeezed += (flags[1] & kFlagSeparation) != 0;
    EXPECT_GE(min_pairwise_distance(uavs), 1000.0);
    for (const Vec2& uav : uavs) EXPECT_GE(uav.norm(), 5000.0 * (1.0 - 1e-12));
  }
  EXPECT_GT(squeezed, 0);
}

// The orbit baseline: straight in to the circle, then one step of arc per
// update counter-clockwise along it.
TEST(PlannerOrbit, FliesStraightToTheCircleThenCirclesItCounterClockwise) {
  PlannerOptions options;
  options.kind = PlannerKind::orbit;
  const Planner planner(suite_of(kAoa, 1), options);
  const Vec2 estimate(2000.0, 1000.0);
  std::vector<Vec2> uavs{estimate + polar(20e3, 0.7)};
  std::vector<Vec2> headings(1, Vec2::Zero());
  std::vector<std::uint8_t> flags(1);
  for (int k = 0; k < 16; ++k) {
    const Vec2 before = uavs[0];
    planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), flags);
    EXPECT_NEAR(std::atan2((uavs[0] - estimate).y(), (uavs[0] - estimate).x()), 0.7, 1e-12) << "step " << k;
    EXPECT_NEAR((uavs[0] - before).norm(), 900.0, 1e-9);
  }
  planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), flags);  // 20 km − 16·900 m = 5.6 km: onto the circle
  EXPECT_EQ(flags[0], kFlagMinRange);
  EXPECT_NEAR((uavs[0] - estimate).norm(), 5000.0, 1e-9);
  const double arc = 900.0 / 5000.0;
  for (int k = 1; k <= 40; ++k) {
    planner.step(uavs, headings, {}, estimate, 0.0, Mat2::Zero(), flags);
    const Vec2 offset = uavs[0] - estimate;
    EXPECT_NEAR(offset.norm(), 5000.0, 1e-6);
    EXPECT_NEAR(std::remainder(std::atan2(offset.y(), offset.x()) - (0.7 + k * arc), 2.0 * kPi), 0.0, 1e-9);
  }
}

struct OptimalityCase {
  SensorKind kind;
  std::size_t uavs;
  PlannerCriterion criterion;
  double separation;
};

std::string describe(const OptimalityCase& c) {
  return std::string(to_string(c.kind)) + " x" + std::to_string(c.uavs) + " " +
         std::string(to_string(c.criterion)) + " separation " + std::to_string(c.separation);
}

// Σ_i exp(i·m·θ_i) / N about the estimate.
double mean_phasor(const std::vector<Vec2>& uavs, int m) {
  std::complex<double> sum;
  for (const Vec2& uav : uavs) sum += std::polar(1.0, m * std::atan2(uav.y(), uav.x()));
  return std::abs(sum) / static_cast<double>(uavs.size());
}

// Bishop et al. (Automatica 2010): N sensors at one range with equal weights
// maximize det Φ, and minimize trace Φ⁻¹, exactly when Σ exp(2iθ) = 0 for
// bearings (Φ ∝ Σ u⊥u⊥ᵀ = N/2·I − Re/Im parts of that sum) and, for range
// differences, when also Σ exp(iθ) = 0 (Φ ∝ Σ uuᵀ − N ū ūᵀ, whose −N ū ūᵀ
// vanishes only then). With β = 0 the criterion pulls every UAV onto the
// d_min circle, where the weights are equal; 50 m steps let the projected
// gradient settle to the stationary geometry.
TEST(PlannerOptimality, TheFinalGeometryOnTheCircleMeetsTheAnalyticConditions) {
  std::vector<OptimalityCase> cases;
  for (const double separation : {0.0, 1000.0}) {
    for (const PlannerCriterion criterion : kPlannerCriteria) {
      for (std::size_t n = 2; n <= 6; ++n) cases.push_back({SensorKind::aoa, n, criterion, separation});
      // Two UAVs give one difference: a singular FIM.
      for (std::size_t n = 3; n <= 6; ++n) cases.push_back({SensorKind::tdoa, n, criterion, separation});
    }
  }
  std::mt19937_64 engine(14);
  for (const OptimalityCase& c : cases) {
    SCOPED_TRACE(describe(c));
    PlannerOptions options;
    options.step_length = 50.0;
    options.criterion = c.criterion;
    options.min_separation = c.separation;
    const Planner planner(suite_of(SensorSet{c.kind}, c.uavs), options);
    std::uniform_real_distribution<double> angle(-kPi, kPi);
    std::vector<Vec2> uavs;
    while (uavs.size() < c.uavs) {
      const Vec2 candidate = polar(6500.0, angle(engine));
      if (uavs.empty() || min_pairwise_distance([&] {
            std::vector<Vec2> with = uavs;
            with.push_back(candidate);
            return with;
          }()) >= 1500.0) {
        uavs.push_back(candidate);
      }
    }
    std::vector<Vec2> headings(c.uavs, Vec2::Zero());
    std::vector<std::uint8_t> flags(c.uavs);
    for (int k = 0; k < 4000; ++k) planner.step(uavs, headings, {}, Vec2::Zero(), 0.0, Mat2::Zero(), flags);
    for (const Vec2& uav : uavs) EXPECT_NEAR(uav.norm(), 5000.0, 1e-6);
    EXPECT_LT(mean_phasor(uavs, 2), 1e-3);
    if (c.kind == SensorKind::tdoa) {
      EXPECT_LT(mean_phasor(uavs, 1), 1e-3);
    }
    if (c.separation > 0.0) {
      EXPECT_GE(min_pairwise_distance(uavs), c.separation);
    }
  }
}

}  // namespace
}  // namespace uavgeo
