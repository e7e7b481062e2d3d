#include "uavgeo/config/config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace uavgeo {

namespace {

// Shortest text that reads back to the same double. Whole numbers are written
// in full ("50000", not "5e+04"), and exponent forms get a decimal point
// ("1.0e-07") so that YAML 1.1 readers such as PyYAML also see a number.
std::string format_number(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  std::array<char, 64> buffer{};
  constexpr double kExactIntegers = 9007199254740992.0;  // 2^53
  const bool whole = value == std::trunc(value) && std::abs(value) < kExactIntegers;
  const auto result =
      whole ? std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::fixed, 0)
            : std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  if (const auto e = text.find('e'); e != std::string::npos && text.find('.') == std::string::npos)
    text.insert(e, ".0");
  return text;
}

// A config value whose reader multiplies it by `to_internal` (sigma_deg to
// radians, say), from the internal value. Dividing then multiplying need not
// return the same double, so search the few doubles next to the quotient for
// one that the reader maps back exactly, preferring the shortest text.
std::string format_converted(double internal, double to_internal) {
  if (to_internal == 1.0) return format_number(internal);
  const double nearest = internal / to_internal;
  constexpr int kUlps = 4;
  double candidate = nearest;
  for (int i = 0; i < kUlps; ++i) candidate = std::nextafter(candidate, -std::numeric_limits<double>::infinity());
  std::optional<std::string> best;
  for (int i = 0; i <= 2 * kUlps; ++i) {
    if (candidate * to_internal == internal) {
      std::string text = format_number(candidate);
      if (!best || text.size() < best->size()) best = std::move(text);
    }
    candidate = std::nextafter(candidate, std::numeric_limits<double>::infinity());
  }
  return best ? *best : format_number(nearest);
}

YAML::Emitter& key(YAML::Emitter& out, std::string_view name) {
  return out << YAML::Key << std::string(name) << YAML::Value;
}

YAML::Emitter& word(YAML::Emitter& out, std::string_view text) { return out << std::string(text); }

// The emitter's own doubles carry a fixed precision, not the shortest round
// trip, so numbers go out as format_number's text. yaml-cpp writes that text
// as a plain scalar, which the reader resolves to a number again.
YAML::Emitter& number(YAML::Emitter& out, double value) { return out << format_number(value); }

YAML::Emitter& numbers(YAML::Emitter& out, std::initializer_list<double> values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (const double value : values) number(out, value);
  return out << YAML::EndSeq;
}

YAML::Emitter& position(YAML::Emitter& out, const Vec2& p) { return numbers(out, {p.x(), p.y()}); }

YAML::Emitter& region(YAML::Emitter& out, const SearchRegion& r) {
  return numbers(out, {r.xmin, r.xmax, r.ymin, r.ymax});
}

// A block list with one flow map per item, written by `write_fields`. An
// empty list stays on its key's line ("threats: []"), where yaml-cpp would
// put a block list's "[]" on a line of its own.
template <typename Item, typename WriteFields>
void flow_map_list(YAML::Emitter& out, std::string_view name, const std::vector<Item>& items,
                   WriteFields write_fields) {
  key(out, name);
  if (items.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const Item& item : items) {
    out << YAML::Flow << YAML::BeginMap;
    write_fields(item);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

}  // namespace

std::string to_yaml(const MissionConfig& config) {
  YAML::Emitter out;
  // ASCII whatever the name holds: a raw DEL, for one, is text to yaml-cpp but
  // not to PyYAML, which reads this back from campaign files.
  out.SetOutputCharset(YAML::EscapeNonAscii);
  out << YAML::BeginMap;
  // Quoted, so that a name such as yes, null or 1e3 stays a string for any reader.
  key(out, "name") << YAML::DoubleQuoted << config.name;
  flow_map_list(out, "uavs", config.uavs, [&](const UavConfig& uav) {
    position(key(out, "position"), uav.position);
    key(out, "sensors") << YAML::Flow << YAML::BeginSeq;
    for (const SensorKindInfo& kind : kSensorKindInfo) {
      if (uav.sensors.has(kind.kind)) word(out, kind.name);
    }
    out << YAML::EndSeq;
    number(key(out, "heading_deg"), uav.heading_deg);
  });
  flow_map_list(out, "emitters", config.emitters, [&](const EmitterConfig& emitter) {
    position(key(out, "position"), emitter.position);
    key(out, "waypoints") << emitter.waypoints;
  });
  key(out, "emitter_scan") << YAML::Flow << YAML::BeginMap;
  number(key(out, "period_s"), config.emitter_scan.period_s);
  word(key(out, "direction"), to_string(config.emitter_scan.direction));
  out << YAML::EndMap;
  number(key(out, "emitter_carrier_hz"), config.emitter_carrier_hz);
  key(out, "sensors") << YAML::BeginMap;
  for (const SensorKindInfo& kind : kSensorKindInfo) {
    const RangeNoiseConfig& noise = config.noise(kind.kind);
    key(out, kind.name) << YAML::Flow << YAML::BeginMap;
    key(out, kind.sigma_key) << format_converted(noise.sigma_ref, kind.sigma_to_internal);
    number(key(out, "reference_range"), noise.reference_range);
    number(key(out, "range_exponent"), noise.range_exponent);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  key(out, "measurements_per_waypoint") << config.measurements_per_waypoint;
  key(out, "platform") << YAML::Flow << YAML::BeginMap;
  number(key(out, "speed"), config.platform.speed);
  number(key(out, "update_interval"), config.platform.update_interval);
  number(key(out, "max_turn_deg"), config.platform.max_turn_deg);
  out << YAML::EndMap;
  key(out, "planner");
  if (!config.planner.beta_ramp_waypoints) {
    out << YAML::Comment("beta_ramp_waypoints unset: beta ramps over each phase's own waypoints");
  }
  out << YAML::BeginMap;
  number(key(out, "beta_max"), config.planner.beta_max);
  if (config.planner.beta_ramp_waypoints) key(out, "beta_ramp_waypoints") << *config.planner.beta_ramp_waypoints;
  number(key(out, "min_range"), config.planner.min_range);
  number(key(out, "min_separation"), config.planner.min_separation);
  word(key(out, "kind"), to_string(config.planner.kind));
  word(key(out, "criterion"), to_string(config.planner.criterion));
  word(key(out, "fim"), to_string(config.planner.fim));
  word(key(out, "gradient"), to_string(config.planner.gradient));
  out << YAML::EndMap;
  flow_map_list(out, "threats", config.threats, [&](const ThreatConfig& threat) {
    position(key(out, "position"), threat.position);
    number(key(out, "kappa"), threat.kappa);
  });
  if (config.estimator.search_region) {
    key(out, "estimator") << YAML::BeginMap;
    region(key(out, "search_region"), *config.estimator.search_region);
    word(key(out, "mode"), to_string(config.estimator.mode));
    out << YAML::EndMap;
  } else {
    YAML::Emitter resolved;
    region(resolved, config.resolved_search_region());
    key(out, "estimator") << YAML::Flow << YAML::BeginMap;
    word(key(out, "mode"), to_string(config.estimator.mode));
    out << YAML::EndMap
                          << YAML::Comment("search_region unset: " + std::string(resolved.c_str()) +
                                           " about the UAVs' centroid");
  }
  out << YAML::EndMap << YAML::Newline;
  // Only a misordered sequence of calls above fails, never a value.
  if (!out.good()) throw std::logic_error("to_yaml: " + out.GetLastError());
  return out.c_str();
}

}  // namespace uavgeo
