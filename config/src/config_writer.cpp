#include "uavgeo/config/config_yaml.hpp"

#include "config_keys.hpp"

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
#include <variant>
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

using config_yaml::ConfigKey;
using config_yaml::Overloaded;
using config_yaml::config_keys;
using config_yaml::Layout;
using config_yaml::Slot;

// Writes every row of the table as the reader reads it; `item` is the list
// item's index for the keys of a list's items.
class RowWriter {
 public:
  RowWriter(YAML::Emitter& out, const MissionConfig& config) : out_(out), config_(config) {}

  void write_keys(const ConfigKey& mapping, std::size_t item) {
    for (const std::size_t child : mapping.children) write_key(config_keys()[child], item);
  }

 private:
  // "beta_ramp_waypoints unset: ...", for each optional key of `mapping`
  // left unset, in row order.
  std::vector<std::string> unset_notes(const ConfigKey& mapping, std::size_t item) const {
    std::vector<std::string> notes;
    for (const std::size_t child : mapping.children) {
      const ConfigKey& row = config_keys()[child];
      if (is_set(row, item)) continue;
      std::string note = std::string(row.name) + " unset: ";
      // An unset region stands for the resolved one, which the note gives.
      if (std::holds_alternative<Slot<std::optional<SearchRegion>>>(row.access)) {
        YAML::Emitter resolved;
        region(resolved, config_.resolved_search_region());
        note += std::string(resolved.c_str()) + " ";
      }
      notes.push_back(note + std::string(row.unset_means));
    }
    return notes;
  }

  bool is_set(const ConfigKey& row, std::size_t item) const {
    return std::visit(Overloaded{
                          [&](const Slot<std::optional<int>>& slot) { return slot.value(config_, item).has_value(); },
                          [&](const Slot<std::optional<SearchRegion>>& slot) {
                            return slot.value(config_, item).has_value();
                          },
                          [](const auto&) { return true; },
                      },
                      row.access);
  }

  void write_key(const ConfigKey& row, std::size_t item) {
    if (!is_set(row, item)) return;
    std::visit(Overloaded{
                   [&](const config_yaml::Mapping&) { write_mapping(row, item); },
                   [&](const config_yaml::ListSlot& list) { write_list(row, list.size(config_)); },
                   [&](const Slot<double>& slot) {
                     key(out_, row.name) << format_converted(slot.value(config_, item), row.to_internal);
                   },
                   [&](const Slot<int>& slot) { key(out_, row.name) << slot.value(config_, item); },
                   [&](const Slot<std::optional<int>>& slot) { key(out_, row.name) << *slot.value(config_, item); },
                   // Quoted, so that a name such as yes, null or 1e3 stays a string for any reader.
                   [&](const Slot<std::string>& slot) {
                     key(out_, row.name) << YAML::DoubleQuoted << slot.value(config_, item);
                   },
                   [&](const config_yaml::ChoiceSlot& choice) {
                     word(key(out_, row.name), choice.names[choice.get(config_, item)]);
                   },
                   [&](const Slot<Vec2>& slot) { position(key(out_, row.name), slot.value(config_, item)); },
                   [&](const Slot<SensorSet>& slot) {
                     key(out_, row.name) << YAML::Flow << YAML::BeginSeq;
                     for (const SensorKindInfo& kind : kSensorKindInfo) {
                       if (slot.value(config_, item).has(kind.kind)) word(out_, kind.name);
                     }
                     out_ << YAML::EndSeq;
                   },
                   [&](const Slot<std::optional<SearchRegion>>& slot) {
                     region(key(out_, row.name), *slot.value(config_, item));
                   },
               },
               row.access);
  }

  void write_mapping(const ConfigKey& row, std::size_t item) {
    key(out_, row.name);
    const std::vector<std::string> notes = unset_notes(row, item);
    const bool flow = row.layout == Layout::flow || (row.layout == Layout::block_when_set && !notes.empty());
    if (row.layout == Layout::block) {
      for (const std::string& note : notes) out_ << YAML::Comment(note);
    }
    if (flow) out_ << YAML::Flow;
    out_ << YAML::BeginMap;
    write_keys(row, item);
    out_ << YAML::EndMap;
    if (row.layout == Layout::block_when_set) {
      for (const std::string& note : notes) out_ << YAML::Comment(note);
    }
  }

  // A block list with one flow map per item. An empty list stays on its
  // key's line ("threats: []"), where yaml-cpp would put a block list's "[]"
  // on a line of its own.
  void write_list(const ConfigKey& row, std::size_t size) {
    key(out_, row.name);
    if (size == 0) out_ << YAML::Flow;
    out_ << YAML::BeginSeq;
    for (std::size_t i = 0; i < size; ++i) {
      out_ << YAML::Flow << YAML::BeginMap;
      write_keys(row, i);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }

  YAML::Emitter& out_;
  const MissionConfig& config_;
};

}  // namespace

std::string to_yaml(const MissionConfig& config) {
  YAML::Emitter out;
  // ASCII whatever the name holds: a raw DEL, for one, is text to yaml-cpp but
  // not to PyYAML, which reads this back from campaign files.
  out.SetOutputCharset(YAML::EscapeNonAscii);
  out << YAML::BeginMap;
  RowWriter(out, config).write_keys(config_keys().front(), 0);
  out << YAML::EndMap << YAML::Newline;
  // Only a misordered sequence of calls above fails, never a value.
  if (!out.good()) throw std::logic_error("to_yaml: " + out.GetLastError());
  return out.c_str();
}

}  // namespace uavgeo
