#include "config_schema.hpp"

#include "uavgeo/core/sensor_models.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace uavgeo {

// ---------------------------------------------------------------------------
// The admissible ranges. Coordinates, and every length that is compared with
// them, stay within Earth scale: squared distances then stay far from
// overflow, and a coordinate's rounding (2e-9 m at 1e7 m) far below a step.

namespace {

constexpr double kEarthScale = 1e7;  // m, a quarter of the Earth's circumference
constexpr std::string_view kCoordinateWhy = "Earth scale: no mission spans more than 10 000 km";
// σ(d) = σ_ref·(max(d, 1 km)/reference_range)^γ (SPEC §3.1): with d at most
// 3e7 m, these bounds keep the factor within 1e-20 .. 1e30 and σ² finite.
constexpr std::string_view kReferenceRangeWhy = "1 m to beyond any range: σ(d) stays finite for every γ <= 4";
constexpr std::string_view kRangeExponentWhy =
    "γ = 2 is free-space loss at fixed power, 4 a two-way path; beyond, σ(d)² overflows at long range";

using Kind = ConfigLimit::Kind;

// Every key but the sensors' noise, whose rows come from kSensorKindInfo.
constexpr std::array kFixedLimits{
    ConfigLimit{"name", Kind::text, "bytes", 0, 256, "a label for files and plots"},
    ConfigLimit{"uavs", Kind::items, "UAVs", 1, 1000, "any swarm; every planning step and FIM grows with each UAV"},
    ConfigLimit{"uavs[].position[]", Kind::real, "m", -kEarthScale, kEarthScale, kCoordinateWhy},
    ConfigLimit{"uavs[].sensors", Kind::items, "sensors", 1, kNumSensorKinds, "each kind at most once"},
    ConfigLimit{"uavs[].heading_deg", Kind::real, "deg", -360, 360,
                "the direction of the first velocity, counter-clockwise from +x"},
    ConfigLimit{"emitters", Kind::items, "emitters", 1, 1000, "localized one after another, a phase each"},
    ConfigLimit{"emitters[].position[]", Kind::real, "m", -kEarthScale, kEarthScale, kCoordinateWhy},
    // 1000 phases of 10^6 waypoints keep K = Σ waypoints within an int.
    ConfigLimit{"emitters[].waypoints", Kind::whole, "waypoints", 1, 1e6,
                "10^6 waypoints of the shortest interval already span 17 minutes, of the paper's 30 s a year"},
    ConfigLimit{"emitter_scan.period_s", Kind::real, "s", 1e-3, 1e6,
                "from 1000 turns a second to one in 11 days: beyond either no beam scans"},
    ConfigLimit{"emitter_carrier_hz", Kind::real, "Hz", 1e3, 1e12,
                "from VLF to beyond millimetre waves; the FDOA shift scales with it"},
    ConfigLimit{"measurements_per_waypoint", Kind::whole, "", 1, 1000,
                "repeats from one place add no direction; 1000 already makes the noise negligible"},
    ConfigLimit{"platform.speed", Kind::real, "m/s", 1e-3, 1e4,
                "from drifting to beyond any aircraft; slower steps are lost in the coordinates' rounding"},
    ConfigLimit{"platform.update_interval", Kind::real, "s", 1e-3, 1e6,
                "from a millisecond to 11 days between waypoints"},
    ConfigLimit{"platform.max_turn_deg", Kind::real, "deg", 0, 180,
                "the most a heading turns per update: 0 flies straight after the first heading, 180 is no limit"},
    ConfigLimit{"planner.beta_max", Kind::real, "", 0, 100,
                "β weighs log range against log det FIM (eq. 16); beyond 100 range alone steers the UAVs"},
    ConfigLimit{"planner.beta_ramp_waypoints", Kind::whole, "waypoints", 1, 1e6, "as long as the longest phase can be"},
    ConfigLimit{"planner.min_range", Kind::real, "m", 0, kEarthScale,
                "d_min of eq. (17): a keep-out radius beyond Earth scale excludes everything"},
    ConfigLimit{"planner.min_separation", Kind::real, "m", 0, kEarthScale,
                "0 is off; a separation beyond Earth scale leaves no UAV anywhere to go"},
    ConfigLimit{"threats", Kind::items, "threats", 0, 1000, "each adds a term to every UAV's planning step"},
    ConfigLimit{"threats[].position[]", Kind::real, "m", -kEarthScale, kEarthScale, kCoordinateWhy},
    ConfigLimit{"threats[].kappa", Kind::real, "m", 1, kEarthScale,
                "κ of eq. (16): a threat narrower than 1 m is a point, one wider than Earth scale covers everything"},
    ConfigLimit{"estimator.search_region[]", Kind::real, "m", -kEarthScale, kEarthScale, kCoordinateWhy},
};

// Shortest round-trip text: "1e-06", "0.001", "10000".
std::string shortest(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

}  // namespace

std::string ConfigLimit::range_text() const { return "[" + shortest(min) + ", " + shortest(max) + "]"; }

namespace {

// kFixedLimits, then three rows per sensor kind. The keys of the generated
// rows live in `keys`, which never moves them (a deque).
struct LimitTable {
  std::deque<std::string> keys;
  std::vector<ConfigLimit> rows;

