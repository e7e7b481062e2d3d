#include "uavgeo/montecarlo/campaign_file.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/core/planner.hpp"
#include "uavgeo/core/random.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"
#include "chunk_filter.hpp"
#include "h5.hpp"

namespace uavgeo {
namespace {


std::string now_iso8601_utc() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text.data();
}

hsize_t to_hsize(std::int64_t value) { return static_cast<hsize_t>(value); }

template <typename T>
std::span<const T> as_span(const std::vector<T>& values) {
  return {values.data(), values.size()};
}
std::span<double> as_doubles(std::vector<Vec2>& values) {
  return {values.empty() ? nullptr : values.front().data(), 2 * values.size()};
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

// Per-trial rows are small (tens of kB): level 1 deflate gets most of the
// gain of higher levels at a fraction of the time.
constexpr int kDeflateLevel = 1;
constexpr h5::Layout kTrialLayout{.chunk_by_row = true, .deflate_level = kDeflateLevel, .checksum = true};

// Calls f(T{}) for the C++ type of an element type.
template <typename F>
decltype(auto) visit_element(ElementType element, F&& f) {
  switch (element) {
    case ElementType::float64:
      return f(double{});
    case ElementType::int8:
      return f(std::int8_t{});
    case ElementType::int32:
      return f(std::int32_t{});
    case ElementType::uint8:
      return f(std::uint8_t{});
  }
  throw std::logic_error("unknown element type");
}

// How a campaign file stores each field of the trial record (kTrialFields,
// trial_record.hpp, which gives its name, shape, units and bytes): one row
// (trial) is one chunk.
struct TrialDatasetSpec : TrialField {
  double fill;       // what rows of trials not yet run read as
  bool full_only;    // dropped by --store summary
  int first_format;  // the campaign format that added it: older files lack it
};

constexpr std::array<TrialDatasetSpec, kTrialFieldCount> kTrialDatasets{{
    {kTrialFields[kUavPositions], kNaN, true, 1},
    {kTrialFields[kMeasurements], kNaN, true, 1},
    {kTrialFields[kProjected], 0.0, true, 1},
    {kTrialFields[kEstimate], kNaN, false, 1},
    {kTrialFields[kCrlb], kNaN, false, 1},
    // Kept by --store summary like the CRLB: NEES against it is a statistic.
    {kTrialFields[kCovariance], kNaN, false, 6},
    // -1 marks a trial not run: no estimator status has that code.
    {kTrialFields[kEstimatorStatus], -1.0, false, 1},
    {kTrialFields[kEstimatorIterations], 0.0, false, 1},
    // The mission metrics: all a --store summary file keeps of the
    // trajectories, so kept by both modes.
    {kTrialFields[kMinThreatClearance], kNaN, false, 8},
    {kTrialFields[kMinUavSeparation], kNaN, false, 8},
    {kTrialFields[kWaypointsToMinRange], static_cast<double>(kNeverReachedMinRange), false, 8},
    {kTrialFields[kFinalGaps], kNaN, false, 8},
}};
constexpr bool datasets_follow_fields() {
  for (std::size_t d = 0; d < kTrialFieldCount; ++d)
    if (kTrialDatasets[d].name != kTrialFields[d].name) return false;
  return true;
}
static_assert(datasets_follow_fields());

// The file's dimensions besides the record's (kTrialDimNames), by their
// SPEC §17 names; the meaning is each dimension scale's long_name.
enum class CampaignDim : std::uint8_t { trial, emitter, column, bound };
constexpr EnumNames<CampaignDim, 4> kCampaignDimNames{{
    {CampaignDim::trial, "trial", "trial index n; its noise is a function of (seed, n) alone"},
    {CampaignDim::emitter, "emitter", "emitter index, in config order: phase e measures emitter e"},
    {CampaignDim::column, "column", "column of /truth/threats: x, y, kappa"},
    {CampaignDim::bound, "bound", "end of a band: 0 low, 1 high"},
}};
constexpr bool dimension_names_are_distinct() {
  for (const auto& campaign : kCampaignDimNames)
    for (const auto& trial : kTrialDimNames)
      if (campaign.name == trial.name) return false;
  return names_are_distinct(kCampaignDimNames);
}
static_assert(dimension_names_are_distinct());

constexpr std::string_view dim(TrialDim d) { return to_string(d); }
constexpr std::string_view dim(CampaignDim d) { return name_of(kCampaignDimNames, d); }

// A mission without threats has no /trials/min_threat_clearance: HDF5
// cannot chunk an empty row, and a row of nothing has nothing to keep.
bool is_stored(const TrialDatasetSpec& spec, const CampaignHeader& header, int format_version) {
  return (header.store == StoreMode::full || !spec.full_only) && format_version >= spec.first_format &&
         spec.row_values(header.trial_sizes()) > 0;
}

std::string dataset_path(const TrialDatasetSpec& spec) {
  std::string path = "/trials/";
  path += spec.name;
  return path;
}

// Format 3 stores one measurement slot per kind present (SPEC §13); 1 and 2
// stored [aoa, scan] whatever the mission carried.
constexpr std::array kPartOneSlots{SensorKind::aoa, SensorKind::scan};

// The slot names of SPEC §13, in slot order, and their units.
std::vector<std::string> slot_names(std::span<const SensorKind> slots) {
  std::vector<std::string> names;
  for (const SensorKind kind : slots) names.emplace_back(info(kind).name);
  return names;
}

std::vector<std::string> slot_units(std::span<const SensorKind> slots) {
  std::vector<std::string> units;
  for (const SensorKind kind : slots) units.emplace_back(info(kind).slot_unit);
  return units;
}

// The units attribute of /trials/measurements: its slots' unit where they
// share one. Slots of different units have none, because no one UDUNITS
// string says "rad, s" (CF); the attribute slot_units gives each slot's.
std::optional<std::string> measurement_units(std::span<const SensorKind> slots) {
  std::vector<std::string> units = slot_units(slots);
  if (units.empty()) return "1";
  if (std::ranges::adjacent_find(units, std::not_equal_to<>()) != units.end()) return std::nullopt;
  return units[0];
}

std::string list_text(const std::vector<std::string>& items) {
  std::string text = "[";
  for (const std::string& item : items) text += (text.size() > 1 ? ", " : "") + item;
  return text + "]";
}

// The sizes of `header`'s records; `stored_slots`: how many measurement
// slots the file has (the header's in the current format).
TrialSizes trial_sizes(const CampaignHeader& header, std::size_t stored_slots) {
  TrialSizes sizes = header.trial_sizes();
  sizes.slots = static_cast<std::int64_t>(stored_slots);
  return sizes;
}

std::vector<hsize_t> trial_dims(const TrialDatasetSpec& spec, const CampaignHeader& header, std::size_t stored_slots) {
  const TrialSizes sizes = trial_sizes(header, stored_slots);
  std::vector<hsize_t> dims{to_hsize(header.trials)};
  for (const TrialDim dim : spec.row_dims()) dims.push_back(to_hsize(sizes.extent(dim)));
  return dims;
}

std::vector<hsize_t> trial_dims(const TrialDatasetSpec& spec, const CampaignHeader& header) {
  return trial_dims(spec, header, header.slots.size());
}

std::size_t row_byte_count(const TrialDatasetSpec& spec, const CampaignHeader& header) {
  return spec.row_bytes(header.trial_sizes());
}

h5::Handle create_trial_dataset(const h5::Handle& group, const TrialDatasetSpec& spec,
                                const std::vector<hsize_t>& dims) {
  return visit_element(spec.element, [&]<typename T>(T) {
    return h5::create_dataset<T>(group, std::string(spec.name).c_str(), dims, kTrialLayout, static_cast<T>(spec.fill));
  });
}

// What open() and read_trial() check. Every value of a file that indexes a
// table (a phase, a status code, a flag) or sizes one (a shape, a count) is
// checked against what it indexes before anything is looked up with it: a
// flipped bit must give a refusal naming the file and the dataset, never a
// read past an array. The refusals are std::runtime_error, which the commands
// turn into status 2.
[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what);
}

std::string number_text(double value) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.10g", value);
  return text.data();
}

