// Fisher information and CRLB, SPEC §4 (paper eqs. 8–11). Φ = Jᵀ Σ⁻¹ J with
// Σ evaluated at the emitter position; the term that differentiates Σ is left
// out, as in the paper.
#pragma once

#include <span>

#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/measurement.hpp"

namespace uavgeo {

// AOA part of one epoch with one repeat: Σ_i g_i g_iᵀ / σ_aoa(d_i)².
template <typename T>
Mat2T<T> aoa_fim(const Vec2T<T>& emitter, std::span<const Vec2T<T>> uavs, std::span<const SensorSet> layout,
                 const SensorNoise& noise) {
  Mat2T<T> fim = Mat2T<T>::Zero();
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    if (!layout[i].aoa) continue;
    const Vec2T<T> g = bearing_gradient<T>(emitter, uavs[i]);
    const T weight = noise_inverse_variance(noise.aoa, T((emitter - uavs[i]).norm()));
    fim.noalias() += weight * (g * g.transpose());
  }
  return fim;
}

// Scan part of one epoch with one repeat. The M−1 correlated angle
// differences of SPEC §3.3 carry exactly the information of the M raw TOIs
// t_i = t_0 + s·φ_i(p)/ω + n_i with the start time t_0 unknown; eliminating
// t_0 by a Schur complement gives, with w_i = 1/(ω σ_i)²,
//   Φ = Σ w_i g_i g_iᵀ − (Σ w_i g_i)(Σ w_i g_i)ᵀ / Σ w_i,
// which is O(M), symmetric in the UAVs (no reference UAV) and free of the
// sign s. Tests check it against Jᵀ Σ_scan⁻¹ J of the angle differences.
template <typename T>
Mat2T<T> scan_fim(const Vec2T<T>& emitter, std::span<const Vec2T<T>> uavs, std::span<const SensorSet> layout,
                  const SensorNoise& noise) {
  Mat2T<T> weighted_outer = Mat2T<T>::Zero();
  Vec2T<T> weighted_gradient = Vec2T<T>::Zero();
  T weight_sum(0.0);
  int scan_uavs = 0;
  const double inv_omega_sq = 1.0 / (noise.omega * noise.omega);
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    if (!layout[i].scan) continue;
    ++scan_uavs;
    const Vec2T<T> g = bearing_gradient<T>(emitter, uavs[i]);
    const T weight = inv_omega_sq * noise_inverse_variance(noise.scan, T((emitter - uavs[i]).norm()));
    weighted_outer.noalias() += weight * (g * g.transpose());
    weighted_gradient += weight * g;
    weight_sum += weight;
  }
  if (scan_uavs < 2) return Mat2T<T>::Zero();  // one TOI says nothing without t_0
  return weighted_outer - (weighted_gradient * weighted_gradient.transpose()) / weight_sum;
}

// The instantaneous FIM of one epoch (SPEC §4): AOA and scan noises are
// independent (eq. 7), and the epoch's `repeats` measurements are i.i.d.
template <typename T>
Mat2T<T> epoch_fim(const Vec2T<T>& emitter, std::span<const Vec2T<T>> uavs, std::span<const SensorSet> layout,
                   const SensorNoise& noise, int repeats) {
  return T(static_cast<double>(repeats)) *
         (aoa_fim<T>(emitter, uavs, layout, noise) + scan_fim<T>(emitter, uavs, layout, noise));
}

inline Mat2 epoch_fim(const Vec2& emitter, std::span<const Vec2> uavs, std::span<const SensorSet> layout,
                      const SensorNoise& noise, int repeats) {
  return epoch_fim<double>(emitter, uavs, layout, noise, repeats);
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