  LimitTable() : rows(kFixedLimits.begin(), kFixedLimits.end()) {
    for (const SensorKindInfo& kind : kSensorKindInfo) {
      const std::string section = "sensors." + std::string(kind.name) + ".";
      const auto key = [&](std::string_view name) -> std::string_view { return keys.emplace_back(section + std::string(name)); };
      rows.push_back(ConfigLimit{key(kind.sigma_key), Kind::real, kind.sigma_unit, kind.sigma_min, kind.sigma_max,
                                 kind.sigma_why});
      rows.push_back(ConfigLimit{key("reference_range"), Kind::real, "m", 1, 1e8, kReferenceRangeWhy});
      rows.push_back(ConfigLimit{key("range_exponent"), Kind::real, "", 0, 4, kRangeExponentWhy});
    }
  }
};

const LimitTable& limit_table() {
  static const LimitTable table;
  return table;
}

}  // namespace

std::span<const ConfigLimit> config_limits() { return limit_table().rows; }

std::string key_pattern(std::string_view key_path) {
  std::string out;
  for (std::size_t i = 0; i < key_path.size(); ++i) {
    out += key_path[i];
    if (key_path[i] == '[') i = std::min(key_path.find(']', i), key_path.size()) - 1;
  }
  return out;
}

const ConfigLimit& config_limit(std::string_view key_path) {
  const std::string pattern = key_pattern(key_path);
  const std::span<const ConfigLimit> limits = config_limits();
  const auto it = std::ranges::find(limits, pattern, &ConfigLimit::key);
  if (it == limits.end()) throw std::logic_error("config key " + pattern + " has no admissible range");
  return *it;
}

}  // namespace uavgeo

namespace uavgeo::config_yaml {

namespace {

// "a, b, c" from the names `name_of` gives the items.
template <typename Range, typename NameOf = std::identity>
std::string join(const Range& items, NameOf name_of = {}) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += ", ";
    out += std::string_view(std::invoke(name_of, item));
  }
  return out;
}

// Matches [-+]? ( \. [0-9]+ | [0-9]+ ( \. [0-9]* )? ) ( [eE] [-+]? [0-9]+ )?,
// YAML 1.2's core-schema float (§10.3.2) without its .inf and .nan forms.
bool is_decimal_number(std::string_view text) {
  std::size_t i = 0;
  const auto skip_sign = [&] {
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  };
  const auto skip_digits = [&] {
    const std::size_t start = i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i;
    return i - start;
  };
  skip_sign();
  const std::size_t integer_digits = skip_digits();
  std::size_t fraction_digits = 0;
  if (i < text.size() && text[i] == '.') {
    ++i;
    fraction_digits = skip_digits();
  }
  if (integer_digits == 0 && fraction_digits == 0) return false;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    skip_sign();
    if (skip_digits() == 0) return false;
  }
  return i == text.size();
}

}  // namespace

