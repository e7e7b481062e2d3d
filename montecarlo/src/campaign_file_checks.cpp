// The checks of CampaignFile::open() (campaign_file.hpp): the header's
// schedule, truth and /config against one another, and every per-trial
// dataset's presence, shape and written rows against the header.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/text.hpp"
#include "campaign_file_impl.hpp"

namespace uavgeo {
using namespace campaign_io;
namespace {

// The phases of SPEC §7 as EpochSchedule::from_config lays them out: emitter
// 0's waypoints, then emitter 1's, ..., each emitter one contiguous run of at
// least one epoch, counted from waypoint 0; time goes forward; β >= 0.
void check_schedule(const std::filesystem::path& path, const EpochSchedule& epochs, std::size_t emitters) {
  const std::size_t k_end = epochs.phase.size();
  for (std::size_t k = 0; k < k_end; ++k) {
    const std::int32_t phase = epochs.phase[k];
    const std::string at = "/epochs/phase[" + std::to_string(k) + "] = " + std::to_string(phase);
    if (phase < 0 || static_cast<std::size_t>(phase) >= emitters) {
      refuse(path, at + ", but /truth/emitters has " + text::counted(emitters, "emitter"));
    }
    if (k == 0 && phase != 0) refuse(path, at + ", but the first epoch is of phase 0");
    if (k > 0 && phase != epochs.phase[k - 1] && phase != epochs.phase[k - 1] + 1) {
      refuse(path, at + " after /epochs/phase[" + std::to_string(k - 1) + "] = " + std::to_string(epochs.phase[k - 1]) +
                       ": the phases run in order, each emitter's epochs one after the other");
    }
  }
  if (static_cast<std::size_t>(epochs.phase.back()) + 1 != emitters) {
    refuse(path, "/epochs/phase ends in phase " + std::to_string(epochs.phase.back()) + ", but /truth/emitters has " +
                     text::counted(emitters, "emitter") + ", each with a phase");
  }
  std::int32_t waypoint = 0;
  for (std::size_t k = 0; k < k_end; ++k) {
    waypoint = k > 0 && epochs.phase[k] == epochs.phase[k - 1] ? waypoint + 1 : 0;
    if (epochs.waypoint_in_phase[k] != waypoint) {
      refuse(path, "/epochs/waypoint_in_phase[" + std::to_string(k) + "] = " +
                       std::to_string(epochs.waypoint_in_phase[k]) + ", but epoch " + std::to_string(k) +
                       " is waypoint " + std::to_string(waypoint) + " of phase " + std::to_string(epochs.phase[k]));
    }
  }
  for (std::size_t k = 0; k < k_end; ++k) {
    const std::string at = "/epochs/time[" + std::to_string(k) + "] = " + number_text(epochs.time[k]);
    if (!std::isfinite(epochs.time[k]) || epochs.time[k] < 0.0) {
      refuse(path, at + ", but times are finite seconds since the mission start");
    }
    if (k > 0 && !(epochs.time[k] > epochs.time[k - 1])) {
      refuse(path,
             at + " is not after /epochs/time[" + std::to_string(k - 1) + "] = " + number_text(epochs.time[k - 1]));
    }
    if (!std::isfinite(epochs.beta[k]) || epochs.beta[k] < 0.0) {
      refuse(path, "/epochs/beta[" + std::to_string(k) + "] = " + number_text(epochs.beta[k]) +
                       ", but beta is finite and >= 0");
    }
  }
}

void check_truth(const std::filesystem::path& path, const CampaignHeader& header) {
  for (std::size_t e = 0; e < header.emitters.size(); ++e) {
    if (!header.emitters[e].allFinite()) {
      refuse(path, "/truth/emitters[" + std::to_string(e) + "] = " +
                       point_text({header.emitters[e].x(), header.emitters[e].y()}) + " is not a position");
    }
  }
  for (std::size_t t = 0; t < header.threats.size(); ++t) {
    const ThreatConfig& threat = header.threats[t];
    if (!threat.position.allFinite() || !std::isfinite(threat.kappa) || !(threat.kappa > 0.0)) {
      refuse(path, "/truth/threats[" + std::to_string(t) + "] = " +
                       point_text({threat.position.x(), threat.position.y(), threat.kappa}) +
                       ", but a threat is a finite position with kappa > 0");
    }
  }
}

// The resolved /config says again what the header and the datasets say;
// `compare` takes the mission's geometry from it, so the two must agree.
// Returns the config.
MissionConfig check_config(const std::filesystem::path& path, const CampaignHeader& header) {
  const ConfigLoadResult loaded = parse_mission_config(header.config_yaml, path.string() + ":/config");
  if (!loaded.ok()) refuse(path, "/config does not parse: " + loaded.errors.front().format());
  const MissionConfig& config = *loaded.config;
  if (config.name != header.mission_name) {
    refuse(path, "the attribute name of / = \"" + header.mission_name + "\", but /config names the mission \"" +
                     config.name + "\"");
  }
  if (config.uavs.size() != static_cast<std::size_t>(header.num_uavs)) {
    refuse(path, "the attribute uavs of /trials = " + std::to_string(header.num_uavs) + ", but /config has " +
                     text::counted(config.uavs.size(), "UAV"));
  }
  if (config.measurements_per_waypoint != header.repeats) {
    refuse(path, "the attribute measurements_per_waypoint of /trials = " + std::to_string(header.repeats) +
                     ", but /config has " + std::to_string(config.measurements_per_waypoint));
  }
  if (config.emitters.size() != header.emitters.size()) {
    refuse(path, "/truth/emitters has " + text::counted(header.emitters.size(), "emitter") + ", but /config has " +
                     std::to_string(config.emitters.size()));
  }
  for (std::size_t e = 0; e < config.emitters.size(); ++e) {
    const Vec2& stored = header.emitters[e];
    const Vec2& configured = config.emitters[e].position;
    if (stored != configured) {
      refuse(path, "/truth/emitters[" + std::to_string(e) + "] = " + point_text({stored.x(), stored.y()}) +
                       ", but /config puts emitter " + std::to_string(e) + " at " +
                       point_text({configured.x(), configured.y()}));
    }
    const auto epochs =
        std::count(header.epochs.phase.begin(), header.epochs.phase.end(), static_cast<std::int32_t>(e));
    if (epochs != config.emitters[e].waypoints) {
      refuse(path, "/config gives emitter " + std::to_string(e) + " " + std::to_string(config.emitters[e].waypoints) +
                       " waypoints, but /epochs/phase has " + std::to_string(epochs) + " epochs of phase " +
                       std::to_string(e));
    }
  }
  if (config.threats.size() != header.threats.size()) {
    refuse(path, "/truth/threats has " + text::counted(header.threats.size(), "threat") + ", but /config has " +
                     std::to_string(config.threats.size()));
  }
  for (std::size_t t = 0; t < config.threats.size(); ++t) {
    const ThreatConfig& stored = header.threats[t];
    const ThreatConfig& configured = config.threats[t];
    if (!(stored == configured)) {
      refuse(path, "/truth/threats[" + std::to_string(t) + "] = " +
                       point_text({stored.position.x(), stored.position.y(), stored.kappa}) + ", but /config has " +
                       point_text({configured.position.x(), configured.position.y(), configured.kappa}));
    }
  }
  return config;
}

}  // namespace

void CampaignFile::Impl::check_header() {
  check_truth(path, header);
  check_schedule(path, header.epochs, header.emitters.size());
  const MissionConfig config = check_config(path, header);
  header.slots = config.sensor_kinds_present();
  // Files older than format 8 lack the mission metrics; where they hold the
  // trajectories, read_trial() computes them as format 8 stores them.
  if (format_version < kTrialDatasets[kMinUavSeparation].first_format && full()) {
    geometry = MissionGeometry::from_config(config);
  }
  const std::vector<SensorKind> stored = stored_slots();
  for (const SensorKind kind : header.slots) {
    if (std::ranges::find(stored, kind) == stored.end()) {
      refuse(path, "/config gives UAVs " + std::string(to_string(kind)) + " sensors, which campaign format " +
                       std::to_string(format_version) + " cannot store (format 3 was the first to)");
    }
  }
}

void CampaignFile::Impl::check_slot_attributes(const h5::Handle& measurements) const {
  const auto check = [&](const char* name, const std::vector<std::string>& expected) {
    std::vector<std::string> stored;
    try {
      stored = h5::read_string_list_attribute(measurements, name, kNumSensorKinds);
    } catch (const h5::H5Error& error) {
      refuse(path, std::string("/trials/measurements: attribute ") + name + ": " + error.what());
    }
    if (stored != expected) {
      refuse(path, std::string("the attribute ") + name + " of /trials/measurements = " + list_text(stored) +
                       ", but the sensors of /config make it " + list_text(expected));
    }
  };
  check("slots", slot_names(header.slots));
  check("slot_units", slot_units(header.slots));
}

void CampaignFile::Impl::open_trial_datasets() {
  std::array<hsize_t, kTrialFieldCount> chunks{};
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (!is_stored(kTrialDatasets[d], header, format_version)) continue;
    if (!h5::exists(trials_group, std::string(kTrialDatasets[d].name).c_str())) {
      refuse(path, dataset_path(kTrialDatasets[d]) + " is missing, but a campaign file of format " +
                       std::to_string(format_version) + " and store " + std::string(to_string(header.store)) +
                       " has it");
    }
    // By its path, so that a refusal (a damaged header) names it whole.
    datasets[d] = h5::open_dataset(file, dataset_path(kTrialDatasets[d]).c_str());
    const std::vector<hsize_t> dims = h5::dataset_dims(datasets[d]);
    const std::vector<hsize_t> expected = trial_dims(kTrialDatasets[d], header, stored_slots().size());
    if (dims != expected) {
      refuse(path, dataset_path(kTrialDatasets[d]) + " has shape " + shape_text(dims) +
                       ", but N = " + std::to_string(header.trials) + ", K = " + std::to_string(epochs()) +
                       ", U = " + std::to_string(header.num_uavs) + ", M = " + std::to_string(header.repeats) +
                       ", S = " + std::to_string(stored_slots().size()) + " make it " + shape_text(expected));
    }
    if (d == kMeasurements && format_version >= 3) check_slot_attributes(datasets[d]);
    // A process killed in mid-flush (or a full disk) can leave an index that
    // points past the end of the file; better refused now than failing halfway
    // through a resume or a summary.
    chunks[d] = h5::written_chunks(datasets[d]);
  }
  completed = h5::open_dataset(trials_group, "completed");
  const std::vector<hsize_t> dims = h5::dataset_dims(completed);
  if (dims != std::vector<hsize_t>{to_hsize(header.trials)}) {
    refuse(path, "/trials/completed has shape " + shape_text(dims) + ", but N = " + std::to_string(header.trials) +
                     " makes it [" + std::to_string(header.trials) + "]");
  }
  h5::require_written_whole(completed, to_hsize(header.trials));
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(header.trials));
  h5::read_all<std::uint8_t>(completed, flags);
  const auto bad = std::find_if(flags.begin(), flags.end(), [](std::uint8_t flag) { return flag > 1; });
  if (bad != flags.end()) {
    refuse(path, "/trials/completed[" + std::to_string(bad - flags.begin()) + "] = " + std::to_string(*bad) +
                     ", but a completion flag is 0 or 1");
  }
  // A trial is marked only once its rows are on disk (flush()), so every
  // dataset holds a row, one chunk, for each mark at least.
  const auto marked = static_cast<hsize_t>(std::count(flags.begin(), flags.end(), std::uint8_t{1}));
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (datasets[d] && chunks[d] < marked) {
      refuse(path, "/trials/completed marks " + text::counted(marked, "trial") + " completed, but " +
                       dataset_path(kTrialDatasets[d]) + " holds rows of " + std::to_string(chunks[d]));
    }
  }
}

}  // namespace uavgeo
