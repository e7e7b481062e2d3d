// Issue #11: every number, list and string of the schema has an admissible
// range (config_limits()), checked with its file, line, column and key;
// legal but suspicious values warn; geometries that nothing can localize from
// are refused; and a config file is capped in size before it is parsed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "config/config_test_support.hpp"
#include "uavgeo/core/config.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/core/mission.hpp"

namespace uavgeo {
namespace {

// ---------------------------------------------------------------------------
// Every admissible range, probed just inside and just outside each bound.

// A config that sets every number of the schema, each written as `<key>`
// where its value goes; keys are concrete paths, `[0]` for a list index.
// Its values are set so that moving any one to a bound breaks no other rule
// that is reported under the same key.
constexpr std::string_view kEveryNumber =
    "uavs:\n"
    "  - {position: [<uavs[0].position[0]>, <uavs[0].position[1]>], sensors: [aoa, scan, tdoa, fdoa],\n"
    "     heading_deg: <uavs[0].heading_deg>}\n"
    "  - {position: [-3000, 2000], sensors: [aoa, scan, tdoa, fdoa]}\n"
    "emitters:\n"
    "  - {position: [<emitters[0].position[0]>, <emitters[0].position[1]>], waypoints: <emitters[0].waypoints>}\n"
    "emitter_scan: {period_s: <emitter_scan.period_s>}\n"
    "emitter_carrier_hz: <emitter_carrier_hz>\n"
    "sensors:\n"
    "  aoa: {sigma_deg: <sensors.aoa.sigma_deg>, reference_range: <sensors.aoa.reference_range>,\n"
    "        range_exponent: <sensors.aoa.range_exponent>}\n"
    "  scan: {sigma_s: <sensors.scan.sigma_s>, reference_range: <sensors.scan.reference_range>,\n"
    "         range_exponent: <sensors.scan.range_exponent>}\n"
    "  tdoa: {sigma_s: <sensors.tdoa.sigma_s>, reference_range: <sensors.tdoa.reference_range>,\n"
    "         range_exponent: <sensors.tdoa.range_exponent>}\n"
    "  fdoa: {sigma_hz: <sensors.fdoa.sigma_hz>, reference_range: <sensors.fdoa.reference_range>,\n"
    "         range_exponent: <sensors.fdoa.range_exponent>}\n"
    "measurements_per_waypoint: <measurements_per_waypoint>\n"
    "platform: {speed: <platform.speed>, update_interval: <platform.update_interval>,\n"
    "           max_turn_deg: <platform.max_turn_deg>}\n"
    "planner: {beta_max: <planner.beta_max>, beta_ramp_waypoints: <planner.beta_ramp_waypoints>,\n"
    "          min_range: <planner.min_range>, min_separation: <planner.min_separation>}\n"
    "threats: [{position: [<threats[0].position[0]>, <threats[0].position[1]>], kappa: <threats[0].kappa>}]\n"
    "estimator:\n"
    "  search_region: [<estimator.search_region[0]>, <estimator.search_region[1]>,\n"
    "                  <estimator.search_region[2]>, <estimator.search_region[3]>]\n";

// The value each placeholder holds when it is not the one probed.
const std::map<std::string, std::string>& base_values() {
  static const std::map<std::string, std::string> kValues{
      {"uavs[0].position[0]", "2000"},
      {"uavs[0].position[1]", "3000"},
      {"uavs[0].heading_deg", "30"},
      {"emitters[0].position[0]", "40000"},
      {"emitters[0].position[1]", "-30000"},
      {"emitters[0].waypoints", "5"},
      {"emitter_scan.period_s", "2"},
      {"emitter_carrier_hz", "1000000000"},
      {"sensors.aoa.sigma_deg", "2"},
      {"sensors.aoa.reference_range", "50000"},
      {"sensors.aoa.range_exponent", "1"},
      {"sensors.scan.sigma_s", "0.01"},
      {"sensors.scan.reference_range", "50000"},
      {"sensors.scan.range_exponent", "1"},
      {"sensors.tdoa.sigma_s", "2e-8"},
      {"sensors.tdoa.reference_range", "50000"},
      {"sensors.tdoa.range_exponent", "1"},
      {"sensors.fdoa.sigma_hz", "1"},
      {"sensors.fdoa.reference_range", "50000"},
      {"sensors.fdoa.range_exponent", "1"},
      {"measurements_per_waypoint", "1"},
      {"platform.speed", "30"},
      {"platform.update_interval", "30"},
      {"platform.max_turn_deg", "20"},
      {"planner.beta_max", "5"},
      {"planner.beta_ramp_waypoints", "5"},
      {"planner.min_range", "500"},
      {"planner.min_separation", "1000"},
      {"threats[0].position[0]", "-20000"},
      {"threats[0].position[1]", "20000"},
      {"threats[0].kappa", "1000"},
      {"estimator.search_region[0]", "-200000"},
      {"estimator.search_region[1]", "200000"},
      {"estimator.search_region[2]", "-200000"},
      {"estimator.search_region[3]", "200000"},
  };
  return kValues;
}

struct Placed {
  std::string yaml;
  int line = 0;
  int column = 0;
};

// kEveryNumber with `key` set to `value` and every other key to its base
// value, and the line and column where `value` stands.
Placed place(const std::string& key, const std::string& value) {
  Placed placed{std::string(kEveryNumber)};
  for (const auto& [other, base] : base_values()) {
    if (other == key) continue;
    const std::string marker = "<" + other + ">";
    placed.yaml.replace(placed.yaml.find(marker), marker.size(), base);
  }
  const std::string marker = "<" + key + ">";
  const std::size_t at = placed.yaml.find(marker);
  placed.line = 1 + static_cast<int>(std::count(placed.yaml.begin(), placed.yaml.begin() + at, '\n'));
  placed.column = static_cast<int>(at - placed.yaml.rfind('\n', at));
  placed.yaml.replace(at, marker.size(), value);
  return placed;
}

// "uavs[0].position[1]" for the row "uavs[].position[]".
std::string concrete(std::string_view pattern) {
  std::string out;
  for (const char c : pattern) {
    out += c;
    if (c == '[') out += '0';
  }
  return out;
}

std::string text_of(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::vector<const ConfigLimit*> limits_of(std::initializer_list<ConfigLimit::Kind> kinds) {
  std::vector<const ConfigLimit*> rows;
  for (const ConfigLimit& limit : config_limits()) {
    if (std::ranges::find(kinds, limit.kind) != kinds.end()) rows.push_back(&limit);
  }
  return rows;
}

std::vector<std::string> probed_keys() {
  std::vector<std::string> keys;
  for (const auto& [key, value] : base_values()) keys.push_back(key);
  return keys;
}

std::string test_name(std::string_view key) {
  std::string name;
  for (const char c : key) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name;
}

class NumericLimit : public ::testing::TestWithParam<std::string> {
 protected:
  const ConfigLimit& limit() const { return config_limit(key()); }
  const std::string& key() const { return GetParam(); }

  // Accepted or refused for the key itself; other keys' rules may still
  // object to a bound (a search region edge at the far end of the box).
  void expect_admitted(const std::string& value) const {
    const ConfigLoadResult result = parse(place(key(), value).yaml);
    for (const ConfigDiagnostic& d : result.errors) EXPECT_NE(d.key, key()) << value << ": " << d.format();
  }
  void expect_refused(const std::string& value, std::string_view fragment) const {
    const Placed placed = place(key(), value);
    const ConfigLoadResult result = parse(placed.yaml);
    EXPECT_TRUE(has_single_error(result, "test.yaml", placed.line, placed.column, key(), fragment))
        << "value " << value << " in\n"
        << placed.yaml;
  }
  std::string range_message(const std::string& value) const {
    const std::string unit = limit().unit.empty() ? "" : " " + std::string(limit().unit);
    return "must be within " + limit().range_text() + unit + ", got " + value + " (" + std::string(limit().why) + ")";
  }
};

TEST_P(NumericLimit, BoundsAreAdmittedAndTheNumbersBeyondThemRefused) {
  const bool whole = limit().kind == ConfigLimit::Kind::whole;
  const auto below = [&](double bound) { return whole ? bound - 1 : std::nextafter(bound, -HUGE_VAL); };
  const auto above = [&](double bound) { return whole ? bound + 1 : std::nextafter(bound, HUGE_VAL); };
  for (const double bound : {limit().min, limit().max}) expect_admitted(text_of(bound));
  expect_refused(text_of(below(limit().min)), range_message(text_of(below(limit().min))));
  expect_refused(text_of(above(limit().max)), range_message(text_of(above(limit().max))));
  if (whole) {
    expect_refused("1.5", "expected a whole number, got 1.5");
  } else {
    expect_admitted(text_of(above(limit().min)));
    expect_admitted(text_of(below(limit().max)));
  }
}

// The schema's guard for the writer (SPEC §9): every number the reader takes,
// at either end of its range, is written by to_yaml and read back the same,
// so a key the writer forgets fails here, through its limits row, before it
// can break a resume. A bound another rule refuses (a region edge beyond the
// box, say) is skipped, but some value of every key must get through.
TEST_P(NumericLimit, EveryValueTheReaderTakesTheWriterWritesBack) {
  const bool whole = limit().kind == ConfigLimit::Kind::whole;
  const auto inside = [&](double bound, double toward) {
    return whole ? bound + (toward > bound ? 1 : -1) : std::nextafter(bound, toward);
  };
  int accepted = 0;
  for (const double value : {limit().min, limit().max, inside(limit().min, limit().max),
                             inside(limit().max, limit().min)}) {
    const ConfigLoadResult result = parse(place(key(), text_of(value)).yaml);
    if (!result.ok()) continue;
    ++accepted;
    const std::string yaml = to_yaml(*result.config);
    const ConfigLoadResult again = parse_mission_config(yaml, "to_yaml");
    ASSERT_TRUE(again.ok()) << yaml;
    EXPECT_TRUE(*again.config == *result.config) << key() << " = " << text_of(value) << " written as\n" << yaml;
  }
  EXPECT_GT(accepted, 0) << "no value of " << key() << " is accepted with the other keys at their base values";
}

TEST_P(NumericLimit, NanInfinitiesAndOverflowAreRefused) {
  for (const std::string value : {".nan", ".inf", "-.inf", "1e309", "-1e309"}) {
    expect_refused(value, "expected a finite number within the range of a double, got " + value);
  }
}

TEST_P(NumericLimit, DenormalsAndHugeNumbersFollowTheRange) {
  for (const double value :
       {std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min(), 1e-310, 1e308, -1e308}) {
    const std::string text = text_of(value);
    if (limit().kind == ConfigLimit::Kind::whole && value != std::trunc(value)) {
      expect_refused(text, "expected a whole number, got " + text);
    } else if (limit().admits(value)) {
      expect_admitted(text);
    } else {
      expect_refused(text, range_message(text));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Schema, NumericLimit, ::testing::ValuesIn(probed_keys()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return test_name(info.param); });

// The probe config sets exactly the numbers the table bounds, so a row
// without a probe, or a number read without a row, fails here.
TEST(ConfigLimits, EveryNumericRowIsProbedAndEveryProbeHasARow) {
  std::set<std::string> rows;
  for (const ConfigLimit* limit : limits_of({ConfigLimit::Kind::real, ConfigLimit::Kind::whole})) {
    rows.insert(std::string(limit->key));
  }
  std::set<std::string> probed;
  for (const std::string& key : probed_keys()) probed.insert(key_pattern(key));
  EXPECT_EQ(rows, probed);
}

// config_limit() throws for a key without a row, so parsing a config that
// gives every key proves that every key the reader reads has one.
TEST(ConfigLimits, EveryKeyTheReaderReadsHasARow) {
  std::string yaml(kEveryNumber);
  for (const auto& [key, value] : base_values()) {
    const std::string marker = "<" + key + ">";
    yaml.replace(yaml.find(marker), marker.size(), value);
  }
  yaml += "name: every-key\n";
  ConfigLoadResult result;
  ASSERT_NO_THROW(result = parse(yaml));
  ASSERT_TRUE(result.ok()) << all_errors(result);
  EXPECT_TRUE(result.warnings.empty()) << all_warnings(result);
  // to_yaml writes every key the schema has, including any added later.
  EXPECT_NO_THROW(result = parse(to_yaml(*result.config)));
  EXPECT_THROW(config_limit("planner.no_such_key"), std::logic_error);
}

TEST(ConfigLimits, RowsAreWellFormed) {
  std::set<std::string_view> keys;
  for (const ConfigLimit& limit : config_limits()) {
    SCOPED_TRACE(std::string(limit.key));
    EXPECT_TRUE(keys.insert(limit.key).second) << "duplicate row";
    EXPECT_LE(limit.min, limit.max);
    EXPECT_FALSE(limit.why.empty());
    // Positive lower bounds stay clear of the denormals.
    EXPECT_TRUE(limit.min <= 0 || limit.min >= 1e-300);
    if (limit.kind != ConfigLimit::Kind::real) {
      EXPECT_EQ(limit.min, std::trunc(limit.min));
      EXPECT_EQ(limit.max, std::trunc(limit.max));
      EXPECT_LE(limit.max, std::numeric_limits<int>::max());
    }
    EXPECT_EQ(&config_limit(concrete(limit.key)), &limit);
  }
}

TEST(ConfigLimits, KeyPatternReplacesEveryIndex) {
  EXPECT_EQ(key_pattern("uavs[12].position[0]"), "uavs[].position[]");
  EXPECT_EQ(key_pattern("planner.beta_max"), "planner.beta_max");
}

// docs/config.md documents each row as "| `key` | unit | range |".
TEST(ConfigLimits, DocsListEveryRowWithItsRange) {
  const std::string docs = read_text(fs::path(UAVGEO_CONFIGS_DIR) / ".." / "docs" / "config.md");
  ASSERT_FALSE(docs.empty());
  for (const ConfigLimit& limit : config_limits()) {
    const std::string row =
        "| `" + std::string(limit.key) + "` | " + std::string(limit.unit) + " | " + limit.range_text() + " |";
    EXPECT_NE(docs.find(row), std::string::npos) << "docs/config.md lacks the row\n" << row;
  }
}

// docs/config.md holds the key tables config_reference_markdown() writes
// from the loader's rows, each between its markers; with UAVGEO_UPDATE_DOCS
// set, this rewrites them instead (docs/config.md says how).
TEST(ConfigReference, DocsHoldTheTablesGeneratedFromTheKeyRows) {
  const fs::path path = fs::path(UAVGEO_CONFIGS_DIR) / ".." / "docs" / "config.md";
  std::string docs = read_text(path);
  ASSERT_FALSE(docs.empty());
  const bool update = std::getenv("UAVGEO_UPDATE_DOCS") != nullptr;
  const std::string end_marker = "<!-- end generated -->";
  for (const auto& [table, name] : {std::pair{ConfigReference::limits, "config limits"},
                                    std::pair{ConfigReference::choices, "config choices"}}) {
    const std::string begin_marker = "<!-- generated: " + std::string(name) + " -->\n";
    const std::size_t begin = docs.find(begin_marker);
    ASSERT_NE(begin, std::string::npos) << "docs/config.md lacks " << begin_marker;
    const std::size_t from = begin + begin_marker.size();
    const std::size_t end = docs.find(end_marker, from);
    ASSERT_NE(end, std::string::npos) << "docs/config.md does not close " << begin_marker;
    const std::string generated = config_reference_markdown(table);
    if (update) {
      docs.replace(from, end - from, generated);
    } else {
      EXPECT_EQ(docs.substr(from, end - from), generated)
          << "docs/config.md's " << name << " differ from the key rows; regenerate them with\n"
          << "UAVGEO_UPDATE_DOCS=1 build/release/tests/test_config --gtest_filter='ConfigReference.*'";
    }
  }
  if (update) std::ofstream(path, std::ios::binary) << docs;
}

// Each table has a line per row: every limit, and every key that takes a name.
TEST(ConfigReference, TablesListEveryKey) {
  const std::string limits = config_reference_markdown(ConfigReference::limits);
  for (const ConfigLimit& limit : config_limits()) {
    EXPECT_NE(limits.find("| `" + std::string(limit.key) + "` | " + std::string(limit.unit) + " | " +
                          limit.range_text() + " |"),
              std::string::npos)
        << limit.key;
  }
  const std::string choices = config_reference_markdown(ConfigReference::choices);
  for (const std::string_view line : {"| `uavs[].sensors[]` | `aoa`, `scan`, `tdoa`, `fdoa` | required |",
                                      "| `planner.fim` | `instantaneous`, `cumulative` | `instantaneous` |",
                                      "| `estimator.mode` | `exact`, `incremental` | `exact` |"}) {
    EXPECT_NE(choices.find(line), std::string::npos) << line << " not in\n" << choices;
  }
}

// ---------------------------------------------------------------------------
// Lists and the name.

std::string repeated(std::string_view item, std::size_t count) {
  std::string out = "[";
  for (std::size_t i = 0; i < count; ++i) out += (i == 0 ? "" : ", ") + std::string(item);
  return out + "]";
}

// UAVs on a line, so that no two share a start.
std::string uav_list(std::size_t count) {
  std::string out = "uavs: [";
  for (std::size_t i = 0; i < count; ++i) {
    out += (i == 0 ? "" : ", ") + std::string("{position: [") + std::to_string(1000 * i) + ", 0], sensors: [aoa]}";
  }
  return out + "]\n";
}

TEST(ConfigLimits, UavCountIsCapped) {
  const double max = config_limit("uavs").max;
  const std::string emitter = "emitters: [{position: [5000, 5000], waypoints: 2}]\n";
  EXPECT_TRUE(parse(uav_list(static_cast<std::size_t>(max)) + emitter).ok());
  EXPECT_TRUE(has_single_error(parse(uav_list(static_cast<std::size_t>(max) + 1) + emitter), "test.yaml", 1, 7, "uavs",
                               "has 1001 items, more than the 1000 UAVs a config may list"));
}

TEST(ConfigLimits, EmitterAndThreatCountsAreCapped) {
  const auto count = [](std::string_view key) { return static_cast<std::size_t>(config_limit(key).max); };
  const std::string emitter = "{position: [5000, 5000], waypoints: 1}";
  EXPECT_TRUE(parse(std::string(kUavs) + "emitters: " + repeated(emitter, count("emitters")) + "\n").ok());
  EXPECT_TRUE(
      has_single_error(parse(std::string(kUavs) + "emitters: " + repeated(emitter, count("emitters") + 1) + "\n"),
                       "test.yaml", 4, 11, "emitters", "more than the 1000 emitters"));
  const std::string threat = "{position: [-9000, 9000]}";
  EXPECT_TRUE(parse(kMinimal + "threats: " + repeated(threat, count("threats")) + "\n").ok());
  EXPECT_TRUE(has_single_error(parse(kMinimal + "threats: " + repeated(threat, count("threats") + 1) + "\n"),
                               "test.yaml", 6, 10, "threats", "more than the 1000 threats"));
}

TEST(ConfigLimits, NameLengthIsCapped) {
  const auto max = static_cast<std::size_t>(config_limit("name").max);
  EXPECT_EQ(parse_ok(kMinimal + "name: " + std::string(max, 'n') + "\n").name.size(), max);
  EXPECT_TRUE(has_single_error(parse(kMinimal + "name: " + std::string(70000, 'n') + "\n"), "test.yaml", 6, 7, "name",
                               "is 70000 bytes long, more than the 256 bytes allowed"));
  // From the command line the message quotes the override, but not all 70 000 bytes of it.
  const ConfigLoadResult overridden =
      parse_mission_config(kMinimal, "test.yaml", {"name=" + std::string(70000, 'n')});
  ASSERT_EQ(overridden.errors.size(), 1u);
  EXPECT_LT(overridden.errors[0].format().size(), 400u) << overridden.errors[0].format();
  EXPECT_NE(overridden.errors[0].format().find("(from --set name=nnn"), std::string::npos);
}

// ---------------------------------------------------------------------------
// Rules across keys.

TEST(ConfigLimits, SearchRegionNeedsAWidthOfAMetre) {
  EXPECT_TRUE(parse(kMinimal + "estimator: {search_region: [0, 1, -1, 0]}\n").ok());
  EXPECT_TRUE(has_single_error(parse(kMinimal + "estimator: {search_region: [0, 0.5, 0, 10]}\n"), "test.yaml", 6, 28,
                               "estimator.search_region", "needs xmax >= xmin + 1 m, got 0 and 0.5"));
  EXPECT_TRUE(has_single_error(parse(kMinimal + "estimator: {search_region: [0, 10, 3, 3]}\n"), "test.yaml", 6, 28,
                               "estimator.search_region", "needs ymax >= ymin + 1 m, got 3 and 3"));
}

TEST(ConfigTrialRecord, BytesAreThoseOfTheTrialRecord) {
  MissionConfig config = parse_ok(kMinimal + "measurements_per_waypoint: 3\n");
  config.emitters.push_back(EmitterConfig{.position = Vec2(1, 2), .waypoints = 7});
  config.threats.push_back(ThreatConfig{.position = Vec2(3, 4), .kappa = 1000.0});
  TrialRecord record;
  record.resize({.epochs = config.total_epochs(),
                 .uavs = static_cast<std::int64_t>(config.uavs.size()),
                 .repeats = config.measurements_per_waypoint,
                 .slots = static_cast<std::int64_t>(config.sensor_kinds_present().size()),
                 .phases = static_cast<std::int64_t>(config.emitters.size()),
                 .threats = static_cast<std::int64_t>(config.threats.size())});
  const auto bytes = [](const auto& v) { return v.size() * sizeof(v[0]); };
  const std::uint64_t expected = bytes(record.uav_positions) + bytes(record.estimates) + bytes(record.crlb) +
                                 bytes(record.covariance) + bytes(record.measurements) + bytes(record.estimator_status) +
                                 bytes(record.estimator_iterations) + bytes(record.projected) +
                                 bytes(record.min_threat_clearance) + bytes(record.min_uav_separation) +
                                 bytes(record.waypoints_to_min_range) + bytes(record.final_gaps) +
                                 bytes(record.estimator_termination);
  EXPECT_EQ(config.trial_record_bytes(), expected);
}

TEST(ConfigTrialRecord, SaturatesInsteadOfOverflowing) {
  MissionConfig config = parse_ok(kMinimal);
  config.uavs.resize(1000);
  config.measurements_per_waypoint = std::numeric_limits<int>::max();
  config.emitters.assign(1000, EmitterConfig{.waypoints = std::numeric_limits<int>::max()});
  EXPECT_EQ(config.trial_record_bytes(), std::numeric_limits<std::uint64_t>::max());
}

TEST(ConfigTrialRecord, ARecordBeyondTheCapIsRefused) {
  // 10^6 epochs x 2 UAVs x 1000 repeats x 8 bytes (one AOA slot): 16 GB for one trial.
  const std::string emitters = "emitters:\n  - {position: [5000, 5000], waypoints: 1000000}\n";
  EXPECT_TRUE(has_single_error(parse(std::string(kUavs) + emitters + "measurements_per_waypoint: 1000\n"), "test.yaml",
                               5, 3, "emitters", "more than the 1073741824 (1 GiB) one trial may hold"));
  const MissionConfig within = parse_ok(std::string(kUavs) + emitters + "measurements_per_waypoint: 10\n");
  EXPECT_LE(within.trial_record_bytes(), kMaxTrialRecordBytes);
}

// ---------------------------------------------------------------------------
// Degenerate geometry: refused with the reason.

TEST(ConfigGeometry, UavsAllAtOnePointAreRefused) {
  const std::string emitters = "emitters: [{position: [5000, 5000]}]\n";
  EXPECT_TRUE(has_single_error(
      parse("uavs:\n  - {position: [10, 20], sensors: [aoa, scan]}\n  - {position: [10, 20], sensors: [aoa]}\n"
            "  - {position: [10.5, 20], sensors: [scan]}\n" +
            emitters),
      "test.yaml", 2, 3, "uavs", "all UAVs start within 1 m of one point"));
  // Also under a cumulative FIM: co-located UAVs move alike, so it never gains a second direction.
  EXPECT_FALSE(parse("uavs: [{position: [0, 0], sensors: [aoa]}, {position: [0, 0], sensors: [aoa]}]\n" + emitters +
                     "planner: {fim: cumulative}\n")
                   .ok());
  // A metre apart they are two UAVs, and the planner parts them.
  EXPECT_TRUE(
      parse("uavs: [{position: [0, 0], sensors: [aoa]}, {position: [1, 0], sensors: [aoa]}]\n" + emitters).ok());
}

TEST(ConfigGeometry, EmitterOnAUavStartIsRefused) {
  EXPECT_TRUE(has_single_error(parse(std::string(kUavs) + "emitters:\n  - {position: [1000, 0.5]}\n"), "test.yaml", 5,
                               16, "emitters[0].position", "lies within 1 m of uavs[1]'s start"));
  EXPECT_TRUE(has_single_error(parse(kMinimal, {"emitters[0].position=[0, 0]"}), "--set", 1, 22, "emitters[0].position",
                               "lies within 1 m of uavs[0]'s start"));
  // A later phase starts wherever the UAVs have flown to.
  EXPECT_TRUE(parse(kMinimal + "  - {position: [1000, 0]}\n").ok());
}

// ---------------------------------------------------------------------------
// Warnings: accepted, with the key named.

TEST(ConfigWarnings, SigmaDegBelowATenthOfADegreeLooksLikeRadians) {
  EXPECT_TRUE(has_single_warning(parse(kMinimal + "sensors: {aoa: {sigma_deg: 0.0436}}\n"), "test.yaml", 6, 28,
                                 "sensors.aoa.sigma_deg", "0.0436 rad would be 2.4981 deg"));
  EXPECT_TRUE(parse(kMinimal + "sensors: {aoa: {sigma_deg: 0.1}}\n").warnings.empty());
}

TEST(ConfigWarnings, KappaBelow100MetresLooksLikeKilometres) {
  const ConfigLoadResult result = parse(kMinimal + "threats: [{position: [-9000, 0], kappa: 5}]\n");
  EXPECT_TRUE(has_single_warning(result, "test.yaml", 6, 41, "threats[0].kappa", "5 km would be 5000 m"));
  EXPECT_TRUE(parse(kMinimal + "threats: [{position: [-9000, 0], kappa: 100}]\n").warnings.empty());
}

TEST(ConfigWarnings, ScanNoiseBeyondHalfAPeriodWraps) {
  EXPECT_TRUE(has_single_warning(parse(kMinimal + "sensors: {scan: {sigma_s: 1.5}}\n"), "test.yaml", 6, 27,
                                 "sensors.scan.sigma_s", "rad exceeds π"));
  EXPECT_TRUE(has_single_warning(parse(kMinimal + "emitter_scan: {period_s: 0.015}\n"), "test.yaml", 6, 26,
                                 "emitter_scan.period_s", "rad exceeds π"));
  EXPECT_TRUE(parse(kMinimal + "sensors: {scan: {sigma_s: 1}}\n").warnings.empty());  // σ·ω = π exactly
}

TEST(ConfigWarnings, UavStartingInsideMinRangeOfTheFirstEmitter) {
  // kMinimal's emitter is 5000·√2 from uavs[0] and 6403 m from uavs[1].
  const ConfigLoadResult result = parse(kMinimal + "planner: {min_range: 7000}\n");
  ASSERT_TRUE(result.ok()) << all_errors(result);
  ASSERT_EQ(result.warnings.size(), 1u) << all_warnings(result);
  EXPECT_EQ(result.warnings[0].format(),
            "test.yaml:3:16: warning: uavs[1].position: starts 6403.12 m from emitters[0], inside planner.min_range "
            "(7000 m, d_min of eq. 17): the first steps are spent leaving it");
  EXPECT_TRUE(parse(kMinimal + "planner: {min_range: 6400}\n").warnings.empty());
}

TEST(ConfigWarnings, EmitterOutsideTheSearchRegion) {
  EXPECT_TRUE(has_single_warning(parse(kMinimal + "estimator: {search_region: [-4000, 4000, -4000, 4000]}\n"),
                                 "test.yaml", 5, 16, "emitters[0].position",
                                 "lies outside the search region [-4000, 4000] x [-4000, 4000]: the estimator "
                                 "searches only inside it, so its solves for this emitter fail (no fixed point inside "
                                 "it, or the cost's minimum on its edge) or give an estimate by its edge; make "
                                 "estimator.search_region hold the emitter"));
  // The default region is 400 km about the UAVs' starts.
  EXPECT_TRUE(has_single_warning(parse(std::string(kUavs) + "emitters: [{position: [300000, 5000]}]\n"), "test.yaml", 4,
                                 23, "emitters[0].position", "the default 400 km box"));
}

TEST(ConfigWarnings, UavsOnOneLineThroughTheFirstEmitter) {
  EXPECT_TRUE(has_single_warning(parse(std::string(kUavs) + "emitters: [{position: [-5000, 0]}]\n"), "test.yaml", 2, 3,
                                 "uavs", "all UAVs start on one line through emitters[0]"));
  // On both sides of the emitter, too: the bearings differ by 180 degrees.
  EXPECT_FALSE(parse(std::string(kUavs) + "emitters: [{position: [500, 0]}]\n").warnings.empty());
}

TEST(ConfigWarnings, AreFormattedAsWarnings) {
  const ConfigLoadResult result = parse(kMinimal + "sensors: {aoa: {sigma_deg: 0.05}}\n");
  ASSERT_EQ(result.warnings.size(), 1u);
  EXPECT_EQ(result.warnings[0].format().rfind("test.yaml:6:28: warning: sensors.aoa.sigma_deg: 0.05 deg", 0), 0u)
      << result.warnings[0].format();
}

TEST(ConfigWarnings, FromAnOverrideNameIt) {
  const ConfigLoadResult result = parse(kMinimal, {"threats=[{position: [-9000, 0], kappa: 2}]"});
  ASSERT_EQ(result.warnings.size(), 1u) << all_warnings(result);
  EXPECT_EQ(result.warnings[0].source, "--set");
  EXPECT_TRUE(result.warnings[0].message.ends_with("(from --set threats=[{position: [-9000, 0], kappa: 2}])"));
}

TEST(ConfigWarnings, AreNotJudgedWhileThereAreErrors) {
  const ConfigLoadResult result = parse(kMinimal + "sensors: {aoa: {sigma_deg: 0.05}}\nplatform: {speed: 0}\n");
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(result.warnings.empty()) << all_warnings(result);
}

// ---------------------------------------------------------------------------
// The file itself: a size cap and regular files only, before parsing.

using ConfigFile = ScratchDirectory;

TEST_F(ConfigFile, AtTheSizeCapIsReadAndBeyondItRefused) {
  std::string at_cap = kMinimal + "# ";
  at_cap += std::string(kMaxConfigBytes - at_cap.size() - 1, 'x') + "\n";
  ASSERT_EQ(at_cap.size(), kMaxConfigBytes);
  EXPECT_TRUE(load_mission_config(write("at_cap.yaml", at_cap).string()).ok());
  const fs::path beyond = write("beyond.yaml", at_cap + "\n");
  EXPECT_TRUE(has_single_error(load_mission_config(beyond.string()), beyond.string(), 0, 0, "",
                               "holds more than 1048576 bytes (1 MiB)"));
  EXPECT_TRUE(has_single_error(parse(at_cap + "\n"), "test.yaml", 0, 0, "", "holds more than 1048576 bytes"));
}

TEST_F(ConfigFile, A60MegabyteFileIsRefusedAtOnce) {
  const fs::path big = dir_ / "big.yaml";
  {
    std::ofstream out(big, std::ios::binary);
    const std::string line = "  - {position: [1, 2], sensors: [aoa]}\n";
    out << "uavs:\n";
    for (std::size_t written = 0; written < 60u << 20; written += line.size()) out << line;
  }
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(has_single_error(load_mission_config(big.string()), big.string(), 0, 0, "", "holds more than"));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

TEST_F(ConfigFile, DevZeroIsRefusedWithoutBeingRead) {
  EXPECT_TRUE(has_single_error(load_mission_config("/dev/zero"), "/dev/zero", 0, 0, "", "is a device or socket"));
}

TEST_F(ConfigFile, AFifoIsReadLikeAFileUpToTheSameCap) {
  // The reader closes a pipe that holds more than the cap: the writer's
  // last write then fails with EPIPE instead of killing the test.
  std::signal(SIGPIPE, SIG_IGN);
  const fs::path fifo = dir_ / "config.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& text : {kMinimal, kMinimal + "# " + std::string(kMaxConfigBytes, 'x') + "\n"}) {
    std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });
    const ConfigLoadResult result = load_mission_config(fifo.string());
    writer.join();
    if (text.size() <= kMaxConfigBytes) {
      EXPECT_TRUE(result.ok()) << all_errors(result);
    } else {
      EXPECT_TRUE(has_single_error(result, fifo.string(), 0, 0, "", "holds more than 1048576 bytes (1 MiB)"));
    }
  }
}

TEST_F(ConfigFile, ADirectoryIsRefused) {
  EXPECT_TRUE(has_single_error(load_mission_config(dir_.string()), dir_.string(), 0, 0, "", "is a directory"));
}

// ---------------------------------------------------------------------------
// Text that YAML refuses, said in the config's terms (issue 24).

TEST(ConfigText, ATabInIndentationIsNamedAtTheTab) {
  // yaml-cpp calls these "illegal map value" (line 7) and "illegal block entry" (line 3).
  EXPECT_TRUE(has_single_error(parse(kMinimal + "planner:\n\tbeta_max: 5\n"), "test.yaml", 7, 1, "",
                               "tab character in indentation; YAML indents with spaces"));
  EXPECT_TRUE(has_single_error(parse("uavs:\n  - {position: [0, 0], sensors: [aoa]}\n \t- {position: [1000, 0]}\n"),
                               "test.yaml", 3, 2, "", "tab character in indentation"));
  // A tab between a key and its value is YAML's separation, not indentation.
  parse_ok(kMinimal + "planner:\n  beta_max:\t5\n");
}

TEST(ConfigText, ControlBytesAreRefusedWhereTheyAreAndShownEscaped) {
  const std::string nul = kMinimal + "name: a" + std::string(1, '\0') + "b\n";
  const ConfigLoadResult result = parse(nul);
  EXPECT_TRUE(has_single_error(result, "test.yaml", 6, 8, "", "control character \\x00"));
  const std::string bell = kMinimal + "name: \"a\x07\"\n";
  const ConfigLoadResult bell_result = parse(bell);
  EXPECT_TRUE(has_single_error(bell_result, "test.yaml", 6, 9, "", "control character \\x07"));
  // The message holds no raw control byte, whatever it quotes.
  for (const ConfigDiagnostic& d : {result.errors.at(0), bell_result.errors.at(0)}) {
    const std::string text = d.format();
    EXPECT_TRUE(std::ranges::none_of(text, [](char c) { return static_cast<unsigned char>(c) < 0x20; })) << text;
  }
}

TEST(ConfigText, NestingPastTheParsersLimitIsLocated) {
  // yaml-cpp throws DeepRecursion ("bad file", at 1:1) for this; the loader
  // says where the nesting went too deep.
  const std::string deep = kMinimal + "name: " + std::string(3000, '[') + "\n";
  EXPECT_TRUE(has_single_error(parse(deep), "test.yaml", 6, 71, "", "nested more than 64 levels deep"));
}

TEST(ConfigText, ASetValueWithAControlCharacterIsRefusedEscaped) {
  for (const std::string& value : {std::string("name=a\nb"), std::string("name=a\tb"), std::string("name=\x1b[31m")}) {
    const ConfigLoadResult result = parse(kMinimal, {value});
    ASSERT_EQ(result.errors.size(), 1u) << value;
    const ConfigDiagnostic& d = result.errors[0];
    EXPECT_EQ(d.source, "--set");
    EXPECT_EQ(d.column, static_cast<int>(value.find_first_of("\n\t\x1b")) + 1);
    EXPECT_NE(d.message.find("control character"), std::string::npos) << d.format();
    const std::string text = d.format();
    EXPECT_TRUE(std::ranges::none_of(text, [](char c) { return static_cast<unsigned char>(c) < 0x20; })) << text;
  }
}

TEST_F(ConfigFile, ASymlinkToAConfigIsRead) {
  const fs::path target = write("target.yaml", kMinimal);
  const fs::path link = dir_ / "link.yaml";
  fs::create_symlink(target, link);
  EXPECT_TRUE(load_mission_config(link.string()).ok());
}

// ---------------------------------------------------------------------------
// `uavgeo validate` prints warnings and still exits 0.

TEST_F(CommandTest, ValidatePrintsWarningsAndExitsZero) {
  const fs::path config = write("radians.yaml", kMinimal + "sensors: {aoa: {sigma_deg: 0.0436}}\n");
  const CommandResult result = run({"validate", config.string()});
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(result.out, config.string() + ": ok\n");
  EXPECT_EQ(result.err.rfind(config.string() + ":6:28: warning: sensors.aoa.sigma_deg: ", 0), 0u) << result.err;
}

TEST_F(CommandTest, ValidateRefusesADeviceWithStatusTwo) {
  const CommandResult result = run({"validate", "/dev/zero"});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.err, "/dev/zero: error: is a device or socket, not a config file: give a config file or a pipe\n");
}

}  // namespace
}  // namespace uavgeo