// The scalars that YAML 1.2's core schema resolves to a number: plain or
// tagged !!int / !!float, never quoted. ".inf" and ".nan" are numbers here and
// are rejected later as not finite, as is anything beyond the range of a
// double, which from_chars reports as out of range.
std::optional<double> parse_number(const Node& node) {
  if (node.kind != Node::Kind::scalar) return std::nullopt;
  if (node.tag != "?" && node.tag != "tag:yaml.org,2002:int" && node.tag != "tag:yaml.org,2002:float") {
    return std::nullopt;
  }
  const std::string_view text = node.text;
  const char* const end = text.data() + text.size();
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const double beyond_range = text.starts_with('-') ? -kInfinity : kInfinity;
  if (is_decimal_number(text)) {
    double value = 0.0;
    const auto result = std::from_chars(text.data() + (text.starts_with('+') ? 1 : 0), end, value);
    return result.ec == std::errc::result_out_of_range ? beyond_range : value;
  }
  const std::string_view magnitude = text.substr(text.starts_with('+') || text.starts_with('-') ? 1 : 0);
  if (magnitude == ".inf" || magnitude == ".Inf" || magnitude == ".INF") return beyond_range;
  if (text == ".nan" || text == ".NaN" || text == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  const bool octal = text.starts_with("0o");
  if (octal || text.starts_with("0x")) {
    unsigned long long value = 0;
    const auto result = std::from_chars(text.data() + 2, end, value, octal ? 8 : 16);
    if (result.ptr != end || text.size() == 2) return std::nullopt;
    return result.ec == std::errc::result_out_of_range ? kInfinity : static_cast<double>(value);
  }
  return std::nullopt;
}

// Where the first byte is that starts no Unicode character in well-formed
// UTF-8 (Unicode §3.9: no overlong forms, surrogates or code points beyond
// U+10FFFF), or that starts a noncharacter (U+FDD0..U+FDEF, U+xxFFFE/F).
// yaml-cpp's reader keeps such bytes, but its emitter writes each as U+FFFD,
// so a name holding one would not survive to_yaml.
std::optional<std::size_t> first_non_character(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto byte = [&](std::size_t at) { return static_cast<unsigned char>(text[at]); };
    const unsigned lead = byte(i);
    // 0x80..0xC1 (continuations, overlong leads) and 0xF5.. start nothing.
    const std::size_t length = lead < 0x80   ? 1
                               : lead < 0xC2 ? 0
                               : lead < 0xE0 ? 2
                               : lead < 0xF0 ? 3
                               : lead < 0xF5 ? 4
                                             : 0;
    if (length == 0 || length > text.size() - i) return i;
    char32_t code = length == 1 ? lead : lead & (0x7Fu >> length);
    for (std::size_t k = 1; k < length; ++k) {
      if ((byte(i + k) & 0xC0) != 0x80) return i;
      code = code << 6 | (byte(i + k) & 0x3F);
    }
    constexpr std::array<char32_t, 5> kShortestFrom{0, 0, 0x80, 0x800, 0x10000};
    const bool encoded_well = code >= kShortestFrom[length] && code <= 0x10FFFF && (code < 0xD800 || code > 0xDFFF);
    const bool noncharacter = (code & 0xFFFE) == 0xFFFE || (code >= 0xFDD0 && code <= 0xFDEF);
    if (!encoded_well || noncharacter) return i;
    i += length;
  }
  return std::nullopt;
}

namespace {

// ---------------------------------------------------------------------------
// Typed reading. Every reader reports what is wrong and returns nullopt, and
// reading goes on, so that one bad value never hides another.

enum class Need { optional, required };

class Reader {
 public:
  explicit Reader(Diagnostics& diagnostics) : diagnostics_(diagnostics) {}

  void error(const Location& at, std::string key, std::string message) {
    diagnostics_.error(at, std::move(key), std::move(message));
  }

  // Within the key's row of kLimits, and whole when the row says so.
  std::optional<double> number(const Node& node, const std::string& key) {
    const ConfigLimit& limit = limit_of(key, {Kind::real, Kind::whole});
    const std::optional<double> value = parse_number(node);
    if (!value) {
      error(node.where, key, "expected a number, got " + describe(node));
      return std::nullopt;
    }
    if (!std::isfinite(*value)) {
      error(node.where, key, "expected a finite number within the range of a double, got " + node.text);
      return std::nullopt;
    }
    if (limit.kind == Kind::whole && *value != std::trunc(*value)) {
      error(node.where, key, "expected a whole number, got " + node.text);
      return std::nullopt;
    }
    if (!limit.admits(*value)) {
      error(node.where, key,
            "must be within " + limit.range_text() + with_unit(limit) + ", got " + node.text + " (" +
                std::string(limit.why) + ")");
      return std::nullopt;
    }
    return value;
  }

  // kLimits bounds whole numbers well within an int.
  std::optional<int> whole_number(const Node& node, const std::string& key) {
    const std::optional<double> value = number(node, key);
    if (!value) return std::nullopt;
    return static_cast<int>(*value);
  }

