// The header of a campaign file (campaign_file.hpp): the root attributes,
// the dimension scales, /config, /epochs and /truth, written and read, and
// the comparison of two headers that decides a resume or a growth.
#include <array>
#include <charconv>
#include <ctime>
#include <limits>
#include <sstream>
#include <string>
#include <system_error>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/random.hpp"
#include "campaign_file_impl.hpp"

namespace uavgeo {
using namespace campaign_io;
namespace {

std::string now_iso8601_utc() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text.data();
}

// The first line where two texts differ, for a resume refused over the config.
std::string first_difference(const std::string& stored, const std::string& expected) {
  std::istringstream a(stored), b(expected);
  std::string line_a, line_b;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(a, line_a));
    const bool more_b = static_cast<bool>(std::getline(b, line_b));
    if (!more_a && !more_b) return {};
    if (!more_a) line_a = "<end of file>";
    if (!more_b) line_b = "<end of file>";
    if (line_a != line_b) {
      return "line " + std::to_string(line) + " of the resolved config is \"" + line_a + "\" in the file but \"" +
             line_b + "\" now";
    }
  }
}

}  // namespace

std::optional<Shard> Shard::parse(std::string_view text) {
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) return std::nullopt;
  const auto integer = [](std::string_view digits) -> std::optional<std::int64_t> {
    std::int64_t value = 0;
    const char* const end = digits.data() + digits.size();
    const auto [stop, error] = std::from_chars(digits.data(), end, value);
    if (digits.empty() || digits.front() == '-' || error != std::errc{} || stop != end) return std::nullopt;
    return value;
  };
  const std::optional<std::int64_t> index = integer(text.substr(0, slash));
  const std::optional<std::int64_t> count = integer(text.substr(slash + 1));
  if (!index || !count || *index >= *count) return std::nullopt;
  return Shard{.index = *index, .count = *count};
}

CampaignHeader CampaignHeader::from_config(const MissionConfig& config, std::uint64_t seed, std::int64_t trials,
                                           StoreMode store) {
  CampaignHeader header;
  header.seed = seed;
  header.trials = trials;
  header.store = store;
  header.config_yaml = to_yaml(config);
  header.mission_name = config.name;
  header.num_uavs = static_cast<int>(config.uavs.size());
  header.repeats = config.measurements_per_waypoint;
  header.slots = config.sensor_kinds_present();
  header.epochs = EpochSchedule::from_config(config);
  for (const EmitterConfig& emitter : config.emitters) header.emitters.push_back(emitter.position);
  header.threats = config.threats;
  header.version = UAVGEO_VERSION;
  header.git_revision = UAVGEO_GIT_REVISION;
  header.created = now_iso8601_utc();
  return header;
}

std::string campaign_mismatch(const CampaignHeader& stored, const CampaignHeader& expected) {
  // An older format's rows have another layout, and its config text lacks
  // the keys added since: its trials cannot be mixed with new ones.
  if (stored.format_version != expected.format_version) {
    return "it is in campaign format " + std::to_string(stored.format_version) + " (written by uavgeo " +
           stored.version + "), and this program continues only format " + std::to_string(expected.format_version) +
           " campaigns";
  }
  if (stored.seed != expected.seed) {
    return "it was started with --seed " + std::to_string(stored.seed) + ", not " + std::to_string(expected.seed);
  }
  if (stored.store != expected.store) {
    return "it was started with --store " + std::string(to_string(stored.store)) + ", not " +
           std::string(to_string(expected.store));
  }
  if (stored.config_yaml != expected.config_yaml) {
    return "it was started with a different configuration (" +
           first_difference(stored.config_yaml, expected.config_yaml) + ")";
  }
  return {};
}

std::string resume_mismatch(const CampaignHeader& stored, const CampaignHeader& expected) {
  if (std::string mismatch = campaign_mismatch(stored, expected); !mismatch.empty()) return mismatch;
  if (stored.trials != expected.trials) {
    return "it was started with --trials " + std::to_string(stored.trials) + ", not " +
           std::to_string(expected.trials);
  }
  return {};
}

