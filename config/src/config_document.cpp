#include "config_document.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstddef>
#include <sstream>
#include <tuple>

namespace uavgeo {

std::string ConfigDiagnostic::format() const {
  std::string out = config_yaml::escaped(source);
  // Appended piece by piece: gcc 12 misreports `":" + std::string` (-Wrestrict).
  if (line > 0) out.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
  out += severity == Severity::warning ? ": warning: " : ": error: ";
  if (!key.empty()) out += config_yaml::escaped(key) + ": ";
  return out + config_yaml::escaped(message);
}

}  // namespace uavgeo

namespace uavgeo::config_yaml {

Node* Node::value_of(std::string_view key) {
  const auto it = std::ranges::find(entries, key, &Entry::key);
  return it == entries.end() ? nullptr : &it->value;
}

const Node* Node::value_of(std::string_view key) const {
  const auto it = std::ranges::find(entries, key, &Entry::key);
  return it == entries.end() ? nullptr : &it->value;
}

std::string child_key(std::string_view parent, std::string_view key) {
  return parent.empty() ? std::string(key) : std::string(parent) + "." + std::string(key);
}

std::string item_key(std::string_view parent, std::size_t index) {
  return std::string(parent) + "[" + std::to_string(index) + "]";
}

bool is_control(char c) {
  const auto byte = static_cast<unsigned char>(c);
  return byte < 0x20 || byte == 0x7f;
}

std::string escaped(std::string_view text) {
  static constexpr std::string_view kHex = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (!is_control(c)) {
      out += c;
      continue;
    }
    const auto byte = static_cast<unsigned char>(c);
    out.append("\\x").append(1, kHex[byte >> 4]).append(1, kHex[byte & 0xf]);
  }
  return out;
}

std::string describe(const Node& node) {
  switch (node.kind) {
    case Node::Kind::null:
      return "nothing";
    case Node::Kind::sequence:
      return "a list";
    case Node::Kind::mapping:
      return "a mapping";
    case Node::Kind::scalar:
      break;
  }
  const std::string quoted = "\"" + node.text + "\"";
  return node.tag == "!" ? "the quoted string " + quoted : quoted;
}

ConfigLoadResult Diagnostics::take_sorted(std::optional<MissionConfig> config) && {
  sort(errors_);
  sort(warnings_);
  return ConfigLoadResult{std::move(config), std::move(errors_), std::move(warnings_)};
}

void Diagnostics::add(std::vector<ConfigDiagnostic>& to, Severity severity, const Location& at, std::string key,
                      std::string message) {
  // An override as long as a 70 000-character name would bury the message.
  constexpr std::size_t kQuotedOverride = 80;
  if (!at.override_text.empty()) {
    const bool cut = at.override_text.size() > kQuotedOverride;
    message += " (from --set " + at.override_text.substr(0, kQuotedOverride) + (cut ? "..." : "") + ")";
  }
  to.push_back({at.source, at.line, at.column, std::move(key), std::move(message), severity});
}

void Diagnostics::sort(std::vector<ConfigDiagnostic>& diagnostics) {
  const auto from_override = [](const ConfigDiagnostic& d) { return d.source == kOverrideSource; };
  // A study's diagnostics come from two files, its own and its base config:
  // each file's in reading order, the files in the order first met.
  std::vector<std::string> sources;  // copies: the sort moves the diagnostics
  for (const ConfigDiagnostic& d : diagnostics)
    if (std::ranges::find(sources, d.source) == sources.end()) sources.push_back(d.source);
  const auto rank = [&](const ConfigDiagnostic& d) { return std::ranges::find(sources, d.source) - sources.begin(); };
  std::ranges::stable_sort(diagnostics, [&](const ConfigDiagnostic& a, const ConfigDiagnostic& b) {
    if (from_override(a) != from_override(b)) return from_override(b);
    if (from_override(a)) return false;
    return std::tuple(rank(a), a.line, a.column) < std::tuple(rank(b), b.line, b.column);
  });
}

namespace {

// The deepest a config may nest (its own need a few levels), checked on the tree
// and where yaml-cpp's own, deeper recursion limit stops it.
constexpr int kMaxDepth = 64;

class TreeBuilder {
 public:
  TreeBuilder(const TextOrigin& origin, Diagnostics& diagnostics) : origin_(origin), diagnostics_(diagnostics) {}