  // A flow list of exactly `count` finite numbers, e.g. [x, y].
  std::optional<std::vector<double>> numbers(const Node& node, const std::string& key, std::size_t count,
                                             std::string_view layout) {
    const std::string expected =
        "expected " + std::string(layout) + ", a list of " + std::to_string(count) + " numbers, got ";
    if (node.kind != Node::Kind::sequence) {
      error(node.where, key, expected + describe(node));
      return std::nullopt;
    }
    if (node.items.size() != count) {
      error(node.where, key, expected + "a list of " + std::to_string(node.items.size()));
      return std::nullopt;
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < count; ++i) {
      if (const auto value = number(node.items[i], item_key(key, i))) values.push_back(*value);
    }
    if (values.size() != count) return std::nullopt;
    return values;
  }

  std::optional<Vec2> position(const Node& node, const std::string& key) {
    const auto xy = numbers(node, key, 2, "[x, y]");
    if (!xy) return std::nullopt;
    return Vec2((*xy)[0], (*xy)[1]);
  }

  template <typename T, std::size_t N>
  std::optional<T> choice(const Node& node, const std::string& key, const std::array<EnumName<T>, N>& choices) {
    if (node.kind == Node::Kind::scalar) {
      const auto it = std::ranges::find(choices, node.text, &EnumName<T>::name);
      if (it != choices.end()) return it->value;
    }
    error(node.where, key, "expected one of " + join(choices, &EnumName<T>::name) + ", got " + describe(node));
    return std::nullopt;
  }

  std::optional<std::string> text(const Node& node, const std::string& key) {
    const ConfigLimit& limit = limit_of(key, {Kind::text});
    if (node.kind != Node::Kind::scalar) {
      error(node.where, key, "expected a string, got " + describe(node));
      return std::nullopt;
    }
    if (!limit.admits(static_cast<double>(node.text.size()))) {
      error(node.where, key,
            "is " + std::to_string(node.text.size()) + " bytes long, more than the " + shortest(limit.max) +
                with_unit(limit) + " allowed (" + std::string(limit.why) + ")");
      return std::nullopt;
    }
    if (const std::optional<std::size_t> at = first_non_character(node.text)) {
      error(node.where, key,
            "expected UTF-8 text, but byte " + std::to_string(*at) +
                " starts no Unicode character (an invalid or overlong sequence, a surrogate or a noncharacter)");
      return std::nullopt;
    }
    return node.text;
  }

  // The node if it is a list of an admissible length, else nullptr.
  const Node* list(const Node& node, const std::string& key) {
    const ConfigLimit& limit = limit_of(key, {Kind::items});
    if (node.kind != Node::Kind::sequence) {
      error(node.where, key, "expected a list, got " + describe(node));
      return nullptr;
    }
    const std::size_t size = node.items.size();
    if (size == 0 && limit.min > 0) {
      error(node.where, key, "must not be empty");
      return nullptr;
    }
    if (!limit.admits(static_cast<double>(size))) {
      error(node.where, key,
            "has " + std::to_string(size) + " items, more than the " + shortest(limit.max) + with_unit(limit) +
                " a config may list (" + std::string(limit.why) + ")");
      return nullptr;
    }
    return &node;
  }

  void warning(const Location& at, std::string key, std::string message) {
    diagnostics_.warning(at, std::move(key), std::move(message));
  }

  // The node each present key was given by, for the checks that span keys;
  // the tree outlives the reader.
  void note(const std::string& key, const Node& node) { given_.insert_or_assign(key, &node); }
  const Node* given(const std::string& key) const {
    const auto it = given_.find(key);
    return it == given_.end() ? nullptr : it->second;
  }

 private:
  static const ConfigLimit& limit_of(const std::string& key, std::initializer_list<Kind> kinds) {
    const ConfigLimit& limit = config_limit(key);
    if (std::ranges::find(kinds, limit.kind) == kinds.end()) {
      throw std::logic_error("config key " + std::string(limit.key) + " is read as another kind than its range's");
    }
    return limit;
  }
  static std::string with_unit(const ConfigLimit& limit) {
    return limit.unit.empty() ? "" : " " + std::string(limit.unit);
  }

