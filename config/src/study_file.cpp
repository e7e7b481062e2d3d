#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "config_document.hpp"
#include "config_override.hpp"
#include "config_schema.hpp"
#include "uavgeo/config/study.hpp"

namespace uavgeo {

using config_yaml::Diagnostics;
using config_yaml::Entry;
using config_yaml::Location;
using config_yaml::Node;

bool StudyFactor::numeric() const {
  return std::ranges::all_of(levels, [](const StudyLevel& level) { return level.value.has_value(); });
}

namespace {

// Names become columns of study.csv and parts of file names; a point's name
// joins them with '=' and ','.
constexpr std::size_t kMaxNameBytes = 64;
constexpr std::size_t kMaxFactors = 16;

// One override of a level: a key path and the value to put there, both as
// the study file wrote them.
struct LevelSetting {
  std::string key;
  Location key_where;
  Node value;
};

std::string file_stem_of(std::string_view point_name) {
  std::string stem(point_name);
  for (char& c : stem) {
    const bool kept = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      std::string_view("._=,+-").find(c) != std::string_view::npos;
    if (!kept) c = '_';
  }
  return stem;
}

class StudyReader {
 public:
  StudyReader(const std::string& path, std::int64_t max_trials, Diagnostics& diagnostics)
      : path_(path), max_trials_(max_trials), diagnostics_(diagnostics) {}

  // The study without its points, and each factor's levels' settings.
  std::optional<Study> read(const Node& root) {
    Study study;
    study.file = path_;
    study.name = std::filesystem::path(path_).stem().string();
    if (!expect_mapping(root, "", {"name", "base", "trials", "seed", "factors"})) return std::nullopt;
    bool ok = true;
    if (const Node* name = root.value_of("name")) ok &= read_name(*name, "name", study.name);
    if (const Node* base = root.value_of("base")) {
      std::string text;
      if (read_name(*base, "base", text, std::numeric_limits<std::size_t>::max())) {
        study.base = std::filesystem::path(path_).parent_path() / text;
      } else {
        ok = false;
      }
    } else {
      error(root.where, "base", "missing required key: the mission config the study varies");
      ok = false;
    }
    if (const Node* trials = root.value_of("trials")) {
      study.trials = whole_number<std::int64_t>(*trials, "trials", 1, max_trials_);
      ok &= study.trials.has_value();
    }
    if (const Node* seed = root.value_of("seed")) {
      study.seed = whole_number<std::uint64_t>(*seed, "seed", 0, std::numeric_limits<std::uint64_t>::max());
      ok &= study.seed.has_value();
    }
    if (const Node* factors = root.value_of("factors")) {
      ok &= read_factors(*factors, study.factors);
    } else {
      error(root.where, "factors", "missing required key: a list of factors, each a key with values or variants");
      ok = false;
    }
    if (!ok) return std::nullopt;
    return study;
  }

  // [factor][level]: the overrides that level applies.
  std::vector<std::vector<std::vector<LevelSetting>>> settings;

 private:
  void error(const Location& at, std::string key, std::string message) {
    diagnostics_.error(at, std::move(key), std::move(message));
  }

  bool expect_mapping(const Node& node, const std::string& key, const std::vector<std::string_view>& keys) {
    const std::string list = text::join(keys);
    if (node.kind != Node::Kind::mapping) {
      error(node.where, key, "expected a mapping with keys " + list + ", got " + config_yaml::describe(node));
      return false;
    }
    bool ok = true;
    for (const Entry& entry : node.entries) {
      if (std::ranges::find(keys, entry.key) == keys.end()) {
        error(entry.key_where, config_yaml::child_key(key, entry.key), "unknown key; expected one of " + list);
        ok = false;
      }
    }
    return ok;
  }

