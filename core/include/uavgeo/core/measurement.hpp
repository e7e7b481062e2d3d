// Measurement models of SPEC §3 (paper eqs. 1–5): the predicted measurement,
// its Jacobian with respect to the emitter position, and the per-epoch noise.
// Kernels are templated on the scalar so that the planner can differentiate
// them automatically and the tests can run them on ceres::Jet.
#pragma once

#include <cmath>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"

namespace uavgeo {

// SPEC §2: bearings are singular at the UAV itself, so noise weights never use
// a range below this.
inline constexpr double kMinNoiseRange = 1000.0;

// sigma(d) of SPEC §3.1, in the unit of noise.sigma_ref.
template <typename T>
T noise_sigma(const RangeNoiseConfig& noise, const T& range) {
  using std::pow;
  if (noise.range_exponent == 0.0) return T(noise.sigma_ref);
  const T clamped = range < T(kMinNoiseRange) ? T(kMinNoiseRange) : range;
  const T ratio = clamped / noise.reference_range;
  // The paper's γ = 1 and the common γ = 2 without pow, which dominates the
  // planner's FIM otherwise; pow(x, 1) and pow(x, 2) round to these exactly.
  if (noise.range_exponent == 1.0) return noise.sigma_ref * ratio;
  if (noise.range_exponent == 2.0) return noise.sigma_ref * (ratio * ratio);
  return noise.sigma_ref * pow(ratio, noise.range_exponent);
}

// 1 / sigma(d)^2 without a second pow.
template <typename T>
T noise_inverse_variance(const RangeNoiseConfig& noise, const T& range) {
  const T sigma = noise_sigma(noise, range);
  return T(1.0) / (sigma * sigma);
}

// Everything the models need to know about the sensors and the emitter's beam.
struct SensorNoise {
  RangeNoiseConfig aoa;   // sigma_ref in rad
  RangeNoiseConfig scan;  // sigma_ref in s
  double omega = kPi;     // beam rate ω, rad/s
  double beam_sign = 1.0;  // s of SPEC §3.3: +1 ccw, −1 cw

  static SensorNoise from_config(const MissionConfig& config);
};

// θ_i(p) of eq. (1): bearing from the UAV to the emitter.
template <typename T>
T aoa_bearing(const Vec2T<T>& emitter, const Vec2T<T>& uav) {
  using std::atan2;
  return atan2(emitter.y() - uav.y(), emitter.x() - uav.x());
}

// φ_i(p) of SPEC §3.3: bearing from the emitter to the UAV, where its beam
// points at the time of intercept.
template <typename T>
T beam_bearing(const Vec2T<T>& emitter, const Vec2T<T>& uav) {
  using std::atan2;
  return atan2(uav.y() - emitter.y(), uav.x() - emitter.x());
}

// ∂θ_i/∂p = ∂φ_i/∂p = (1/d²)[−(p_y − r_y), p_x − r_x]: φ and θ differ by the
// constant π, so one Jacobian serves both sensors.
template <typename T>
Vec2T<T> bearing_gradient(const Vec2T<T>& emitter, const Vec2T<T>& uav) {
  const Vec2T<T> delta = emitter - uav;
  const T inv_range_sq = T(1.0) / delta.squaredNorm();
  return Vec2T<T>(-delta.y() * inv_range_sq, delta.x() * inv_range_sq);
}

// One epoch's raw measurements for U UAVs and M repeats, stored as in the
// HDF5 dataset /trials/measurements[n, k]: [m][i][0] the measured AOA bearing θ̃,
// [m][i][1] the measured scan angle ψ̃_i = wrap(φ_i(p) + s·ω·n_i); NaN where
// the UAV lacks the sensor. Scan angles only matter through differences
// α_0j = wrap(ψ̃_j − ψ̃_0), so the unknown beam phase drops out.
class EpochMeasurementsView {
 public:
  EpochMeasurementsView(std::span<const double> data, int num_uavs)
      : data_(data), num_uavs_(num_uavs) {}
  int num_uavs() const { return num_uavs_; }
  int repeats() const { return static_cast<int>(data_.size()) / (2 * num_uavs_); }
  double aoa(int repeat, int uav) const { return data_[index(repeat, uav)]; }
  double scan(int repeat, int uav) const { return data_[index(repeat, uav) + 1]; }
  std::span<const double> raw() const { return data_; }

 private:
  std::size_t index(int repeat, int uav) const {
    return 2 * (static_cast<std::size_t>(repeat) * num_uavs_ + uav);
  }
  std::span<const double> data_;
  int num_uavs_;
};

inline std::size_t epoch_measurement_size(int num_uavs, int repeats) {
  return 2 * static_cast<std::size_t>(num_uavs) * repeats;
}

// Σ_scan of SPEC §3.3 for the M−1 angle differences of one epoch, given the
// TOI standard deviations (s) of the M scan UAVs in index order, the first
// being the reference: ω²(σ_0² 1·1ᵀ + diag(σ_1², …, σ_{M−1}²)).
Eigen::MatrixXd scan_angle_covariance(std::span<const double> toi_sigmas, double omega);

class RandomStream;

// Draws the measurements of SPEC §3 at the true emitter position. It is the
// only place besides the CRLB that sees the truth, and gets it per call.
class MeasurementSimulator {
 public:
  MeasurementSimulator(std::vector<SensorSet> layout, const SensorNoise& noise, int repeats);

  // Per repeat: one beam start angle (if any UAV scans), then per UAV in index
  // order an AOA noise draw and a TOI noise draw for each sensor it carries.
  // `out` has epoch_measurement_size(U, repeats) elements.
  void draw(const Vec2& true_emitter, std::span<const Vec2> uav_positions, RandomStream& rng,
            std::span<double> out) const;

  int repeats() const { return repeats_; }
  std::size_t epoch_size() const { return epoch_measurement_size(static_cast<int>(layout_.size()), repeats_); }

 private:
  std::vector<SensorSet> layout_;
  SensorNoise noise_;
  int repeats_;
  bool any_scan_;
};

}  // namespace uavgeo