  // yaml-cpp marks are 0-based, and -1 where it has no position.
  Location locate(const YAML::Mark& mark, const Location& fallback) const {
    if (mark.line < 0) return fallback;
    const int offset = mark.line == 0 ? origin_.column_offset : 0;
    return Location{origin_.source, mark.line + 1, mark.column + 1 + offset, origin_.override_text};
  }

  // `fallback` locates nulls: yaml-cpp marks an empty value at the token after it.
  Node build(const YAML::Node& yaml, const std::string& path, const Location& fallback) {
    Node node;
    node.tag = yaml.Tag();
    if (yaml.IsNull() || !yaml.IsDefined()) {
      node.where = fallback;
      return node;
    }
    node.where = locate(yaml.Mark(), fallback);
    if (!within_bounds(node.where, path)) return Node{.entries = {}, .where = node.where};
    if (yaml.IsScalar()) {
      node.kind = Node::Kind::scalar;
      node.text = yaml.Scalar();
    } else if (yaml.IsSequence()) {
      node.kind = Node::Kind::sequence;
      ++depth_;
      for (const YAML::Node& item : yaml)
        node.items.push_back(build(item, item_key(path, node.items.size()), node.where));
      --depth_;
    } else {
      node.kind = Node::Kind::mapping;
      ++depth_;
      for (const auto& pair : yaml) add_entry(node, pair.first, pair.second, path);
      --depth_;
    }
    return node;
  }

 private:
  // yaml-cpp resolves an alias to its anchor's node, so an alias inside its
  // own anchor ("a: &x [*x]") is a cycle, and aliases of aliases multiply a
  // short text exponentially. No config comes near these bounds; reported once.
  static constexpr std::size_t kMaxNodes = 100000;
  bool within_bounds(const Location& where, const std::string& path) {
    if (depth_ < kMaxDepth && ++nodes_ <= kMaxNodes) return true;
    if (!out_of_bounds_) {
      diagnostics_.error(where, path,
                         "nested more than " + std::to_string(kMaxDepth) + " levels deep or more than " +
                             std::to_string(kMaxNodes) + " values (a recursive or repeated alias?)");
    }
    out_of_bounds_ = true;
    return false;
  }

  void add_entry(Node& mapping, const YAML::Node& key, const YAML::Node& value, const std::string& path) {
    const Location key_where = locate(key.Mark(), mapping.where);
    if (!key.IsScalar()) {
      diagnostics_.error(key_where, path, "a key must be a plain name, got a list or mapping as a key");
      return;
    }
    const std::string key_path = child_key(path, key.Scalar());
    if (const auto first = std::ranges::find(mapping.entries, key.Scalar(), &Entry::key);
        first != mapping.entries.end()) {
      diagnostics_.error(key_where, key_path,
                         "duplicate key (first given at line " + std::to_string(first->key_where.line) + ", column " +
                             std::to_string(first->key_where.column) + ")");
      return;
    }
    mapping.entries.push_back(Entry{key.Scalar(), key_where, build(value, key_path, key_where)});
  }

  const TextOrigin& origin_;
  Diagnostics& diagnostics_;
  int depth_ = 0;
  std::size_t nodes_ = 0;
  bool out_of_bounds_ = false;
};

// Where the root node of the second YAML document in `text` is, if there is
// one. Not YAML::LoadAll: on some malformed text (a leading ",") yaml-cpp
// 0.7 reports empty documents forever without consuming input, and LoadAll
// collects them until memory runs out (fixed upstream in jbeder/yaml-cpp#1319).
// Two documents are all the check needs.
std::optional<YAML::Mark> second_document(const std::string& text) {
  class SecondRoot final : public YAML::EventHandler {
   public:
    std::optional<YAML::Mark> mark;
    void OnDocumentStart(const YAML::Mark&) override { ++documents_; }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark& at, YAML::anchor_t) override { node(at); }
    void OnAlias(const YAML::Mark& at, YAML::anchor_t) override { node(at); }
    void OnScalar(const YAML::Mark& at, const std::string&, YAML::anchor_t, const std::string&) override {
      node(at);
    }
    void OnSequenceStart(const YAML::Mark& at, const std::string&, YAML::anchor_t,
                         YAML::EmitterStyle::value) override {
      node(at);
    }
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark& at, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
      node(at);
    }
    void OnMapEnd() override {}

