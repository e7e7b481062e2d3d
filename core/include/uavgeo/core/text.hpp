// The few ways the messages, reports and files of every layer turn values
// into text, so that a number or a list reads the same wherever it appears.
// std::to_chars, not printf: it needs no buffer arithmetic and no locale
// (the standard defines its precision forms as printf's in the C locale, so
// significant(x, 6) is exactly "%.6g").
#pragma once

#include <array>
#include <charconv>
#include <concepts>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace uavgeo::text {

// The shortest text that reads back to the same double: "1e-06", "0.001".
inline std::string shortest(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

// `digits` significant digits, as printf's %g: significant(0.1234567, 3) is "0.123".
inline std::string significant(double value, int digits) {
  std::array<char, 64> buffer{};
  const auto result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::general, digits);
  return std::string(buffer.data(), result.ptr);
}

// `digits` decimals, as printf's %.Nf: fixed(2.345, 1) is "2.3".
inline std::string fixed(double value, int digits) {
  std::array<char, 352> buffer{};  // DBL_MAX in full, with room for the decimals admitted
  const auto result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::fixed, digits);
  return std::string(buffer.data(), result.ptr);
}

// "3 trials", "1 trial": English plurals by an s.
template <std::integral Count>
std::string counted(Count count, std::string_view noun) {
  std::string out = std::to_string(count);
  out += ' ';
  out += noun;
  if (count != 1) out += 's';
  return out;
}

// "a, b, c" from the text `to_text` gives each item. Appended piece by piece:
// gcc 12 misreports `"..." + std::string` (-Wrestrict).
template <typename Range, typename ToText = std::identity>
std::string join(const Range& items, std::string_view separator = ", ", ToText to_text = {}) {
  std::string out;
  bool first = true;
  for (const auto& item : items) {
    if (!first) out += separator;
    first = false;
    out += std::invoke(to_text, item);
  }
  return out;
}

}  // namespace uavgeo::text
