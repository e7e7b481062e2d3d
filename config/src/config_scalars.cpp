// The scalars of SPEC §9 as YAML 1.2's core schema reads them: numbers in
// their plain and tagged forms, and names checked for UTF-8.
#include <array>
#include <charconv>
#include <limits>
#include <system_error>

#include "config_schema.hpp"

namespace uavgeo::config_yaml {

namespace {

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

}  // namespace uavgeo::config_yaml
