// How every enum of uavgeo is spelled: in a config, in a file attribute, in
// a status code's documentation. Each enum lists its enumerators once, in a
// table of EnumName next to its declaration, and to_string, *_from_string,
// the config loader's choices and the file's code attributes all read that
// table, so that no spelling is written twice.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace uavgeo {

template <typename Enum>
struct EnumName {
  Enum value;
  std::string_view name;
  std::string_view meaning = {};  // one line for the reader of a file, where its codes are documented
};

template <typename Enum, std::size_t N>
using EnumNames = std::array<EnumName<Enum>, N>;

// A value outside the table (a code read from a file of a newer version)
// has no entry.
template <typename Enum, std::size_t N>
constexpr const EnumName<Enum>* find_name(const EnumNames<Enum, N>& table, Enum value) {
  for (const EnumName<Enum>& entry : table)
    if (entry.value == value) return &entry;
  return nullptr;
}

template <typename Enum, std::size_t N>
constexpr std::string_view name_of(const EnumNames<Enum, N>& table, Enum value) {
  const EnumName<Enum>* entry = find_name(table, value);
  return entry != nullptr ? entry->name : "unknown";
}

template <typename Enum, std::size_t N>
constexpr std::optional<Enum> value_of(const EnumNames<Enum, N>& table, std::string_view name) {
  for (const EnumName<Enum>& entry : table)
    if (entry.name == name) return entry.value;
  return std::nullopt;
}

// The enumerators in table order.
template <typename Enum, std::size_t N>
constexpr std::array<Enum, N> values_of(const EnumNames<Enum, N>& table) {
  std::array<Enum, N> values{};
  for (std::size_t i = 0; i < N; ++i) values[i] = table[i].value;
  return values;
}

// The spellings in table order, for a command line's list of choices.
template <typename Enum, std::size_t N>
std::vector<std::string> names_of(const EnumNames<Enum, N>& table) {
  std::vector<std::string> names;
  for (const EnumName<Enum>& entry : table) names.emplace_back(entry.name);
  return names;
}

// For a static_assert beside each table: no value or name twice.
template <typename Enum, std::size_t N>
constexpr bool names_are_distinct(const EnumNames<Enum, N>& table) {
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = i + 1; j < N; ++j)
      if (table[i].value == table[j].value || table[i].name == table[j].name) return false;
  }
  return true;
}

// For a table whose values are stored codes (a file format): entry i has code
// i, and no name twice.
template <typename Enum, std::size_t N>
constexpr bool follows_codes(const EnumNames<Enum, N>& table) {
  for (std::size_t code = 0; code < N; ++code)
    if (static_cast<std::size_t>(table[code].value) != code) return false;
  return names_are_distinct(table);
}

}  // namespace uavgeo