// Appended piece by piece: gcc 12 misreports `"..." + std::string` (-Wrestrict).
template <typename T, typename Text>
std::string joined(std::span<const T> values, Text text) {
  std::string out;
  for (const T& value : values) {
    if (!out.empty()) out += ", ";
    out += text(value);
  }
  return out;
}

std::string point_text(std::initializer_list<double> coordinates) {
  std::string text = "(";
  text += joined(std::span(coordinates.begin(), coordinates.size()), number_text);
  text += ")";
  return text;
}

std::string list_text(std::span<const hsize_t> values) {
  return joined(values, [](hsize_t value) { return std::to_string(value); });
}
std::string shape_text(std::span<const hsize_t> dims) {
  std::string text = "[";
  text += list_text(dims);
  text += "]";
  return text;
}

std::string count_text(std::size_t count, const char* noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

// The phases of SPEC §7 as EpochSchedule::from_config lays them out: emitter
// 0's waypoints, then emitter 1's, ..., each emitter one contiguous run of at
// least one epoch, counted from waypoint 0; time goes forward; β >= 0.
void check_schedule(const std::filesystem::path& path, const EpochSchedule& epochs, std::size_t emitters) {
  const std::size_t k_end = epochs.phase.size();
  for (std::size_t k = 0; k < k_end; ++k) {
    const std::int32_t phase = epochs.phase[k];
    const std::string at = "/epochs/phase[" + std::to_string(k) + "] = " + std::to_string(phase);
    if (phase < 0 || static_cast<std::size_t>(phase) >= emitters) {
      refuse(path, at + ", but /truth/emitters has " + count_text(emitters, "emitter"));
    }
    if (k == 0 && phase != 0) refuse(path, at + ", but the first epoch is of phase 0");
    if (k > 0 && phase != epochs.phase[k - 1] && phase != epochs.phase[k - 1] + 1) {
      refuse(path, at + " after /epochs/phase[" + std::to_string(k - 1) + "] = " + std::to_string(epochs.phase[k - 1]) +
                       ": the phases run in order, each emitter's epochs one after the other");
    }
  }
  if (static_cast<std::size_t>(epochs.phase.back()) + 1 != emitters) {
    refuse(path, "/epochs/phase ends in phase " + std::to_string(epochs.phase.back()) + ", but /truth/emitters has " +
                     count_text(emitters, "emitter") + ", each with a phase");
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
                     count_text(config.uavs.size(), "UAV"));
  }
  if (config.measurements_per_waypoint != header.repeats) {
    refuse(path, "the attribute measurements_per_waypoint of /trials = " + std::to_string(header.repeats) +
                     ", but /config has " + std::to_string(config.measurements_per_waypoint));
  }
  if (config.emitters.size() != header.emitters.size()) {
    refuse(path, "/truth/emitters has " + count_text(header.emitters.size(), "emitter") + ", but /config has " +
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
    refuse(path, "/truth/threats has " + count_text(header.threats.size(), "threat") + ", but /config has " +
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

// The index in a per-trial dataset of element `offset` of trial `trial`'s
// row (shaped `row_dims`, row-major).
std::vector<hsize_t> element_index(std::span<const hsize_t> row_dims, std::int64_t trial, hsize_t offset) {
  std::vector<hsize_t> index(row_dims.size() + 1);
  index[0] = to_hsize(trial);
  for (std::size_t d = row_dims.size(); d-- > 0;) {
    index[d + 1] = offset % row_dims[d];
    offset /= row_dims[d];
  }
  return index;
}

// Refuses the first value of trial `trial`'s row of `spec` (shaped `row_dims`)
// that is not `valid`, naming its index in the dataset.
template <typename T, typename Valid>
void check_row(const std::filesystem::path& path, const TrialDatasetSpec& spec, const std::vector<hsize_t>& row_dims,
               std::int64_t trial, std::span<const T> row, Valid valid, std::string_view rule) {
  const auto bad = std::find_if_not(row.begin(), row.end(), valid);
  if (bad == row.end()) return;
  const std::vector<hsize_t> index = element_index(row_dims, trial, static_cast<hsize_t>(bad - row.begin()));
  refuse(path, dataset_path(spec) + "[" + list_text(index) + "] = " +
                   std::to_string(static_cast<long long>(*bad)) + ", but " + std::string(rule));
}

const std::string& status_rule() {
  static const std::string rule =
      "an estimator status is -1 (trial not run) or one of the codes its attributes document, 0 to " +
      std::to_string(static_cast<int>(kEstimatorStatuses.back()));
  return rule;
}

bool is_status_code(std::int8_t code) {
  return code == -1 || std::ranges::any_of(kEstimatorStatuses, [code](EstimatorStatus status) {
           return static_cast<std::int8_t>(status) == code;
         });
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

std::vector<std::string> stored_trial_datasets(const CampaignHeader& header) {
  std::vector<std::string> paths;
  for (const TrialDatasetSpec& spec : kTrialDatasets)
    if (is_stored(spec, header, header.format_version)) paths.push_back(dataset_path(spec));
  return paths;
}

namespace {

// One element of a per-trial row, in full precision. Two doubles that print
// alike (NaNs of other payloads) are told apart by their bits.
std::string element_text(ElementType element, const std::byte* at, const std::byte* other) {
  if (element != ElementType::float64) {
    return visit_element(element, [at]<typename T>(T) {
      T value;
      std::memcpy(&value, at, sizeof value);
      return std::to_string(static_cast<long long>(value));
    });
  }
  const auto text = [](const std::byte* bytes) {
    double value;
    std::memcpy(&value, bytes, sizeof value);
    std::array<char, 40> digits{};
    std::snprintf(digits.data(), digits.size(), "%.17g", value);
    return std::string(digits.data());
  };
  std::string value = text(at);
  if (value != text(other)) return value;
  std::uint64_t bits;
  std::memcpy(&bits, at, sizeof bits);
  std::array<char, 32> hex{};
  std::snprintf(hex.data(), hex.size(), " (bits 0x%016llx)", static_cast<unsigned long long>(bits));
  return value + hex.data();
}

// "trial 3, epoch 17, x": an element's index by the names of its dimensions;
// a 2×2 matrix's element reads "xy".
std::string element_words(const TrialDatasetSpec& spec, const CampaignHeader& header, std::span<const hsize_t> index) {
  constexpr std::array<const char*, 2> kAxes{"x", "y"};
  std::string words = "trial ";
  words += std::to_string(index[0]);
  for (std::size_t d = 1; d < index.size(); ++d) {
    const TrialDim dim = spec.dims[d - 1];
    const hsize_t at = index[d];
    if (dim == TrialDim::axis) {
      words += ", ";
      words += kAxes.at(at);
    } else if (dim == TrialDim::axis_col) {
      words += kAxes.at(at);
    } else if (dim == TrialDim::slot) {
      words += ", ";
      words += info(header.slots.at(at)).name;
    } else if (dim == TrialDim::position_epoch) {
      words += ", s(";
      words += std::to_string(at);
      words += ')';
    } else {
      words += ", ";
      words += to_string(dim);
      words += ' ';
      words += std::to_string(at);
    }
  }
  return words;
}

// The epoch a difference at `index` of `spec` first shows in: its epoch, or
// for a metric of a phase, s(last + 1) of the phase, the last position it
// is computed from, so that a changed position, not the metric it carries
// on into, is the cause reported.
hsize_t difference_epoch(const CampaignHeader& header, const TrialDatasetSpec& spec, std::span<const hsize_t> index) {
  if (spec.dims[0] != TrialDim::phase) return index[1];
  const auto phase = static_cast<std::int32_t>(index[1]);
  return static_cast<hsize_t>(std::ranges::count_if(header.epochs.phase, [phase](std::int32_t p) { return p <= phase; }));
}
hsize_t difference_epoch(const CampaignHeader& header, const TrialDifference& difference) {
  const auto spec = std::ranges::find(kTrialDatasets, difference.dataset, dataset_path);
  const std::vector<hsize_t> index(difference.index.begin(), difference.index.end());
  return difference_epoch(header, *spec, index);
}

}  // namespace

TrialComparison compare_trial_rows(const CampaignHeader& header, std::int64_t trial, const TrialRecord& a,
                                   const TrialRecord& b, std::span<const std::string> datasets) {
  for (const std::string& path : datasets) {
    const auto names = [&](const TrialDatasetSpec& spec) { return path == dataset_path(spec); };
    if (std::ranges::none_of(kTrialDatasets, names)) {
      throw std::invalid_argument("compare_trial_rows: " + path + " is no per-trial dataset");
    }
  }
  TrialComparison comparison;
  std::vector<double> scratch_a, scratch_b;
  for (const TrialDatasetSpec& spec : kTrialDatasets) {
    const std::string path = dataset_path(spec);
    if (std::ranges::find(datasets, path) == datasets.end()) continue;
    const std::span<const std::byte> row_a = spec.row(a, scratch_a);
    const std::span<const std::byte> row_b = spec.row(b, scratch_b);
    const std::size_t bytes = row_byte_count(spec, header);
    if (row_a.size() != bytes || row_b.size() != bytes) {
      throw std::logic_error("compare_trial_rows: a trial record does not match the campaign's sizes (" + path + ")");
    }
    const std::size_t size = size_of(spec.element);
    std::size_t at = 0;
    while (at < bytes && std::memcmp(row_a.data() + at, row_b.data() + at, size) == 0) at += size;
    if (at == bytes) continue;
    comparison.differing.push_back(path);
    const std::vector<hsize_t> dims = trial_dims(spec, header);
    const std::vector<hsize_t> index =
        element_index(std::span<const hsize_t>(dims).subspan(1), trial, static_cast<hsize_t>(at / size));
    if (comparison.first && difference_epoch(header, *comparison.first) <= difference_epoch(header, spec, index)) {
      continue;
    }
    comparison.first = TrialDifference{.dataset = path,
                                       .index = std::vector<std::uint64_t>(index.begin(), index.end()),
                                       .element = element_words(spec, header, index),
                                       .a_value = element_text(spec.element, row_a.data() + at, row_b.data() + at),
                                       .b_value = element_text(spec.element, row_b.data() + at, row_a.data() + at)};
  }
  return comparison;
}

struct TrialEncoder::Impl {
  explicit Impl(const CampaignHeader& header) : filter(kDeflateLevel) {
    for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
      if (!is_stored(kTrialDatasets[d], header, kCampaignFormatVersion)) continue;
      stored.push_back(d);
      row_bytes.push_back(row_byte_count(kTrialDatasets[d], header));
    }
  }
  std::vector<std::size_t> stored;     // TrialFieldId of each chunk
  std::vector<std::size_t> row_bytes;  // expected size of each raw row
  TrialChunkFilter filter;
  std::vector<double> scratch;
};

TrialEncoder::TrialEncoder(const CampaignHeader& header) : impl_(std::make_unique<Impl>(header)) {}
TrialEncoder::TrialEncoder(TrialEncoder&&) noexcept = default;
TrialEncoder& TrialEncoder::operator=(TrialEncoder&&) noexcept = default;
TrialEncoder::~TrialEncoder() = default;

void TrialEncoder::encode(const TrialRecord& record, EncodedTrial& out) {
  Impl& e = *impl_;
  out.chunks.resize(e.stored.size());
  for (std::size_t c = 0; c < e.stored.size(); ++c) {
    const TrialDatasetSpec& spec = kTrialDatasets[e.stored[c]];
    const std::span<const std::byte> raw = spec.row(record, e.scratch);
    if (raw.size() != e.row_bytes[c]) {
      throw std::logic_error("trial record does not match the campaign's sizes (" + dataset_path(spec) + ")");
    }
    e.filter.encode(raw, size_of(spec.element), out.chunks[c]);
  }
}

struct CampaignFile::Impl {
  std::filesystem::path path;
  CampaignHeader header;
  int format_version = kCampaignFormatVersion;  // of the file as read: older ones lack datasets
  bool writable = false;
  h5::Handle file;
  h5::Handle trials_group;
  std::array<h5::Handle, kTrialFieldCount> datasets;  // by TrialFieldId; empty where not stored
  h5::Handle completed;
  // Written but not yet marked in /trials/completed: see flush().
  std::vector<std::int64_t> unmarked;
  std::optional<TrialEncoder> encoder;  // for write_trial(TrialRecord)
  EncodedTrial encoded;
  // Set where read_trial() computes the mission metrics from the positions.
  std::optional<MissionGeometry> geometry;

  bool full() const { return header.store == StoreMode::full; }
  std::int64_t epochs() const { return header.num_epochs(); }

  // The dimension scales by name, at the root (netCDF-4: visible to every group).
  std::vector<std::pair<std::string_view, h5::Handle>> dimensions;

  void write_header();
  void create_dimensions();
  // units (none for a quantity of no one unit) and long_name (netCDF-4,
  // CF), and the dimension scales of its axes.
  void describe(const h5::Handle& dataset, const std::vector<std::string_view>& dims,
                const std::optional<std::string_view>& units, std::string_view long_name);
  void create_trial_datasets();
  // The measurement slots /trials/measurements has: the header's, or [aoa,
  // scan] in formats 1 and 2.
  std::vector<SensorKind> stored_slots() const {
    if (format_version >= 3) return header.slots;
    return {kPartOneSlots.begin(), kPartOneSlots.end()};
  }

  void read_header();
  void read_shard();
  void check_header();
  void open_trial_datasets();
  void check_slot_attributes(const h5::Handle& measurements) const;
  void read_measurements(hsize_t row, std::vector<double>& out) const;
  // Trial `trial`'s row of dataset `d` into `record` (sized already); the
  // fill value where the file lacks the dataset.
  void read_row(TrialFieldId d, std::int64_t trial, TrialRecord& record) const;
  // Computes an older file's mission metrics from the positions read, or
  // checks a newer file's.
  void finish_mission_metrics(std::int64_t trial, TrialRecord& record) const;
  // Rows [first, first + count) of a [N,K,2,2] dataset, [count·K] matrices.
  void read_matrices(TrialFieldId dataset, std::int64_t first, std::int64_t count, std::vector<Mat2>& out) const;
  std::optional<EpochStatistics> read_statistics() const;
};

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

namespace {

// CF's bit-field convention (flag_masks, flag_meanings), so that a netCDF
// reader decodes /trials/projected by itself; `flags` says it in words.
void write_planner_flag_attributes(const h5::Handle& projected) {
  std::vector<std::uint8_t> masks;
  std::string meanings;
  std::string description;
  for (const PlannerFlagInfo& info : kPlannerFlags) {
    masks.push_back(info.flag);
    if (!meanings.empty()) meanings += ' ';
    meanings += info.name;
    description += std::to_string(static_cast<int>(info.flag)) + " " + std::string(info.name) + ": " +
                   std::string(info.meaning) + "\n";
  }
  h5::write_array_attribute<std::uint8_t>(projected, "flag_masks", masks);
  h5::write_attribute(projected, "flag_meanings", meanings);
  h5::write_attribute(projected, "flags", description);
}

}  // namespace

void CampaignFile::Impl::create_trial_datasets() {
  trials_group = h5::create_group(file, "trials");
  h5::write_scalar_attribute<std::int32_t>(trials_group, "uavs", header.num_uavs);
  h5::write_scalar_attribute<std::int32_t>(trials_group, "measurements_per_waypoint", header.repeats);
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (is_stored(kTrialDatasets[d], header, kCampaignFormatVersion)) {
      datasets[d] = create_trial_dataset(trials_group, kTrialDatasets[d], trial_dims(kTrialDatasets[d], header));
    }
  }
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (!datasets[d]) continue;
    const TrialDatasetSpec& spec = kTrialDatasets[d];
    std::vector<std::string_view> dims{dim(CampaignDim::trial)};
    for (const TrialDim row_dim : spec.row_dims()) dims.push_back(dim(row_dim));
    const std::optional<std::string> units =
        d == kMeasurements ? measurement_units(header.slots) : std::string(spec.units);
    describe(datasets[d], dims, units, spec.long_name);
  }
  if (full()) {
    h5::write_string_list_attribute(datasets[kMeasurements], "slots", slot_names(header.slots));
    h5::write_string_list_attribute(datasets[kMeasurements], "slot_units", slot_units(header.slots));
  }
  std::string codes;
  // Every status with its meaning (SPEC §11: values documented in the file),
  // in words and as CF's flag_values and flag_meanings.
  std::vector<std::int8_t> flag_values{-1};
  std::string flag_meanings = "not_run";
  for (const EnumName<EstimatorStatus>& status : kEstimatorStatusNames) {
    const std::string name(status.name);
    const auto code = static_cast<std::int8_t>(status.value);
    h5::write_scalar_attribute<std::int8_t>(datasets[kEstimatorStatus], name.c_str(), code);
    codes += std::to_string(code) + " " + name + ": " + std::string(status.meaning) + "\n";
    flag_values.push_back(code);
    flag_meanings += " " + name;
  }
  codes += "-1 (fill value): trial not run yet\n";
  h5::write_attribute(datasets[kEstimatorStatus], "codes", codes);
  h5::write_array_attribute<std::int8_t>(datasets[kEstimatorStatus], "flag_values", flag_values);
  h5::write_attribute(datasets[kEstimatorStatus], "flag_meanings", flag_meanings);
  if (full()) write_planner_flag_attributes(datasets[kProjected]);
  // One byte per trial: contiguous, so that checking progress reads one block,
  // and written out now, so that marking trials later rewrites bytes in place
  // and never has to allocate (see flush()).
  const std::array<hsize_t, 1> trials{to_hsize(header.trials)};
  completed = h5::create_dataset<std::uint8_t>(trials_group, "completed", trials, h5::Layout{}, 0);
  h5::write_all<std::uint8_t>(completed, std::vector<std::uint8_t>(static_cast<std::size_t>(header.trials), 0));
  describe(completed, {dim(CampaignDim::trial)}, "1", "1 once every dataset of trial n is written, 0 before");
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
      refuse(path, "/trials/completed marks " + count_text(marked, "trial") + " completed, but " +
                       dataset_path(kTrialDatasets[d]) + " holds rows of " + std::to_string(chunks[d]));
    }
  }
}