void CampaignFile::Impl::create_dimensions() {
  const TrialSizes sizes = header.trial_sizes();
  // The meaning goes in long_name, for h5dump's and h5py's reader.
  const auto add = [&](const auto& entry, std::int64_t size) {
    h5::Handle scale = h5::create_dimension(file, std::string(entry.name).c_str(), to_hsize(size),
                                            static_cast<int>(dimensions.size()));
    h5::write_attribute(scale, "long_name", entry.meaning);
    dimensions.emplace_back(entry.name, std::move(scale));
  };
  const auto campaign_dim = [](CampaignDim d) { return *find_name(kCampaignDimNames, d); };
  const auto trial_dim = [&](TrialDim d) { add(*find_name(kTrialDimNames, d), sizes.extent(d)); };
  // In format 7's order, which numbered them (_Netcdf4Dimid); phase, added
  // by format 8, last.
  add(campaign_dim(CampaignDim::trial), header.trials);
  for (const EnumName<TrialDim>& d : kTrialDimNames)
    if (d.value != TrialDim::phase && d.value != TrialDim::threat) trial_dim(d.value);
  add(campaign_dim(CampaignDim::emitter), static_cast<std::int64_t>(header.emitters.size()));
  trial_dim(TrialDim::threat);
  add(campaign_dim(CampaignDim::column), 3);
  add(campaign_dim(CampaignDim::bound), 2);
  trial_dim(TrialDim::phase);
}

void CampaignFile::Impl::describe(const h5::Handle& dataset, const std::vector<std::string_view>& dims,
                                  const std::optional<std::string_view>& units, std::string_view long_name) {
  if (units) h5::write_attribute(dataset, "units", *units);
  h5::write_attribute(dataset, "long_name", long_name);
  unsigned axis = 0;
  for (const std::string_view name : dims) {
    auto it = std::ranges::find(dimensions, name, &std::pair<std::string_view, h5::Handle>::first);
    if (it == dimensions.end()) {
      // A file reopened to be finished: its scales are on disk.
      dimensions.emplace_back(name, h5::open_dataset(file, std::string(name).c_str()));
      it = dimensions.end() - 1;
    }
    h5::attach_dimension(dataset, it->second, axis++);
  }
}

