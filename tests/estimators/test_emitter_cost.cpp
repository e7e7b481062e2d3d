// EmitterCost (estimators/src/emitter_cost.hpp), the weighted least-squares
// cost of SPEC §5 and §13: its residuals, Jacobian and normal equations
// against the independent ReferenceCost and core's FIM, and its shortcuts
// (cached bearings, incremental passes, summaries, the grid's batch) against
// evaluations from scratch.
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "estimator_test_support.hpp"

namespace uavgeo::estimator_tests {
namespace {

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

}  // namespace
}  // namespace uavgeo::estimator_tests
