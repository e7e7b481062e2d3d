// One row per config key (SPEC §9, docs/config.md): its path, unit,
// admissible range and reason, default, documentation and where its value
// lives in MissionConfig. The reader (config_schema.cpp), the writer
// (config_writer.cpp), config_limits() and the key tables of docs/config.md
// all walk these rows, so a new key is one row plus its struct member.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "uavgeo/core/config.hpp"

namespace uavgeo::config_yaml {

// A value's place in a config: the config, and the index of the list item
// the row is a key of (0 outside lists). One generic accessor gives both the
// reader's and the writer's view.
template <typename T>
struct Slot {
  std::function<T&(MissionConfig&, std::size_t)> field;
  std::function<const T&(const MissionConfig&, std::size_t)> value;
};

// A key that takes a name (EnumNames), by the name's index.
struct ChoiceSlot {
  std::vector<std::string_view> names;
  std::function<void(MissionConfig&, std::size_t item, std::size_t choice)> set;
  std::function<std::size_t(const MissionConfig&, std::size_t item)> get;
};

struct ListSlot {
  std::function<void(MissionConfig&)> append;
  std::function<std::size_t(const MissionConfig&)> size;
};

struct Mapping {};  // a section of keys: emitter_scan, sensors.aoa, ...

// The alternative says the key's type: a mapping, a list of items, a number
// (real or whole, the whole one perhaps optional), a text, a name, a
// position [x, y], a sensor list, a search region [xmin, xmax, ymin, ymax].
using Access = std::variant<Mapping, ListSlot, Slot<double>, Slot<int>, Slot<std::optional<int>>, Slot<std::string>,
                            ChoiceSlot, Slot<Vec2>, Slot<SensorSet>, Slot<std::optional<SearchRegion>>>;

// The visitor of an Access: one lambda per alternative.
template <typename... Cases>
struct Overloaded : Cases... {
  using Cases::operator()...;
};
template <typename... Cases>
Overloaded(Cases...) -> Overloaded<Cases...>;

// How the writer lays out a mapping or a list's items.
enum class Layout {
  block,
  flow,
  // A block while its optional keys are set; otherwise a flow map, the unset
  // keys described in a comment after it, so that the default stays a line.
  block_when_set,
};

struct ConfigKey {
  std::string path;  // "planner.beta_max"; "[]" stands for any list index
  Access access;
  std::string_view unit{};  // empty when dimensionless
  // The admissible range, inclusive (for positions and regions, of each
  // coordinate; for lists, of the item count; for texts, of the bytes), and
  // why, as error messages quote it. Mappings and names have none.
  double min = 0.0;
  double max = 0.0;
  std::string_view why{};
  bool required = false;
  std::string default_text{};  // as docs/config.md shows it
  // The docs' "why" (for a name, "what it chooses"), where it says more than
  // `why`; empty: `why`.
  std::string doc{};
  std::string_view chooses{};  // a sensor list's entry in the docs' table of names
  double to_internal = 1.0;    // config unit -> MissionConfig's (sigma_deg -> rad)
  Layout layout = Layout::block;
  std::string_view unset_means{};  // what an optional key's absence means, for to_yaml's comment

  // Filled by the table.
  std::string_view name{};                // the last step of the path
  std::optional<std::size_t> parent{};    // index of the enclosing mapping or list row
  std::vector<std::size_t> children{};    // rows directly inside, in document order
  std::vector<std::string_view> keys{};   // their names, as a mapping's "expected one of" lists them

  bool has_range() const;
  // The path config_limits() knows it by: a position's or region's
  // coordinates as "key[]".
  std::string limit_key() const;
  // The path for list item `index`: "uavs[].position" -> "uavs[2].position".
  std::string at(std::size_t index) const;
};

// Every row in document order (the order of to_yaml and the key lists), a
// mapping or list before its keys. Row 0 is the top-level mapping.
const std::vector<ConfigKey>& config_keys();

// The row for a path such as "planner.fim" or "threats[].kappa";
// std::logic_error for a path without one (a bug in the caller).
const ConfigKey& config_key(std::string_view path);
std::size_t config_key_index(std::string_view path);

// "sensors.aoa.sigma_deg": a kind's noise key.
std::string sigma_key_path(const SensorKindInfo& kind);

}  // namespace uavgeo::config_yaml