std::optional<EpochStatistics> CampaignFile::Impl::read_statistics() const {
  if (!h5::exists(file, "summary")) return std::nullopt;
  const h5::Handle group = h5::open_group(file, "summary");
  const std::vector<hsize_t> epoch_dims{to_hsize(epochs())};
  const auto read = [&]<typename T>(const char* name, std::vector<T>& values) {
    std::vector<hsize_t> dims;
    values = h5::read_dataset<T>(group, name, &dims);
    if (dims != epoch_dims) {
      refuse(path, std::string("/summary/") + name + " has shape " + shape_text(dims) + ", but K = " +
                       std::to_string(epochs()) + " makes it " + shape_text(epoch_dims));
    }
  };
  const auto read_counts = [&](const char* name, std::vector<std::int64_t>& counts) {
    read(name, counts);
    for (std::size_t k = 0; k < counts.size(); ++k) {
      if (counts[k] < 0 || counts[k] > header.trials) {
        refuse(path, std::string("/summary/") + name + "[" + std::to_string(k) + "] = " + std::to_string(counts[k]) +
                         ", but the file has " + count_text(static_cast<std::size_t>(header.trials), "trial"));
      }
    }
  };
  EpochStatistics statistics;
  read("mse", statistics.mse);
  read("mse_stderr", statistics.mse_stderr);
  read("crlb_trace", statistics.crlb_trace);
  read("efficiency", statistics.efficiency);
  read("rmse", statistics.rmse);
  read_counts("trials_with_estimate", statistics.trials_with_estimate);
  if (format_version >= 2) {
    read_counts("trials_with_crlb", statistics.trials_with_crlb);
  } else {
    // Version 1 has no trials_with_crlb: trials_with_estimate counted only
    // the trials with both an estimate and a finite CRLB, and every
    // statistic was over those, so the one count serves for both.
    statistics.trials_with_crlb = statistics.trials_with_estimate;
  }
  if (format_version >= 6) {
    read("nees", statistics.nees);
    read("nees_crlb", statistics.nees_crlb);
    read_counts("trials_with_nees", statistics.trials_with_nees);
    read_counts("trials_with_nees_crlb", statistics.trials_with_nees_crlb);
  }
  // A subset's count is at most the count of what it is a subset of.
  const auto require_at_most = [&](const char* name, const std::vector<std::int64_t>& subset) {
    for (std::size_t k = 0; k < subset.size(); ++k) {
      if (subset[k] > statistics.trials_with_estimate[k]) {
        refuse(path, std::string("/summary/") + name + "[" + std::to_string(k) + "] = " + std::to_string(subset[k]) +
                         ", more than /summary/trials_with_estimate[" + std::to_string(k) +
                         "] = " + std::to_string(statistics.trials_with_estimate[k]));
      }
    }
  };
  require_at_most("trials_with_crlb", statistics.trials_with_crlb);
  require_at_most("trials_with_nees", statistics.trials_with_nees);
  require_at_most("trials_with_nees_crlb", statistics.trials_with_nees_crlb);
  return statistics;
}

