#include "config_rules.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "config_keys.hpp"
#include "uavgeo/core/sensor_models.hpp"

namespace uavgeo::config_yaml {

namespace {

// Where the rules report: the node a key was given by. Every key they name
// is looked up in the table first, so a renamed key fails in every test.
const Location& where(const Reader& reader, std::string_view path) {
  return reader.given(config_key(path).path)->where;
}

}  // namespace


// The rules that span keys (SPEC §3.3, §6, §13), applied once every sensor list read.
void check_sensor_counts(Reader& reader, const MissionConfig& config, bool fim_ok) {
  const Location& uavs_where = where(reader, "uavs");
  for (const SensorKindInfo& kind : kSensorKindInfo) {
    if (!kind.difference) continue;
    const auto carriers =
        std::ranges::count_if(config.uavs, [&](const UavConfig& uav) { return uav.sensors.has(kind.kind); });
    if (carriers == 1) {
      reader.error(uavs_where, "uavs",
                   "only one UAV has a " + std::string(kind.name) + " sensor, and a " + std::string(kind.name) +
                       " measurement is the difference of two UAVs' values (" + std::string(kind.measures) +
                       "): give a " + std::string(kind.name) + " sensor to at least two UAVs, or to none");
    }
  }
  // Repeating a measurement from the same place adds no direction, so
  // measurements_per_waypoint does not count here.
  const int independent = SensorSuite::from_config(config).independent_measurements();
  if (fim_ok && config.planner.fim == PlannerFim::instantaneous && independent < 2) {
    std::vector<std::string_view> direct;
    std::vector<std::string_view> differences;
    for (const SensorKindInfo& kind : kSensorKindInfo) (kind.difference ? differences : direct).push_back(kind.name);
    const Node* fim = reader.given(config_key("planner.fim").path);
    reader.error(fim != nullptr ? fim->where : uavs_where, fim != nullptr ? "planner.fim" : "uavs",
                 "the instantaneous FIM (planner.fim: instantaneous) needs at least two independent measurements "
                 "per epoch (" + join(direct) + " UAVs + for each of " + join(differences) +
                     " its UAVs - 1 >= 2), and these UAVs give " + std::to_string(independent) +
                     ": add sensors or set planner.fim: cumulative");
  }
}

// One trial's buffers must always be allocatable (kMaxTrialRecordBytes).
void check_record_size(Reader& reader, const MissionConfig& config) {
  const std::uint64_t bytes = config.trial_record_bytes();
  if (bytes <= kMaxTrialRecordBytes) return;
  reader.error(where(reader, "emitters"), "emitters",
               "a trial of " + std::to_string(config.total_epochs()) + " epochs, " +
                   std::to_string(config.uavs.size()) + " UAVs and " +
                   std::to_string(config.measurements_per_waypoint) + " measurements per waypoint records " +
                   std::to_string(bytes) + " bytes, more than the " + std::to_string(kMaxTrialRecordBytes) +
                   " (1 GiB) one trial may hold: give fewer waypoints, UAVs or measurements_per_waypoint");
}

// Geometries that no sensor can localize from at all (SPEC §3-§4).
void check_geometry(Reader& reader, const MissionConfig& config) {
  const std::vector<UavConfig>& uavs = config.uavs;
  const auto near = [](const Vec2& a, const Vec2& b) { return (a - b).norm() < kMinSeparation; };
  if (uavs.size() >= 2 &&
      std::ranges::all_of(uavs, [&](const UavConfig& uav) { return near(uav.position, uavs.front().position); })) {
    reader.error(where(reader, "uavs"), "uavs",
                 "all UAVs start within " + shortest(kMinSeparation) +
                     " m of one point: they see every point along the same line, so their bearings share one "
                     "gradient and their scan time differences have none, and the FIM is singular; the planner "
                     "moves UAVs at one point alike, so it stays singular for the whole mission. Give them "
                     "distinct starts");
  }
  const Vec2& emitter = config.emitters.front().position;
  const auto on_emitter = std::ranges::find_if(uavs, [&](const UavConfig& uav) { return near(uav.position, emitter); });
  if (on_emitter != uavs.end()) {
    const std::string uav = item_key("uavs", static_cast<std::size_t>(on_emitter - uavs.begin()));
    const std::string key = config_key("emitters[].position").at(0);
    reader.error(reader.given(key)->where, key,
                 "lies within " + shortest(kMinSeparation) + " m of " + uav +
                     "'s start, where its bearing and the bearing's gradient (eq. 1) are undefined: move the "
                     "emitter or the UAV");
  }
}

// All UAVs on one line through the first emitter: every bearing, and every
// scan time difference, then varies in one direction, so the first epoch's
// FIM is singular. The planner moves them off it, so this costs epochs, not
// the mission (tests/hardening: a finite trial). Within this sine of the
// angle the FIM is singular to within rounding of a CRLB.
constexpr double kCollinearSine = 1e-6;

namespace {

void warn_collinear(Reader& reader, const MissionConfig& config) {
  if (config.uavs.size() < 2) return;
  const Vec2& emitter = config.emitters.front().position;
  const Vec2 first = config.uavs.front().position - emitter;
  const bool collinear = std::ranges::all_of(config.uavs, [&](const UavConfig& uav) {
    const Vec2 line = uav.position - emitter;
    return std::abs(first.x() * line.y() - first.y() * line.x()) <= kCollinearSine * first.norm() * line.norm();
  });
  if (!collinear) return;
  reader.warning(where(reader, "uavs"), "uavs",
                 "all UAVs start on one line through emitters[0]: their bearings share one gradient, so the first "
                 "epoch's FIM is singular and its CRLB unbounded until the planner moves them off the line");
}


// The hard constraints of SPEC §14 that a start can break before the planner
// has taken a step.
}  // namespace

void check_planner_constraints(Reader& reader, const MissionConfig& config) {
  const double separation = config.planner.min_separation;
  for (std::size_t j = 1; j < config.uavs.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const double distance = (config.uavs[j].position - config.uavs[i].position).norm();
      if (distance >= separation) continue;
      const std::string key = config_key("uavs[].position").at(j);
      reader.error(reader.given(key)->where, key,
                   "starts " + brief(distance) + " m from " + item_key("uavs", i) +
                       ", closer than planner.min_separation (" + brief(separation) +
                       " m), which must hold from the start: move the UAVs apart or lower min_separation");
      return;  // one pair says it; a crowded start would otherwise list every pair
    }
  }
  if (config.planner.kind == PlannerKind::orbit && config.planner.min_range == 0.0) {
    reader.error(where(reader, "planner.kind"), "planner.kind",
                 "the orbit baseline circles the d_min circle, and planner.min_range = 0 gives it none: set "
                 "planner.min_range > 0");
  }
}