  Diagnostics& diagnostics_;
  std::map<std::string, const Node*> given_;
};

// One mapping of the schema. Unknown keys are reported when it is opened;
// then its keys are read by name into fields, which keep their defaults when
// the key is absent or its value is wrong. An absent mapping reads as empty;
// a node that is not a mapping is reported once and reads as empty.
class Section {
 public:
  Section(Reader& reader, const Node* node, std::string path, const std::vector<std::string_view>& keys)
      : reader_(reader), path_(std::move(path)) {
    if (node == nullptr) return;
    if (node->kind != Node::Kind::mapping) {
      reader_.error(node->where, path_, "expected a mapping with keys " + join(keys) + ", got " + describe(*node));
      return;
    }
    node_ = node;
    for (const Entry& entry : node->entries) {
      if (std::ranges::find(keys, entry.key) == keys.end()) {
        reader_.error(entry.key_where, key_path(entry.key), "unknown key; expected one of " + join(keys));
      }
    }
  }

  std::string key_path(std::string_view key) const { return child_key(path_, key); }

  // Reports a required key that is missing from an existing mapping.
  const Node* find(std::string_view key, Need need = Need::optional) const {
    if (node_ == nullptr) return nullptr;
    const Node* value = node_->value_of(key);
    if (value == nullptr && need == Need::required) reader_.error(node_->where, key_path(key), "missing required key");
    return value;
  }

  Section section(std::string_view key, const std::vector<std::string_view>& keys) const {
    return Section(reader_, find(key), key_path(key), keys);
  }

  const Node* list(std::string_view key, Need need) const {
    const Node* node = find(key, need);
    if (node == nullptr) return nullptr;
    reader_.note(key_path(key), *node);
    return reader_.list(*node, key_path(key));
  }

  // Each returns false when the key is present but its value is wrong.
  template <typename Field>
  bool number(std::string_view key, Field& field) const {
    return read(key, Need::optional, field, [&](const Node& n, const std::string& k) { return reader_.number(n, k); });
  }
  template <typename Field>
  bool whole_number(std::string_view key, Field& field) const {
    return read(key, Need::optional, field,
                [&](const Node& n, const std::string& k) { return reader_.whole_number(n, k); });
  }
  bool position(std::string_view key, Vec2& field, Need need) const {
    return read(key, need, field, [&](const Node& n, const std::string& k) { return reader_.position(n, k); });
  }
  bool text(std::string_view key, std::string& field) const {
    return read(key, Need::optional, field, [&](const Node& n, const std::string& k) { return reader_.text(n, k); });
  }
  template <typename T, std::size_t N>
  bool choice(std::string_view key, T& field, const std::array<EnumName<T>, N>& choices) const {
    return read(key, Need::optional, field,
                [&](const Node& n, const std::string& k) { return reader_.choice(n, k, choices); });
  }

 private:
  template <typename Field, typename ReadValue>
  bool read(std::string_view key, Need need, Field& field, ReadValue read_value) const {
    const Node* node = find(key, need);
    if (node == nullptr) return need == Need::optional;
    reader_.note(key_path(key), *node);
    auto value = read_value(*node, key_path(key));
    if (value) field = std::move(*value);
    return value.has_value();
  }

