// EmitterCost's fixed-weight least-squares problem as a ceres::TinySolver
// function.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "uavgeo/core/geometry.hpp"
#include "emitter_cost.hpp"

namespace uavgeo {

// TinySolver wants the
// residual vector and the Jacobian, and with a dynamic residual count it
// resizes them (reallocating as the problem grows) and makes three more passes
// over N × 2 entries per iteration. All it uses of them is JᵀJ, Jᵀr and ‖r‖²,
// so the problem is handed over in square-root information form: three
// residuals r' = (R⁻ᵀJᵀr, ρ) with Jacobian J' = [R; 0], where RᵀR = JᵀJ and
// ρ² = ‖r‖² − ‖R⁻ᵀJᵀr‖². J'ᵀJ' = JᵀJ, J'ᵀr' = Jᵀr and ‖r'‖² = ‖r‖², so every
// Levenberg–Marquardt iterate equals that of the full problem, while one pass
// of EmitterCost::evaluate() yields all three.
//
// Parameters: x = (p − origin)/scale with scale the range, so that the
// solver's step test ‖Δx‖ ≤ tol·(‖x‖ + tol) measures steps in units of the
// range; the origin puts the start at ‖x‖ = 1, which keeps the test's
// relative part from vanishing when the emitter sits among the UAVs. The
// start maps back to itself exactly (origin + scale would round it), so that
// the solver's first evaluation is the caller's, from the memo.
class SquareRootProblem {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = 3, NUM_PARAMETERS = 2 };

  SquareRootProblem(EmitterCost& cost, const Vec2& start, double scale)
      : cost_(&cost), start_(start), origin_(start - scale * Vec2::UnitX()), scale_(scale) {}

  static Eigen::Vector2d start() { return Eigen::Vector2d::UnitX(); }
  Vec2 position(const Eigen::Vector2d& x) const { return x == start() ? start_ : Vec2(origin_ + scale_ * x); }

  // Normal equations at p. TinySolver evaluates every candidate without and
  // then, once accepted, with the Jacobian, and may end on the point before
  // a rejected candidate: the last two evaluations serve all of these.
  const NormalEquations* normal_equations(const Vec2& p) const {
    for (const Memo& memo : memos_)
      if (memo.used && memo.point == p) return memo.valid ? &memo.normal : nullptr;
    newest_ = 1 - newest_;
    Memo& memo = memos_[static_cast<std::size_t>(newest_)];
    memo.used = true;
    memo.point = p;
    memo.valid = cost_->evaluate(p, memo.normal);
    ++evaluations_;
    return memo.valid ? &memo.normal : nullptr;
  }

  bool operator()(const double* x, double* residuals, double* jacobian) const {
    const NormalEquations* normal = normal_equations(position(Eigen::Vector2d(x[0], x[1])));
    if (!normal) {
      std::fill_n(residuals, 3, std::numeric_limits<double>::quiet_NaN());
      return false;
    }
    if (!jacobian) {
      residuals[0] = std::sqrt(normal->squared_norm);
      residuals[1] = residuals[2] = 0.0;
      return true;
    }
    // In x: J_x = scale · J_p. Cholesky of the 2 × 2 JᵀJ, with a rank-deficient
    // direction (no information) given a zero row instead of a division by ~0.
    const double h00 = scale_ * scale_ * normal->jtj(0, 0);
    const double h01 = scale_ * scale_ * normal->jtj(0, 1);
    const double h11 = scale_ * scale_ * normal->jtj(1, 1);
    const double g0 = scale_ * normal->jtr(0);
    const double g1 = scale_ * normal->jtr(1);
    double r00 = 0.0, r01 = 0.0, r11 = 0.0, y0 = 0.0, y1 = 0.0;
    if (h00 > 0.0) {
      r00 = std::sqrt(h00);
      r01 = h01 / r00;
      y0 = g0 / r00;
    }
    const double schur = h11 - r01 * r01;
    if (schur > kRankTolerance * h11) {
      r11 = std::sqrt(schur);
      y1 = (g1 - r01 * y0) / r11;
    }
    residuals[0] = y0;
    residuals[1] = y1;
    residuals[2] = std::sqrt(std::max(normal->squared_norm - y0 * y0 - y1 * y1, 0.0));
    // Column-major 3 × 2.
    jacobian[0] = r00;
    jacobian[1] = 0.0;
    jacobian[2] = 0.0;
    jacobian[3] = r01;
    jacobian[4] = r11;
    jacobian[5] = 0.0;
    return true;
  }

  int evaluations() const { return evaluations_; }

 private:
  static constexpr double kRankTolerance = 1e-14;

  EmitterCost* cost_;
  Vec2 start_;
  Vec2 origin_;
  double scale_;
  struct Memo {
    bool used = false;
    bool valid = false;
    Vec2 point = Vec2::Zero();
    NormalEquations normal;
  };
  mutable std::array<Memo, 2> memos_;
  mutable int newest_ = 0;
  mutable int evaluations_ = 0;
};

}  // namespace uavgeo