// Legal values that are probably not what was meant (docs/config.md).
void warn_suspicious(Reader& reader, const MissionConfig& config) {
  const auto warn = [&](const std::string& key, const std::string& message) {
    if (const Node* node = reader.given(key)) reader.warning(node->where, key, message);
  };
  const double sigma_deg = rad_to_deg(config.noise(SensorKind::aoa).sigma_ref);
  if (sigma_deg < 0.1) {
    warn(sigma_key_path(info(SensorKind::aoa)),
         brief(sigma_deg) + " deg is finer than direction finders resolve; sigma_deg is in degrees, and " +
             brief(sigma_deg) + " rad would be " + brief(rad_to_deg(sigma_deg)) + " deg");
  }
  for (std::size_t i = 0; i < config.threats.size(); ++i) {
    const double kappa = config.threats[i].kappa;
    if (kappa < 100.0) {
      warn(config_key("threats[].kappa").at(i),
           brief(kappa) + " m is narrower than any threat reaches; kappa is in metres, and " + brief(kappa) +
               " km would be " + brief(kappa * 1000.0) + " m");
    }
  }
  // ω = 2π / period (SPEC §3.3): beyond σ·ω = π the scan angle's noise wraps
  // around the turn, and an intercept time no longer tells a direction.
  const double scan_angle_sigma = config.noise(SensorKind::scan).sigma_ref * 2.0 * kPi / config.emitter_scan.period_s;
  if (scan_angle_sigma > kPi) {
    const std::string sigma_key = sigma_key_path(info(SensorKind::scan));
    const std::string key =
        reader.given(sigma_key) != nullptr ? sigma_key : config_key("emitter_scan.period_s").path;
    warn(key, "sigma_s · 2π / period_s = " + brief(scan_angle_sigma) +
                  " rad exceeds π: the scan angle's noise wraps around the beam's turn, so intercept times tell no "
                  "direction");
  }
  // Only the first emitter's phase starts where the UAVs do.
  const Vec2& first_emitter = config.emitters.front().position;
  for (std::size_t i = 0; i < config.uavs.size(); ++i) {
    const double range = (config.uavs[i].position - first_emitter).norm();
    if (range < config.planner.min_range) {
      warn(config_key("uavs[].position").at(i),
           "starts " + brief(range) + " m from emitters[0], inside planner.min_range (" +
               brief(config.planner.min_range) + " m, d_min of eq. 17): the first steps are spent leaving it");
    }
  }
  const SearchRegion region = config.resolved_search_region();
  for (std::size_t j = 0; j < config.emitters.size(); ++j) {
    const Vec2& p = config.emitters[j].position;
    if (p.x() < region.xmin || p.x() > region.xmax || p.y() < region.ymin || p.y() > region.ymax) {
      warn(config_key("emitters[].position").at(j),
           "lies outside the search region [" + brief(region.xmin) + ", " + brief(region.xmax) + "] x [" +
               brief(region.ymin) + ", " + brief(region.ymax) + "]" +
               (config.estimator.search_region ? "" : " (the default 400 km box about the UAVs' starts)") +
               ": the estimator searches only inside it, so its solves for this emitter fail (no fixed point inside "
               "it, or the cost's minimum on its edge) or give an estimate by its edge; make estimator.search_region "
               "hold the emitter");
    }
  }
  warn_collinear(reader, config);
}

}  // namespace uavgeo::config_yaml
