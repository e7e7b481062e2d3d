#include "uavgeo/core/mission_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uavgeo {
namespace {

// The metrics index a trial read from a file with the schedule of its stored
// config: checked, so that a record of other sizes is an exception, not a
// read past its positions.
const Vec2& position(const TrialRecord& record, int epoch, int uav) {
  return record.uav_positions.at(static_cast<std::size_t>(epoch) * static_cast<std::size_t>(record.num_uavs) +
                                 static_cast<std::size_t>(uav));
}

}  // namespace

MissionGeometry MissionGeometry::from_config(const MissionConfig& config) {
  MissionGeometry geometry;
  geometry.schedule = EpochSchedule::from_config(config);
  geometry.threats = config.threats;
  geometry.min_range = config.planner.min_range;
  geometry.step_length = config.platform.speed * config.platform.update_interval;
  for (const EmitterConfig& emitter : config.emitters) geometry.emitters.push_back(emitter.position);
  return geometry;
}

int MissionGeometry::phase_first_epoch(int phase) const {
  const auto first = std::find(schedule.phase.begin(), schedule.phase.end(), phase);
  return static_cast<int>(first - schedule.phase.begin());
}

int MissionGeometry::phase_waypoints(int phase) const {
  return static_cast<int>(std::count(schedule.phase.begin(), schedule.phase.end(), phase));
}

std::vector<double> angular_gaps_deg(const TrialRecord& record, int epoch, const Vec2& emitter) {
  std::vector<double> angles;
  for (int i = 0; i < record.num_uavs; ++i) {
    const Vec2 offset = position(record, epoch, i) - emitter;
    angles.push_back(std::atan2(offset.y(), offset.x()));
  }
  // Positions a file holds as NaN have no gaps, and std::sort, which needs an
  // order that NaN does not give, must not see them.
  if (!std::ranges::all_of(angles, [](double angle) { return std::isfinite(angle); })) {
    return std::vector<double>(angles.size(), std::numeric_limits<double>::quiet_NaN());
  }
  std::sort(angles.begin(), angles.end());
  std::vector<double> gaps;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double next = i + 1 < angles.size() ? angles[i + 1] : angles[0] + kTwoPi;
    gaps.push_back(rad_to_deg(next - angles[i]));
  }
  std::sort(gaps.begin(), gaps.end());
  return gaps;
}

std::vector<double> final_angular_gaps_deg(const MissionGeometry& geometry, const TrialRecord& record, int phase) {
  const int end = geometry.phase_first_epoch(phase) + geometry.phase_waypoints(phase);
  return angular_gaps_deg(record, end, geometry.emitters.at(static_cast<std::size_t>(phase)));
}

std::optional<int> waypoints_to_min_range(const MissionGeometry& geometry, const TrialRecord& record, int phase) {
  const Vec2& emitter = geometry.emitters.at(static_cast<std::size_t>(phase));
  const double reach = geometry.min_range + geometry.step_length;
  const int first = geometry.phase_first_epoch(phase);
  for (int w = 0; w <= geometry.phase_waypoints(phase); ++w) {
    bool all_close = true;
    for (int i = 0; i < record.num_uavs && all_close; ++i)
      all_close = (position(record, first + w, i) - emitter).norm() <= reach;
    if (all_close) return w;
  }
  return std::nullopt;
}

double min_threat_clearance(const MissionGeometry& geometry, const TrialRecord& record, int phase,
                            const ThreatConfig& threat) {
  const int first = geometry.phase_first_epoch(phase);
  const int end = first + geometry.phase_waypoints(phase);
  double clearance = std::numeric_limits<double>::infinity();
  for (int k = first; k <= end; ++k)
    for (int i = 0; i < record.num_uavs; ++i)
      clearance = std::min(clearance, (position(record, k, i) - threat.position).norm());
  return clearance;
}

double min_pairwise_distance(const MissionGeometry& geometry, const TrialRecord& record, int phase) {
  const int first = geometry.phase_first_epoch(phase);
  const int end = first + geometry.phase_waypoints(phase);
  double distance = std::numeric_limits<double>::infinity();
  for (int k = first; k <= end; ++k) {
    for (int i = 0; i < record.num_uavs; ++i) {
      for (int j = i + 1; j < record.num_uavs; ++j) {
        const double d = (position(record, k, i) - position(record, k, j)).norm();
        // std::min(distance, NaN) keeps distance: the missing position would go unseen.
        if (std::isnan(d)) return d;
        distance = std::min(distance, d);
      }
    }
  }
  return distance;
}

void record_mission_metrics(const MissionGeometry& geometry, TrialRecord& record) {
  if (record.phases != geometry.num_phases() || record.threats != static_cast<int>(geometry.threats.size())) {
    throw std::logic_error("record_mission_metrics: the record is not of this mission");
  }
  const auto uavs = static_cast<std::size_t>(record.num_uavs);
  const auto threats = geometry.threats.size();
  for (int phase = 0; phase < geometry.num_phases(); ++phase) {
    const auto p = static_cast<std::size_t>(phase);
    for (std::size_t t = 0; t < threats; ++t)
      record.min_threat_clearance[p * threats + t] = min_threat_clearance(geometry, record, phase, geometry.threats[t]);
    record.min_uav_separation[p] = min_pairwise_distance(geometry, record, phase);
    record.waypoints_to_min_range[p] = waypoints_to_min_range(geometry, record, phase).value_or(kNeverReachedMinRange);
    const std::vector<double> gaps = final_angular_gaps_deg(geometry, record, phase);
    std::copy(gaps.begin(), gaps.end(), record.final_gaps.begin() + static_cast<std::ptrdiff_t>(p * uavs));
  }
}

}  // namespace uavgeo