  Reader& reader_;
  const Node* node_ = nullptr;
  std::string path_;
};

// ---------------------------------------------------------------------------
// The schema of SPEC §9.

// False when some sensor list could not be read: the counting rules below
// must not judge a partial list.
bool read_sensors(Reader& reader, const Section& uav, SensorSet& sensors) {
  const Node* list = uav.list("sensors", Need::required);
  if (list == nullptr) return false;
  bool ok = true;
  for (std::size_t j = 0; j < list->items.size(); ++j) {
    const Node& item = list->items[j];
    const std::string key = item_key(uav.key_path("sensors"), j);
    const auto kind = reader.choice(item, key, kSensorKindNames);
    if (!kind) {
      ok = false;
    } else if (sensors.has(*kind)) {
      reader.error(item.where, key, "duplicate sensor " + item.text);
      ok = false;
    } else {
      sensors.add(*kind);
    }
  }
  return ok;
}

bool read_uavs(Reader& reader, const Section& top, std::vector<UavConfig>& uavs) {
  const Node* list = top.list("uavs", Need::required);
  if (list == nullptr) return false;
  bool sensors_ok = true;
  for (std::size_t i = 0; i < list->items.size(); ++i) {
    const Section item(reader, &list->items[i], item_key("uavs", i), {"position", "sensors", "heading_deg"});
    UavConfig& uav = uavs.emplace_back();
    item.position("position", uav.position, Need::required);
    item.number("heading_deg", uav.heading_deg);
    sensors_ok = read_sensors(reader, item, uav.sensors) && sensors_ok;
  }
  return sensors_ok;
}

void read_emitters(Reader& reader, const Section& top, std::vector<EmitterConfig>& emitters) {
  const Node* list = top.list("emitters", Need::required);
  if (list == nullptr) return;
  for (std::size_t i = 0; i < list->items.size(); ++i) {
    const Section item(reader, &list->items[i], item_key("emitters", i), {"position", "waypoints"});
    EmitterConfig& emitter = emitters.emplace_back();
    item.position("position", emitter.position, Need::required);
    item.whole_number("waypoints", emitter.waypoints);
  }
}

void read_threats(Reader& reader, const Section& top, std::vector<ThreatConfig>& threats) {
  const Node* list = top.list("threats", Need::optional);
  if (list == nullptr) return;
  for (std::size_t i = 0; i < list->items.size(); ++i) {
    const Section item(reader, &list->items[i], item_key("threats", i), {"position", "kappa"});
    ThreatConfig& threat = threats.emplace_back();
    item.position("position", threat.position, Need::required);
    item.number("kappa", threat.kappa);
  }
}

// The kind's sigma key carries its config unit (sigma_deg, sigma_s,
// sigma_hz), converted to the unit of RangeNoiseConfig::sigma_ref.
void read_noise(const Section& sensors, const SensorKindInfo& kind, RangeNoiseConfig& noise) {
  const Section section = sensors.section(kind.name, {kind.sigma_key, "reference_range", "range_exponent"});
  std::optional<double> sigma;
  section.number(kind.sigma_key, sigma);
  if (sigma) noise.sigma_ref = *sigma * kind.sigma_to_internal;
  section.number("reference_range", noise.reference_range);
  section.number("range_exponent", noise.range_exponent);
}

void read_estimator(Reader& reader, const Section& top, EstimatorConfig& estimator) {
  const Section section = top.section("estimator", {"search_region", "mode"});
  section.choice("mode", estimator.mode, kEstimatorModeNames);
  const Node* node = section.find("search_region");
  if (node == nullptr) return;
  const std::string key = section.key_path("search_region");
  reader.note(key, *node);
  const auto bounds = reader.numbers(*node, key, 4, "[xmin, xmax, ymin, ymax]");
  if (!bounds) return;
  const std::vector<double>& v = *bounds;
  // A box narrower than kMinSeparation has no room for the estimator's search.
  const auto wide = [&](std::size_t low, std::string_view high_name, std::string_view low_name) {
    if (v[low + 1] - v[low] >= kMinSeparation) return true;
    reader.error(node->where, key,
                 "needs " + std::string(high_name) + " >= " + std::string(low_name) + " + " + shortest(kMinSeparation) +
                     " m, got " + node->items[low].text + " and " + node->items[low + 1].text);
    return false;
  };
  const bool x_ok = wide(0, "xmax", "xmin");
  const bool y_ok = wide(2, "ymax", "ymin");
  if (x_ok && y_ok) estimator.search_region = SearchRegion{.xmin = v[0], .xmax = v[1], .ymin = v[2], .ymax = v[3]};
}

// The rules that span keys (SPEC §3.3, §6, §13), applied once every sensor list read.
void check_sensor_counts(Reader& reader, const Section& top, const Section& planner, const MissionConfig& config,
                         bool fim_ok) {
  const Location& uavs_where = top.find("uavs")->where;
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
    const Node* fim = planner.find("fim");
    reader.error(fim != nullptr ? fim->where : uavs_where, fim != nullptr ? "planner.fim" : "uavs",
                 "the instantaneous FIM (planner.fim: instantaneous) needs at least two independent measurements "
                 "per epoch (" + join(direct) + " UAVs + for each of " + join(differences) +
                     " its UAVs - 1 >= 2), and these UAVs give " + std::to_string(independent) +
                     ": add sensors or set planner.fim: cumulative");
  }
}

// One trial's buffers must always be allocatable (kMaxTrialRecordBytes).
void check_record_size(Reader& reader, const Section& top, const MissionConfig& config) {
  const std::uint64_t bytes = config.trial_record_bytes();
  if (bytes <= kMaxTrialRecordBytes) return;
  reader.error(top.find("emitters")->where, "emitters",
               "a trial of " + std::to_string(config.total_epochs()) + " epochs, " +
                   std::to_string(config.uavs.size()) + " UAVs and " +
                   std::to_string(config.measurements_per_waypoint) + " measurements per waypoint records " +
                   std::to_string(bytes) + " bytes, more than the " + std::to_string(kMaxTrialRecordBytes) +
                   " (1 GiB) one trial may hold: give fewer waypoints, UAVs or measurements_per_waypoint");
}

