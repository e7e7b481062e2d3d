// The planner's criteria (SPEC §14): the scalar of the 2×2 FIM Φ that eq. (14)
// maximizes, as its log, log J_T(Φ). A criterion is a struct with
//   static constexpr PlannerCriterion kKind;
//   template <typename T> static T log_value(const Mat2T<T>& fim);
// on T = double for the objective and on the planner's forward-mode dual
// numbers (Eigen::AutoDiffScalar) for its gradient, so that the derivative
// comes through the same FIM kernel (planner.cpp). A new criterion is one
// struct here, its entry in InformationCriteria, and its enumerator and name
// in config.hpp / config.cpp.
#pragma once

#include <cmath>
#include <limits>
#include <tuple>
#include <type_traits>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/kind_list.hpp"

namespace uavgeo {

namespace detail {
// log x, −∞ for x ≤ 0: a singular FIM (det 0, or below 0 by rounding) has no
// usable direction, so a dual's derivative is NaN rather than der/0.
template <typename T>
T log_positive(const T& x) {
  constexpr double kNegativeInfinity = -std::numeric_limits<double>::infinity();
  if constexpr (std::is_floating_point_v<T>) {
    return x > 0.0 ? std::log(x) : kNegativeInfinity;
  } else {
    if (x.value() > 0.0) return T(std::log(x.value()), x.derivatives() / x.value());
    return T(kNegativeInfinity, T::DerType::Constant(x.derivatives().size(), kNaN));
  }
}

// On any scalar, without <Eigen/LU>.
template <typename T>
T determinant(const Mat2T<T>& m) {
  return T(m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0));
}
}  // namespace detail

// The paper's eq. (14): log det Φ, i.e. the smallest error ellipse (eq. 11).
struct DOptimal {
  static constexpr PlannerCriterion kKind = PlannerCriterion::d_optimal;
  template <typename T>
  static T log_value(const Mat2T<T>& fim) {
    return detail::log_positive(detail::determinant(fim));
  }
};

// Maximizes −trace Φ⁻¹, i.e. minimizes the CRLB's trace, the bound on the
// MSE. For 2×2, trace Φ⁻¹ = trace Φ / det Φ, so J_T = 1 / trace Φ⁻¹ rises
// with −trace Φ⁻¹ and its log is log det Φ − log trace Φ.
struct AOptimal {
  static constexpr PlannerCriterion kKind = PlannerCriterion::a_optimal;
  template <typename T>
  static T log_value(const Mat2T<T>& fim) {
    const T det = detail::determinant(fim);
    // A zero Φ would give −∞ − (−∞) = NaN; singular is −∞, as for DOptimal.
    if (!(det > 0.0)) return detail::log_positive(det);
    return detail::log_positive(det) - detail::log_positive(T(fim(0, 0) + fim(1, 1)));
  }
};

using InformationCriteria = std::tuple<DOptimal, AOptimal>;
static_assert(lists_every_kind_in_order<InformationCriteria>(kPlannerCriteria),
              "InformationCriteria lists one struct per PlannerCriterion, in kPlannerCriteria order");

// log J_T(fim) of `criterion`.
template <typename T>
T log_information(PlannerCriterion criterion, const Mat2T<T>& fim) {
  return visit_kind<InformationCriteria>(criterion, [&](auto entry) { return decltype(entry)::log_value(fim); });
}

}  // namespace uavgeo
