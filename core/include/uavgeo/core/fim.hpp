// Fisher information and CRLB, SPEC §4 (paper eqs. 8–11). Φ = Jᵀ Σ⁻¹ J with
// Σ evaluated at the emitter position; the term that differentiates Σ is left
// out, as in the paper.
#pragma once

#include <span>
#include <type_traits>

#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo {

// One kind's block of one epoch's FIM with one repeat, at an emitter and UAV
// positions of scalar T (the planner differentiates it by the UAV positions),
// or at UAV positions of scalar P, constants (the mission differentiates it
// by the emitter's), and fixed velocities (empty when no kind reads them). With g_i = ∂h_i/∂p the model's Jacobian and
// w_i = 1/(noise_scale·σ(d_i))²:
//   independent kind (AOA):  Φ = Σ w_i g_i g_iᵀ;
//   difference kind:         Φ = Σ w_i g_i g_iᵀ − (Σ w_i g_i)(Σ w_i g_i)ᵀ / Σ w_i.
// The second is the information of the M raw values h_i + b + n_i with the
// common offset b (beam phase, emission time, carrier offset) unknown and
// eliminated by a Schur complement: exactly that of the M−1 differences
// against any reference UAV with their correlated covariance (SPEC §3.3,
// §13), but O(M) and free of the reference. Tests check it against
// Jᵀ Σ⁻¹ J of the differences and against independent reference values.
template <typename Model, typename T, typename P = T>
Mat2T<T> kind_fim(const Vec2T<T>& emitter, std::span<const Vec2T<std::type_identity_t<P>>> uavs,
                  std::span<const Vec2> velocities, const SensorSuite& suite) {
  const SensorParameters& parameters = suite.parameters();
  const RangeNoiseConfig& noise = parameters.of(Model::kKind);
  const double scale = Model::noise_scale(parameters);
  const double inv_scale_sq = 1.0 / (scale * scale);
  const Vec2 no_velocity = Vec2::Zero();
  Mat2T<T> weighted_outer = Mat2T<T>::Zero();
  Vec2T<T> weighted_gradient = Vec2T<T>::Zero();
  T weight_sum(0.0);
  for (const int uav : suite.uavs_with(Model::kKind)) {
    const auto i = static_cast<std::size_t>(uav);
    const Vec2& velocity = velocities.empty() ? no_velocity : velocities[i];
    const Vec2T<T> position = uavs[i].template cast<T>();
    const Vec2T<T> g = Model::template jacobian<T>(emitter, position, velocity, parameters);
    const T weight = inv_scale_sq * noise_inverse_variance(noise, T((emitter - position).norm()));
    weighted_outer.noalias() += weight * (g * g.transpose());
    if constexpr (info(Model::kKind).difference) {
      weighted_gradient += weight * g;
      weight_sum += weight;
    }
  }
  if constexpr (info(Model::kKind).difference) {
    if (suite.uavs_with(Model::kKind).empty()) return weighted_outer;
    return weighted_outer - (weighted_gradient * weighted_gradient.transpose()) / weight_sum;
  } else {
    return weighted_outer;
  }
}

// The instantaneous FIM of one epoch (SPEC §4): the kinds' noises are
// independent (eq. 7, SPEC §13), so their blocks add, and the epoch's
// `repeats` measurements are i.i.d.
template <typename T, typename P = T>
Mat2T<T> epoch_fim(const Vec2T<T>& emitter, std::span<const Vec2T<std::type_identity_t<P>>> uavs,
                   std::span<const Vec2> velocities, const SensorSuite& suite) {
  Mat2T<T> fim = Mat2T<T>::Zero();
  for_each_model([&](auto model) {
    using Model = decltype(model);
    if (suite.measures(Model::kKind)) fim += kind_fim<Model, T, P>(emitter, uavs, velocities, suite);
  });
  return T(static_cast<double>(suite.repeats())) * fim;
}

inline Mat2 epoch_fim(const Vec2& emitter, std::span<const Vec2> uavs, std::span<const Vec2> velocities,
                      const SensorSuite& suite) {
  return epoch_fim<double>(emitter, uavs, velocities, suite);
}

// A FIM this ill conditioned (det below 1e-12 of its scale squared) carries
// no information in some direction, e.g. collinear AOA UAVs.
bool is_singular_fim(const Mat2& fim);

// CRLB = Φ⁻¹ (eq. 8); all NaN when Φ is singular, so that a bound never looks
// valid when it is not.
Mat2 crlb_from_fim(const Mat2& fim);

// A_1σ = π / sqrt(det Φ) (eq. 11), m²; +∞ for a singular Φ.
double error_ellipse_area(const Mat2& fim);

// The cumulative FIM of one emitter's phase (SPEC §4): the sum of the epoch
// FIMs at the UAV positions where each epoch was taken.
class CumulativeFim {
 public:
  void add_epoch(const Mat2& epoch) { fim_ += epoch; }
  void reset() { fim_.setZero(); }
  const Mat2& fim() const { return fim_; }
  Mat2 crlb() const { return crlb_from_fim(fim_); }

 private:
  Mat2 fim_ = Mat2::Zero();
};

}  // namespace uavgeo
