#include "uavgeo/core/measurement.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

#include "uavgeo/core/random.hpp"

namespace uavgeo {

SensorNoise SensorNoise::from_config(const MissionConfig& config) {
  return SensorNoise{.aoa = config.aoa_noise,
                     .scan = config.scan_noise,
                     .omega = kTwoPi / config.emitter_scan.period_s,
                     .beam_sign = config.emitter_scan.direction == BeamDirection::ccw ? 1.0 : -1.0};
}

Eigen::MatrixXd scan_angle_covariance(std::span<const double> toi_sigmas, double omega) {
  const auto differences = static_cast<Eigen::Index>(toi_sigmas.size()) - 1;
  assert(differences >= 1);
  const double reference_variance = toi_sigmas[0] * toi_sigmas[0];
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Constant(differences, differences, reference_variance);
  for (Eigen::Index j = 0; j < differences; ++j) {
    const double sigma = toi_sigmas[static_cast<std::size_t>(j) + 1];
    covariance(j, j) += sigma * sigma;
  }
  return omega * omega * covariance;
}

MeasurementSimulator::MeasurementSimulator(std::vector<SensorSet> layout, const SensorNoise& noise, int repeats)
    : layout_(std::move(layout)),
      noise_(noise),
      repeats_(repeats),
      any_scan_(std::any_of(layout_.begin(), layout_.end(), [](const SensorSet& s) { return s.scan; })) {}

void MeasurementSimulator::draw(const Vec2& true_emitter, std::span<const Vec2> uav_positions, RandomStream& rng,
                                std::span<double> out) const {
  assert(uav_positions.size() == layout_.size() && out.size() == epoch_size());
  constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
  const double period = kTwoPi / noise_.omega;
  std::size_t slot = 0;
  for (int repeat = 0; repeat < repeats_; ++repeat) {
    // The receiver never learns where the beam started; it is drawn so that
    // the TOIs are those of a real rotating beam, modulo its period.
    const double beam_start = any_scan_ ? kTwoPi * rng.uniform() - kPi : 0.0;
    for (std::size_t i = 0; i < layout_.size(); ++i, slot += 2) {
      const Vec2& uav = uav_positions[i];
      const double range = (true_emitter - uav).norm();
      out[slot] = kMissing;
      out[slot + 1] = kMissing;
      if (layout_[i].aoa) {
        const double noise = noise_sigma(noise_.aoa, range) * rng.normal();
        out[slot] = wrap_angle(aoa_bearing<double>(true_emitter, uav) + noise);
      }
      if (layout_[i].scan) {
        const double sweep = noise_.beam_sign * (beam_bearing<double>(true_emitter, uav) - beam_start);
        const double intercept_time = std::fmod(sweep + 2.0 * kTwoPi, kTwoPi) / noise_.omega +
                                      noise_sigma(noise_.scan, range) * rng.normal();
        const double beam_at_intercept =
            beam_start + noise_.beam_sign * noise_.omega * std::fmod(intercept_time, period);
        out[slot + 1] = wrap_angle(beam_at_intercept);
      }
    }
  }
}

}  // namespace uavgeo
