// SquareRootProblem (estimators/src/square_root_problem.hpp), the cost
// handed to ceres::TinySolver in square-root information form: the same
// normal equations and the same iterates as the full problem.
#include <cmath>

#include <ceres/tiny_solver.h>
#include <gtest/gtest.h>

#include "estimator_test_support.hpp"
#include "square_root_problem.hpp"

namespace uavgeo::estimator_tests {
namespace {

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

}  // namespace
}  // namespace uavgeo::estimator_tests
