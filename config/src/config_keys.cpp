#include "config_keys.hpp"

#include <algorithm>
#include <stdexcept>

#include "config_document.hpp"
#include "config_reader.hpp"

namespace uavgeo::config_yaml {

namespace {

// Coordinates, and every length that is compared with them, stay within
// Earth scale: squared distances then stay far from overflow, and a
// coordinate's rounding (2e-9 m at 1e7 m) far below a step.
constexpr double kEarthScale = 1e7;  // m, a quarter of the Earth's circumference
constexpr std::string_view kCoordinateWhy = "Earth scale: no mission spans more than 10 000 km";
// σ(d) = σ_ref·(max(d, 1 km)/reference_range)^γ (SPEC §3.1): with d at most
// 3e7 m, these bounds keep the factor within 1e-20 .. 1e30 and σ² finite.
constexpr std::string_view kReferenceRangeWhy = "1 m to beyond any range: σ(d) stays finite for every γ <= 4";
constexpr std::string_view kRangeExponentWhy =
    "γ = 2 is free-space loss at fixed power, 4 a two-way path; beyond, σ(d)² overflows at long range";

// Accessors: each generic lambda serves the reader (MissionConfig&) and the
// writer (const MissionConfig&) alike.
template <typename T, typename Get>
Slot<T> slot(Get get) {
  return Slot<T>{get, get};
}

template <typename T>
Slot<T> top(T MissionConfig::*member) {
  return slot<T>([member](auto& config, std::size_t) -> auto& { return config.*member; });
}

template <typename Section, typename T>
Slot<T> in(Section MissionConfig::*section, T Section::*member) {
  return slot<T>([section, member](auto& config, std::size_t) -> auto& { return (config.*section).*member; });
}

template <typename Item, typename T>
Slot<T> item(std::vector<Item> MissionConfig::*list, T Item::*member) {
  return slot<T>([list, member](auto& config, std::size_t index) -> auto& { return (config.*list)[index].*member; });
}

template <typename T>
Slot<T> noise(SensorKind kind, T RangeNoiseConfig::*member) {
  return slot<T>([kind, member](auto& config, std::size_t) -> auto& { return config.noise(kind).*member; });
}

template <typename Item>
ListSlot list(std::vector<Item> MissionConfig::*member) {
  return ListSlot{[member](MissionConfig& config) { (config.*member).emplace_back(); },
                  [member](const MissionConfig& config) { return (config.*member).size(); }};
}

template <typename T, std::size_t N>
ChoiceSlot choice(Slot<T> slot, const EnumNames<T, N>& names) {
  ChoiceSlot choice;
  for (const EnumName<T>& name : names) choice.names.push_back(name.name);
  choice.set = [slot, &names](MissionConfig& config, std::size_t index, std::size_t k) {
    slot.field(config, index) = names[k].value;
  };
  choice.get = [slot, &names](const MissionConfig& config, std::size_t index) {
    return static_cast<std::size_t>(std::ranges::find(names, slot.value(config, index), &EnumName<T>::value) -
                                    names.begin());
  };
  return choice;
}

// A position [x, y] or a region [xmin, xmax, ymin, ymax]: each coordinate
// within Earth scale.
ConfigKey coordinates(std::string path, Access access, Need need, std::string default_text, std::string doc) {
  return ConfigKey{.path = std::move(path),
                   .access = std::move(access),
                   .unit = "m",
                   .min = -kEarthScale,
                   .max = kEarthScale,
                   .why = kCoordinateWhy,
                   .required = need == Need::required,
                   .default_text = std::move(default_text),
                   .doc = std::move(doc)};
}

void add_sensor_rows(std::vector<ConfigKey>& rows) {
  for (const SensorKindInfo& kind : kSensorKindInfo) {
    const std::string section = "sensors." + std::string(kind.name);
    const bool first = &kind == &kSensorKindInfo.front();
    // Later kinds share the first one's reasons.
    const auto as_first = [&](std::string_view key, std::string_view doc) {
      return first ? std::string(doc)
                   : "as for `sensors." + std::string(kSensorKindInfo.front().name) + "." + std::string(key) + "`";
    };
    const RangeNoiseConfig& defaults = kind.default_noise;
    rows.push_back({.path = section, .access = Mapping{}, .layout = Layout::flow});
    rows.push_back({.path = section + "." + std::string(kind.sigma_key),
                    .access = noise(kind.kind, &RangeNoiseConfig::sigma_ref),
                    .unit = kind.sigma_unit,
                    .min = kind.sigma_min,
                    .max = kind.sigma_max,
                    .why = kind.sigma_why,
                    .default_text = shortest(defaults.sigma_ref / kind.sigma_to_internal),
                    .to_internal = kind.sigma_to_internal});
    rows.push_back({.path = section + ".reference_range",
                    .access = noise(kind.kind, &RangeNoiseConfig::reference_range),
                    .unit = "m",
                    .min = 1,
                    .max = 1e8,
                    .why = kReferenceRangeWhy,
                    .default_text = shortest(defaults.reference_range),
                    .doc = as_first("reference_range",
                                    "σ(d) = σ_ref·(max(d, 1 km)/reference_range)^γ stays within 1e-20…1e30 of σ_ref "
                                    "for every γ ≤ 4")});
    rows.push_back({.path = section + ".range_exponent",
                    .access = noise(kind.kind, &RangeNoiseConfig::range_exponent),
                    .min = 0,
                    .max = 4,
                    .why = kRangeExponentWhy,
                    .default_text = shortest(defaults.range_exponent),
                    .doc = as_first("range_exponent", kRangeExponentWhy)});
  }
}

// In the order to_yaml writes them and each mapping's "expected one of"
// lists them; a new key goes where it is to be written.
std::vector<ConfigKey> rows_in_document_order() {
  std::vector<ConfigKey> rows;
  rows.push_back({.path = "", .access = Mapping{}});
  rows.push_back({.path = "name",
                  .access = top(&MissionConfig::name),
                  .unit = "bytes",
                  .min = 0,
                  .max = 256,
                  .why = "a label for files and plots",
                  .default_text = "\"\""});
  rows.push_back({.path = "uavs",
                  .access = list(&MissionConfig::uavs),
                  .unit = "UAVs",
                  .min = 1,
                  .max = 1000,
                  .why = "any swarm; every planning step and FIM grows with each UAV",
                  .required = true,
                  .default_text = "required",
                  .layout = Layout::flow});
  rows.push_back(coordinates("uavs[].position", item(&MissionConfig::uavs, &UavConfig::position), Need::required,
                             "required",
                             "Earth scale: no mission spans more than 10 000 km, and squared distances stay far from "
                             "overflow"));
  rows.push_back({.path = "uavs[].sensors",
                  .access = item(&MissionConfig::uavs, &UavConfig::sensors),
                  .unit = "sensors",
                  .min = 1,
                  .max = kNumSensorKinds,
                  .why = "each kind at most once",
                  .required = true,
                  .default_text = "required",
                  .doc = "each kind (" + join(kSensorKindNames, ", ", &EnumName<SensorKind>::name) + ") at most once",
                  .chooses = "the UAV's sensor kinds (SPEC §13)"});
  rows.push_back({.path = "uavs[].heading_deg",
                  .access = item(&MissionConfig::uavs, &UavConfig::heading_deg),
                  .unit = "deg",
                  .min = -360,
                  .max = 360,
                  .why = "the direction of the first velocity, counter-clockwise from +x",
                  .default_text = "0",
                  .doc = "the direction of the first velocity, counter-clockwise from +x (FDOA, SPEC §13)"});
  rows.push_back({.path = "emitters",
                  .access = list(&MissionConfig::emitters),
                  .unit = "emitters",
                  .min = 1,
                  .max = 1000,
                  .why = "localized one after another, a phase each",
                  .required = true,
                  .default_text = "required",
                  .layout = Layout::flow});
  rows.push_back(coordinates("emitters[].position", item(&MissionConfig::emitters, &EmitterConfig::position),
                             Need::required, "required", "Earth scale"));
  // 1000 phases of 10^6 waypoints keep K = Σ waypoints within an int.
  rows.push_back({.path = "emitters[].waypoints",
                  .access = item(&MissionConfig::emitters, &EmitterConfig::waypoints),
                  .unit = "waypoints",
                  .min = 1,
                  .max = 1e6,
                  .why = "10^6 waypoints of the shortest interval already span 17 minutes, of the paper's 30 s a year",
                  .default_text = "250",
                  .doc = "10⁶ waypoints of the shortest interval already span 17 minutes, of the paper's 30 s a year; "
                         "with at most 1000 emitters, K stays within an int"});
  rows.push_back({.path = "emitter_scan", .access = Mapping{}, .layout = Layout::flow});
  rows.push_back({.path = "emitter_scan.period_s",
                  .access = in(&MissionConfig::emitter_scan, &EmitterScanConfig::period_s),
                  .unit = "s",
                  .min = 1e-3,
                  .max = 1e6,
                  .why = "from 1000 turns a second to one in 11 days: beyond either no beam scans",
                  .default_text = "2",
                  .doc = "from 1000 turns a second to one in 11 days"});
  rows.push_back({.path = "emitter_scan.direction",
                  .access =
                      choice(in(&MissionConfig::emitter_scan, &EmitterScanConfig::direction), kBeamDirectionNames),
                  .doc = "the beam's sense of rotation"});
  rows.push_back({.path = "emitter_carrier_hz",
                  .access = top(&MissionConfig::emitter_carrier_hz),
                  .unit = "Hz",
                  .min = 1e3,
                  .max = 1e12,
                  .why = "from VLF to beyond millimetre waves; the FDOA shift scales with it",
                  .default_text = "1e9"});
  rows.push_back({.path = "sensors", .access = Mapping{}});
  add_sensor_rows(rows);
  rows.push_back({.path = "measurements_per_waypoint",
                  .access = top(&MissionConfig::measurements_per_waypoint),
                  .min = 1,
                  .max = 1000,
                  .why = "repeats from one place add no direction; 1000 already makes the noise negligible",
                  .default_text = "1"});
  rows.push_back({.path = "platform", .access = Mapping{}, .layout = Layout::flow});
  rows.push_back({.path = "platform.speed",
                  .access = in(&MissionConfig::platform, &PlatformConfig::speed),
                  .unit = "m/s",
                  .min = 1e-3,
                  .max = 1e4,
                  .why = "from drifting to beyond any aircraft; slower steps are lost in the coordinates' rounding",
                  .default_text = "30"});
  rows.push_back({.path = "platform.update_interval",
                  .access = in(&MissionConfig::platform, &PlatformConfig::update_interval),
                  .unit = "s",
                  .min = 1e-3,
                  .max = 1e6,
                  .why = "from a millisecond to 11 days between waypoints",
                  .default_text = "30"});
  rows.push_back({.path = "platform.max_turn_deg",
                  .access = in(&MissionConfig::platform, &PlatformConfig::max_turn_deg),
                  .unit = "deg",
                  .min = 0,
                  .max = 180,
                  .why = "the most a heading turns per update: 0 flies straight after the first heading, 180 is no "
                         "limit",
                  .default_text = "180"});
  rows.push_back({.path = "planner", .access = Mapping{}});
  rows.push_back({.path = "planner.beta_max",
                  .access = in(&MissionConfig::planner, &PlannerConfig::beta_max),
                  .min = 0,
                  .max = 100,
                  .why = "β weighs log range against log det FIM (eq. 16); beyond 100 range alone steers the UAVs",
                  .default_text = "0"});
  rows.push_back({.path = "planner.beta_ramp_waypoints",
                  .access = in(&MissionConfig::planner, &PlannerConfig::beta_ramp_waypoints),
                  .unit = "waypoints",
                  .min = 1,
                  .max = 1e6,
                  .why = "as long as the longest phase can be",
                  .default_text = "each phase's waypoints",
                  .unset_means = "beta ramps over each phase's own waypoints"});
  rows.push_back({.path = "planner.min_range",
                  .access = in(&MissionConfig::planner, &PlannerConfig::min_range),
                  .unit = "m",
                  .min = 0,
                  .max = kEarthScale,
                  .why = "d_min of eq. (17): a keep-out radius beyond Earth scale excludes everything",
                  .default_text = "5000"});
  rows.push_back({.path = "planner.min_separation",
                  .access = in(&MissionConfig::planner, &PlannerConfig::min_separation),
                  .unit = "m",
                  .min = 0,
                  .max = kEarthScale,
                  .why = "0 is off; a separation beyond Earth scale leaves no UAV anywhere to go",
                  .default_text = "0"});
  rows.push_back({.path = "planner.kind",
                  .access = choice(in(&MissionConfig::planner, &PlannerConfig::kind), kPlannerKindNames),
                  .doc = "how each UAV's step is chosen (SPEC §14): along its block of the gradient of log J_c (the "
                         "paper, eq. 13), or the non-adaptive orbit baseline, which flies straight at the current "
                         "estimate until within half a step of the d_min circle, then one step of arc "
                         "counter-clockwise along it per update; the turn limit, d_min and separation apply to "
                         "either"});
  rows.push_back({.path = "planner.criterion",
                  .access = choice(in(&MissionConfig::planner, &PlannerConfig::criterion), kPlannerCriterionNames),
                  .doc = "what the planner maximizes of the FIM Φ (SPEC §14): log det Φ (the paper, eq. 14), or "
                         "−trace Φ⁻¹, i.e. the smallest CRLB trace, as log det Φ − log trace Φ; the β, threat and "
                         "d_min terms apply to either"});
  rows.push_back({.path = "planner.fim",
                  .access = choice(in(&MissionConfig::planner, &PlannerConfig::fim), kPlannerFimNames),
                  .doc = "Φ of the next epoch alone (the paper) or added to the phase's cumulative FIM, before the "
                         "criterion (SPEC §6)"});
  rows.push_back({.path = "planner.gradient",
                  .access = choice(in(&MissionConfig::planner, &PlannerConfig::gradient), kGradientMethodNames),
                  .doc = "the planner's gradient, exact or the paper's forward differences (SPEC §6)"});
  rows.push_back({.path = "threats",
                  .access = list(&MissionConfig::threats),
                  .unit = "threats",
                  .min = 0,
                  .max = 1000,
                  .why = "each adds a term to every UAV's planning step",
                  .default_text = "none",
                  .layout = Layout::flow});
  rows.push_back(coordinates("threats[].position", item(&MissionConfig::threats, &ThreatConfig::position),
                             Need::required, "required", "Earth scale"));
  rows.push_back({.path = "threats[].kappa",
                  .access = item(&MissionConfig::threats, &ThreatConfig::kappa),
                  .unit = "m",
                  .min = 1,
                  .max = kEarthScale,
                  .why = "κ of eq. (16): a threat narrower than 1 m is a point, one wider than Earth scale covers "
                         "everything",
                  .default_text = "1000"});
  rows.push_back({.path = "estimator", .access = Mapping{}, .layout = Layout::block_when_set});
  ConfigKey search_region = coordinates("estimator.search_region",
                                        in(&MissionConfig::estimator, &EstimatorConfig::search_region),
                                        Need::optional, "400 km box about the UAVs' starts", "Earth scale");
  search_region.unset_means = "about the UAVs' centroid";
  rows.push_back(std::move(search_region));
  rows.push_back({.path = "estimator.mode",
                  .access = choice(in(&MissionConfig::estimator, &EstimatorConfig::mode), kEstimatorModeNames),
                  .doc = "the MLE over every epoch at every epoch, or with the epochs before the last few summarized "
                         "by their Gauss–Newton quadratic once the estimate is well conditioned, so that a mission's "
                         "cost grows linearly with its length; every estimate within 1e-3 · sqrt(trace CRLB) of the "
                         "exact one (SPEC §18)"});
  return rows;
}

// The parent of "uavs[].position" is "uavs", of "sensors.aoa.sigma_deg"
// "sensors.aoa", of "name" the top.
std::string parent_path(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos) return "";
  std::string_view parent = path.substr(0, dot);
  if (parent.ends_with("[]")) parent.remove_suffix(2);
  return std::string(parent);
}

std::vector<ConfigKey> build_table() {
  std::vector<ConfigKey> rows = rows_in_document_order();
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ConfigKey& row = rows[i];
    const std::size_t dot = row.path.rfind('.');
    row.name = std::string_view(row.path).substr(dot == std::string::npos ? 0 : dot + 1);
    if (row.doc.empty()) row.doc = std::string(row.why);
    const std::string parent = parent_path(row.path);
    const auto it = std::ranges::find(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(i), parent,
                                      &ConfigKey::path);
    if (it == rows.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw std::logic_error("config key " + row.path + " comes before its mapping");
    }
    row.parent = static_cast<std::size_t>(it - rows.begin());
    it->children.push_back(i);
    it->keys.push_back(row.name);
  }
  return rows;
}

}  // namespace