CampaignFile::CampaignFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CampaignFile::CampaignFile(CampaignFile&&) noexcept = default;
CampaignFile& CampaignFile::operator=(CampaignFile&&) noexcept = default;
CampaignFile::~CampaignFile() = default;

CampaignFile CampaignFile::create(const std::filesystem::path& path, const CampaignHeader& header, bool overwrite) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->header = header;
  impl->writable = true;
  impl->file = h5::create_file(path, overwrite);
  impl->write_header();
  impl->create_trial_datasets();
  return CampaignFile(std::move(impl));
}

CampaignFile CampaignFile::open(const std::filesystem::path& path, bool writable) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path.string() + ": no such file");
  // Before HDF5, whose own lock would only say "unable to lock file".
  if (std::string writer = campaign_in_use(path); !writer.empty()) throw std::runtime_error(writer);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->writable = writable;
  impl->file = h5::open_file(path, writable);
  try {
    impl->read_header();
    impl->check_header();
    impl->open_trial_datasets();
    impl->read_statistics();
  } catch (const h5::H5Error& error) {
    throw std::runtime_error(path.string() + " is not a readable campaign file (" + error.what() + ")");
  }
  return CampaignFile(std::move(impl));
}

const CampaignHeader& CampaignFile::header() const { return impl_->header; }
const std::filesystem::path& CampaignFile::path() const { return impl_->path; }

