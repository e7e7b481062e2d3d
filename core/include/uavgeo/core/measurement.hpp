// What the sensor models of SPEC §3 and §13 share: the range-dependent noise
// law, the bearing kernels, and the layout of an epoch's measurements.
// Kernels are templated on the scalar so that the planner can differentiate
// them automatically and the tests can run them on ceres::Jet.
#pragma once

#include <cmath>
#include <span>

#include <Eigen/Core>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/geometry.hpp"
#include "uavgeo/core/range_noise.hpp"

namespace uavgeo {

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

// The gradient below from the offset (dx, dy) = p − r and d² = dx² + dy², for
// one scalar (double, the planner's AutoDiffScalar, ceres::Jet) or for Eigen
// arrays of many offsets: the one formula of the bearing models' Jacobian
// and of their batched form (sensors/bearing_lanes.hpp). An array's
// reciprocal is its inverse(); a scalar's is S(1) / d², whose derivative part
// a plain 1.0 / d² would round differently.
template <typename S>
struct BearingGradient {
  S x, y;
};
template <typename S>
BearingGradient<S> bearing_gradient_of_offset(const S& dx, const S& dy, const S& squared_distance) {
  S inverse_squared;
  if constexpr (requires { squared_distance.inverse(); }) {
    inverse_squared = squared_distance.inverse();
  } else {
    inverse_squared = S(1.0) / squared_distance;
  }
  return {-dy * inverse_squared, dx * inverse_squared};
}

// ∂θ_i/∂p = ∂φ_i/∂p = (1/d²)[−(p_y − r_y), p_x − r_x]: φ and θ differ by the
// constant π, so one Jacobian serves both sensors.
template <typename T>
Vec2T<T> bearing_gradient(const Vec2T<T>& emitter, const Vec2T<T>& uav) {
  const Vec2T<T> delta = emitter - uav;
  const auto [x, y] = bearing_gradient_of_offset<T>(delta.x(), delta.y(), delta.squaredNorm());
  return Vec2T<T>(x, y);
}

// One epoch's raw measurements for U UAVs, M repeats and S slots, stored as
// in the HDF5 dataset /trials/measurements[n, k]: [m][i][slot], one slot per
// kind present in the mission in list order (SensorSuite::slots()), each the
// value that kind's model draws (sensors/<kind>.hpp); NaN where the UAV lacks
// the kind. Difference kinds only matter through differences against their
// first UAV, so their unknown offsets (beam phase, emission time) drop out.
class EpochMeasurementsView {
 public:
  EpochMeasurementsView(std::span<const double> data, int num_uavs, int num_slots)
      : data_(data), num_uavs_(num_uavs), num_slots_(num_slots) {}
  int num_uavs() const { return num_uavs_; }
  int num_slots() const { return num_slots_; }
  int repeats() const { return static_cast<int>(data_.size()) / (num_slots_ * num_uavs_); }
  double value(int repeat, int uav, int slot) const { return data_[index(repeat, uav) + static_cast<std::size_t>(slot)]; }
  std::span<const double> raw() const { return data_; }

 private:
  std::size_t index(int repeat, int uav) const {
    return static_cast<std::size_t>(num_slots_) * (static_cast<std::size_t>(repeat) * num_uavs_ + uav);
  }
  std::span<const double> data_;
  int num_uavs_;
  int num_slots_;
};

inline std::size_t epoch_measurement_size(int num_uavs, int repeats, int num_slots) {
  return static_cast<std::size_t>(num_slots) * static_cast<std::size_t>(num_uavs) * repeats;
}

// The covariance of the M−1 differences of a difference kind (SPEC §3.3,
// §13), given the standard deviations of its M raw values in index order,
// the first being the reference: σ_0² 1·1ᵀ + diag(σ_1², …, σ_{M−1}²).
Eigen::MatrixXd difference_covariance(std::span<const double> sigmas);

}  // namespace uavgeo
