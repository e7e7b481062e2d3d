// Study files (SPEC §16): the grid, each point's resolved config, and every
// error located in the study file (or its base) once.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_files.hpp"
#include "uavgeo/config/study.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

const std::string kFig7a = std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml";

// SPEC §16's example, on the paper's panel 7(a).
const std::string kSpecExample = R"(name: sensor-mix-vs-sigma
base: )" + kFig7a + R"(
trials: 300
seed: 1
factors:
  - name: mix
    variants:
      - {name: aoa_only,  set: {"uavs[0].sensors": [aoa],  "uavs[1].sensors": [aoa],  "uavs[2].sensors": [aoa]}}
      - {name: scan_only, set: {"uavs[0].sensors": [scan], "uavs[1].sensors": [scan], "uavs[2].sensors": [scan]}}
      - {name: hybrid,    set: {"uavs[0].sensors": [aoa, scan], "uavs[1].sensors": [aoa, scan], "uavs[2].sensors": [aoa, scan]}}
  - {key: sensors.aoa.sigma_deg, values: [1.0, 2.5, 5.0]}
)";

class StudyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = testing::fresh_test_directory("uavgeo_study_file");
  }
  void TearDown() override { fs::remove_all(folder_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path path = folder_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  StudyLoadResult load(const std::string& text) { return load_study(write("study.yaml", text), 1000); }

  // The only error's formatted text; fails the test unless there is exactly one.
  std::string only_error(const std::string& text) {
    const StudyLoadResult result = load(text);
    EXPECT_FALSE(result.study.has_value());
    std::string all;
    for (const ConfigDiagnostic& d : result.errors) all += d.format() + "\n";
    EXPECT_EQ(result.errors.size(), 1u) << all;
    return result.errors.size() == 1 ? result.errors[0].format() : all;
  }

  std::string study_path() const { return (folder_ / "study.yaml").string(); }

  fs::path folder_;
};

std::string key_factor_study(const std::string& factors) {
  return "base: " + kFig7a + "\nfactors:\n" + factors;
}

TEST_F(StudyFileTest, SpecExampleIsTheFullGridWithTheLastFactorFastest) {
  const StudyLoadResult result = load(kSpecExample);
  ASSERT_TRUE(result.study.has_value()) << (result.errors.empty() ? "" : result.errors[0].format());
  const Study& study = *result.study;
  EXPECT_EQ(study.name, "sensor-mix-vs-sigma");
  EXPECT_EQ(study.trials, 300);
  EXPECT_EQ(study.seed, 1u);
  ASSERT_EQ(study.factors.size(), 2u);
  EXPECT_EQ(study.factors[0].name, "mix");
  EXPECT_FALSE(study.factors[0].numeric());
  EXPECT_EQ(study.factors[1].name, "sensors.aoa.sigma_deg");  // a key factor is named by its key
  EXPECT_TRUE(study.factors[1].numeric());
  ASSERT_EQ(study.points.size(), 9u);
  const std::vector<std::string> mixes{"aoa_only", "scan_only", "hybrid"};
  const std::vector<SensorSet> sensors{SensorSet{SensorKind::aoa}, SensorSet{SensorKind::scan},
                                       SensorSet{SensorKind::aoa, SensorKind::scan}};
  const std::vector<double> sigmas{1.0, 2.5, 5.0};
  const std::vector<std::string> sigma_texts{"1.0", "2.5", "5.0"};
  for (std::size_t p = 0; p < 9; ++p) {
    const StudyPoint& point = study.points[p];
    const std::size_t mix = p / 3, sigma = p % 3;
    EXPECT_EQ(point.levels, (std::vector<std::size_t>{mix, sigma}));
    EXPECT_EQ(point.name, "mix=" + mixes[mix] + ",sensors.aoa.sigma_deg=" + sigma_texts[sigma]);
    EXPECT_EQ(point.file_stem, point.name);  // nothing in it needs replacing
    for (const UavConfig& uav : point.config.uavs) EXPECT_EQ(uav.sensors, sensors[mix]) << point.name;
    EXPECT_DOUBLE_EQ(point.config.noise(SensorKind::aoa).sigma_ref, sigmas[sigma] * std::numbers::pi / 180.0);
    // What the factors leave alone is the base's.
    EXPECT_EQ(point.config.planner.beta_max, 10.0);
    EXPECT_EQ(point.config.emitters.size(), 2u);
  }
  EXPECT_EQ(study.factors[1].levels[1].value, 2.5);
}

TEST_F(StudyFileTest, BaseIsRelativeToTheStudyFileAndTrialsAndSeedAreOptional) {
  fs::copy_file(kFig7a, folder_ / "panel.yaml");
  const StudyLoadResult result = load("base: panel.yaml\nfactors:\n  - {key: planner.beta_max, values: [0, 20]}\n");
  ASSERT_TRUE(result.study.has_value());
  EXPECT_EQ(result.study->base, folder_ / "panel.yaml");
  EXPECT_EQ(result.study->name, "study");  // the file's stem
  EXPECT_FALSE(result.study->trials.has_value());
  EXPECT_FALSE(result.study->seed.has_value());
  EXPECT_EQ(result.study->points[1].config.planner.beta_max, 20.0);
}

TEST_F(StudyFileTest, TheLargestSeedIsReadExactly) {
  const StudyLoadResult result =
      load("seed: 18446744073709551615\n" + key_factor_study("  - {key: planner.beta_max, values: [1]}\n"));
  ASSERT_TRUE(result.study.has_value());
  EXPECT_EQ(result.study->seed, 18446744073709551615u);
}

TEST_F(StudyFileTest, AValueTheConfigRefusesIsLocatedInTheStudyFileOnce) {
  // Line 4, column 45: the -1.0; the `mix` factor's three levels would report it three times.
  const std::string error = only_error(
      "base: " + kFig7a +
      "\nfactors:\n  - name: mix\n    variants: [{name: a, set: {sensors.aoa.sigma_deg: -1.0}}, {name: b, set: "
      "{planner.beta_max: 5}}]\n  - {key: planner.min_range, values: [5000, 6000, 7000]}\n");
  EXPECT_EQ(error.rfind(study_path() + ":4:", 0), 0u) << error;
  EXPECT_NE(error.find("sensors.aoa.sigma_deg: must be within"), std::string::npos) << error;
}

TEST_F(StudyFileTest, AnUnknownKeyInASetIsLocatedAtTheKey) {
  const std::string error =
      only_error(key_factor_study("  - name: typo\n    variants:\n      - {name: a, set: {planer.beta_max: 5}}\n"));
  EXPECT_EQ(error.rfind(study_path() + ":5:", 0), 0u) << error;
  EXPECT_NE(error.find("planer"), std::string::npos) << error;
}

TEST_F(StudyFileTest, AListIndexBeyondTheBaseIsLocatedInTheKey) {
  const std::string error =
      only_error(key_factor_study("  - name: u\n    variants: [{name: a, set: {\"uavs[7].sensors\": [aoa]}}]\n"));
  EXPECT_EQ(error.rfind(study_path() + ":4:", 0), 0u) << error;
  EXPECT_NE(error.find("index out of range"), std::string::npos) << error;
}

TEST_F(StudyFileTest, StructuralErrorsAreLocatedAndExplained) {
  struct Case {
    std::string text;
    std::string where;  // "LINE:COLUMN" in the study file
    std::string says;
  };
  const std::string base = "base: " + kFig7a + "\n";
  const std::vector<Case> cases{
      {base + "factor: []\n", "2:1", "unknown key"},
      {base, "1:1", "factors: missing required key"},
      {"factors:\n  - {key: planner.beta_max, values: [1]}\n", "1:1", "base: missing required key"},
      {base + "factors: []\n", "2:10", "a list of 1 to 16 factors"},
      {base + "factors:\n  - {values: [1, 2]}\n", "3:5", "expected a factor"},
      {base + "factors:\n  - {key: planner.beta_max, values: []}\n", "3:37", "non-empty list of values"},
      {base + "factors:\n  - {key: planner.beta_max, values: [1, 1]}\n", "3:41", "a second level named '1'"},
      {base + "factors:\n  - {key: \"uavs[0].sensors\", values: [[aoa]]}\n", "3:39", "a variant"},
      {base + "factors:\n  - name: m\n    variants: [{name: a}]\n", "4:16", "needs a name and a set"},
      {base + "factors:\n  - name: m\n    variants: [{name: a, set: []}]\n", "4:31",
       "expected a mapping of config key paths to values, such as {planner.beta_max: 20}, got a list"},
      {base + "factors:\n  - {key: planner.beta_max, name: x, values: [1]}\n  - {key: planner.min_range, name: x, "
              "values: [6000]}\n",
       "4:5", "a second factor named 'x'"},
      {base + "factors:\n  - {key: planner.beta_max, values: [1]}\n  - {name: b, variants: [{name: x, set: "
              "{planner.beta_max: 3}}]}\n",
       "4:5", "sets planner.beta_max, which the factor at line 3 sets too"},
      {base + "trials: 0\nfactors:\n  - {key: planner.beta_max, values: [1]}\n", "2:9",
       "expected a whole number from 1 to 1000"},
      {base + "seed: -1\nfactors:\n  - {key: planner.beta_max, values: [1]}\n", "2:7", "expected a whole number"},
      {base + "seed: \"7\"\nfactors:\n  - {key: planner.beta_max, values: [1]}\n", "2:7", "expected a whole number"},
  };
  for (const Case& c : cases) {
    const std::string error = only_error(c.text);
    EXPECT_EQ(error.rfind(study_path() + ":" + c.where + ": error: ", 0), 0u) << c.text << "\n-> " << error;
    EXPECT_NE(error.find(c.says), std::string::npos) << c.text << "\n-> " << error;
  }
}

TEST_F(StudyFileTest, AMissingBaseIsReportedAtTheBaseKey) {
  const std::string error = only_error("base: nowhere.yaml\nfactors:\n  - {key: planner.beta_max, values: [1]}\n");
  EXPECT_EQ(error.rfind(study_path() + ":1:7: error: base: ", 0), 0u) << error;
  EXPECT_NE(error.find("nowhere.yaml: cannot open"), std::string::npos) << error;
}

TEST_F(StudyFileTest, ABrokenBaseIsReportedInTheBase) {
  const std::string base = write("broken.yaml", "name: x\nuavs: 3\n");
  const StudyLoadResult result = load("base: broken.yaml\nfactors:\n  - {key: planner.beta_max, values: [1, 2]}\n");
  ASSERT_FALSE(result.errors.empty());
  EXPECT_EQ(result.errors[0].source, base);
  for (std::size_t i = 0; i < result.errors.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(result.errors[i].format(), result.errors[j].format());
}

TEST_F(StudyFileTest, PointsThatWouldShareAFileAreRefused) {
  const StudyLoadResult result = load(key_factor_study("  - {key: name, values: [\"a/b\", \"a_b\"]}\n"));
  ASSERT_FALSE(result.study.has_value());
  ASSERT_EQ(result.errors.size(), 1u);
  EXPECT_NE(result.errors[0].message.find("would share the file points/name=a_b.h5"), std::string::npos)
      << result.errors[0].format();
}

TEST_F(StudyFileTest, AGridBeyondTheLimitIsRefusedBeforeAnyPointIsResolved) {
  std::string values;
  for (int i = 0; i < 101; ++i) values += (i == 0 ? "" : ", ") + std::to_string(1000 + i);
  const std::string error = only_error(key_factor_study("  - {key: planner.min_range, values: [" + values +
                                                        "]}\n  - {key: planner.beta_max, values: [" + values + "]}\n"));
  EXPECT_NE(error.find("more than 10000 points"), std::string::npos) << error;
}

TEST_F(StudyFileTest, ADuplicateKeyOrASecondDocumentIsRefusedWhereItIs) {
  const std::string factors = "factors:\n  - {key: planner.beta_max, values: [1]}\n";
  const std::string duplicate = only_error("base: " + kFig7a + "\nseed: 1\nseed: 2\n" + factors);
  EXPECT_EQ(duplicate.rfind(study_path() + ":3:1: error: seed: duplicate key (first given at line 2, column 1)", 0),
            0u)
      << duplicate;
  const std::string second = only_error("base: " + kFig7a + "\n" + factors + "---\nseed: 2\n");
  EXPECT_EQ(second.rfind(study_path() + ":5:1: error: ", 0), 0u) << second;
  EXPECT_NE(second.find("found a second one here"), std::string::npos) << second;
}

TEST_F(StudyFileTest, ADuplicateKeyInTheBaseIsRefusedInTheBase) {
  std::ifstream in(kFig7a);
  const std::string fig7a{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::string base = write("base.yaml", fig7a + "measurements_per_waypoint: 2\n");
  const StudyLoadResult result = load("base: base.yaml\nfactors:\n  - {key: planner.beta_max, values: [1, 2]}\n");
  ASSERT_FALSE(result.study.has_value());
  ASSERT_EQ(result.errors.size(), 1u);
  EXPECT_EQ(result.errors[0].source, base);
  EXPECT_NE(result.errors[0].message.find("duplicate key"), std::string::npos) << result.errors[0].format();
}

TEST_F(StudyFileTest, AVariantThatBreaksAWholeConfigRuleIsBlamedAtItsSetNotTheBase) {
  // fig7a is valid; one tdoa sensor is not (a difference needs two UAVs).
  const std::string error = only_error(
      key_factor_study("  - name: mix\n    variants:\n      - {name: one_tdoa, set: {\"uavs[0].sensors\": [tdoa]}}\n"));
  EXPECT_EQ(error.rfind(study_path() + ":5:32: error: point mix=one_tdoa: uavs: only one UAV has a tdoa sensor", 0), 0u)
      << error;
  EXPECT_NE(error.find("(the point's levels set uavs[0].sensors at line 5:32; the base "), std::string::npos) << error;
  EXPECT_EQ(error.find(kFig7a + ":"), std::string::npos) << "the valid base is not blamed: " << error;
}

TEST_F(StudyFileTest, AnEmptySetIsTheBaseItself) {
  const StudyLoadResult result = load(key_factor_study(
      "  - name: mix\n    variants: [{name: base, set: {}}, {name: beta5, set: {planner.beta_max: 5}}]\n"));
  ASSERT_TRUE(result.study.has_value()) << (result.errors.empty() ? "" : result.errors[0].format());
  ASSERT_EQ(result.study->points.size(), 2u);
  const ConfigLoadResult base = load_mission_config(kFig7a);
  ASSERT_TRUE(base.ok());
  EXPECT_EQ(to_yaml(result.study->points[0].config), to_yaml(*base.config));
  EXPECT_EQ(result.study->points[1].config.planner.beta_max, 5.0);
}

TEST_F(StudyFileTest, APointWhoseFileNameExceedsNameMaxIsRefusedAtLoad) {
  // Four factors of 30-byte names and 30-byte levels: a point's name is
  // 4 * 61 + 3 = 247 bytes, and points/NAME.h5.partial is 258.
  std::string factors;
  const std::string keys[] = {"planner.beta_max", "planner.min_range", "sensors.aoa.sigma_deg", "platform.speed"};
  const std::string values[] = {"10", "5000", "2.5", "30"};
  for (int f = 0; f < 4; ++f) {
    const std::string name = std::string(29, static_cast<char>('a' + f)) + "x";
    factors += "  - name: " + name + "\n    variants: [{name: " + std::string(30, 'v') + ", set: {" + keys[f] + ": " +
               values[f] + "}}]\n";
  }
  const std::string error = only_error(key_factor_study(factors));
  EXPECT_EQ(error.rfind(study_path() + ":3:3: error: factors: ", 0), 0u) << error;
  EXPECT_NE(error.find(".h5.partial, a file name of 258 bytes, more than the 255"), std::string::npos) << error;
}

TEST(StudyFiles, EveryExampleStudyLoadsWithoutWarnings) {
  int studies = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(fs::path(UAVGEO_CONFIGS_DIR) / "studies")) {
    const StudyLoadResult result = load_study(entry.path().string(), 1000);
    for (const ConfigDiagnostic& d : result.errors) ADD_FAILURE() << d.format();
    for (const ConfigDiagnostic& d : result.warnings) ADD_FAILURE() << d.format();
    ASSERT_TRUE(result.study.has_value()) << entry.path();
    EXPECT_EQ(result.study->name, entry.path().stem().string()) << "a study's name is its file's";
    ++studies;
  }
  EXPECT_GE(studies, 3);
}

}  // namespace
}  // namespace uavgeo