// Geometries that no sensor can localize from at all (SPEC §3-§4).
void check_geometry(Reader& reader, const Section& top, const MissionConfig& config) {
  const std::vector<UavConfig>& uavs = config.uavs;
  const auto near = [](const Vec2& a, const Vec2& b) { return (a - b).norm() < kMinSeparation; };
  if (uavs.size() >= 2 &&
      std::ranges::all_of(uavs, [&](const UavConfig& uav) { return near(uav.position, uavs.front().position); })) {
    reader.error(top.find("uavs")->where, "uavs",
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
    const std::string key = "emitters[0].position";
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

void warn_collinear(Reader& reader, const Section& top, const MissionConfig& config) {
  if (config.uavs.size() < 2) return;
  const Vec2& emitter = config.emitters.front().position;
  const Vec2 first = config.uavs.front().position - emitter;
  const bool collinear = std::ranges::all_of(config.uavs, [&](const UavConfig& uav) {
    const Vec2 line = uav.position - emitter;
    return std::abs(first.x() * line.y() - first.y() * line.x()) <= kCollinearSine * first.norm() * line.norm();
  });
  if (!collinear) return;
  reader.warning(top.find("uavs")->where, "uavs",
                 "all UAVs start on one line through emitters[0]: their bearings share one gradient, so the first "
                 "epoch's FIM is singular and its CRLB unbounded until the planner moves them off the line");
}

// Six significant digits, for values quoted back in warnings.
std::string brief(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::general, 6);
  return std::string(buffer.data(), result.ptr);
}

// The hard constraints of SPEC §14 that a start can break before the planner
// has taken a step.
void check_planner_constraints(Reader& reader, const Section& planner, const MissionConfig& config) {
  const double separation = config.planner.min_separation;
  for (std::size_t j = 1; j < config.uavs.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const double distance = (config.uavs[j].position - config.uavs[i].position).norm();
      if (distance >= separation) continue;
      const std::string key = item_key("uavs", j) + ".position";
      reader.error(reader.given(key)->where, key,
                   "starts " + brief(distance) + " m from " + item_key("uavs", i) +
                       ", closer than planner.min_separation (" + brief(separation) +
                       " m), which must hold from the start: move the UAVs apart or lower min_separation");
      return;  // one pair says it; a crowded start would otherwise list every pair
    }
  }
  if (config.planner.kind == PlannerKind::orbit && config.planner.min_range == 0.0) {
    const Node* kind = planner.find("kind");
    reader.error(kind->where, "planner.kind",
                 "the orbit baseline circles the d_min circle, and planner.min_range = 0 gives it none: set "
                 "planner.min_range > 0");
  }
}

// Legal values that are probably not what was meant (docs/config.md).
void warn_suspicious(Reader& reader, const Section& top, const MissionConfig& config) {
  const auto warn = [&](const std::string& key, const std::string& message) {
    if (const Node* node = reader.given(key)) reader.warning(node->where, key, message);
  };
  const double sigma_deg = rad_to_deg(config.noise(SensorKind::aoa).sigma_ref);
  if (sigma_deg < 0.1) {
    warn("sensors.aoa.sigma_deg", brief(sigma_deg) +
                                      " deg is finer than direction finders resolve; sigma_deg is in degrees, and " +
                                      brief(sigma_deg) + " rad would be " + brief(rad_to_deg(sigma_deg)) + " deg");
  }
  for (std::size_t i = 0; i < config.threats.size(); ++i) {
    const double kappa = config.threats[i].kappa;
    if (kappa < 100.0) {
      warn(item_key("threats", i) + ".kappa", brief(kappa) +
                                                  " m is narrower than any threat reaches; kappa is in metres, and " +
                                                  brief(kappa) + " km would be " + brief(kappa * 1000.0) + " m");
    }
  }
  // ω = 2π / period (SPEC §3.3): beyond σ·ω = π the scan angle's noise wraps
  // around the turn, and an intercept time no longer tells a direction.
  const double scan_angle_sigma = config.noise(SensorKind::scan).sigma_ref * 2.0 * kPi / config.emitter_scan.period_s;
  if (scan_angle_sigma > kPi) {
    const std::string key =
        reader.given("sensors.scan.sigma_s") != nullptr ? "sensors.scan.sigma_s" : "emitter_scan.period_s";
    warn(key, "sigma_s · 2π / period_s = " + brief(scan_angle_sigma) +
                  " rad exceeds π: the scan angle's noise wraps around the beam's turn, so intercept times tell no "
                  "direction");
  }
  // Only the first emitter's phase starts where the UAVs do.
  const Vec2& first_emitter = config.emitters.front().position;
  for (std::size_t i = 0; i < config.uavs.size(); ++i) {
    const double range = (config.uavs[i].position - first_emitter).norm();
    if (range < config.planner.min_range) {
      warn(item_key("uavs", i) + ".position",
           "starts " + brief(range) + " m from emitters[0], inside planner.min_range (" +
               brief(config.planner.min_range) + " m, d_min of eq. 17): the first steps are spent leaving it");
    }
  }
  const SearchRegion region = config.resolved_search_region();
  for (std::size_t j = 0; j < config.emitters.size(); ++j) {
    const Vec2& p = config.emitters[j].position;
    if (p.x() < region.xmin || p.x() > region.xmax || p.y() < region.ymin || p.y() > region.ymax) {
      warn(item_key("emitters", j) + ".position",
           "lies outside the search region [" + brief(region.xmin) + ", " + brief(region.xmax) + "] x [" +
               brief(region.ymin) + ", " + brief(region.ymax) + "]" +
               (config.estimator.search_region ? "" : " (the default 400 km box about the UAVs' starts)") +
               ": the estimator searches only inside it, so its solves for this emitter fail and the trials get no "
               "estimate of it; make estimator.search_region hold the emitter");
    }
  }
  warn_collinear(reader, top, config);
}

}  // namespace