void CampaignFile::write_trial(std::int64_t trial, const EncodedTrial& encoded) {
  Impl& f = *impl_;
  if (!f.writable) throw std::logic_error("CampaignFile::write_trial on a read-only file");
  if (trial < 0 || trial >= f.header.trials) throw std::logic_error("CampaignFile::write_trial: no such trial");
  std::size_t chunk = 0;
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (!f.datasets[d]) continue;
    if (chunk == encoded.chunks.size()) throw std::logic_error("CampaignFile::write_trial: too few chunks");
    h5::write_chunk(f.datasets[d], to_hsize(trial), encoded.chunks[chunk++]);
  }
  if (chunk != encoded.chunks.size()) throw std::logic_error("CampaignFile::write_trial: too many chunks");
  f.unmarked.push_back(trial);
}

bool CampaignFile::copy_trial(const CampaignFile& from, std::int64_t trial) {
  Impl& f = *impl_;
  if (!f.writable) throw std::logic_error("CampaignFile::copy_trial on a read-only file");
  if (!campaign_mismatch(from.header(), f.header).empty()) throw std::logic_error("CampaignFile::copy_trial: another campaign");
  if (trial >= from.header().trials) return false;
  EncodedTrial& copied = f.encoded;
  copied.chunks.clear();
  try {
    for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
      if (!f.datasets[d]) continue;
      copied.chunks.emplace_back();
      if (!h5::read_chunk(from.impl_->datasets[d], to_hsize(trial), copied.chunks.back())) return false;
    }
  } catch (const h5::H5Error&) {
    return false;  // unreadable there
  }
  write_trial(trial, copied);
  return true;
}

