// Geometric outcomes of one trial that the paper's figures show (SPEC §12):
// how the UAVs spread about the emitter, when they close on it, and how far
// they stay from the threats and from each other. They judge the mission
// against the truth, as analysis may; the estimator and the planner never
// call them. A campaign stores them per trial (record_mission_metrics), so
// that a --store summary file, without the trajectories, still has them.
#pragma once

#include <optional>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/mission.hpp"

namespace uavgeo {

// What the metrics need to know of a mission, taken from its config.
struct MissionGeometry {
  EpochSchedule schedule;
  std::vector<Vec2> emitters;  // true positions, m
  std::vector<ThreatConfig> threats;
  double min_range = 0.0;    // d_min, m
  double step_length = 0.0;  // speed × update_interval, m

  static MissionGeometry from_config(const MissionConfig& config);
  int num_phases() const { return static_cast<int>(emitters.size()); }
  int phase_first_epoch(int phase) const;
  int phase_waypoints(int phase) const;
};

// Gaps between angularly neighbouring UAVs about `emitter` at s(epoch), in
// degrees, sorted ascending; they sum to 360. All NaN when a position is not
// finite (a trial a file holds without its positions).
std::vector<double> angular_gaps_deg(const TrialRecord& record, int epoch, const Vec2& emitter);

// The gaps at the end of `phase`, i.e. at s(last epoch + 1).
std::vector<double> final_angular_gaps_deg(const MissionGeometry& geometry, const TrialRecord& record, int phase);

// The first waypoint of `phase` (0-based) at which every UAV is within one
// step of the d_min circle about the true emitter; unset if that never
// happens before the phase ends.
std::optional<int> waypoints_to_min_range(const MissionGeometry& geometry, const TrialRecord& record, int phase);

// The smallest distance of any UAV to `threat` over s(first) … s(last + 1) of
// `phase`, m.
double min_threat_clearance(const MissionGeometry& geometry, const TrialRecord& record, int phase,
                            const ThreatConfig& threat);

// The smallest distance between any two UAVs over s(first) … s(last + 1) of
// `phase`, m: how close the planner brings them to a collision. +infinity for
// a mission of one UAV (no pair); otherwise NaN when a position in the phase
// is NaN (a trial a file holds without its positions), rather than a minimum
// over the positions that happen to be there.
double min_pairwise_distance(const MissionGeometry& geometry, const TrialRecord& record, int phase);

// Fills the record's per-phase metrics (min_threat_clearance, ...,
// final_gaps) from its positions: the rows of SPEC §11's format-8 datasets.
// The record must be of `geometry`'s mission (sized for its phases and
// threats); std::logic_error otherwise.
void record_mission_metrics(const MissionGeometry& geometry, TrialRecord& record);

}  // namespace uavgeo
