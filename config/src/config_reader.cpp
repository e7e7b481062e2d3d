#include "config_reader.hpp"

#include <cmath>
#include <stdexcept>

#include "config_schema.hpp"

namespace uavgeo::config_yaml {

namespace {

using Kind = ConfigLimit::Kind;

const ConfigLimit& limit_of(const std::string& key, std::initializer_list<Kind> kinds) {
  const ConfigLimit& limit = config_limit(key);
  if (std::ranges::find(kinds, limit.kind) == kinds.end()) {
    throw std::logic_error("config key " + std::string(limit.key) + " is read as another kind than its range's");
  }
  return limit;
}

// Appended, not " " + unit: GCC 12 warns falsely (-Wrestrict) on the sum inlined here.
std::string with_unit(const ConfigLimit& limit) {
  std::string text;
  if (!limit.unit.empty()) text.append(" ").append(limit.unit);
  return text;
}

}  // namespace

std::optional<double> Reader::number(const Node& node, const std::string& key) {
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

std::optional<int> Reader::whole_number(const Node& node, const std::string& key) {
  const std::optional<double> value = number(node, key);
  if (!value) return std::nullopt;
  return static_cast<int>(*value);
}

std::optional<std::vector<double>> Reader::numbers(const Node& node, const std::string& key, std::size_t count,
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

std::optional<Vec2> Reader::position(const Node& node, const std::string& key) {
  const auto xy = numbers(node, key, 2, "[x, y]");
  if (!xy) return std::nullopt;
  return Vec2((*xy)[0], (*xy)[1]);
}

std::optional<std::size_t> Reader::choice(const Node& node, const std::string& key,
                                        std::span<const std::string_view> names) {
if (node.kind == Node::Kind::scalar) {
  const auto it = std::ranges::find(names, node.text);
  if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
}
error(node.where, key, "expected one of " + join(names) + ", got " + describe(node));
return std::nullopt;
}

std::optional<std::string> Reader::text(const Node& node, const std::string& key) {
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

const Node* Reader::list(const Node& node, const std::string& key) {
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


}  // namespace uavgeo::config_yaml
