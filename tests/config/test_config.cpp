// Mission configuration: the YAML schema of SPEC §9, its diagnostics,
// `--set` overrides, the paper panels in configs/ (SPEC §12), and the
// `uavgeo validate` command end to end (SPEC §10).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <ostream>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "config/config_test_support.hpp"
#include "uavgeo/core/config.hpp"
#include "uavgeo/config/config_yaml.hpp"

namespace uavgeo {
namespace {

// ---------------------------------------------------------------------------
// The paper panels (SPEC §12) and the sensor mixes (SPEC §13).

constexpr SensorSet kAoa{SensorKind::aoa};
constexpr SensorSet kScan{SensorKind::scan};
constexpr SensorSet kHybrid{SensorKind::aoa, SensorKind::scan};

// SPEC §7: the paper scenario with every value the panels share.
MissionConfig paper_scenario(SensorSet sensors) {
  MissionConfig config;
  for (const Vec2& start : {Vec2(-45000, 25000), Vec2(-42000, 30000), Vec2(-44000, 33000)}) {
    config.uavs.push_back(UavConfig{.position = start, .sensors = sensors});
  }
  config.emitters = {EmitterConfig{.position = Vec2(0, 0), .waypoints = 250},
                     EmitterConfig{.position = Vec2(-10000, 50000), .waypoints = 250}};
  config.emitter_scan = EmitterScanConfig{.period_s = 2.0, .direction = BeamDirection::ccw};
  config.noise(SensorKind::aoa) =
      RangeNoiseConfig{.sigma_ref = deg_to_rad(2.5), .reference_range = 50000, .range_exponent = 1};
  config.noise(SensorKind::scan) = RangeNoiseConfig{.sigma_ref = 0.010, .reference_range = 50000, .range_exponent = 1};
  config.platform = PlatformConfig{.speed = 30, .update_interval = 30};
  config.planner.beta_ramp_waypoints = 150;
  config.planner.min_range = 5000;
  return config;
}

struct Panel {
  std::string file;
  std::string name;
  SensorSet sensors;
  double beta_max;
  double kappa;  // 0: no threats
  PlannerCriterion criterion = PlannerCriterion::d_optimal;
  PlannerKind kind = PlannerKind::gradient;
  double max_turn_deg = 180.0;
};

const std::vector<Panel>& panels() {
  static const std::vector<Panel> kPanels{
      {"fig4a", "fig4a-scan-beta0", kScan, 0, 0},          {"fig4b", "fig4b-scan-beta20", kScan, 20, 0},
      {"fig5a", "fig5a-scan-kappa1", kScan, 10, 1000},     {"fig5b", "fig5b-scan-kappa5", kScan, 10, 5000},
      {"fig6a", "fig6a-aoa-kappa1", kAoa, 10, 1000},       {"fig6b", "fig6b-aoa-kappa5", kAoa, 10, 5000},
      {"fig7a", "fig7a-hybrid-kappa1", kHybrid, 10, 1000}, {"fig7b", "fig7b-hybrid-kappa5", kHybrid, 10, 5000},
  };
  return kPanels;
}

// The paper's panel (a) of figures 5-7 with the other sensors on every UAV.
const std::vector<Panel>& mixes() {
  static const std::vector<Panel> kMixes{
      {"mix-tdoa", "mix-tdoa", {SensorKind::tdoa}, 10, 1000},
      {"mix-aoa-tdoa", "mix-aoa-tdoa", {SensorKind::aoa, SensorKind::tdoa}, 10, 1000},
      {"mix-aoa-fdoa", "mix-aoa-fdoa", {SensorKind::aoa, SensorKind::fdoa}, 10, 1000},
      {"mix-all-four", "mix-all-four", {SensorKind::aoa, SensorKind::scan, SensorKind::tdoa, SensorKind::fdoa}, 10,
       1000},
  };
  return kMixes;
}

// Panel 7(a) under the planners of SPEC §14.
const std::vector<Panel>& planner_variants() {
  static const std::vector<Panel> kVariants{
      {"fig7a-aoptimal", "fig7a-aoptimal", kHybrid, 10, 1000, PlannerCriterion::a_optimal},
      {"fig7a-turn15", "fig7a-turn15", kHybrid, 10, 1000, PlannerCriterion::d_optimal, PlannerKind::gradient, 15},
      {"fig7a-orbit", "fig7a-orbit", kHybrid, 10, 1000, PlannerCriterion::d_optimal, PlannerKind::orbit},
  };
  return kVariants;
}

MissionConfig expected_panel(const Panel& panel) {
  MissionConfig config = paper_scenario(panel.sensors);
  config.name = panel.name;
  config.planner.beta_max = panel.beta_max;
  config.planner.criterion = panel.criterion;
  config.planner.kind = panel.kind;
  config.platform.max_turn_deg = panel.max_turn_deg;
  if (panel.kappa > 0) {
    config.threats = {ThreatConfig{.position = Vec2(-19000, 18000), .kappa = panel.kappa},
                      ThreatConfig{.position = Vec2(-25000, 2000), .kappa = panel.kappa}};
  }
  return config;
}

fs::path panel_path(const Panel& panel) { return fs::path(UAVGEO_CONFIGS_DIR) / (panel.file + ".yaml"); }

TEST(ConfigFiles, ConfigsDirectoryHoldsExactlyThePanelsMixesAndPlannerVariantsAndAllLoad) {
  std::set<std::string> found;
  for (const fs::directory_entry& entry : fs::directory_iterator(UAVGEO_CONFIGS_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    found.insert(entry.path().stem().string());
    const ConfigLoadResult result = load_mission_config(entry.path().string());
    EXPECT_TRUE(result.ok()) << all_errors(result);
    EXPECT_TRUE(result.warnings.empty()) << all_warnings(result);
  }
  std::set<std::string> expected;
  for (const Panel& panel : panels()) expected.insert(panel.file);
  for (const Panel& mix : mixes()) expected.insert(mix.file);
  for (const Panel& variant : planner_variants()) expected.insert(variant.file);
  EXPECT_EQ(found, expected);
}

void PrintTo(const Panel& panel, std::ostream* os) { *os << panel.file; }

class PanelConfig : public ::testing::TestWithParam<Panel> {};

TEST_P(PanelConfig, IsThePaperScenarioWithThePanelsSensorsBetaAndKappa) {
  const ConfigLoadResult result = load_mission_config(panel_path(GetParam()).string());
  ASSERT_TRUE(result.ok()) << all_errors(result);
  const MissionConfig& config = *result.config;
  EXPECT_TRUE(config == expected_panel(GetParam())) << to_yaml(config);
  EXPECT_EQ(config.total_epochs(), 500);
}

TEST_P(PanelConfig, RoundTripsThroughToYaml) {
  const ConfigLoadResult loaded = load_mission_config(panel_path(GetParam()).string());
  ASSERT_TRUE(loaded.ok()) << all_errors(loaded);
  const std::string yaml = to_yaml(*loaded.config);
  const ConfigLoadResult again = parse(yaml);
  ASSERT_TRUE(again.ok()) << all_errors(again) << yaml;
  EXPECT_TRUE(*again.config == *loaded.config) << yaml;
  EXPECT_EQ(to_yaml(*again.config), yaml);
}

// The file's stem, '-' made '_' for gtest.
std::string panel_test_name(const ::testing::TestParamInfo<Panel>& info) {
  std::string name = info.param.file;
  std::ranges::replace(name, '-', '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Paper, PanelConfig, ::testing::ValuesIn(panels()), panel_test_name);
INSTANTIATE_TEST_SUITE_P(Mixes, PanelConfig, ::testing::ValuesIn(mixes()), panel_test_name);
INSTANTIATE_TEST_SUITE_P(Planners, PanelConfig, ::testing::ValuesIn(planner_variants()), panel_test_name);

// ---------------------------------------------------------------------------
// Defaults, derived values, enums.

TEST(ConfigDefaults, MinimalConfigGetsThePaperDefaults) {
  const MissionConfig config = parse_ok(kMinimal);
  MissionConfig expected;
  expected.uavs = {UavConfig{.position = Vec2(0, 0), .sensors = {SensorKind::aoa}},
                   UavConfig{.position = Vec2(1000, 0), .sensors = {SensorKind::aoa}}};
  expected.emitters = {EmitterConfig{.position = Vec2(5000, 5000)}};
  EXPECT_TRUE(config == expected) << to_yaml(config);
  EXPECT_EQ(config.emitters[0].waypoints, 250);
  EXPECT_DOUBLE_EQ(config.noise(SensorKind::aoa).sigma_ref, deg_to_rad(2.5));
  EXPECT_DOUBLE_EQ(config.noise(SensorKind::scan).sigma_ref, 0.010);
  EXPECT_EQ(config.planner.beta_max, 0.0);
  EXPECT_EQ(config.planner.criterion, PlannerCriterion::d_optimal);
  EXPECT_EQ(config.planner.fim, PlannerFim::instantaneous);
  EXPECT_EQ(config.planner.gradient, GradientMethod::analytic);
  // SPEC §14's limits are off by default: the paper's planner.
  EXPECT_EQ(config.planner.kind, PlannerKind::gradient);
  EXPECT_EQ(config.planner.min_separation, 0.0);
  EXPECT_EQ(config.platform.max_turn_deg, 180.0);
  EXPECT_FALSE(config.planner.beta_ramp_waypoints.has_value());
  EXPECT_FALSE(config.estimator.search_region.has_value());
  EXPECT_EQ(config.estimator.mode, EstimatorMode::exact);
  EXPECT_TRUE(config.threats.empty());
}

TEST(ConfigDefaults, SigmaDegIsStoredInRadians) {
  const MissionConfig config = parse_ok(kMinimal + "sensors: {aoa: {sigma_deg: 90}}\n");
  EXPECT_DOUBLE_EQ(config.noise(SensorKind::aoa).sigma_ref, kPi / 2);
}

TEST(ConfigDerived, TotalEpochsSumsThePhases) {
  const MissionConfig config = parse_ok(
      std::string(kUavs) + "emitters: [{position: [5000, 0], waypoints: 7}, {position: [1, 1], waypoints: 5}]\n");
  EXPECT_EQ(config.total_epochs(), 12);
}

TEST(ConfigDerived, DefaultSearchRegionIs400KmAboutTheStartCentroid) {
  const MissionConfig config = parse_ok(
      "uavs: [{position: [0, 0], sensors: [aoa]}, {position: [3000, 6000], sensors: [aoa]}]\n"
      "emitters: [{position: [5000, 0]}]\n");
  const SearchRegion region = config.resolved_search_region();
  EXPECT_DOUBLE_EQ(region.xmin, 1500 - 200000.0);
  EXPECT_DOUBLE_EQ(region.xmax, 1500 + 200000.0);
  EXPECT_DOUBLE_EQ(region.ymin, 3000 - 200000.0);
  EXPECT_DOUBLE_EQ(region.ymax, 3000 + 200000.0);
}

TEST(ConfigDerived, ExplicitSearchRegionIsUsedAsGiven) {
  const MissionConfig config = parse_ok(kMinimal + "estimator: {search_region: [-1, 2, -3, 4]}\n");
  EXPECT_TRUE(config.resolved_search_region() == (SearchRegion{.xmin = -1, .xmax = 2, .ymin = -3, .ymax = 4}));
}

TEST(ConfigDerived, SensorLayoutFollowsUavOrder) {
  const MissionConfig config = parse_ok(
      "uavs: [{position: [0, 0], sensors: [scan]}, {position: [1000, 0], sensors: [scan, aoa]}]\n"
      "emitters: [{position: [5000, 5000]}]\n");
  const std::vector<SensorSet> layout = config.sensor_layout();
  ASSERT_EQ(layout.size(), 2u);
  EXPECT_TRUE(layout[0] == (SensorSet{SensorKind::scan}));
  EXPECT_TRUE(layout[1] == (SensorSet{SensorKind::aoa, SensorKind::scan}));
}

TEST(ConfigEnums, NamesRoundTripAndUnknownNamesAreRejected) {
  for (const BeamDirection value : {BeamDirection::ccw, BeamDirection::cw}) {
    EXPECT_EQ(beam_direction_from_string(to_string(value)), value);
  }
  for (const PlannerCriterion value : kPlannerCriteria) {
    EXPECT_EQ(planner_criterion_from_string(to_string(value)), value);
  }
  EXPECT_EQ(to_string(PlannerCriterion::a_optimal), "a_optimal");
  for (const PlannerKind value : values_of(kPlannerKindNames)) EXPECT_EQ(planner_kind_from_string(to_string(value)), value);
  EXPECT_EQ(to_string(PlannerKind::orbit), "orbit");
  EXPECT_FALSE(planner_kind_from_string("Orbit").has_value());
  for (const EstimatorMode value : values_of(kEstimatorModeNames)) EXPECT_EQ(estimator_mode_from_string(to_string(value)), value);
  EXPECT_EQ(to_string(EstimatorMode::incremental), "incremental");
  for (const PlannerFim value : {PlannerFim::instantaneous, PlannerFim::cumulative}) {
    EXPECT_EQ(planner_fim_from_string(to_string(value)), value);
  }
  for (const GradientMethod value : {GradientMethod::analytic, GradientMethod::finite_difference}) {
    EXPECT_EQ(gradient_method_from_string(to_string(value)), value);
  }
  EXPECT_EQ(to_string(GradientMethod::finite_difference), "finite_difference");
  EXPECT_FALSE(beam_direction_from_string("CCW").has_value());
  EXPECT_FALSE(planner_criterion_from_string("D_optimal").has_value());
  EXPECT_FALSE(planner_fim_from_string("").has_value());
  EXPECT_FALSE(gradient_method_from_string("numeric").has_value());
}

// ---------------------------------------------------------------------------
// Numbers follow YAML 1.2's core schema.

TEST(ConfigNumbers, AcceptsEveryYaml12NumberForm) {
  const MissionConfig config = parse_ok(kMinimal +
                                        "sensors: {scan: {sigma_s: 1e-7}, aoa: {sigma_deg: .5, range_exponent: 0}}\n"
                                        "planner: {beta_max: +3, min_range: 0x10, beta_ramp_waypoints: 1e2}\n"
                                        "threats: [{position: [-3, 0o17], kappa: 5.}]\n");
  EXPECT_EQ(config.noise(SensorKind::scan).sigma_ref, 1e-7);
  EXPECT_EQ(config.noise(SensorKind::aoa).sigma_ref, deg_to_rad(0.5));
  EXPECT_EQ(config.noise(SensorKind::aoa).range_exponent, 0.0);
  EXPECT_EQ(config.planner.beta_max, 3.0);
  EXPECT_EQ(config.planner.min_range, 16.0);
  EXPECT_EQ(config.planner.beta_ramp_waypoints, 100);
  ASSERT_EQ(config.threats.size(), 1u);
  EXPECT_TRUE(config.threats[0].position == Vec2(-3, 15));
  EXPECT_EQ(config.threats[0].kappa, 5.0);
}

// The writer's yaml-cpp emitter turns any other bytes into U+FFFD, so such
// a name could not be written back (config_yaml.hpp's round-trip contract).
TEST(ConfigText, NameMustBeUnicodeText) {
  for (const std::string_view name : {"caf\xc3\xa9 \xf0\x9f\x9b\xb8", "\xef\xbf\xbd", "\xf4\x8f\xbf\xbd"}) {
    EXPECT_TRUE(parse(kMinimal + "name: \"" + std::string(name) + "\"\n").ok()) << name;
  }
  const std::vector<std::string_view> bad = {
      "a\xff",              // no lead byte
      "a\xc0\xaf",          // overlong '/'
      "a\xed\xa0\x80",      // a surrogate
      "a\xf4\x90\x80\x80",  // beyond U+10FFFF
      "a\xe2\x82",          // cut short
      "a\\uFFFE",           // noncharacters, as YAML escapes
      "a\\uFDD0",
      "a\\U0010FFFF",
  };
  for (const std::string_view name : bad) {
    EXPECT_TRUE(has_single_error(parse(kMinimal + "name: \"" + std::string(name) + "\"\n"), "test.yaml", 6, 7,
                                 "name", "expected UTF-8 text, but byte 1 starts no Unicode character"))
        << name;
  }
}

class NotANumber : public ::testing::TestWithParam<std::string> {};

TEST_P(NotANumber, IsRejectedWhereANumberIsExpected) {
  const ConfigLoadResult result = parse(kMinimal + "planner: {beta_max: " + GetParam() + "}\n");
  ASSERT_EQ(result.errors.size(), 1u) << all_errors(result);
  EXPECT_EQ(result.errors[0].key, "planner.beta_max");
  EXPECT_NE(result.errors[0].message.find("expected a number"), std::string::npos) << result.errors[0].message;
}

// YAML 1.1 numbers and booleans, quoted numbers, nulls and near misses.
INSTANTIATE_TEST_SUITE_P(Yaml12, NotANumber,
                         ::testing::Values("ten", "true", "yes", "1_000", "inf", "nan", "0x", "0x1G", "0o8", ".", "1e",
                                           "1e5e", "+-1", "'3'", "\"3\"", "~", "!!str 3", "[3]"));

// ---------------------------------------------------------------------------
// One test per error class: each reports exactly one error, with its line,
// column and key.

struct ErrorCase {
  std::string name;
  std::string yaml;
  int line;
  int column;
  std::string key;
  std::string fragment;
};

std::string with_emitters(std::string_view emitters_line) { return std::string(kUavs) + std::string(emitters_line); }

std::string with_first_uav(std::string_view first_uav_line) {
  return "uavs:\n" + std::string(first_uav_line) + "\n  - {position: [1000, 0], sensors: [aoa]}\n" +
         "emitters:\n  - {position: [5000, 5000]}\n";
}

const std::vector<ErrorCase>& error_cases() {
  static const std::vector<ErrorCase> kCases{
      // YAML syntax: the indentation of `min_range` ends the mapping early.
      {"SyntaxError", kMinimal + "planner:\n  beta_max: 1\n min_range: 2\n", 8, 2, "", "YAML syntax error"},
      {"SecondDocument", kMinimal + "---\nname: x\n", 7, 1, "", "one YAML document"},
      // Unknown keys, at every level.
      {"UnknownTopLevelKey", kMinimal + "bogus: 1\n", 6, 1, "bogus", "unknown key"},
      {"UnknownNestedKey", kMinimal + "planner: {beta_mx: 3}\n", 6, 11, "planner.beta_mx", "unknown key"},
      {"UnknownDeepKey", kMinimal + "sensors: {aoa: {sigma: 3}}\n", 6, 17, "sensors.aoa.sigma", "unknown key"},
      {"UnknownSensorType", kMinimal + "sensors: {radar: {}}\n", 6, 11, "sensors.radar", "unknown key"},
      {"UnknownKeyInListItem", with_first_uav("  - {position: [0, 0], sensors: [aoa], speed: 3}"), 2, 40,
       "uavs[0].speed", "unknown key"},
      // Wrong types.
      {"StringForNumber", kMinimal + "planner: {beta_max: ten}\n", 6, 21, "planner.beta_max",
       "expected a number, got \"ten\""},
      {"QuotedNumber", kMinimal + "planner: {beta_max: \"10\"}\n", 6, 21, "planner.beta_max", "quoted string \"10\""},
      {"BooleanForNumber", kMinimal + "platform: {speed: true}\n", 6, 19, "platform.speed", "expected a number"},
      {"ScalarForList", kMinimal + "threats: 5\n", 6, 10, "threats", "expected a list, got \"5\""},
      {"ScalarForMapping", kMinimal + "planner: 5\n", 6, 10, "planner", "expected a mapping"},
      {"ScalarForListItem", with_emitters("emitters: [5]\n"), 4, 12, "emitters[0]", "expected a mapping"},
      {"ScalarForSensorList", with_first_uav("  - {position: [0, 0], sensors: aoa}"), 2, 33, "uavs[0].sensors",
       "expected a list"},
      {"PositionOfThreeNumbers", kMinimal + "threats: [{position: [1, 2, 3]}]\n", 6, 22, "threats[0].position",
       "a list of 2 numbers, got a list of 3"},
      {"PositionNotAList", with_emitters("emitters: [{position: 5}]\n"), 4, 23, "emitters[0].position",
       "a list of 2 numbers, got \"5\""},
      {"ListForName", kMinimal + "name: [a]\n", 6, 7, "name", "expected a string, got a list"},
      // Missing required keys.
      {"MissingUavs", "emitters: [{position: [0, 0]}]\n", 1, 1, "uavs", "missing required key"},
      {"MissingEmitters", std::string(kUavs), 1, 1, "emitters", "missing required key"},
      {"MissingUavPosition", with_first_uav("  - {sensors: [aoa]}"), 2, 5, "uavs[0].position", "missing required key"},
      {"MissingUavSensors", with_first_uav("  - {position: [0, 0]}"), 2, 5, "uavs[0].sensors", "missing required key"},
      {"MissingEmitterPosition", with_emitters("emitters:\n  - {waypoints: 10}\n"), 5, 5, "emitters[0].position",
       "missing required key"},
      {"MissingThreatPosition", kMinimal + "threats: [{kappa: 5}]\n", 6, 11, "threats[0].position",
       "missing required key"},
      // Numbers that are not finite.
      {"NanPeriod", kMinimal + "emitter_scan: {period_s: .nan}\n", 6, 26, "emitter_scan.period_s",
       "expected a finite number within the range of a double, got .nan"},
      {"InfiniteSigma", kMinimal + "sensors: {scan: {sigma_s: .inf}}\n", 6, 27, "sensors.scan.sigma_s",
       "expected a finite number"},
      {"InfiniteCoordinate", kMinimal + "threats: [{position: [-.inf, 0]}]\n", 6, 23, "threats[0].position[0]",
       "expected a finite number"},
      {"OverflowingNumber", kMinimal + "planner: {min_range: 1e999}\n", 6, 22, "planner.min_range",
       "expected a finite number within the range of a double, got 1e999"},
      {"UnderflowingNumber", kMinimal + "planner: {min_range: 1e-999}\n", 6, 22, "planner.min_range",
       "within the range of a double"},
      // Out-of-range values.
      {"ZeroSigmaDeg", kMinimal + "sensors: {aoa: {sigma_deg: 0}}\n", 6, 28, "sensors.aoa.sigma_deg",
       "must be within [1e-06, 180] deg, got 0 (no direction finder"},
      {"NegativeSigmaS", kMinimal + "sensors: {scan: {sigma_s: -1}}\n", 6, 27, "sensors.scan.sigma_s",
       "must be within [1e-12, 1e+06] s, got -1"},
      {"ZeroReferenceRange", kMinimal + "sensors: {aoa: {reference_range: 0}}\n", 6, 34, "sensors.aoa.reference_range",
       "must be within [1, 1e+08] m, got 0"},
      {"NegativeRangeExponent", kMinimal + "sensors: {scan: {range_exponent: -1}}\n", 6, 34,
       "sensors.scan.range_exponent", "must be within [0, 4], got -1 ("},
      {"ZeroSpeed", kMinimal + "platform: {speed: 0}\n", 6, 19, "platform.speed",
       "must be within [0.001, 10000] m/s, got 0"},
      {"NegativeUpdateInterval", kMinimal + "platform: {update_interval: -30}\n", 6, 29, "platform.update_interval",
       "must be within [0.001, 1e+06] s, got -30"},
      {"ZeroScanPeriod", kMinimal + "emitter_scan: {period_s: 0}\n", 6, 26, "emitter_scan.period_s",
       "must be within [0.001, 1e+06] s"},
      {"ZeroKappa", kMinimal + "threats: [{position: [0, 0], kappa: 0}]\n", 6, 37, "threats[0].kappa",
       "must be within [1, 1e+07] m"},
      {"NegativeMinRange", kMinimal + "planner: {min_range: -1}\n", 6, 22, "planner.min_range",
       "must be within [0, 1e+07] m"},
      {"NegativeBetaMax", kMinimal + "planner: {beta_max: -0.5}\n", 6, 21, "planner.beta_max",
       "must be within [0, 100]"},
      {"ZeroBetaRamp", kMinimal + "planner: {beta_ramp_waypoints: 0}\n", 6, 32, "planner.beta_ramp_waypoints",
       "must be within [1, 1e+06] waypoints, got 0"},
      {"ZeroMeasurementsPerWaypoint", kMinimal + "measurements_per_waypoint: 0\n", 6, 28, "measurements_per_waypoint",
       "must be within [1, 1000], got 0"},
      {"FractionalMeasurementsPerWaypoint", kMinimal + "measurements_per_waypoint: 1.5\n", 6, 28,
       "measurements_per_waypoint", "expected a whole number, got 1.5"},
      {"ZeroWaypoints", with_emitters("emitters:\n  - {position: [5000, 5000], waypoints: 0}\n"), 5, 41,
       "emitters[0].waypoints", "must be within [1, 1e+06] waypoints"},
      {"FractionalWaypoints", with_emitters("emitters:\n  - {position: [5000, 5000], waypoints: 2.5}\n"), 5, 41,
       "emitters[0].waypoints", "expected a whole number"},
      {"HugeWaypoints", with_emitters("emitters:\n  - {position: [5000, 5000], waypoints: 1e10}\n"), 5, 41,
       "emitters[0].waypoints", "must be within [1, 1e+06] waypoints, got 1e10"},
      {"SearchRegionXReversed", kMinimal + "estimator: {search_region: [5, 5, 0, 1]}\n", 6, 28,
       "estimator.search_region", "xmax >= xmin + 1 m, got 5 and 5"},
      {"SearchRegionYReversed", kMinimal + "estimator: {search_region: [0, 1, 2, -2]}\n", 6, 28,
       "estimator.search_region", "ymax >= ymin + 1 m, got 2 and -2"},
      {"SearchRegionOfThreeNumbers", kMinimal + "estimator: {search_region: [0, 1, 2]}\n", 6, 28,
       "estimator.search_region", "a list of 3"},
      {"EmptyUavs", "uavs: []\nemitters: [{position: [0, 0]}]\n", 1, 7, "uavs", "must not be empty"},
      {"EmptyEmitters", with_emitters("emitters: []\n"), 4, 11, "emitters", "must not be empty"},
      {"EmptySensorList", with_first_uav("  - {position: [0, 0], sensors: []}"), 2, 33, "uavs[0].sensors",
       "must not be empty"},
      {"DuplicateSensor", with_first_uav("  - {position: [0, 0], sensors: [aoa, aoa]}"), 2, 39, "uavs[0].sensors[1]",
       "duplicate sensor aoa"},
      // Unknown names.
      {"UnknownSensorName", with_first_uav("  - {position: [0, 0], sensors: [aoa, radar]}"), 2, 39,
       "uavs[0].sensors[1]", "expected one of aoa, scan, tdoa, fdoa, got \"radar\""},
      {"UnknownCriterion", kMinimal + "planner: {criterion: e_optimal}\n", 6, 22, "planner.criterion",
       "expected one of d_optimal, a_optimal, got \"e_optimal\""},
      {"UnknownPlannerKind", kMinimal + "planner: {kind: spiral}\n", 6, 17, "planner.kind",
       "expected one of gradient, orbit, got \"spiral\""},
      {"UnknownEstimatorMode", kMinimal + "estimator: {mode: approximate}\n", 6, 19, "estimator.mode",
       "expected one of exact, incremental, got \"approximate\""},
      // SPEC §14's hard constraints, which a start can break.
      {"StartCloserThanTheSeparation", kMinimal + "planner: {min_separation: 1500}\n", 3, 16, "uavs[1].position",
       "starts 1000 m from uavs[0], closer than planner.min_separation (1500 m)"},
      {"OrbitWithoutACircle", kMinimal + "planner: {kind: orbit, min_range: 0}\n", 6, 17, "planner.kind",
       "planner.min_range = 0 gives it none"},
      {"UnknownFim", kMinimal + "planner: {fim: instant}\n", 6, 16, "planner.fim",
       "expected one of instantaneous, cumulative"},
      {"UnknownGradient", kMinimal + "planner: {gradient: numeric}\n", 6, 21, "planner.gradient",
       "expected one of analytic, finite_difference"},
      {"UnknownDirection", kMinimal + "emitter_scan: {direction: up}\n", 6, 27, "emitter_scan.direction",
       "expected one of ccw, cw"},
      // Sensor counts that the models cannot use.
      {"SingleScanUav", with_first_uav("  - {position: [0, 0], sensors: [aoa, scan]}"), 2, 3, "uavs",
       "only one UAV has a scan sensor"},
      {"InstantaneousFimWithOneAoaUav",
       "uavs:\n  - {position: [0, 0], sensors: [aoa]}\nemitters: [{position: [0, 0]}]\n", 2, 3, "uavs",
       "needs at least two independent measurements per epoch"},
      {"InstantaneousFimWithTwoScanUavs",
       "uavs: [{position: [0, 0], sensors: [scan]}, {position: [1, 0], sensors: [scan]}]\n"
       "emitters: [{position: [0, 0]}]\n",
       1, 7, "uavs", "these UAVs give 1"},
      {"ExplicitInstantaneousFimWithOneAoaUav",
       "uavs:\n  - {position: [0, 0], sensors: [aoa]}\nemitters: [{position: [0, 0]}]\nplanner: {fim: instantaneous}\n",
       4, 16, "planner.fim", "set planner.fim: cumulative"},
      // Duplicate keys, which yaml-cpp would silently resolve.
      {"DuplicateTopLevelKey", kMinimal + "name: a\nname: b\n", 7, 1, "name",
       "duplicate key (first given at line 6, column 1)"},
      {"DuplicateNestedKey", kMinimal + "planner:\n  beta_max: 1\n  beta_max: 2\n", 8, 3, "planner.beta_max",
       "duplicate key (first given at line 7, column 3)"},
      {"DuplicateKeyInFlowMapping", with_emitters("emitters: [{position: [0, 0], position: [1, 1]}]\n"), 4, 31,
       "emitters[0].position", "duplicate key"},
  };
  return kCases;
}

void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name; }

class ConfigError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(ConfigError, IsReportedWithLineColumnAndKey) {
  const ErrorCase& c = GetParam();
  EXPECT_TRUE(has_single_error(parse(c.yaml), "test.yaml", c.line, c.column, c.key, c.fragment)) << c.yaml;
}

INSTANTIATE_TEST_SUITE_P(Classes, ConfigError, ::testing::ValuesIn(error_cases()),
                         [](const ::testing::TestParamInfo<ErrorCase>& info) { return info.param.name; });

TEST(ConfigErrors, CumulativeFimAcceptsASingleAoaUav) {
  const MissionConfig config = parse_ok(
      "uavs:\n  - {position: [0, 0], sensors: [aoa]}\nemitters: [{position: [9000, 0]}]\nplanner: {fim: cumulative}\n");
  EXPECT_EQ(config.planner.fim, PlannerFim::cumulative);
}

TEST(ConfigErrors, EveryErrorInAFileIsReportedInFileOrder) {
  const ConfigLoadResult result = parse(
      "uavs:\n"                                      // 1
      "  - {position: [0, 0], sensors: [radar]}\n"   // 2
      "  - {position: [1000, 0], sensors: [aoa]}\n"  // 3
      "emitters:\n"                                  // 4
      "  - {position: [5000], waypoints: 0}\n"       // 5
      "planner: {beta_max: ten, fim: instant}\n"     // 6
      "platform: {speed: -1}\n"                      // 7
      "extra: 1\n");                                 // 8
  ASSERT_FALSE(result.config.has_value());
  const std::vector<std::tuple<int, int, std::string>> expected{
      {2, 34, "uavs[0].sensors[0]"},
      {5, 16, "emitters[0].position"},
      {5, 35, "emitters[0].waypoints"},
      {6, 21, "planner.beta_max"},
      {6, 31, "planner.fim"},
      {7, 19, "platform.speed"},
      {8, 1, "extra"},
  };
  std::vector<std::tuple<int, int, std::string>> got;
  for (const ConfigDiagnostic& d : result.errors) got.emplace_back(d.line, d.column, d.key);
  EXPECT_EQ(got, expected) << all_errors(result);
}

TEST(ConfigErrors, DiagnosticFormatNamesFileLineColumnAndKey) {
  const ConfigDiagnostic diagnostic{"configs/x.yaml", 12, 5, "planner.beta_max", "expected a number, got \"ten\""};
  EXPECT_EQ(diagnostic.format(), "configs/x.yaml:12:5: error: planner.beta_max: expected a number, got \"ten\"");
  const ConfigDiagnostic unplaced{"missing.yaml", 0, 0, "", "cannot open: No such file or directory"};
  EXPECT_EQ(unplaced.format(), "missing.yaml: error: cannot open: No such file or directory");
}

TEST(ConfigErrors, FirstErrorOfAFileIsFormattedAsFileLineColumn) {
  const ConfigLoadResult result = parse(kMinimal + "planner: {beta_max: ten}\n");
  ASSERT_EQ(result.errors.size(), 1u);
  EXPECT_EQ(result.errors[0].format(), "test.yaml:6:21: error: planner.beta_max: expected a number, got \"ten\"");
}

// ---------------------------------------------------------------------------
// Files.

using ConfigLoad = ScratchDirectory;

TEST_F(ConfigLoad, ReadsAFileAndNamesItInDiagnostics) {
  const fs::path good = write("good.yaml", kMinimal);
  EXPECT_TRUE(load_mission_config(good.string()).ok());
  const fs::path bad = write("bad.yaml", kMinimal + "planner: {beta_max: ten}\n");
  EXPECT_TRUE(has_single_error(load_mission_config(bad.string()), bad.string(), 6, 21, "planner.beta_max",
                               "expected a number"));
}

TEST_F(ConfigLoad, MissingFileIsADiagnostic) {
  const std::string path = (dir_ / "absent.yaml").string();
  const ConfigLoadResult result = load_mission_config(path);
  EXPECT_TRUE(has_single_error(result, path, 0, 0, "", "cannot open"));
}

TEST_F(ConfigLoad, DirectoryIsADiagnostic) {
  EXPECT_TRUE(has_single_error(load_mission_config(dir_.string()), dir_.string(), 0, 0, "", "is a directory"));
}

TEST_F(ConfigLoad, EmptyFileIsRejectedAtItsStart) {
  const fs::path empty = write("empty.yaml", "");
  EXPECT_TRUE(has_single_error(load_mission_config(empty.string()), empty.string(), 1, 1, "", "expected a mapping"));
}

// ---------------------------------------------------------------------------
// to_yaml.

TEST(ConfigToYaml, RoundTripsEveryFieldBitForBit) {
  MissionConfig config = paper_scenario(kHybrid);
  config.name = "quotes \" back\\slash: colon # hash\nnewline \xc3\xa9";
  config.uavs[1].sensors = SensorSet{SensorKind::scan};
  for (const std::size_t i : {0u, 2u}) {
    config.uavs[i].sensors.add(SensorKind::tdoa);
    config.uavs[i].sensors.add(SensorKind::fdoa);
  }
  config.uavs[0].heading_deg = -100.0 / 3.0;
  config.uavs[2].heading_deg = 359.99999999999994;
  config.emitters[0].position = Vec2(0.1 + 0.2, -1.0 / 3.0);
  config.emitters[1].waypoints = 7;
  config.emitter_scan = EmitterScanConfig{.period_s = 1.0 / 7.0, .direction = BeamDirection::cw};
  config.noise(SensorKind::aoa) = RangeNoiseConfig{
      .sigma_ref = deg_to_rad(1.2345678901234567), .reference_range = 1.0000000000000002, .range_exponent = 0.0};
  config.noise(SensorKind::scan) =
      RangeNoiseConfig{.sigma_ref = 3e-9, .reference_range = 1.2345678901234567e+7, .range_exponent = 2.5};
  config.noise(SensorKind::tdoa) =
      RangeNoiseConfig{.sigma_ref = 1.2345678901234567e-9, .reference_range = 7777.7, .range_exponent = 0.5};
  config.noise(SensorKind::fdoa) = RangeNoiseConfig{.sigma_ref = 0.1 + 0.2, .reference_range = 1e8, .range_exponent = 4};
  config.emitter_carrier_hz = 2.4e9 / 7.0;
  config.measurements_per_waypoint = 3;
  config.platform = PlatformConfig{.speed = 33.3, .update_interval = 12.5, .max_turn_deg = 12.345678901234567};
  config.planner = PlannerConfig{.beta_max = 17.25,
                                 .beta_ramp_waypoints = 9,
                                 .min_range = 0.0,
                                 .min_separation = 1234.5678901234567,
                                 .criterion = PlannerCriterion::a_optimal,
                                 .fim = PlannerFim::cumulative,
                                 .gradient = GradientMethod::finite_difference};
  config.threats = {ThreatConfig{.position = Vec2(-1e5, 2e5), .kappa = 123.456}};
  config.estimator.search_region = SearchRegion{.xmin = -1.5e5, .xmax = 1.5e5, .ymin = -0.5, .ymax = 9999999.999999998};

  const std::string yaml = to_yaml(config);
  const ConfigLoadResult result = parse(yaml);
  ASSERT_TRUE(result.ok()) << all_errors(result) << yaml;
  EXPECT_TRUE(*result.config == config) << yaml;
}

TEST(ConfigToYaml, TheIncrementalEstimatorRoundTrips) {
  for (const std::string estimator :
       {"estimator: {mode: incremental}\n", "estimator: {search_region: [-1, 2, -3, 4], mode: incremental}\n"}) {
    const MissionConfig config = parse_ok(kMinimal + estimator);
    ASSERT_EQ(config.estimator.mode, EstimatorMode::incremental);
    EXPECT_TRUE(parse_ok(to_yaml(config)) == config) << to_yaml(config);
  }
}

TEST(ConfigToYaml, TheOrbitBaselineRoundTrips) {
  const MissionConfig config = parse_ok(kMinimal + "planner: {kind: orbit}\n");
  ASSERT_EQ(config.planner.kind, PlannerKind::orbit);
  EXPECT_TRUE(parse_ok(to_yaml(config)) == config);
}

TEST(ConfigToYaml, UnsetOptionalsStayUnset) {
  const MissionConfig config = parse_ok(kMinimal);
  const std::string yaml = to_yaml(config);
  const MissionConfig again = parse_ok(yaml);
  EXPECT_FALSE(again.planner.beta_ramp_waypoints.has_value());
  EXPECT_FALSE(again.estimator.search_region.has_value());
  EXPECT_TRUE(again == config) << yaml;
}

// Quoted, so that no reader takes "yes" or "1e3" for anything but a string,
// and in ASCII, escapes and all, since PyYAML reads the campaign file's copy
// and refuses some raw characters (DEL) that yaml-cpp accepts.
TEST(ConfigToYaml, AnyNameReadsBackAsTheSameString) {
  MissionConfig config = parse_ok(kMinimal);
  const std::vector<std::string> names = {
      "", "yes", "null", "~", "1e3", "0x10", " leading", "trailing ", "- dash", "# hash", "key: value", "[flow]",
      "{map}", "'single'", "quote \" back\\slash", "tab\tcr\rlf\n", std::string("nul\0", 4), "del\x7f", "bel\x07",
      "caf\xc3\xa9", "nel\xc2\x85 nbsp\xc2\xa0", "bom\xef\xbb\xbf", "ls\xe2\x80\xa8", "ufo\xf0\x9f\x9b\xb8"};
  for (const std::string& name : names) {
    config.name = name;
    const std::string yaml = to_yaml(config);
    EXPECT_EQ(yaml.rfind("name: \"", 0), 0u) << yaml;
    EXPECT_TRUE(std::ranges::all_of(yaml, [](char c) { return c == '\n' || (c >= 0x20 && c < 0x7f); })) << yaml;
    const ConfigLoadResult again = parse(yaml);
    ASSERT_TRUE(again.ok()) << all_errors(again) << yaml;
    EXPECT_EQ(again.config->name, name) << yaml;
  }
}

TEST(ConfigToYaml, WritesEveryKeyWithReadableNumbers) {
  const ConfigLoadResult loaded = load_mission_config(panel_path(panels()[6]).string());
  ASSERT_TRUE(loaded.ok());
  const std::string yaml = to_yaml(*loaded.config);
  for (const std::string_view expected :
       {"name: \"fig7a-hybrid-kappa1\"", "  - {position: [-45000, 25000], sensors: [aoa, scan], heading_deg: 0}",
        "  - {position: [-10000, 50000], waypoints: 250}", "emitter_scan: {period_s: 2, direction: ccw}",
        "emitter_carrier_hz: 1000000000", "  aoa: {sigma_deg: 2.5, reference_range: 50000, range_exponent: 1}",
        "  scan: {sigma_s: 0.01, reference_range: 50000, range_exponent: 1}",
        "  tdoa: {sigma_s: 2.0e-08, reference_range: 50000, range_exponent: 1}",
        "  fdoa: {sigma_hz: 1, reference_range: 50000, range_exponent: 1}", "measurements_per_waypoint: 1",
        "platform: {speed: 30, update_interval: 30, max_turn_deg: 180}", "  beta_max: 10",
        "  beta_ramp_waypoints: 150", "  min_range: 5000", "  min_separation: 0", "  kind: gradient",
        "  criterion: d_optimal", "  fim: instantaneous", "  gradient: analytic",
        "  - {position: [-19000, 18000], kappa: 1000}", "estimator: {mode: exact}"}) {
    EXPECT_NE(yaml.find(expected), std::string::npos) << "missing '" << expected << "' in\n" << yaml;
  }
}

TEST(ConfigToYaml, ExponentFormsCarryADecimalPointForYaml11Readers) {
  MissionConfig config = parse_ok(kMinimal);
  config.noise(SensorKind::scan).sigma_ref = 1e-7;
  EXPECT_NE(to_yaml(config).find("sigma_s: 1.0e-07"), std::string::npos) << to_yaml(config);
}

// deg -> rad -> deg is not exact in floating point; to_yaml must still write
// a sigma_deg that reads back to the very same radians.
TEST(ConfigToYaml, SigmaDegRoundTripsForManyValues) {
  MissionConfig config = parse_ok(kMinimal);
  int mismatches = 0;
  for (int i = 1; i <= 2000; ++i) {
    config.noise(SensorKind::aoa).sigma_ref = deg_to_rad(0.0137 * i + 1e-9 * i * i);
    const MissionConfig again = parse_ok(to_yaml(config));
    if (again.noise(SensorKind::aoa).sigma_ref != config.noise(SensorKind::aoa).sigma_ref) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
}

// ---------------------------------------------------------------------------
// --set overrides.

std::string fig7a_text() { return read_text(panel_path(panels()[6])); }

TEST(ConfigOverrides, ChangeTheAddressedValuesOnly) {
  const MissionConfig config =
      parse_ok(fig7a_text(), {"planner.beta_max=20", "emitters[1].waypoints=300", "threats[0].kappa=5000",
                              "uavs[0].position=[1, 2]", "uavs[2].sensors=[scan]", "name=renamed"});
  MissionConfig expected = expected_panel(panels()[6]);
  expected.name = "renamed";
  expected.planner.beta_max = 20;
  expected.emitters[1].waypoints = 300;
  expected.threats[0].kappa = 5000;
  expected.uavs[0].position = Vec2(1, 2);
  expected.uavs[2].sensors = SensorSet{SensorKind::scan};
  EXPECT_TRUE(config == expected) << to_yaml(config);
}

TEST(ConfigOverrides, MaySetAKeyTheFileOmits) {
  const MissionConfig config =
      parse_ok(kMinimal, {"planner.beta_ramp_waypoints=40", "estimator.search_region=[-1, 1, -2, 2]"});
  EXPECT_EQ(config.planner.beta_ramp_waypoints, 40);
  EXPECT_TRUE(config.estimator.search_region == (SearchRegion{.xmin = -1, .xmax = 1, .ymin = -2, .ymax = 2}));
}

TEST(ConfigOverrides, LaterOverrideWins) {
  EXPECT_EQ(parse_ok(kMinimal, {"planner.beta_max=1", "planner.beta_max=2"}).planner.beta_max, 2.0);
}

TEST(ConfigOverrides, MayReplaceAWholeMapping) {
  const MissionConfig config =
      parse_ok(kMinimal + "planner: {beta_max: 5, min_range: 7}\n", {"planner={beta_max: 3, fim: cumulative}"});
  EXPECT_EQ(config.planner.beta_max, 3.0);
  EXPECT_EQ(config.planner.fim, PlannerFim::cumulative);
  EXPECT_EQ(config.planner.min_range, 5000.0);  // the file's mapping is gone, and with it min_range: 7
}

TEST(ConfigOverrides, BadValueIsRejectedAndNamesTheOverride) {
  const ConfigLoadResult result = parse(kMinimal, {"planner.beta_max=ten"});
  EXPECT_TRUE(has_single_error(result, "--set", 1, 18, "planner.beta_max",
                               "expected a number, got \"ten\" (from --set planner.beta_max=ten)"));
}

TEST(ConfigOverrides, UnknownChoiceIsRejectedAndNamesTheOverride) {
  EXPECT_TRUE(has_single_error(parse(kMinimal, {"planner.criterion=e_optimal"}), "--set", 1, 19, "planner.criterion",
                               "expected one of d_optimal, a_optimal, got \"e_optimal\" (from --set "
                               "planner.criterion=e_optimal)"));
  EXPECT_EQ(parse_ok(kMinimal, {"planner.criterion=a_optimal"}).planner.criterion, PlannerCriterion::a_optimal);
}

TEST(ConfigOverrides, OutOfRangeValueIsRejected) {
  EXPECT_TRUE(has_single_error(parse(fig7a_text(), {"threats[1].kappa=-5"}), "--set", 1, 18, "threats[1].kappa",
                               "must be within [1, 1e+07] m, got -5 (κ of eq. (16)"));
}

TEST(ConfigOverrides, ValueInsideAFlowListIsLocatedWithinTheOverride) {
  EXPECT_TRUE(has_single_error(parse(kMinimal, {"uavs[1].position=[1, x]"}), "--set", 1, 22, "uavs[1].position[1]",
                               "expected a number, got \"x\""));
}

TEST(ConfigOverrides, UnknownKeyIsRejectedByTheSchema) {
  EXPECT_TRUE(
      has_single_error(parse(kMinimal, {"planner.beta_mx=3"}), "--set", 1, 9, "planner.beta_mx", "unknown key"));
}

TEST(ConfigOverrides, ValueWithAYamlSyntaxErrorIsRejected) {
  const ConfigLoadResult result = parse(kMinimal, {"uavs[0].position=[1, 2"});
  ASSERT_EQ(result.errors.size(), 1u) << all_errors(result);
  EXPECT_EQ(result.errors[0].source, "--set");
  EXPECT_NE(result.errors[0].message.find("YAML syntax error"), std::string::npos);
  EXPECT_NE(result.errors[0].message.find("from --set uavs[0].position=[1, 2"), std::string::npos);
}

TEST(ConfigOverrides, FileErrorsComeBeforeOverrideErrors) {
  const ConfigLoadResult result = parse(kMinimal + "planner: {beta_max: -1}\n", {"platform.speed=0"});
  ASSERT_EQ(result.errors.size(), 2u) << all_errors(result);
  EXPECT_EQ(result.errors[0].format(), "test.yaml:6:21: error: planner.beta_max: must be within [0, 100], got -1 (" +
                                           std::string(config_limit("planner.beta_max").why) + ")");
  EXPECT_EQ(result.errors[1].format(), "--set:1:16: error: platform.speed: must be within [0.001, 10000] m/s, got 0 (" +
                                           std::string(config_limit("platform.speed").why) +
                                           ") (from --set platform.speed=0)");
}

struct BadOverride {
  std::string name;
  std::string text;
  int column;
  std::string key;
  std::string fragment;
};

void PrintTo(const BadOverride& c, std::ostream* os) { *os << c.text; }

class MalformedOverride : public ::testing::TestWithParam<BadOverride> {};

TEST_P(MalformedOverride, IsRejectedAtItsPosition) {
  const BadOverride& c = GetParam();
  const ConfigLoadResult result = parse(kMinimal, {c.text});
  EXPECT_TRUE(has_single_error(result, "--set", 1, c.column, c.key, c.fragment));
  EXPECT_TRUE(result.errors.empty() || result.errors[0].message.ends_with(" (from --set " + c.text + ")"));
}

INSTANTIATE_TEST_SUITE_P(
    Syntax, MalformedOverride,
    ::testing::Values(
        BadOverride{"NoEquals", "planner.beta_max", 1, "", "expected key.path=value"},
        BadOverride{"EmptyPath", "=5", 1, "", "expected a key name"},
        BadOverride{"EmptyKey", "planner..beta_max=1", 9, "planner", "expected a key name"},
        BadOverride{"TrailingDot", "planner.=1", 9, "planner", "expected a key name"},
        BadOverride{"LetterIndex", "uavs[a].position=[1, 2]", 5, "uavs", "expected a list index"},
        BadOverride{"UnclosedIndex", "uavs[0.position=[1, 2]", 5, "uavs", "expected a list index"},
        BadOverride{"NegativeIndex", "uavs[-1].position=[1, 2]", 5, "uavs", "expected a list index"},
        BadOverride{"JunkAfterIndex", "uavs[0]x=1", 8, "uavs[0]", "unexpected 'x'"},
        BadOverride{"IndexOutOfRange", "uavs[2].position=[1, 2]", 5, "uavs[2]", "index out of range: uavs has 2 items"},
        BadOverride{"IndexIntoMapping", "emitters[0][0]=1", 12, "emitters[0]", "is a mapping, not a list"},
        BadOverride{"IndexIntoAbsentList", "threats[0].kappa=5", 8, "threats", "is not in the config"},
        BadOverride{"KeyIntoList", "uavs.position=[1, 2]", 6, "uavs", "a list, not a mapping"},
        BadOverride{"KeyIntoPositionList", "uavs[0].position.x=1", 18, "uavs[0].position", "a list, not a mapping"},
        BadOverride{"KeyIntoScalar", "emitters[0].position[0].x=1", 25, "emitters[0].position[0]",
                    "is \"5000\", not a mapping"}),
    [](const ::testing::TestParamInfo<BadOverride>& info) { return info.param.name; });

// ---------------------------------------------------------------------------
// `uavgeo validate`, end to end (SPEC §10).

TEST_F(ValidateCommand, GoodConfigsExitZeroAndSayOk) {
  const std::string a = panel_path(panels()[0]).string();
  const std::string b = panel_path(panels()[7]).string();
  const CommandResult result = run({"validate", a, b});
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(result.out, a + ": ok\n" + b + ": ok\n");
  EXPECT_EQ(result.err, "");
}

TEST_F(ValidateCommand, BadConfigExitsTwoWithFileLineColumn) {
  const fs::path bad = write("bad.yaml", kMinimal + "planner: {beta_max: ten}\nplatform: {speed: 0}\n");
  const std::string good = panel_path(panels()[0]).string();
  const CommandResult result = run({"validate", good, bad.string()});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.out, good + ": ok\n");
  EXPECT_EQ(result.err, bad.string() + ":6:21: error: planner.beta_max: expected a number, got \"ten\"\n" +
                            bad.string() + ":7:19: error: platform.speed: must be within [0.001, 10000] m/s, got 0 (" +
                            std::string(config_limit("platform.speed").why) + ")\n");
}

TEST_F(ValidateCommand, OverridesAreAppliedAndChecked) {
  const std::string config = panel_path(panels()[6]).string();
  EXPECT_EQ(run({"validate", config, "--set", "planner.beta_max=20", "--set=emitters[1].waypoints=300"}).status, 0);
  const CommandResult bad = run({"validate", "--set", "planner.beta_max=ten", config});
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--set:1:18: error: planner.beta_max: expected a number"), std::string::npos) << bad.err;
}

TEST_F(ValidateCommand, MissingFileExitsTwo) {
  const std::string absent = (dir_ / "absent.yaml").string();
  const CommandResult result = run({"validate", absent});
  EXPECT_EQ(result.status, 2);
  EXPECT_NE(result.err.find(absent + ": error: cannot open"), std::string::npos) << result.err;
}

TEST_F(ValidateCommand, UsageErrorsExitTwo) {
  EXPECT_EQ(run({"frobnicate"}).status, 2);
  EXPECT_EQ(run({}).status, 2);
  EXPECT_EQ(run({"validate"}).status, 2);
  const CommandResult unknown_option = run({"validate", "--bogus", panel_path(panels()[0]).string()});
  EXPECT_EQ(unknown_option.status, 2);
  EXPECT_NE(unknown_option.err.find("--bogus"), std::string::npos) << unknown_option.err;
}

TEST_F(ValidateCommand, VersionAndHelpExitZero) {
  const CommandResult version = run({"--version"});
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.out.rfind("uavgeo ", 0), 0u) << version.out;
  const CommandResult help = run({"validate", "--help"});
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--set"), std::string::npos) << help.out;
}

}  // namespace
}  // namespace uavgeo