bool ConfigKey::has_range() const {
  return !std::holds_alternative<Mapping>(access) && !std::holds_alternative<ChoiceSlot>(access);
}

std::string ConfigKey::limit_key() const {
  const bool coordinates =
      std::holds_alternative<Slot<Vec2>>(access) || std::holds_alternative<Slot<std::optional<SearchRegion>>>(access);
  return coordinates ? path + "[]" : path;
}

std::string ConfigKey::at(std::size_t index) const {
  std::string out = path;
  const std::size_t brackets = out.find("[]");
  if (brackets != std::string::npos) out.insert(brackets + 1, std::to_string(index));
  return out;
}

const std::vector<ConfigKey>& config_keys() {
  static const std::vector<ConfigKey> rows = build_table();
  return rows;
}

std::size_t config_key_index(std::string_view path) {
  const std::vector<ConfigKey>& rows = config_keys();
  const auto it = std::ranges::find(rows, path, &ConfigKey::path);
  if (it == rows.end()) throw std::logic_error("no config key " + std::string(path));
  return static_cast<std::size_t>(it - rows.begin());
}

const ConfigKey& config_key(std::string_view path) { return config_keys()[config_key_index(path)]; }

std::string sigma_key_path(const SensorKindInfo& kind) {
  return "sensors." + std::string(kind.name) + "." + std::string(kind.sigma_key);
}

}  // namespace uavgeo::config_yaml
