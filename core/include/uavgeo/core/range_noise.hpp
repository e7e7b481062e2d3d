// The range law of SPEC §3.1, the one noise law of every sensor kind:
//   σ(d) = σ_ref · (max(d, 1 km) / reference_range)^γ.
// σ(d) for the models and the FIM (templated, so that the planner
// differentiates it), and σ(d)² from d² for the estimator's reweighting,
// which evaluates it for every UAV of every epoch and cannot afford a sqrt
// and a pow each.
#pragma once

#include <cmath>
#include <type_traits>

#include "uavgeo/core/sensor_kind.hpp"

namespace uavgeo {

// SPEC §2: bearings are singular at the UAV itself, so noise weights never use
// a range below this.
inline constexpr double kMinNoiseRange = 1000.0;

class RangeNoise {
 public:
  // How σ grows with the range: the exponents that occur in practice written
  // out (the paper's γ = 1, free-space γ = 2, range-independent γ = 0), and any other.
  enum class Law { constant, linear, quadratic, power };

  explicit RangeNoise(const RangeNoiseConfig& noise)
      : noise_(noise),
        law_(noise.range_exponent == 0.0   ? Law::constant
             : noise.range_exponent == 1.0 ? Law::linear
             : noise.range_exponent == 2.0 ? Law::quadratic
                                           : Law::power) {}

  Law law() const { return law_; }

  // σ(d), in the unit of sigma_ref. pow(x, 1) and pow(x, 2) round to the
  // written-out forms exactly, so the law only saves time.
  template <typename T>
  T sigma(const T& range) const {
    using std::pow;
    if (law_ == Law::constant) return T(noise_.sigma_ref);
    const T clamped = range < T(kMinNoiseRange) ? T(kMinNoiseRange) : range;
    const T ratio = clamped / noise_.reference_range;
    if (law_ == Law::linear) return noise_.sigma_ref * ratio;
    if (law_ == Law::quadratic) return noise_.sigma_ref * (ratio * ratio);
    return noise_.sigma_ref * pow(ratio, noise_.range_exponent);
  }

  // 1/σ(d)² without a second pow.
  template <typename T>
  T inverse_variance(const T& range) const {
    const T s = sigma(range);
    return T(1.0) / (s * s);
  }

  // σ(d)² from d², for a law known at compile time, so that loops over many
  // ranges have no branch left in them. kLaw must be law(). The linear and
  // quadratic laws are a constant times d² or d⁴ (clamped), the constant
  // written so that a loop computes it once: no division per range.
  template <Law kLaw>
  double variance_at_squared_range(double range_squared) const {
    const double sigma_ref_squared = noise_.sigma_ref * noise_.sigma_ref;
    if constexpr (kLaw == Law::constant) {
      return sigma_ref_squared;
    } else {
      constexpr double kMinRangeSquared = kMinNoiseRange * kMinNoiseRange;
      const double clamped = range_squared < kMinRangeSquared ? kMinRangeSquared : range_squared;
      const double reference_squared = noise_.reference_range * noise_.reference_range;
      if constexpr (kLaw == Law::linear) return (sigma_ref_squared / reference_squared) * clamped;
      if constexpr (kLaw == Law::quadratic)
        return (sigma_ref_squared / (reference_squared * reference_squared)) * (clamped * clamped);
      if constexpr (kLaw == Law::power)
        return sigma_ref_squared * std::pow(clamped / reference_squared, noise_.range_exponent);
    }
  }
  double variance_at_squared_range(double range_squared) const;

 private:
  RangeNoiseConfig noise_;
  Law law_;
};

// Calls f(std::integral_constant<Law, law>) with the law as a compile-time constant.
template <typename F>
void with_law(RangeNoise::Law law, F&& f) {
  using Law = RangeNoise::Law;
  switch (law) {
    case Law::constant:
      return f(std::integral_constant<Law, Law::constant>{});
    case Law::linear:
      return f(std::integral_constant<Law, Law::linear>{});
    case Law::quadratic:
      return f(std::integral_constant<Law, Law::quadratic>{});
    case Law::power:
      return f(std::integral_constant<Law, Law::power>{});
  }
}

inline double RangeNoise::variance_at_squared_range(double range_squared) const {
  double variance = 0.0;
  with_law(law_, [&](auto law) { variance = variance_at_squared_range<decltype(law)::value>(range_squared); });
  return variance;
}

// σ(d) and 1/σ(d)² of one kind's noise.
template <typename T>
T noise_sigma(const RangeNoiseConfig& noise, const T& range) {
  return RangeNoise(noise).sigma(range);
}
template <typename T>
T noise_inverse_variance(const RangeNoiseConfig& noise, const T& range) {
  return RangeNoise(noise).inverse_variance(range);
}

}  // namespace uavgeo
