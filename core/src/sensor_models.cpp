#include "uavgeo/core/sensor_models.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

#include "uavgeo/core/random.hpp"

namespace uavgeo {

SensorParameters SensorParameters::from_config(const MissionConfig& config) {
  return SensorParameters{.noise = config.sensor_noise,
                          .omega = kTwoPi / config.emitter_scan.period_s,
                          .beam_sign = config.emitter_scan.direction == BeamDirection::ccw ? 1.0 : -1.0,
                          .carrier_hz = config.emitter_carrier_hz};
}

SensorSuite::SensorSuite(std::vector<SensorSet> layout, SensorParameters parameters, int repeats)
    : layout_(std::move(layout)), parameters_(parameters), repeats_(repeats) {
  slot_of_.fill(-1);
  for (const SensorKind kind : kSensorKinds) {
    std::vector<int>& uavs = uavs_with_[index_of(kind)];
    for (int i = 0; i < num_uavs(); ++i)
      if (layout_[static_cast<std::size_t>(i)].has(kind)) uavs.push_back(i);
    if (!uavs.empty()) {
      slot_of_[index_of(kind)] = static_cast<int>(slots_.size());
      slots_.push_back(kind);
    }
    // One UAV of a difference kind only fixes the unknown offset.
    if (info(kind).difference && uavs.size() < 2) uavs.clear();
  }
  for_each_model([&](auto model) {
    needs_velocities_ = needs_velocities_ || (decltype(model)::kReadsVelocity && measures(model.kKind));
  });
}

SensorSuite SensorSuite::from_config(const MissionConfig& config) {
  return SensorSuite(config.sensor_layout(), SensorParameters::from_config(config), config.measurements_per_waypoint);
}

int SensorSuite::independent_measurements() const {
  int count = 0;
  for (const SensorKind kind : kSensorKinds) {
    const int uavs = static_cast<int>(uavs_with(kind).size());
    count += info(kind).difference ? std::max(uavs - 1, 0) : uavs;
  }
  return count;
}

bool SensorSuite::valid_parameters() const {
  bool valid = true;
  for (const SensorKind kind : slots_) {
    visit_model(kind, [&](auto model) { valid = valid && model.valid_parameters(parameters_); });
  }
  return valid;
}

Vec2 initial_velocity(const UavConfig& uav, double speed) {
  const double heading = deg_to_rad(uav.heading_deg);
  return speed * Vec2(std::cos(heading), std::sin(heading));
}

Vec2 next_velocity(const Vec2& previous, const Vec2& from, const Vec2& to, double speed, double step_length) {
  const Vec2 moved = to - from;
  if (!(moved.norm() > 1e-9 * step_length)) return previous;
  return speed * moved.normalized();
}

MeasurementSimulator::MeasurementSimulator(SensorSuite suite) : suite_(std::move(suite)) {}

std::size_t MeasurementSimulator::epoch_size() const {
  return epoch_measurement_size(suite_.num_uavs(), suite_.repeats(), suite_.num_slots());
}

void MeasurementSimulator::draw(const Vec2& true_emitter, std::span<const Vec2> uav_positions,
                                std::span<const Vec2> uav_velocities, const EpochNoise& noise,
                                std::span<double> out) const {
  assert(static_cast<int>(uav_positions.size()) == suite_.num_uavs() && out.size() == epoch_size());
  assert(!suite_.needs_velocities() || uav_velocities.size() == uav_positions.size());
  const SensorParameters& parameters = suite_.parameters();
  const std::span<const SensorKind> slots = suite_.slots();
  std::fill(out.begin(), out.end(), std::numeric_limits<double>::quiet_NaN());
  const Vec2 no_velocity = Vec2::Zero();
  std::size_t offset = 0;
  for (int repeat = 0; repeat < suite_.repeats(); ++repeat) {
    RepeatState state;
    for (const SensorKind kind : slots) {
      visit_model(kind, [&](auto model) {
        if constexpr (decltype(model)::kDrawsPerRepeat) {
          model.begin_repeat(state, parameters, noise.repeat_uniform(kind, repeat));
        }
      });
    }
    for (std::size_t i = 0; i < uav_positions.size(); ++i, offset += slots.size()) {
      const Vec2& uav = uav_positions[i];
      const Vec2& velocity = uav_velocities.empty() ? no_velocity : uav_velocities[i];
      const double range = (true_emitter - uav).norm();
      for (std::size_t slot = 0; slot < slots.size(); ++slot) {
        if (!suite_.layout()[i].has(slots[slot])) continue;
        visit_model(slots[slot], [&](auto model) {
          const double sigma = noise_sigma(parameters.of(model.kKind), range);
          const double standard_normal = noise.measurement(model.kKind, static_cast<int>(i), repeat);
          out[offset + slot] = model.draw(true_emitter, uav, velocity, sigma, parameters, state, standard_normal);
        });
      }
    }
  }
}

}  // namespace uavgeo