void CampaignFile::write_trial(std::int64_t trial, const TrialRecord& record) {
  Impl& f = *impl_;
  if (!f.encoder) f.encoder.emplace(f.header);
  f.encoder->encode(record, f.encoded);
  write_trial(trial, f.encoded);
}

void CampaignFile::write_statistics(const EpochStatistics& statistics) {
  Impl& f = *impl_;
  if (!f.writable) throw std::logic_error("CampaignFile::write_statistics on a read-only file");
  const std::array<hsize_t, 1> dims{to_hsize(f.epochs())};
  h5::Handle group = h5::create_group(f.file, "summary");
  h5::write_attribute(group, "trials_counted",
                      "mse, mse_stderr, rmse: the completed trials with a finite estimate at epoch k "
                      "(trials_with_estimate); crlb_trace, efficiency: those of them with a finite CRLB too "
                      "(trials_with_crlb)");
  const auto write = [&](const char* name, const std::vector<double>& values, const char* units,
                         const char* meaning) {
    f.describe(h5::write_dataset<double>(group, name, dims, as_span(values)), {dim(TrialDim::epoch)}, units, meaning);
  };
  write("mse", statistics.mse, "m^2", "mean over trials of |estimate(k) - true emitter|^2");
  write("mse_stderr", statistics.mse_stderr, "m^2", "standard error of mse (sample deviation / sqrt(count))");
  write("crlb_trace", statistics.crlb_trace, "m^2", "mean over the trials_with_crlb of trace CRLB(k)");
  write("efficiency", statistics.efficiency, "1",
        "crlb_trace / (mse over the trials_with_crlb): 1 efficient, < 1 above the bound");
  write("rmse", statistics.rmse, "m", "sqrt(mse)");
  const auto write_count = [&](const char* name, const std::vector<std::int64_t>& counts, const char* meaning) {
    f.describe(h5::write_dataset<std::int64_t>(group, name, dims, as_span(counts)), {dim(TrialDim::epoch)}, "1",
               meaning);
  };
  write_count("trials_with_estimate", statistics.trials_with_estimate,
              "completed trials with a finite estimate at epoch k");
  write_count("trials_with_crlb", statistics.trials_with_crlb,
              "of those, trials with a finite CRLB(k): the FIM at the truth is singular for the others");
  write("nees", statistics.nees, "1",
        "mean over the trials_with_nees of e' P^-1 e, e = estimate(k) - true emitter, P = /trials/covariance "
        "(the estimator's own); 2 for a consistent estimator");
  write("nees_crlb", statistics.nees_crlb, "1", "the same with P = CRLB(k), over the trials_with_nees_crlb");
  write_count("trials_with_nees", statistics.trials_with_nees,
              "completed trials with a finite estimate and a positive definite /trials/covariance at epoch k");
  write_count("trials_with_nees_crlb", statistics.trials_with_nees_crlb,
              "completed trials with a finite estimate and a positive definite CRLB(k)");
  // The bands, for readers without chi-squared quantiles (the plots).
  const auto write_band = [&](const char* name, const std::vector<std::int64_t>& counts, const char* meaning) {
    std::vector<double> band;
    for (const std::int64_t n : counts) {
      const NeesBand b = nees_band(n);
      band.insert(band.end(), {b.low, b.high});
    }
    const std::array<hsize_t, 2> band_dims{to_hsize(f.epochs()), 2};
    h5::Handle dataset = h5::write_dataset<double>(group, name, band_dims, as_span(band));
    h5::write_attribute(dataset, "columns", "low, high");
    f.describe(dataset, {dim(TrialDim::epoch), dim(CampaignDim::bound)}, "1", meaning);
  };
  write_band("nees_band", statistics.trials_with_nees,
             "two-sided 95 % band of nees for a consistent estimator: "
             "[chi2_2n(0.025) / n, chi2_2n(0.975) / n], n = trials_with_nees");
  write_band("nees_crlb_band", statistics.trials_with_nees_crlb,
             "the same for nees_crlb, n = trials_with_nees_crlb");
}