   private:
    void node(const YAML::Mark& at) {
      if (documents_ == 2 && !mark) mark = at;
    }
    int documents_ = 0;
  };
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  SecondRoot handler;
  for (int document = 0; document < 2 && parser.HandleNextDocument(handler); ++document) {
  }
  return handler.mark;
}

// yaml-cpp's 0-based position of text[offset].
YAML::Mark mark_at(const std::string& text, std::size_t offset) {
  const std::string_view before = std::string_view(text).substr(0, offset);
  const std::size_t last_break = before.rfind('\n');
  YAML::Mark mark;
  mark.pos = static_cast<int>(offset);
  mark.line = static_cast<int>(std::ranges::count(before, '\n'));
  mark.column = static_cast<int>(offset - (last_break == std::string_view::npos ? 0 : last_break + 1));
  return mark;
}

// The first tab among the spaces that start a line, on the line of a syntax
// error or before it (`last_line` 0-based, -1 for none known).
std::optional<YAML::Mark> tab_in_indentation(const std::string& text, int last_line) {
  std::size_t line_start = 0;
  for (int line = 0; line_start <= text.size() && (last_line < 0 || line <= last_line); ++line) {
    const std::size_t content = text.find_first_not_of(" \t", line_start);
    const std::size_t tab = text.find('\t', line_start);
    if (tab != std::string::npos && tab < content && content < text.size() && text[content] != '\n' &&
        text[content] != '\r' && text[content] != '#') {
      return mark_at(text, tab);
    }
    const std::size_t end = text.find('\n', line_start);
    if (end == std::string::npos) break;
    line_start = end + 1;
  }
  return std::nullopt;
}

// Where flow brackets first nest more than kMaxDepth deep (outside quotes
// and comments), the way a text that yaml-cpp refuses as too deep usually
// is nested; nullopt when they do not.
std::optional<YAML::Mark> deeply_nested(const std::string& text) {
  int depth = 0;
  char quote = 0;
  bool comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (comment) {
      comment = c != '\n';
    } else if (quote != 0) {
      if (c == '\\' && quote == '"') ++i;
      else if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) return mark_at(text, i);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<Node> parse_document(const std::string& text, const TextOrigin& origin, const Location& start,
                                   Diagnostics& diagnostics) {
  TreeBuilder builder(origin, diagnostics);
  // yaml-cpp takes a NUL for the end of a line or reads on past it ("unknown
  // escape character"), and keeps other control bytes in values, which then
  // reach a terminal raw: YAML allows none of them (c-printable).
  const auto not_yaml = [](char c) { return is_control(c) && c != '\t' && c != '\n' && c != '\r'; };
  if (const auto at = std::ranges::find_if(text, not_yaml); at != text.end()) {
    diagnostics.error(builder.locate(mark_at(text, static_cast<std::size_t>(at - text.begin())), start), "",
                      "control character " + escaped(std::string_view(&*at, 1)) +
                          ": YAML text holds no control characters but tab and line breaks");
    return std::nullopt;
  }
  YAML::Node document;
  std::optional<YAML::Mark> second;
  try {
    document = YAML::Load(text);  // null for an empty text
    second = second_document(text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own message is "bad file", at the start of the text.
    const std::optional<YAML::Mark> deep = deeply_nested(text);
    diagnostics.error(builder.locate(deep.value_or(e.mark), start), "",
                      "nested more than " + std::to_string(deep ? kMaxDepth : e.depth()) +
                          " levels deep, past what the YAML parser reads; configs nest a few levels");
    return std::nullopt;
  } catch (const YAML::Exception& e) {
    // yaml-cpp says "illegal map value" or "illegal block entry" for most
    // tab-indented lines, which names neither the tab nor where it is.
    if (const std::optional<YAML::Mark> tab = tab_in_indentation(text, e.mark.line)) {
      diagnostics.error(builder.locate(*tab, start), "",
                        "tab character in indentation; YAML indents with spaces");
    } else {
      diagnostics.error(builder.locate(e.mark, start), "", "YAML syntax error: " + e.msg);
    }
    return std::nullopt;
  }
  if (second) {
    diagnostics.error(builder.locate(*second, start), "", "a config holds one YAML document; found a second one here");
  }
  return builder.build(document, "", start);
}

}  // namespace uavgeo::config_yaml