void CampaignFile::Impl::write_header() {
  h5::write_attribute(file, "format", kCampaignFormat);
  h5::write_scalar_attribute<std::int32_t>(file, "format_version", kCampaignFormatVersion);
  h5::write_attribute(file, "version", header.version);
  h5::write_attribute(file, "git_revision", header.git_revision);
  h5::write_attribute(file, "created", header.created);
  h5::write_scalar_attribute<std::uint64_t>(file, "seed", header.seed);
  h5::write_attribute(file, "noise", kNoiseDescription);
  h5::write_scalar_attribute<std::int64_t>(file, "trials", header.trials);
  h5::write_attribute(file, "store", to_string(header.store));
  if (header.shard) {
    // The range as well as I/N, for a reader that does not know the rule.
    const TrialRange range = header.trial_range();
    h5::write_scalar_attribute<std::int64_t>(file, "shard_index", header.shard->index);
    h5::write_scalar_attribute<std::int64_t>(file, "shard_count", header.shard->count);
    h5::write_scalar_attribute<std::int64_t>(file, "shard_first_trial", range.first);
    h5::write_scalar_attribute<std::int64_t>(file, "shard_end_trial", range.end);
  }
  h5::write_attribute(file, "name", header.mission_name);
  h5::write_attribute(file, "command_line", header.command_line);
  h5::write_attribute(file, "overrides", header.overrides);
  create_dimensions();
  h5::Handle config = h5::write_string_dataset(file, "config", header.config_yaml);
  describe(config, {}, "1", "the resolved YAML of the mission (SPEC 9): every key, defaults included");

  const hsize_t k = to_hsize(epochs());
  const std::array<hsize_t, 1> epoch_dims{k};
  const std::string_view epoch = dim(TrialDim::epoch);
  h5::Handle epochs_group = h5::create_group(file, "epochs");
  describe(h5::write_dataset<std::int32_t>(epochs_group, "phase", epoch_dims, as_span(header.epochs.phase)), {epoch},
           "1", "phase of epoch k: the index of the emitter it measures");
  // "s", not "s since ...": xarray would decode the latter into dates.
  describe(h5::write_dataset<double>(epochs_group, "time", epoch_dims, as_span(header.epochs.time)), {epoch}, "s",
           "time of epoch k since the mission start");
  describe(h5::write_dataset<double>(epochs_group, "beta", epoch_dims, as_span(header.epochs.beta)), {epoch}, "1",
           "beta, the weight of the force term, used to plan from epoch k");
  describe(h5::write_dataset<std::int32_t>(epochs_group, "waypoint_in_phase", epoch_dims,
                                           as_span(header.epochs.waypoint_in_phase)),
           {epoch}, "1", "index of epoch k among the waypoints of its phase, from 0");

  h5::Handle truth = h5::create_group(file, "truth");
  const std::array<hsize_t, 2> emitter_dims{header.emitters.size(), 2};
  describe(h5::write_dataset<double>(truth, "emitters", emitter_dims, as_doubles(header.emitters)),
           {dim(CampaignDim::emitter), dim(TrialDim::axis)}, "m", "true emitter positions (for analysis only)");
  std::vector<double> threats;
  for (const ThreatConfig& threat : header.threats) {
    threats.insert(threats.end(), {threat.position.x(), threat.position.y(), threat.kappa});
  }
  const std::array<hsize_t, 2> threat_dims{header.threats.size(), 3};
  h5::Handle threat_set = h5::write_dataset<double>(truth, "threats", threat_dims, as_span(threats));
  h5::write_attribute(threat_set, "columns", "x (m), y (m), kappa (m)");
  describe(threat_set, {dim(TrialDim::threat), dim(CampaignDim::column)}, "m",
           "threats: position x, y and the soft constraint's range kappa");
}