std::optional<MissionConfig> read_mission(const Node& root, Diagnostics& diagnostics) {
  Reader reader(diagnostics);
  MissionConfig config;
  const Section top(reader, &root, "",
                    {"name", "uavs", "emitters", "emitter_scan", "emitter_carrier_hz", "sensors",
                     "measurements_per_waypoint", "platform", "planner", "threats", "estimator"});
  top.text("name", config.name);
  const bool sensors_ok = read_uavs(reader, top, config.uavs);
  read_emitters(reader, top, config.emitters);

  const Section scan = top.section("emitter_scan", {"period_s", "direction"});
  scan.number("period_s", config.emitter_scan.period_s);
  scan.choice("direction", config.emitter_scan.direction, kBeamDirectionNames);

  top.number("emitter_carrier_hz", config.emitter_carrier_hz);

  std::vector<std::string_view> kind_names;
  for (const SensorKindInfo& kind : kSensorKindInfo) kind_names.push_back(kind.name);
  const Section sensors = top.section("sensors", kind_names);
  for (const SensorKindInfo& kind : kSensorKindInfo) read_noise(sensors, kind, config.noise(kind.kind));

  top.whole_number("measurements_per_waypoint", config.measurements_per_waypoint);

  const Section platform = top.section("platform", {"speed", "update_interval", "max_turn_deg"});
  platform.number("speed", config.platform.speed);
  platform.number("update_interval", config.platform.update_interval);
  platform.number("max_turn_deg", config.platform.max_turn_deg);

  const Section planner =
      top.section("planner", {"beta_max", "beta_ramp_waypoints", "min_range", "min_separation", "kind", "criterion",
                              "fim", "gradient"});
  planner.number("beta_max", config.planner.beta_max);
  planner.whole_number("beta_ramp_waypoints", config.planner.beta_ramp_waypoints);
  planner.number("min_range", config.planner.min_range);
  planner.number("min_separation", config.planner.min_separation);
  planner.choice("kind", config.planner.kind, kPlannerKindNames);
  planner.choice("criterion", config.planner.criterion, kPlannerCriterionNames);
  const bool fim_ok = planner.choice("fim", config.planner.fim, kPlannerFimNames);
  planner.choice("gradient", config.planner.gradient, kGradientMethodNames);

  read_threats(reader, top, config.threats);
  read_estimator(reader, top, config.estimator);

  if (sensors_ok) check_sensor_counts(reader, top, planner, config, fim_ok);
  // These weigh values against each other, so only values read as given.
  if (diagnostics.empty()) check_record_size(reader, top, config);
  if (diagnostics.empty()) check_geometry(reader, top, config);
  if (diagnostics.empty()) check_planner_constraints(reader, planner, config);
  if (!diagnostics.empty()) return std::nullopt;
  warn_suspicious(reader, top, config);
  return config;
}

}  // namespace uavgeo::config_yaml
