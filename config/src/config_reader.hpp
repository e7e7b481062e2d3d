// The typed reader under the schema: each value checked against its row of
// config_limits(), every problem reported with its place and key, and
// reading going on past it, so that one bad value never hides another.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <initializer_list>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config_document.hpp"

namespace uavgeo::config_yaml {

enum class Need { optional, required };

class Reader {
 public:
  explicit Reader(Diagnostics& diagnostics) : diagnostics_(diagnostics) {}

  void error(const Location& at, std::string key, std::string message) {
    diagnostics_.error(at, std::move(key), std::move(message));
  }
  void warning(const Location& at, std::string key, std::string message) {
    diagnostics_.warning(at, std::move(key), std::move(message));
  }

  // Within the key's row of config_limits(), and whole when the row says so.
  std::optional<double> number(const Node& node, const std::string& key);
  // config_limits() bounds whole numbers well within an int.
  std::optional<int> whole_number(const Node& node, const std::string& key);
  // A flow list of exactly `count` finite numbers, e.g. [x, y].
  std::optional<std::vector<double>> numbers(const Node& node, const std::string& key, std::size_t count,
                                             std::string_view layout);
  std::optional<Vec2> position(const Node& node, const std::string& key);
  // The index of the node's name among `names`.
  std::optional<std::size_t> choice(const Node& node, const std::string& key, std::span<const std::string_view> names);
  template <typename T, std::size_t N>
  std::optional<T> choice(const Node& node, const std::string& key, const std::array<EnumName<T>, N>& choices) {
    std::array<std::string_view, N> names;
    for (std::size_t i = 0; i < N; ++i) names[i] = choices[i].name;
    const std::optional<std::size_t> index = choice(node, key, names);
    if (!index) return std::nullopt;
    return choices[*index].value;
  }
  std::optional<std::string> text(const Node& node, const std::string& key);
  // The node if it is a list of an admissible length, else nullptr.
  const Node* list(const Node& node, const std::string& key);

  // The node each present key was given by, for the checks that span keys;
  // the tree outlives the reader.
  void note(const std::string& key, const Node& node) { given_.insert_or_assign(key, &node); }
  const Node* given(const std::string& key) const {
    const auto it = given_.find(key);
    return it == given_.end() ? nullptr : it->second;
  }

 private:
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
  // The key's value read by `read_value` into `field`, for the types above
  // and the ones the schema adds (a name by its index).
  template <typename Field, typename ReadValue>
  bool read(std::string_view key, Need need, Field& field, ReadValue read_value) const {
    const Node* node = find(key, need);
    if (node == nullptr) return need == Need::optional;
    reader_.note(key_path(key), *node);
    auto value = read_value(*node, key_path(key));
    if (value) field = std::move(*value);
    return value.has_value();
  }

 private:
  Reader& reader_;
  const Node* node_ = nullptr;
  std::string path_;
};

}  // namespace uavgeo::config_yaml
