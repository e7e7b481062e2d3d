#include "config_schema.hpp"

#include <algorithm>
#include <cstddef>
#include <deque>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "config_keys.hpp"
#include "config_reader.hpp"
#include "config_rules.hpp"

namespace uavgeo {

// ---------------------------------------------------------------------------
// The admissible ranges: the rows of config_keys() that have one.

std::string ConfigLimit::range_text() const {
  // Appended, not summed: GCC 12 warns falsely (-Wrestrict) on the sum inlined here.
  std::string text = "[";
  return text.append(config_yaml::shortest(min)).append(", ").append(config_yaml::shortest(max)).append("]");
}

namespace {

using Kind = ConfigLimit::Kind;

Kind limit_kind(const config_yaml::Access& access) {
  using namespace config_yaml;
  if (std::holds_alternative<ListSlot>(access) || std::holds_alternative<Slot<SensorSet>>(access)) return Kind::items;
  if (std::holds_alternative<Slot<int>>(access) || std::holds_alternative<Slot<std::optional<int>>>(access)) {
    return Kind::whole;
  }
  if (std::holds_alternative<Slot<std::string>>(access)) return Kind::text;
  return Kind::real;
}

// The keys of the rows live in `keys`, which never moves them (a deque).
struct LimitTable {
  std::deque<std::string> keys;
  std::vector<ConfigLimit> rows;

  LimitTable() {
    for (const config_yaml::ConfigKey& key : config_yaml::config_keys()) {
      if (!key.has_range()) continue;
      rows.push_back(ConfigLimit{keys.emplace_back(key.limit_key()), limit_kind(key.access), key.unit, key.min,
                                 key.max, key.why});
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

// False when the list could not be read: the counting rules must not judge
// a partial list.
bool read_sensors(Reader& reader, const Section& uav, const ConfigKey& row, SensorSet& sensors) {
  const Node* list = uav.list(row.name, Need::required);
  if (list == nullptr) return false;
  bool ok = true;
  for (std::size_t j = 0; j < list->items.size(); ++j) {
    const Node& item = list->items[j];
    const std::string key = item_key(uav.key_path(row.name), j);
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

bool read_search_region(Reader& reader, const Section& estimator, const ConfigKey& row,
                        std::optional<SearchRegion>& region) {
  const Node* node = estimator.find(row.name);
  if (node == nullptr) return true;
  const std::string key = estimator.key_path(row.name);
  reader.note(key, *node);
  const auto bounds = reader.numbers(*node, key, 4, "[xmin, xmax, ymin, ymax]");
  if (!bounds) return false;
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
  if (x_ok && y_ok) region = SearchRegion{.xmin = v[0], .xmax = v[1], .ymin = v[2], .ymax = v[3]};
  return x_ok && y_ok;
}

// A sensor list and a search region check across their own items, and are
// read after the other keys of their mapping: diagnostics from overrides
// stay in reading order, which users and tests see.
bool read_last(const ConfigKey& row) {
  return std::holds_alternative<Slot<SensorSet>>(row.access) ||
         std::holds_alternative<Slot<std::optional<SearchRegion>>>(row.access);
}

// Reads every row into the config, recording which could not be read as
// given, for the rules that must not judge a partial value.
class RowReader {
 public:
  RowReader(Reader& reader, MissionConfig& config)
      : reader_(reader), config_(config), failed_(config_keys().size(), false) {}

  // The keys of `mapping`, a mapping row or a list's item row, from
  // `section`; `item` is the list item's index.
  void read_mapping(const Section& section, const ConfigKey& mapping, std::size_t item) {
    for (const bool last : {false, true}) {
      for (const std::size_t child : mapping.children) {
        const ConfigKey& row = config_keys()[child];
        if (read_last(row) == last && !read_key(section, row, item)) failed_[child] = true;
      }
    }
  }

  bool failed(std::string_view path) const { return failed_[config_key_index(path)]; }

 private:
  bool read_key(const Section& section, const ConfigKey& row, std::size_t item) {
    const Need need = row.required ? Need::required : Need::optional;
    return std::visit(
        Overloaded{
            [&](const Mapping&) {
              read_mapping(section.section(row.name, row.keys), row, item);
              return true;
            },
            [&](const ListSlot& list) { return read_list(section, row, list); },
            [&](const Slot<double>& slot) {
              std::optional<double> value;
              const bool ok = section.number(row.name, value);
              if (value) slot.field(config_, item) = *value * row.to_internal;
              return ok;
            },
            [&](const Slot<int>& slot) { return section.whole_number(row.name, slot.field(config_, item)); },
            [&](const Slot<std::optional<int>>& slot) {
              return section.whole_number(row.name, slot.field(config_, item));
            },
            [&](const Slot<std::string>& slot) { return section.text(row.name, slot.field(config_, item)); },
            [&](const ChoiceSlot& choice) {
              std::optional<std::size_t> index;
              const bool ok = section.read(row.name, Need::optional, index, [&](const Node& n, const std::string& k) {
                return reader_.choice(n, k, choice.names);
              });
              if (index) choice.set(config_, item, *index);
              return ok;
            },
            [&](const Slot<Vec2>& slot) { return section.position(row.name, slot.field(config_, item), need); },
            [&](const Slot<SensorSet>& slot) { return read_sensors(reader_, section, row, slot.field(config_, item)); },
            [&](const Slot<std::optional<SearchRegion>>& slot) {
              return read_search_region(reader_, section, row, slot.field(config_, item));
            },
        },
        row.access);
  }

  // False when the list is given but cannot be read, or required and missing.
  bool read_list(const Section& section, const ConfigKey& row, const ListSlot& list) {
    const Node* node = section.list(row.name, row.required ? Need::required : Need::optional);
    if (node == nullptr) return !row.required && section.find(row.name) == nullptr;
    const std::string path = section.key_path(row.name);
    for (std::size_t i = 0; i < node->items.size(); ++i) {
      list.append(config_);
      read_mapping(Section(reader_, &node->items[i], item_key(path, i), row.keys), row, i);
    }
    return true;
  }

  Reader& reader_;
  MissionConfig& config_;
  std::vector<bool> failed_;  // by row index
};

}  // namespace

std::optional<MissionConfig> read_mission(const Node& root, Diagnostics& diagnostics) {
  Reader reader(diagnostics);
  MissionConfig config;
  RowReader rows(reader, config);
  const ConfigKey& top = config_keys().front();
  rows.read_mapping(Section(reader, &root, "", top.keys), top, 0);

  if (!rows.failed("uavs") && !rows.failed("uavs[].sensors")) {
    check_sensor_counts(reader, config, !rows.failed("planner.fim"));
  }
  if (diagnostics.empty()) check_record_size(reader, config);
  if (diagnostics.empty()) check_geometry(reader, config);
  if (diagnostics.empty()) check_planner_constraints(reader, config);
  if (!diagnostics.empty()) return std::nullopt;
  warn_suspicious(reader, config);
  return config;
}

}  // namespace uavgeo::config_yaml
