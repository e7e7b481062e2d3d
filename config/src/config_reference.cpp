// The key tables of docs/config.md, from config_keys(); a test compares them
// with the page (tests/config/test_config_limits.cpp, which also rewrites the
// page when asked to).
#include <charconv>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <variant>
#include <vector>

#include "config_document.hpp"
#include "config_keys.hpp"

namespace uavgeo {

namespace {

using config_yaml::ChoiceSlot;
using config_yaml::ConfigKey;
using config_yaml::Slot;

// Appended, not summed: GCC 12 warns falsely (-Wrestrict) on the sum inlined here.
std::string code(std::string_view text) {
  std::string out = "`";
  return out.append(text).append("`");
}

// A documented default that is a number is the default config's value
// (`defaults` holds one default item in each list), or the page would lie.
void check_default(const ConfigKey& row, const MissionConfig& defaults) {
  double documented = 0.0;
  const std::string& text = row.default_text;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), documented);
  if (error != std::errc{} || end != text.data() + text.size()) return;
  const bool agrees = std::visit(
      [&](const auto& access) {
        using Access = std::decay_t<decltype(access)>;
        if constexpr (std::is_same_v<Access, Slot<double>>) {
          return documented * row.to_internal == access.value(defaults, 0);
        } else if constexpr (std::is_same_v<Access, Slot<int>>) {
          return documented == access.value(defaults, 0);
        } else {
          return true;
        }
      },
      row.access);
  if (!agrees) throw std::logic_error("config key " + row.path + " documents the default " + text + ", not its own");
}

std::string limits_table() {
  MissionConfig defaults;
  for (const ConfigKey& row : config_yaml::config_keys()) {
    if (const auto* list = std::get_if<config_yaml::ListSlot>(&row.access)) list->append(defaults);
  }
  std::string out = "| key | unit | admissible range | default | why |\n|---|---|---|---|---|\n";
  for (const ConfigKey& row : config_yaml::config_keys()) {
    if (!row.has_range()) continue;
    check_default(row, defaults);
    const ConfigLimit& limit = config_limit(row.limit_key());
    out += "| " + code(limit.key) + " | " + std::string(row.unit) + " | " + limit.range_text() + " | " +
           row.default_text + " | " + row.doc + " |\n";
  }
  return out;
}

// A name's default is the default config's, except for keys of list items,
// which a default config has none of.
std::string choice_default(const ConfigKey& row, const ChoiceSlot& choice) {
  if (!row.default_text.empty()) return row.default_text;
  if (row.path.find("[]") != std::string::npos) {
    throw std::logic_error("config key " + row.path + " needs a default_text: it is a key of list items");
  }
  return code(choice.names[choice.get(MissionConfig{}, 0)]);
}

std::string choices_table() {
  std::string out = "| key | choices | default | what it chooses |\n|---|---|---|---|\n";
  const auto line = [&](std::string_view key, const auto& names, const std::string& default_text,
                        std::string_view doc) {
    std::string choices;
    for (const std::string_view name : names) choices += (choices.empty() ? "" : ", ") + code(name);
    out += "| " + code(key) + " | " + choices + " | " + default_text + " | " + std::string(doc) + " |\n";
  };
  for (const ConfigKey& row : config_yaml::config_keys()) {
    if (const auto* choice = std::get_if<ChoiceSlot>(&row.access)) {
      line(row.path, choice->names, choice_default(row, *choice), row.doc);
    } else if (std::holds_alternative<Slot<SensorSet>>(row.access)) {
      std::vector<std::string_view> names;
      for (const SensorKindInfo& kind : kSensorKindInfo) names.push_back(kind.name);
      line(row.path + "[]", names, row.default_text, row.chooses);
    }
  }
  return out;
}

}  // namespace

std::string config_reference_markdown(ConfigReference table) {
  switch (table) {
    case ConfigReference::limits:
      return limits_table();
    case ConfigReference::choices:
      return choices_table();
  }
  throw std::logic_error("config_reference_markdown: no such table");
}

}  // namespace uavgeo