// Between flushes HDF5 writes chunks and, whenever its caches evict them,
// metadata in any order, so a mark written with its trial could reach the disk
// before the index that finds the trial's chunks; a killed process would then
// leave a file claiming a trial it cannot read back, and a resume would skip
// it. Hence two steps: the rows and their metadata go to disk first, the marks
// after them, as bytes rewritten in place. Killed at any moment, the file
// marks only trials that are wholly in it.
void CampaignFile::flush() {
  Impl& f = *impl_;
  h5::flush(f.file);
  if (f.unmarked.empty()) return;
  const std::uint8_t done = 1;
  for (const std::int64_t trial : f.unmarked)
    h5::write_rows<std::uint8_t>(f.completed, to_hsize(trial), 1, std::span<const std::uint8_t>(&done, 1));
  f.unmarked.clear();
  h5::flush(f.file);
}

void CampaignFile::close() {
  Impl& f = *impl_;
  if (f.writable) flush();
  for (h5::Handle& dataset : f.datasets) dataset.close("close a dataset of " + f.path.string());
  f.completed.close("close a dataset of " + f.path.string());
  f.trials_group.close("close a group of " + f.path.string());
  f.file.close("close " + f.path.string());
}

void CampaignFile::abandon() noexcept {
  Impl& f = *impl_;
  for (h5::Handle& dataset : f.datasets) dataset.abandon();
  f.completed.abandon();
  f.trials_group.abandon();
  f.file.abandon();
}

std::vector<std::uint8_t> CampaignFile::completed() const {
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(impl_->header.trials));
  h5::read_all<std::uint8_t>(impl_->completed, flags);
  for (const std::int64_t trial : impl_->unmarked) flags[static_cast<std::size_t>(trial)] = 1;
  return flags;
}

namespace {

// HDF5's failures while reading rows (a chunk that does not inflate, say)
// name the dataset; this names the file too.
template <typename Read>
void read_rows_of(const std::filesystem::path& path, Read read) {
  try {
    read();
  } catch (const h5::H5Error& error) {
    refuse(path, error.what());
  }
}

// Rows first … first + count − 1 of a per-trial dataset into `out`. A block
// that fails to read is read again row by row, so that the refusal names the
// trial whose chunk is damaged rather than the block.
template <typename T>
void read_trial_rows(const std::filesystem::path& path, const h5::Handle& dataset, std::int64_t first,
                     std::int64_t count, std::span<T> out) {
  try {
    h5::read_rows<T>(dataset, to_hsize(first), to_hsize(count), out);
    return;
  } catch (const h5::H5Error&) {
    if (count == 1) read_rows_of(path, [&] { h5::read_rows<T>(dataset, to_hsize(first), 1, out); });
  }
  const std::size_t row = out.size() / static_cast<std::size_t>(count);
  for (std::int64_t j = 0; j < count; ++j) {
    read_rows_of(path, [&] {
      h5::read_rows<T>(dataset, to_hsize(first + j), 1, out.subspan(static_cast<std::size_t>(j) * row, row));
    });
  }
}

}  // namespace

// One trial's measurements in the header's slots. An older file's [aoa,
// scan] row is read whole and its slots picked out: check_header() made sure
// the mission's kinds are among them.
void CampaignFile::Impl::read_measurements(hsize_t row, std::vector<double>& out) const {
  const std::vector<SensorKind> stored = stored_slots();
  const std::vector<SensorKind>& wanted = header.slots;
  if (stored == wanted) {
    h5::read_rows<double>(datasets[kMeasurements], row, 1, std::span<double>(out));
    return;
  }
  std::vector<double> raw(out.size() / std::max<std::size_t>(wanted.size(), 1) * stored.size());
  h5::read_rows<double>(datasets[kMeasurements], row, 1, std::span<double>(raw));
  std::vector<std::size_t> source;
  for (const SensorKind kind : wanted)
    source.push_back(static_cast<std::size_t>(std::ranges::find(stored, kind) - stored.begin()));
  for (std::size_t value = 0, cell = 0; value < out.size(); ++cell) {
    for (const std::size_t from : source) out[value++] = raw[cell * stored.size() + from];
  }
}