  bool read_name(const Node& node, const std::string& key, std::string& out,
                 std::size_t max_bytes = kMaxNameBytes) {
    if (node.kind != Node::Kind::scalar || node.text.empty()) {
      error(node.where, key, "expected a non-empty string, got " + config_yaml::describe(node));
      return false;
    }
    if (node.text.size() > max_bytes) {
      error(node.where, key,
            "is " + std::to_string(node.text.size()) + " bytes long, more than the " + std::to_string(max_bytes) +
                " allowed (names are columns of study.csv and parts of file names)");
      return false;
    }
    if (const auto at = config_yaml::first_non_character(node.text)) {
      error(node.where, key, "expected UTF-8 text, but byte " + std::to_string(*at) + " starts no Unicode character");
      return false;
    }
    out = node.text;
    return true;
  }

  // Exact, from the text: a seed of 2^64 - 1 is no double.
  template <typename Integer>
  std::optional<Integer> whole_number(const Node& node, const std::string& key, Integer minimum, Integer maximum) {
    Integer value{};
    const std::string_view text = node.text;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    const bool plain = node.kind == Node::Kind::scalar && node.tag == "?";
    if (!plain || text.empty() || ec != std::errc() || end != text.data() + text.size() || value < minimum ||
        value > maximum) {
      error(node.where, key,
            "expected a whole number from " + std::to_string(minimum) + " to " + std::to_string(maximum) + ", got " +
                config_yaml::describe(node));
      return std::nullopt;
    }
    return value;
  }

  bool read_factors(const Node& node, std::vector<StudyFactor>& factors) {
    if (node.kind != Node::Kind::sequence || node.items.empty() || node.items.size() > kMaxFactors) {
      error(node.where, "factors",
            "expected a list of 1 to " + std::to_string(kMaxFactors) + " factors, got " +
                (node.kind == Node::Kind::sequence ? "a list of " + std::to_string(node.items.size())
                                                   : config_yaml::describe(node)));
      return false;
    }
    bool ok = true;
    std::map<std::string, Location> set_by;  // key path -> the factor that sets it
    for (std::size_t f = 0; f < node.items.size(); ++f) {
      StudyFactor factor;
      std::vector<std::vector<LevelSetting>> levels;
      const Node& item = node.items[f];
      const std::string key = config_yaml::item_key("factors", f);
      if (item.kind == Node::Kind::mapping && item.value_of("variants") != nullptr) {
        ok &= read_variant_factor(item, key, factor, levels);
      } else if (item.kind == Node::Kind::mapping && item.value_of("key") != nullptr) {
        ok &= read_key_factor(item, key, factor, levels);
      } else {
        error(item.where, key,
              "expected a factor: {key: KEY.PATH, values: [...]} or {name: NAME, variants: [{name: ..., set: "
              "{KEY.PATH: VALUE, ...}}, ...]}, got " +
                  config_yaml::describe(item));
        ok = false;
        continue;
      }
      for (const StudyFactor& earlier : factors) {
        if (earlier.name == factor.name) {
          error(item.where, key, "a second factor named '" + factor.name + "': factor names must differ");
          ok = false;
        }
      }
      // Two factors setting one key would make the grid's points depend on
      // the order of the factors, not on their levels.
      std::set<std::string> keys;
      for (const auto& level : levels)
        for (const LevelSetting& setting : level) keys.insert(setting.key);
      for (const std::string& k : keys) {
        const auto [it, fresh] = set_by.emplace(k, item.where);
        if (!fresh) {
          error(item.where, key,
                "sets " + k + ", which the factor at line " + std::to_string(it->second.line) +
                    " sets too: a key belongs to one factor");
          ok = false;
        }
      }
      factors.push_back(std::move(factor));
      settings.push_back(std::move(levels));
    }
    return ok;
  }

  bool unique_level(const StudyFactor& factor, const std::string& name, const Location& at, const std::string& key) {
    if (std::ranges::find(factor.levels, name, &StudyLevel::name) == factor.levels.end()) return true;
    error(at, key, "a second level named '" + name + "' in factor " + factor.name);
    return false;
  }