void CampaignFile::Impl::read_header() {
  if (!h5::has_attribute(file, "format") || h5::read_string_attribute(file, "format") != kCampaignFormat) {
    throw std::runtime_error(path.string() + " is not a uavgeo campaign file");
  }
  const auto version = h5::read_scalar_attribute<std::int32_t>(file, "format_version");
  if (version < 1) {
    throw std::runtime_error(path.string() + " has campaign format version " + std::to_string(version) +
                             ", which no uavgeo writes (the first is 1)");
  }
  if (version > kCampaignFormatVersion) {
    throw std::runtime_error(path.string() + " has campaign format version " + std::to_string(version) +
                             "; this program reads up to version " + std::to_string(kCampaignFormatVersion));
  }
  format_version = version;
  header.format_version = version;
  header.version = h5::read_string_attribute(file, "version");
  header.git_revision = h5::read_string_attribute(file, "git_revision");
  header.created = h5::read_string_attribute(file, "created");
  header.seed = h5::read_scalar_attribute<std::uint64_t>(file, "seed");
  header.trials = h5::read_scalar_attribute<std::int64_t>(file, "trials");
  if (header.trials < 1) {
    refuse(path,
           "the attribute trials of / = " + std::to_string(header.trials) + ", but a campaign has a trial at least");
  }
  const std::optional<StoreMode> store = store_mode_from_string(h5::read_string_attribute(file, "store"));
  if (!store) throw std::runtime_error(path.string() + " has an unknown store mode");
  header.store = *store;
  if (h5::has_attribute(file, "shard_index")) read_shard();
  header.mission_name = h5::read_string_attribute(file, "name");
  // Since format 7.
  if (h5::has_attribute(file, "command_line")) header.command_line = h5::read_string_attribute(file, "command_line");
  if (h5::has_attribute(file, "overrides")) header.overrides = h5::read_string_attribute(file, "overrides");
  header.config_yaml = h5::read_string_dataset(file, "config");

  // K is the length of /epochs/phase; the other epoch datasets must match it.
  h5::Handle epochs_group = h5::open_group(file, "epochs");
  std::vector<hsize_t> phase_dims, dims;
  header.epochs.phase = h5::read_dataset<std::int32_t>(epochs_group, "phase", &phase_dims);
  if (phase_dims.size() != 1 || phase_dims[0] == 0) {
    refuse(path, "/epochs/phase has shape " + shape_text(phase_dims) + ", but it should be [K], K >= 1 epochs");
  }
  const auto require_epochs = [&](const char* name) {
    if (dims != phase_dims) {
      refuse(path, std::string("/epochs/") + name + " has shape " + shape_text(dims) +
                       ", but /epochs/phase has shape " + shape_text(phase_dims));
    }
  };
  header.epochs.time = h5::read_dataset<double>(epochs_group, "time", &dims);
  require_epochs("time");
  header.epochs.beta = h5::read_dataset<double>(epochs_group, "beta", &dims);
  require_epochs("beta");
  header.epochs.waypoint_in_phase = h5::read_dataset<std::int32_t>(epochs_group, "waypoint_in_phase", &dims);
  require_epochs("waypoint_in_phase");

  h5::Handle truth = h5::open_group(file, "truth");
  const std::vector<double> emitters = h5::read_dataset<double>(truth, "emitters", &dims);
  if (dims.size() != 2 || dims[0] == 0 || dims[1] != 2) {
    refuse(path, "/truth/emitters has shape " + shape_text(dims) + ", but it should be [E, 2], E >= 1 emitters");
  }
  header.emitters.clear();
  for (std::size_t i = 0; i + 1 < emitters.size(); i += 2) header.emitters.emplace_back(emitters[i], emitters[i + 1]);
  const std::vector<double> threats = h5::read_dataset<double>(truth, "threats", &dims);
  if (dims.size() != 2 || dims[1] != 3) {
    refuse(path, "/truth/threats has shape " + shape_text(dims) + ", but it should be [T, 3]");
  }
  header.threats.clear();
  for (std::size_t i = 0; i + 2 < threats.size(); i += 3) {
    header.threats.push_back(ThreatConfig{.position = Vec2(threats[i], threats[i + 1]), .kappa = threats[i + 2]});
  }

  trials_group = h5::open_group(file, "trials");
  header.num_uavs = h5::read_scalar_attribute<std::int32_t>(trials_group, "uavs");
  if (header.num_uavs < 1) {
    refuse(path,
           "the attribute uavs of /trials = " + std::to_string(header.num_uavs) + ", but a mission has a UAV at least");
  }
  header.repeats = h5::read_scalar_attribute<std::int32_t>(trials_group, "measurements_per_waypoint");
  if (header.repeats < 1) {
    refuse(path, "the attribute measurements_per_waypoint of /trials = " + std::to_string(header.repeats) +
                     ", but a waypoint has a measurement at least");
  }
}

void CampaignFile::Impl::read_shard() {
  const auto read = [&](const char* name) { return h5::read_scalar_attribute<std::int64_t>(file, name); };
  const Shard shard{.index = read("shard_index"), .count = read("shard_count")};
  const std::string what = "the attributes shard_index, shard_count of / = " + std::to_string(shard.index) + ", " +
                           std::to_string(shard.count);
  // A damaged count must not overflow index · trials in trial_range().
  if (!shard.fits(header.trials) || header.trials > std::numeric_limits<std::int64_t>::max() / shard.count) {
    refuse(path, what + ", but a shard I/N of a campaign of T = " + std::to_string(header.trials) +
                     " trials has 0 <= I < N <= T");
  }
  header.shard = shard;
  const TrialRange range = header.trial_range();
  const std::int64_t first = read("shard_first_trial");
  const std::int64_t end = read("shard_end_trial");
  if (first != range.first || end != range.end) {
    refuse(path, "the attributes shard_first_trial, shard_end_trial of / = " + std::to_string(first) + ", " +
                     std::to_string(end) + ", but shard " + shard.text() + " of " + std::to_string(header.trials) +
                     " trials is trials " + std::to_string(range.first) + " to " + std::to_string(range.end - 1));
  }
}

}  // namespace uavgeo