void CampaignFile::read_trial(std::int64_t trial, TrialRecord& record) const {
  const Impl& f = *impl_;
  const hsize_t row = to_hsize(trial);
  const TrialSizes sizes = f.header.trial_sizes();
  record.resize(sizes);
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (d == kMeasurements && f.datasets[d]) {
      read_rows_of(f.path, [&] { f.read_measurements(row, record.measurements); });
      continue;
    }
    f.read_row(static_cast<TrialFieldId>(d), trial, record);
  }
  // Per-trial data, so checked here rather than over every trial at open.
  const auto check = [&](TrialFieldId d, const auto& values, auto valid, std::string_view rule) {
    const std::vector<hsize_t> dims = trial_dims(kTrialDatasets[d], f.header);
    check_row(f.path, kTrialDatasets[d], std::vector<hsize_t>(dims.begin() + 1, dims.end()), trial,
              std::span(values), valid, rule);
  };
  check(kEstimatorStatus, record.estimator_status, is_status_code, status_rule());
  check(kEstimatorIterations, record.estimator_iterations, [](std::int32_t n) { return n >= 0; },
        "an iteration count is >= 0");
  // Formats 1–3 stored eq. (17)'s flag alone, which is bit 1 of format 4's.
  const std::uint8_t known_bits = f.format_version >= 4 ? kPlannerFlagMask : std::uint8_t{kFlagMinRange};
  static const std::string flag_rule = "a flag sets only the bits its attribute flag_masks documents";
  if (f.full()) {
    check(kProjected, record.projected, [known_bits](std::uint8_t flag) { return (flag & ~known_bits) == 0; },
          f.format_version >= 4 ? flag_rule : std::string("a flag of campaign format 1 to 3 is 0 or 1"));
  }
  f.finish_mission_metrics(trial, record);
}

void CampaignFile::read_mission_metrics(std::int64_t trial, TrialRecord& record) const {
  const Impl& f = *impl_;
  record.resize(f.header.trial_sizes());
  if (f.geometry) f.read_row(kUavPositions, trial, record);
  for (const TrialFieldId d : {kMinThreatClearance, kMinUavSeparation, kWaypointsToMinRange, kFinalGaps})
    f.read_row(d, trial, record);
  f.finish_mission_metrics(trial, record);
}

void CampaignFile::Impl::read_row(TrialFieldId d, std::int64_t trial, TrialRecord& record) const {
  const TrialDatasetSpec& spec = kTrialDatasets[d];
  visit_element(spec.element, [&]<typename T>(T) {
    // A dataset the store mode dropped, or newer than the file, reads as
    // rows not yet run do.
    std::vector<T> values(static_cast<std::size_t>(spec.row_values(header.trial_sizes())), static_cast<T>(spec.fill));
    if (datasets[d]) read_trial_rows<T>(path, datasets[d], trial, 1, std::span<T>(values));
    spec.assign(record, std::as_bytes(std::span<const T>(values)));
  });
}

void CampaignFile::Impl::finish_mission_metrics(std::int64_t trial, TrialRecord& record) const {
  if (geometry) {
    record_mission_metrics(*geometry, record);
  } else if (datasets[kWaypointsToMinRange]) {
    const std::vector<hsize_t> dims = trial_dims(kTrialDatasets[kWaypointsToMinRange], header);
    check_row(path, kTrialDatasets[kWaypointsToMinRange], std::vector<hsize_t>(dims.begin() + 1, dims.end()), trial,
              std::span<const std::int32_t>(record.waypoints_to_min_range),
              [](std::int32_t w) { return w >= kNeverReachedMinRange; },
              "a waypoint index is >= 0, or -1 where the UAVs never reach d_min");
  }
}

bool CampaignFile::has_mission_metrics() const {
  return impl_->geometry.has_value() || impl_->datasets[kMinUavSeparation];
}

void CampaignFile::read_estimates(std::int64_t first, std::int64_t count, std::vector<Vec2>& estimates) const {
  estimates.resize(static_cast<std::size_t>(count * impl_->epochs()));
  read_trial_rows<double>(impl_->path, impl_->datasets[kEstimate], first, count, as_doubles(estimates));
}

void CampaignFile::read_statuses(std::int64_t first, std::int64_t count, std::vector<std::int8_t>& statuses) const {
  const Impl& f = *impl_;
  const auto epochs = static_cast<std::size_t>(f.epochs());
  statuses.resize(static_cast<std::size_t>(count) * epochs);
  read_trial_rows<std::int8_t>(f.path, f.datasets[kEstimatorStatus], first, count, std::span<std::int8_t>(statuses));
  const std::vector<hsize_t> row_dims{to_hsize(f.epochs())};
  for (std::int64_t j = 0; j < count; ++j) {
    check_row(f.path, kTrialDatasets[kEstimatorStatus], row_dims, first + j,
              std::span<const std::int8_t>(statuses).subspan(static_cast<std::size_t>(j) * epochs, epochs),
              is_status_code, status_rule());
  }
}

void CampaignFile::Impl::read_matrices(TrialFieldId dataset, std::int64_t first, std::int64_t count,
                                       std::vector<Mat2>& out) const {
  std::vector<double> values(static_cast<std::size_t>(4 * count * epochs()), kNaN);
  // A dataset newer than the file's format reads as NaN, as rows not yet run do.
  if (datasets[dataset]) read_trial_rows<double>(path, datasets[dataset], first, count, std::span<double>(values));
  matrices_from_row_major(values, out);
}

void CampaignFile::read_crlbs(std::int64_t first, std::int64_t count, std::vector<Mat2>& crlbs) const {
  impl_->read_matrices(kCrlb, first, count, crlbs);
}

void CampaignFile::read_covariances(std::int64_t first, std::int64_t count, std::vector<Mat2>& covariances) const {
  impl_->read_matrices(kCovariance, first, count, covariances);
}

std::optional<EpochStatistics> CampaignFile::statistics() const { return impl_->read_statistics(); }

}  // namespace uavgeo