  bool read_variant_factor(const Node& item, const std::string& key, StudyFactor& factor,
                           std::vector<std::vector<LevelSetting>>& levels) {
    bool ok = expect_mapping(item, key, {"name", "variants"});
    if (const Node* name = item.value_of("name")) {
      ok &= read_name(*name, config_yaml::child_key(key, "name"), factor.name);
    } else {
      error(item.where, config_yaml::child_key(key, "name"), "missing required key: a factor of variants needs a name");
      ok = false;
    }
    const Node& variants = *item.value_of("variants");
    const std::string variants_key = config_yaml::child_key(key, "variants");
    if (variants.kind != Node::Kind::sequence || variants.items.empty()) {
      error(variants.where, variants_key, "expected a non-empty list of variants, got " + config_yaml::describe(variants));
      return false;
    }
    for (std::size_t v = 0; v < variants.items.size(); ++v) {
      const Node& variant = variants.items[v];
      const std::string variant_key = config_yaml::item_key(variants_key, v);
      if (!expect_mapping(variant, variant_key, {"name", "set"})) {
        ok = false;
        continue;
      }
      StudyLevel level;
      const Node* name = variant.value_of("name");
      const Node* set = variant.value_of("set");
      if (name == nullptr || set == nullptr) {
        error(variant.where, variant_key, "a variant needs a name and a set: {name: NAME, set: {KEY.PATH: VALUE}}");
        ok = false;
        continue;
      }
      if (!read_name(*name, config_yaml::child_key(variant_key, "name"), level.name) ||
          !unique_level(factor, level.name, name->where, config_yaml::child_key(variant_key, "name"))) {
        ok = false;
        continue;
      }
      // `set: {}` is the base itself, a level to measure the others against.
      if (set->kind != Node::Kind::mapping) {
        error(set->where, config_yaml::child_key(variant_key, "set"),
              "expected a mapping of config key paths to values, such as {planner.beta_max: 20}, got " +
                  config_yaml::describe(*set));
        ok = false;
        continue;
      }
      std::vector<LevelSetting> level_settings;
      for (const Entry& entry : set->entries) level_settings.push_back({entry.key, entry.key_where, entry.value});
      factor.levels.push_back(std::move(level));
      levels.push_back(std::move(level_settings));
    }
    return ok && !factor.levels.empty();
  }

  bool read_key_factor(const Node& item, const std::string& key, StudyFactor& factor,
                       std::vector<std::vector<LevelSetting>>& levels) {
    bool ok = expect_mapping(item, key, {"key", "values", "name"});
    const Node& key_node = *item.value_of("key");
    ok &= read_name(key_node, config_yaml::child_key(key, "key"), factor.key, std::numeric_limits<std::size_t>::max());
    factor.name = factor.key;
    if (const Node* name = item.value_of("name")) ok &= read_name(*name, config_yaml::child_key(key, "name"), factor.name);
    const Node* values = item.value_of("values");
    const std::string values_key = config_yaml::child_key(key, "values");
    if (values == nullptr || values->kind != Node::Kind::sequence || values->items.empty()) {
      error(values == nullptr ? item.where : values->where, values_key,
            "expected a non-empty list of values, got " + (values == nullptr ? "nothing" : config_yaml::describe(*values)));
      return false;
    }
    for (std::size_t i = 0; i < values->items.size(); ++i) {
      const Node& value = values->items[i];
      const std::string value_key = config_yaml::item_key(values_key, i);
      if (value.kind != Node::Kind::scalar) {
        error(value.where, value_key,
              "expected a single value, got " + config_yaml::describe(value) +
                  ": a level that sets a list or several keys is a variant (name: ..., variants: [...])");
        ok = false;
        continue;
      }
      StudyLevel level{value.text, config_yaml::parse_number(value)};
      if (level.value && !std::isfinite(*level.value)) level.value.reset();
      if (!unique_level(factor, level.name, value.where, value_key)) {
        ok = false;
        continue;
      }
      factor.levels.push_back(std::move(level));
      levels.push_back({LevelSetting{factor.key, key_node.where, value}});
    }
    return ok && !factor.levels.empty();
  }

