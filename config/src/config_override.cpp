#include "config_override.hpp"

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace uavgeo::config_yaml {

namespace {

struct PathStep {
  std::optional<std::size_t> index{};  // set for `[i]`, else `key` names a mapping key
  std::string key{};
  std::size_t offset = 0;  // in the override text
  std::string path;        // key path up to and including this step
};

// Sets the node a key path names. Positions in the path are offsets from
// `path_start`: column 1 of a `--set` argument, or where a study file wrote
// the key.
class OverrideApplier {
 public:
  OverrideApplier(Location path_start, Diagnostics& diagnostics)
      : path_start_(std::move(path_start)), diagnostics_(diagnostics) {}

  // `key.path=value`, the value parsed as YAML.
  void apply_text(const std::string& text, Node& root) {
    // A campaign file keeps its overrides one a line (root attribute
    // `overrides`, SPEC §17): a line break in one would read back as two,
    // and other control bytes are no config text either (parse_document).
    if (const auto control = std::ranges::find_if(text, is_control); control != text.end()) {
      const auto offset = static_cast<std::size_t>(control - text.begin());
      error(offset, "",
            "control character " + escaped(std::string_view(&*control, 1)) +
                " in --set: a value holds no line break, tab or other control character");
      return;
    }
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos) {
      error(0, "", "expected key.path=value");
      return;
    }
    const std::optional<std::vector<PathStep>> steps = parse_path(std::string_view(text).substr(0, equals));
    if (!steps) return;
    const TextOrigin value_origin{std::string(kOverrideSource), text, static_cast<int>(equals) + 1};
    std::optional<Node> value = parse_document(text.substr(equals + 1), value_origin, at(equals + 1), diagnostics_);
    if (!value) return;
    if (Node* target = find_or_create(root, *steps)) *target = std::move(*value);
  }

  void apply_node(std::string_view key_path, Node value, Node& root) {
    const std::optional<std::vector<PathStep>> steps = parse_path(key_path);
    if (!steps) return;
    if (Node* target = find_or_create(root, *steps)) *target = std::move(value);
  }

 private:
  Location at(std::size_t offset) const {
    Location location = path_start_;
    location.column += static_cast<int>(offset);
    return location;
  }

  void error(std::size_t offset, std::string key, std::string message) {
    diagnostics_.error(at(offset), std::move(key), std::move(message));
  }

  // Grammar: key ('[' digits ']')* ('.' key ('[' digits ']')*)*
  std::optional<std::vector<PathStep>> parse_path(std::string_view path) {
    std::vector<PathStep> steps;
    std::string prefix;
    std::size_t pos = 0;
    while (true) {
      const std::size_t key_end = std::min(path.find_first_of(".[]", pos), path.size());
      if (key_end == pos) {
        error(pos, prefix, "expected a key name in key.path=value");
        return std::nullopt;
      }
      const std::string key(path.substr(pos, key_end - pos));
      prefix = child_key(prefix, key);
      steps.push_back(PathStep{.key = key, .offset = pos, .path = prefix});
      pos = key_end;
      while (pos < path.size() && path[pos] == '[') {
        const std::size_t close = path.find(']', pos);
        std::size_t index = 0;
        const char* digits_end = path.data() + (close == std::string_view::npos ? path.size() : close);
        const auto [end, ec] = std::from_chars(path.data() + pos + 1, digits_end, index);
        if (close == std::string_view::npos || ec != std::errc() || end != digits_end) {
          error(pos, prefix, "expected a list index such as [0]");
          return std::nullopt;
        }
        prefix = item_key(prefix, index);
        steps.push_back(PathStep{.index = index, .offset = pos, .path = prefix});
        pos = close + 1;
      }
      if (pos == path.size()) return steps;
      if (path[pos] != '.') {
        error(pos, prefix, std::string("unexpected '") + path[pos] + "' in key path");
        return std::nullopt;
      }
      ++pos;
    }
  }

  // Walks the existing part of the path; keys beyond it are added as empty
  // mappings, so a setting the file omits can be given. List items cannot be
  // added: their other keys would be missing.
  Node* find_or_create(Node& root, const std::vector<PathStep>& steps) {
    Node* node = &root;
    std::size_t i = 0;
    for (; i < steps.size(); ++i) {
      const PathStep& step = steps[i];
      const std::string parent = i == 0 ? "" : steps[i - 1].path;
      if (step.index) {
        if (node->kind != Node::Kind::sequence) {
          error(step.offset, parent,
                "is " + describe(*node) + ", not a list, so it has no item [" + std::to_string(*step.index) + "]");
          return nullptr;
        }
        if (*step.index >= node->items.size()) {
          error(step.offset, step.path,
                "index out of range: " + parent + " has " + std::to_string(node->items.size()) + " items");
          return nullptr;
        }
        node = &node->items[*step.index];
        continue;
      }
      if (node->kind != Node::Kind::mapping) {
        error(step.offset, parent,
              std::string(parent.empty() ? "the config is " : "is ") + describe(*node) +
                  ", not a mapping, so it has no key '" + step.key + "'");
        return nullptr;
      }
      Node* child = node->value_of(step.key);
      if (child == nullptr) break;
      node = child;
    }
    for (std::size_t j = i; j < steps.size(); ++j) {
      if (steps[j].index) {
        error(steps[j].offset, steps[j - 1].path, "is not in the config, so it has no item to set");
        return nullptr;
      }
    }
    for (; i < steps.size(); ++i) {
      node->entries.push_back(
          Entry{steps[i].key, at(steps[i].offset),
                Node{.kind = Node::Kind::mapping, .entries = {}, .where = at(steps[i].offset)}});
      node = &node->entries.back().value;
    }
    return node;
  }

  Location path_start_;
  Diagnostics& diagnostics_;
};

}  // namespace

void apply_override(const std::string& text, Node& root, Diagnostics& diagnostics) {
  OverrideApplier(Location{std::string(kOverrideSource), 1, 1, text}, diagnostics).apply_text(text, root);
}

void apply_override(std::string_view key_path, const Location& key_at, Node value, Node& root,
                    Diagnostics& diagnostics) {
  OverrideApplier(key_at, diagnostics).apply_node(key_path, std::move(value), root);
}

}  // namespace uavgeo::config_yaml
