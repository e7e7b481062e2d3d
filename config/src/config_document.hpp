// The document tree the loader reads and the diagnostics it collects.
// yaml-cpp's nodes are copied into this tree before anything else: overrides
// are spliced in carrying their own positions, and a duplicate key, which
// yaml-cpp keeps while iterating but hides from lookup, is caught while
// copying.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "uavgeo/core/text.hpp"
#include "uavgeo/config/config_yaml.hpp"

namespace uavgeo::config_yaml {

inline constexpr std::string_view kOverrideSource = "--set";

struct Location {
  std::string source;
  int line = 0;
  int column = 0;
  std::string override_text;  // the `--set` argument the node came from; empty for the file
};

struct Entry;

struct Node {
  enum class Kind { null, scalar, sequence, mapping };
  Kind kind = Kind::null;
  std::string text{};  // scalar
  std::string tag{};   // yaml-cpp's: "?" plain, "!" quoted, else an explicit tag
  std::vector<Node> items{};
  // Document order; a duplicate key is reported, not kept. No `{}` here:
  // clang 14 would instantiate ~vector<Entry> while Entry is incomplete.
  std::vector<Entry> entries;
  Location where{};

  Node* value_of(std::string_view key);
  const Node* value_of(std::string_view key) const;
};

struct Entry {
  std::string key;
  Location key_where;
  Node value;
};

std::string child_key(std::string_view parent, std::string_view key);
std::string item_key(std::string_view parent, std::size_t index);

// A byte 0x00 to 0x1f or 0x7f.
bool is_control(char c);
// `text` with each control byte written as \xNN, so that a diagnostic never
// puts one raw on a terminal.
std::string escaped(std::string_view text);

// What a node is, for "expected X, got Y" messages.
std::string describe(const Node& node);

using text::join;
using text::shortest;
// Six significant digits, for values quoted back in warnings.
inline std::string brief(double value) { return text::significant(value, 6); }

class Diagnostics {
 public:
  void error(const Location& at, std::string key, std::string message) {
    add(errors_, Severity::error, at, std::move(key), std::move(message));
  }
  void warning(const Location& at, std::string key, std::string message) {
    add(warnings_, Severity::warning, at, std::move(key), std::move(message));
  }

  bool empty() const { return errors_.empty(); }

  // Each list with the file's diagnostics in reading order, then the
  // overrides' in the order given.
  ConfigLoadResult take_sorted(std::optional<MissionConfig> config) &&;

 private:
  static void add(std::vector<ConfigDiagnostic>& to, Severity severity, const Location& at, std::string key,
                  std::string message);
  static void sort(std::vector<ConfigDiagnostic>& diagnostics);

  std::vector<ConfigDiagnostic> errors_;
  std::vector<ConfigDiagnostic> warnings_;
};

// A piece of YAML text: a whole file, or the value part of one override.
struct TextOrigin {
  std::string source;
  std::string override_text;
  int column_offset = 0;  // characters before the text on its first line
};

// nullopt after a YAML syntax error, which ends reading: yaml-cpp cannot go on.
std::optional<Node> parse_document(const std::string& text, const TextOrigin& origin, const Location& start,
                                   Diagnostics& diagnostics);

// Why the YAML file at `path` (a config or a study) cannot be read, or empty
// with its text in `text`. "-" is standard input; a pipe is read like a
// file. A directory, a device, or more than kMaxConfigBytes is refused
// before yaml-cpp sees any of it.
std::string read_config_file(const std::string& path, std::string& text);

}  // namespace uavgeo::config_yaml