  const std::string& path_;
  std::int64_t max_trials_;
  Diagnostics& diagnostics_;
};

// Adds `from`'s diagnostics to `to`, each once: a bad value in one level is
// found again in every point that has that level.
void merge_unique(std::vector<ConfigDiagnostic>& to, const std::vector<ConfigDiagnostic>& from) {
  for (const ConfigDiagnostic& diagnostic : from) {
    const std::string text = diagnostic.format();
    if (std::ranges::none_of(to, [&](const ConfigDiagnostic& d) { return d.format() == text; }))
      to.push_back(diagnostic);
  }
}

// Why a point's files cannot be made, or empty: of the names it takes in
// DIR/points (NAME.h5, NAME.h5.lock, and NAME.h5.partial while it runs),
// the longest must fit a file name's NAME_MAX bytes.
std::string file_name_problem(const StudyPoint& point) {
  const std::string longest = point.file_stem + ".h5.partial";
  if (longest.size() <= NAME_MAX) return {};
  return "point " + point.name + " would be written as points/" + longest + ", a file name of " +
         std::to_string(longest.size()) + " bytes, more than the " + std::to_string(NAME_MAX) +
         " a file system allows: give its factors or levels shorter names";
}

// A point's diagnostic at a place in the base config that the base alone
// does not have (a whole-config check such as "one UAV has a tdoa sensor",
// failed by the values its levels set) is moved to the study file, to the
// first setting of the point's levels, naming the point and every setting.
void blame_levels(std::vector<ConfigDiagnostic>& diagnostics, const std::vector<ConfigDiagnostic>& base_alone,
                  const std::string& base, const StudyPoint& point,
                  const std::vector<std::vector<std::vector<LevelSetting>>>& settings) {
  std::vector<const LevelSetting*> applied;
  for (std::size_t f = 0; f < point.levels.size(); ++f)
    for (const LevelSetting& setting : settings[f][point.levels[f]]) applied.push_back(&setting);
  if (applied.empty()) return;  // the base itself: its own diagnostics stay where they are
  std::string where;
  for (const LevelSetting* setting : applied) {
    where += (where.empty() ? "" : ", ") + setting->key + " at line " + std::to_string(setting->key_where.line) +
             ":" + std::to_string(setting->key_where.column);
  }
  for (ConfigDiagnostic& diagnostic : diagnostics) {
    if (diagnostic.source != base) continue;
    const std::string text = diagnostic.format();
    if (std::ranges::any_of(base_alone, [&](const ConfigDiagnostic& d) { return d.format() == text; })) continue;
    const Location& at = applied.front()->key_where;
    diagnostic.message += " (the point's levels set " + where + "; the base " + base + " alone passes)";
    if (!diagnostic.key.empty()) diagnostic.message.insert(0, diagnostic.key + ": ");
    diagnostic.key = "point " + point.name;
    diagnostic.source = at.source;
    diagnostic.line = at.line;
    diagnostic.column = at.column;
  }
}

std::size_t grid_size(const std::vector<StudyFactor>& factors) {
  std::size_t size = 1;
  for (const StudyFactor& factor : factors) {
    if (size > kMaxStudyPoints) break;  // no overflow on the way
    size *= factor.levels.size();
  }
  return size;
}

}  // namespace

StudyLoadResult load_study(const std::string& path, std::int64_t max_trials) {
  std::string text;
  if (const std::string refusal = config_yaml::read_config_file(path, text); !refusal.empty()) {
    StudyLoadResult result;
    result.errors.push_back(ConfigDiagnostic{path, 0, 0, "", refusal});
    return result;
  }
  return parse_study(text, path, max_trials);
}

StudyLoadResult parse_study(std::string_view text, const std::string& path, std::int64_t max_trials) {
  StudyLoadResult result;
  const auto fail = [&](Diagnostics& diagnostics) {
    merge_unique(result.errors, std::move(diagnostics).take_sorted(std::nullopt).errors);
    return result;
  };
  Diagnostics diagnostics;
  if (text.size() > kMaxConfigBytes) {
    result.errors.push_back(ConfigDiagnostic{path, 0, 0, "", "holds more than " + std::to_string(kMaxConfigBytes) +
                                                                 " bytes (1 MiB), the most a study file may have"});
    return result;
  }
  const std::optional<Node> root = config_yaml::parse_document(
      std::string(text), config_yaml::TextOrigin{path, "", 0}, Location{path, 1, 1, ""}, diagnostics);
  if (!root) return fail(diagnostics);
  StudyReader reader(path, max_trials, diagnostics);
  std::optional<Study> study = reader.read(*root);
  // parse_document's errors too: a duplicate key or a second document.
  if (!study || !diagnostics.empty()) return fail(diagnostics);
  if (const std::size_t points = grid_size(study->factors); points > kMaxStudyPoints) {
    diagnostics.error(root->value_of("factors")->where, "factors",
                      "the grid has more than " + std::to_string(kMaxStudyPoints) +
                          " points; split the study, or give fewer levels");
    return fail(diagnostics);
  }

  const std::string base = study->base.string();
  std::string base_text;
  if (const std::string refusal = config_yaml::read_config_file(base, base_text); !refusal.empty()) {
    const Location at = root->value_of("base")->where;
    result.errors.push_back(ConfigDiagnostic{path, at.line, at.column, "base", base + ": " + refusal});
    return result;
  }
  const std::optional<Node> base_root = config_yaml::parse_document(
      base_text, config_yaml::TextOrigin{base, "", 0}, Location{base, 1, 1, ""}, diagnostics);
  if (!base_root || !diagnostics.empty()) return fail(diagnostics);
  // What the base alone is blamed for; anything else a point's config is
  // refused or warned for at a place in the base is its levels' doing.
  Diagnostics base_diagnostics;
  std::optional<MissionConfig> base_config = config_yaml::read_mission(*base_root, base_diagnostics);
  const ConfigLoadResult base_alone = std::move(base_diagnostics).take_sorted(std::move(base_config));

  std::vector<std::size_t> levels(study->factors.size(), 0);
  bool long_name_reported = false;
  for (std::size_t p = 0, points = grid_size(study->factors); p < points; ++p) {
    // Odometer order: the last factor varies fastest.
    std::size_t rest = p;
    for (std::size_t f = study->factors.size(); f-- > 0;) {
      levels[f] = rest % study->factors[f].levels.size();
      rest /= study->factors[f].levels.size();
    }
    Diagnostics point_diagnostics;
    Node tree = *base_root;
    StudyPoint point;
    point.levels = levels;
    for (std::size_t f = 0; f < study->factors.size(); ++f) {
      for (const LevelSetting& setting : reader.settings[f][levels[f]]) {
        config_yaml::apply_override(setting.key, setting.key_where, setting.value, tree, point_diagnostics);
      }
      point.name += (f == 0 ? "" : ",") + study->factors[f].name + "=" + study->factors[f].levels[levels[f]].name;
    }
    point.file_stem = file_stem_of(point.name);
    if (const std::string problem = file_name_problem(point); !problem.empty()) {
      // Once: every point of a grid of long names would say the same.
      if (!long_name_reported) {
        const Location at = root->value_of("factors")->where;
        result.errors.push_back(ConfigDiagnostic{path, at.line, at.column, "factors", problem});
      }
      long_name_reported = true;
      continue;
    }
    std::optional<MissionConfig> config = config_yaml::read_mission(tree, point_diagnostics);
    ConfigLoadResult checked = std::move(point_diagnostics).take_sorted(std::move(config));
    blame_levels(checked.errors, base_alone.errors, base, point, reader.settings);
    blame_levels(checked.warnings, base_alone.warnings, base, point, reader.settings);
    merge_unique(result.errors, checked.errors);
    merge_unique(result.warnings, checked.warnings);
    if (!checked.config) continue;
    point.config = std::move(*checked.config);
    for (const StudyPoint& earlier : study->points) {
      if (earlier.file_stem == point.file_stem) {
        result.errors.push_back(ConfigDiagnostic{path, 0, 0, "factors",
                                                 "points " + earlier.name + " and " + point.name +
                                                     " would share the file points/" + point.file_stem +
                                                     ".h5: rename a level"});
      }
    }
    study->points.push_back(std::move(point));
  }
  if (result.errors.empty()) result.study = std::move(study);
  return result;
}

}  // namespace uavgeo
