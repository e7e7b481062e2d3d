// Corrupt campaign files (issue 11): a valid file with one dataset that
// indexes or is indexed damaged in place, as a flipped bit or a foreign tool
// would, must be refused with a message naming the file and that dataset —
// by CampaignFile::open for what describes the campaign, by read_trial for a
// trial's own rows — and `uavgeo summary` and `uavgeo compare` must then exit
// 2 with that message instead of reading past a table.
//
// UAVGEO_WRITE_FUZZ_SEEDS=DIR also keeps each damaged file as
// DIR/refused-<case>.h5, seeds for fuzz/corpus/campaign (which holds a
// selection: one or two for each kind of check).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <hdf5.h>
#include <zlib.h>

#include "montecarlo/synthetic_trials.hpp"
#include "support/h5_edit.hpp"
#include "support/run_process.hpp"
#include "uavgeo/config/config_yaml.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::memory_type;
using testing::RawFile;
using testing::require;
using testing::set_element;

constexpr std::int64_t kTrials = 3;
// The trial whose rows the per-trial cases damage: not the first, so that a
// check of trial 0 alone would not do.
constexpr hsize_t kDamagedTrial = 2;

// Overwrites every element of `dataset` (of the same shape).
template <typename T>
void set_all(const fs::path& path, const char* dataset, const std::vector<T>& values) {
  const RawFile file(path);
  const hid_t set = H5Dopen2(file.id(), dataset, H5P_DEFAULT);
  require(H5Dwrite(set, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          std::string("write ") + dataset);
  H5Dclose(set);
}

// Puts a contiguous dataset of another shape in the place of `dataset`.
template <typename T>
void replace_dataset(const fs::path& path, const char* dataset, const std::vector<hsize_t>& dims, T value) {
  const RawFile file(path);
  require(H5Ldelete(file.id(), dataset, H5P_DEFAULT), std::string("delete ") + dataset);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t set = H5Dcreate2(file.id(), dataset, memory_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  hsize_t elements = 1;
  for (const hsize_t d : dims) elements *= d;
  const std::vector<T> values(elements, value);
  require(H5Dwrite(set, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          std::string("write ") + dataset);
  H5Dclose(set);
  H5Sclose(space);
}

void delete_object(const fs::path& path, const char* object) {
  const RawFile file(path);
  require(H5Ldelete(file.id(), object, H5P_DEFAULT), std::string("delete ") + object);
}

template <typename T>
void set_attribute(const fs::path& path, const char* object, const char* name, T value) {
  const RawFile file(path);
  // Through its object: HDF5 1.10.8 cannot write an attribute of /trials that
  // H5Aopen_by_name opened ("can't locate open attribute").
  const hid_t owner = H5Oopen(file.id(), object, H5P_DEFAULT);
  const hid_t attribute = H5Aopen(owner, name, H5P_DEFAULT);
  require(H5Awrite(attribute, memory_type<T>(), &value), std::string("write attribute ") + name);
  H5Aclose(attribute);
  H5Oclose(owner);
}

// Rewrites a per-trial dataset as it was, chunks, filters and all, but
// without row `row`, which then reads as the fill value.
template <typename T>
void drop_row(const fs::path& path, const char* dataset, hsize_t row) {
  const RawFile file(path);
  const hid_t old_set = H5Dopen2(file.id(), dataset, H5P_DEFAULT);
  const hid_t space = H5Dget_space(old_set);
  const hid_t properties = H5Dget_create_plist(old_set);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  hsize_t row_elements = 1;
  for (std::size_t d = 1; d < dims.size(); ++d) row_elements *= dims[d];
  std::vector<T> values(dims[0] * row_elements);
  require(H5Dread(old_set, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "read a dataset");
  H5Dclose(old_set);
  require(H5Ldelete(file.id(), dataset, H5P_DEFAULT), std::string("delete ") + dataset);
  const hid_t set = H5Dcreate2(file.id(), dataset, memory_type<T>(), space, H5P_DEFAULT, properties, H5P_DEFAULT);
  const hid_t memory = H5Screate_simple(1, &row_elements, nullptr);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  count[0] = 1;
  for (hsize_t r = 0; r < dims[0]; ++r) {
    if (r == row) continue;
    start[0] = r;
    require(H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "select a row");
    require(H5Dwrite(set, memory_type<T>(), memory, space, H5P_DEFAULT, &values[r * row_elements]), "write a row");
  }
  H5Sclose(memory);
  H5Dclose(set);
  H5Pclose(properties);
  H5Sclose(space);
}

// Where row `row`'s chunk of `dataset` is stored, and its size.
std::pair<haddr_t, hsize_t> chunk_location(const fs::path& path, const char* dataset, hsize_t row) {
  const RawFile file(path);
  const hid_t set = H5Dopen2(file.id(), dataset, H5P_DEFAULT);
  const hid_t space = H5Dget_space(set);
  std::vector<hsize_t> offset(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)), 0);
  offset[0] = row;
  unsigned filter_mask = 0;
  haddr_t address = 0;
  hsize_t bytes = 0;
  require(H5Dget_chunk_info_by_coord(set, offset.data(), &filter_mask, &address, &bytes), "find a chunk");
  H5Sclose(space);
  H5Dclose(set);
  return {address, bytes};
}

// Overwrites bytes in the middle of row `row`'s compressed chunk, as a bad
// sector would: the chunk no longer inflates.
void garble_chunk(const fs::path& path, const char* dataset, hsize_t row) {
  const auto [address, bytes] = chunk_location(path, dataset, row);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(static_cast<std::streamoff>(address + bytes / 4));
  const std::string garbage(static_cast<std::size_t>(bytes / 2), '\xA5');
  file.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
}

// Flips bit `bit` of the byte at `offset`, as a bad sector or a cosmic ray would.
void flip_bit(const fs::path& path, haddr_t offset, int bit) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekg(static_cast<std::streamoff>(offset));
  char byte = 0;
  file.read(&byte, 1);
  byte = static_cast<char>(byte ^ (1 << bit));
  file.seekp(static_cast<std::streamoff>(offset));
  file.write(&byte, 1);
}

// The address of `object`'s header, whose bytes the format-1.10 checksum covers.
haddr_t header_address(const fs::path& path, const char* object) {
  const RawFile file(path);
  H5O_info_t info{};
  require(H5Oget_info_by_name2(file.id(), object, &info, H5O_INFO_BASIC, H5P_DEFAULT), "find an object header");
  return info.addr;
}

void replace_config(const fs::path& path, const std::string& yaml) {
  const RawFile file(path);
  require(H5Ldelete(file.id(), "config", H5P_DEFAULT), "delete /config");
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, yaml.size());
  H5Tset_cset(type, H5T_CSET_UTF8);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t set = H5Dcreate2(file.id(), "config", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  require(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, yaml.data()), "write /config");
  H5Dclose(set);
  H5Sclose(space);
  H5Tclose(type);
}

// The resolved YAML of the test mission after `change`.
std::string changed_config(const std::function<void(MissionConfig&)>& change) {
  MissionConfig config = testing::small_mission_config();
  change(config);
  return to_yaml(config);
}

// Where the damage is found: what describes the campaign is checked when the
// file is opened; a trial's own rows when they are read.
// reading_the_trial_only: by read_trial (replay, --paths), but in a dataset
// that neither `summary` nor `compare` reads (no statistic uses the planner's
// flags or the iteration counts; compare takes its geometric rows from the
// mission metrics, not from every trial's rows).
enum class Found { at_open, reading_the_trial, reading_the_trial_only };

struct Corruption {
  const char* name;
  std::function<void(const fs::path&)> apply;
  std::string message;  // the refusal holds this, which names the dataset
  Found found = Found::at_open;
};

void PrintTo(const Corruption& corruption, std::ostream* out) { *out << corruption.name; }

// The test mission: phases {0, 0, 0, 0, 1, 1, 1} over K = 7 epochs, U = 3
// UAVs, M = 2 measurements per waypoint, E = 2 emitters, T = 2 threats.
const std::vector<Corruption>& corruptions() {
  static const std::vector<Corruption> cases{
      {"PhaseBeyondTheEmitters", [](auto& p) { set_element<std::int32_t>(p, "/epochs/phase", {5}, 7); },
       "/epochs/phase[5] = 7, but /truth/emitters has 2 emitters"},
      {"PhaseNegative", [](auto& p) { set_element<std::int32_t>(p, "/epochs/phase", {2}, -1); },
       "/epochs/phase[2] = -1"},
      {"PhaseWithAFlippedHighBit", [](auto& p) { set_element<std::int32_t>(p, "/epochs/phase", {6}, 1 | (1 << 30)); },
       "/epochs/phase[6] = 1073741825"},
      {"PhaseOutOfOrder", [](auto& p) { set_element<std::int32_t>(p, "/epochs/phase", {2}, 1); },
       "/epochs/phase[3] = 0 after /epochs/phase[2] = 1"},
      {"PhaseNotStartingAtZero",
       [](auto& p) { set_all<std::int32_t>(p, "/epochs/phase", {1, 1, 1, 1, 1, 1, 1}); }, "/epochs/phase[0] = 1"},
      {"PhaseMissingAnEmitter",
       [](auto& p) { set_all<std::int32_t>(p, "/epochs/phase", {0, 0, 0, 0, 0, 0, 0}); },
       "/epochs/phase ends in phase 0, but /truth/emitters has 2 emitters"},
      {"PhaseOfAnotherLength", [](auto& p) { replace_dataset<std::int32_t>(p, "/epochs/phase", {6}, 0); },
       "/epochs/time has shape [7], but /epochs/phase has shape [6]"},
      {"PhaseOfAnotherRank", [](auto& p) { replace_dataset<std::int32_t>(p, "/epochs/phase", {7, 1}, 0); },
       "/epochs/phase has shape [7, 1]"},
      {"WaypointInPhaseNotCounting",
       [](auto& p) { set_element<std::int32_t>(p, "/epochs/waypoint_in_phase", {5}, 3); },
       "/epochs/waypoint_in_phase[5] = 3, but epoch 5 is waypoint 1 of phase 1"},
      {"WaypointInPhaseNotRestarting",
       [](auto& p) { set_element<std::int32_t>(p, "/epochs/waypoint_in_phase", {4}, 4); },
       "/epochs/waypoint_in_phase[4] = 4, but epoch 4 is waypoint 0 of phase 1"},
      {"WaypointInPhaseShort",
       [](auto& p) { replace_dataset<std::int32_t>(p, "/epochs/waypoint_in_phase", {3}, 0); },
       "/epochs/waypoint_in_phase has shape [3], but /epochs/phase has shape [7]"},
      {"TimeNaN", [](auto& p) { set_element<double>(p, "/epochs/time", {3}, kNaN); }, "/epochs/time[3] = nan"},
      {"TimeGoingBack", [](auto& p) { set_element<double>(p, "/epochs/time", {4}, 10.0); },
       "/epochs/time[4] = 10 is not after /epochs/time[3] = 90"},
      {"TimeBeforeTheStart", [](auto& p) { set_element<double>(p, "/epochs/time", {0}, -30.0); },
       "/epochs/time[0] = -30"},
      {"BetaNegative", [](auto& p) { set_element<double>(p, "/epochs/beta", {1}, -0.5); }, "/epochs/beta[1] = -0.5"},
      {"BetaInfinite",
       [](auto& p) { set_element<double>(p, "/epochs/beta", {6}, std::numeric_limits<double>::infinity()); },
       "/epochs/beta[6] = inf"},
      {"EmittersFewer", [](auto& p) { replace_dataset<double>(p, "/truth/emitters", {1, 2}, 0.0); },
       "/epochs/phase[4] = 1, but /truth/emitters has 1 emitter"},
      {"EmittersMore", [](auto& p) { replace_dataset<double>(p, "/truth/emitters", {3, 2}, 0.0); },
       "/epochs/phase ends in phase 1, but /truth/emitters has 3 emitters"},
      {"EmittersOfThreeColumns", [](auto& p) { replace_dataset<double>(p, "/truth/emitters", {2, 3}, 0.0); },
       "/truth/emitters has shape [2, 3]"},
      {"EmitterNaN", [](auto& p) { set_element<double>(p, "/truth/emitters", {1, 0}, kNaN); },
       "/truth/emitters[1] = (nan, 50000)"},
      {"EmitterMoved", [](auto& p) { set_element<double>(p, "/truth/emitters", {0, 1}, 5.0); },
       "/truth/emitters[0] = (0, 5), but /config puts emitter 0 at (0, 0)"},
      {"ThreatsOfTwoColumns", [](auto& p) { replace_dataset<double>(p, "/truth/threats", {2, 2}, 0.0); },
       "/truth/threats has shape [2, 2]"},
      {"ThreatKappaNegative", [](auto& p) { set_element<double>(p, "/truth/threats", {1, 2}, -1.0); },
       "/truth/threats[1] = (-25000, 2000, -1)"},
      {"ThreatsFewerThanConfigured", [](auto& p) { replace_dataset<double>(p, "/truth/threats", {1, 3}, 1.0); },
       "/truth/threats has 1 threat, but /config has 2"},
      {"TrialsAttributeZero", [](auto& p) { set_attribute<std::int64_t>(p, "/", "trials", 0); },
       "the attribute trials of / = 0"},
      {"TrialsAttributeLarger", [](auto& p) { set_attribute<std::int64_t>(p, "/", "trials", kTrials + 1); },
       "/trials/uav_positions has shape [3, 8, 3, 2], but N = 4"},
      {"UavsAttributeZero", [](auto& p) { set_attribute<std::int32_t>(p, "/trials", "uavs", 0); },
       "the attribute uavs of /trials = 0"},
      {"UavsAttributeLarger", [](auto& p) { set_attribute<std::int32_t>(p, "/trials", "uavs", 4); },
       "the attribute uavs of /trials = 4, but /config has 3 UAVs"},
      {"MeasurementsAttributeZero",
       [](auto& p) { set_attribute<std::int32_t>(p, "/trials", "measurements_per_waypoint", 0); },
       "the attribute measurements_per_waypoint of /trials = 0"},
      {"FormatVersionZero", [](auto& p) { set_attribute<std::int32_t>(p, "/", "format_version", 0); },
       "format version 0"},
      {"EstimateOfAnotherShape", [](auto& p) { replace_dataset<double>(p, "/trials/estimate", {3, 7, 3}, 0.0); },
       "/trials/estimate has shape [3, 7, 3]"},
      {"CovarianceOfAnotherShape",
       [](auto& p) { replace_dataset<double>(p, "/trials/covariance", {3, 7, 2}, 0.0); },
       "/trials/covariance has shape [3, 7, 2]"},
      {"CovarianceMissing", [](auto& p) { delete_object(p, "/trials/covariance"); },
       "/trials/covariance is missing, but a campaign file of format " + std::to_string(kCampaignFormatVersion)},
      {"MissionMetricMissing", [](auto& p) { delete_object(p, "/trials/final_gaps"); },
       "/trials/final_gaps is missing, but a campaign file of format " + std::to_string(kCampaignFormatVersion)},
      {"CompletedLonger", [](auto& p) { replace_dataset<std::uint8_t>(p, "/trials/completed", {4}, 1); },
       "/trials/completed has shape [4]"},
      {"CompletedTwo", [](auto& p) { set_element<std::uint8_t>(p, "/trials/completed", {1}, 2); },
       "/trials/completed[1] = 2"},
      {"CompletedWithoutItsRows", [](auto& p) { drop_row<double>(p, "/trials/crlb", kDamagedTrial); },
       "/trials/completed marks 3 trials completed, but /trials/crlb holds rows of 2"},
      {"SummaryShort", [](auto& p) { replace_dataset<double>(p, "/summary/mse", {6}, 1.0); },
       "/summary/mse has shape [6]"},
      {"SummaryCountAboveTheTrials",
       [](auto& p) { set_element<std::int64_t>(p, "/summary/trials_with_estimate", {2}, 9); },
       "/summary/trials_with_estimate[2] = 9"},
      {"SummaryCountNegative", [](auto& p) { set_element<std::int64_t>(p, "/summary/trials_with_crlb", {0}, -1); },
       "/summary/trials_with_crlb[0] = -1"},
      {"SummaryNeesShort", [](auto& p) { replace_dataset<double>(p, "/summary/nees_crlb", {6}, 2.0); },
       "/summary/nees_crlb has shape [6]"},
      {"SummaryNeesCountAboveTheTrials",
       [](auto& p) { set_element<std::int64_t>(p, "/summary/trials_with_nees", {4}, 9); },
       "/summary/trials_with_nees[4] = 9"},
      {"SummaryNeesMissing", [](auto& p) { delete_object(p, "/summary/trials_with_nees_crlb"); },
       "trials_with_nees_crlb"},
      {"ConfigUnparsable", [](auto& p) { replace_config(p, "uavs: [oops\n"); }, "/config does not parse"},
      {"ConfigWithOtherWaypoints",
       [](auto& p) { replace_config(p, changed_config([](MissionConfig& c) { c.emitters[0].waypoints = 5; })); },
       "/config gives emitter 0 5 waypoints, but /epochs/phase has 4 epochs of phase 0"},
      {"ConfigWithFewerUavs",
       [](auto& p) { replace_config(p, changed_config([](MissionConfig& c) { c.uavs.pop_back(); })); },
       "the attribute uavs of /trials = 3, but /config has 2 UAVs"},
      {"ConfigWithOtherRepeats",
       [](auto& p) { replace_config(p, changed_config([](MissionConfig& c) { c.measurements_per_waypoint = 1; })); },
       "the attribute measurements_per_waypoint of /trials = 2, but /config has 1"},
      {"ConfigOfAnotherMission",
       [](auto& p) { replace_config(p, changed_config([](MissionConfig& c) { c.name = "other"; })); },
       "the attribute name of / = \"synthetic\", but /config names the mission \"other\""},
      {"StatusNoCode",
       [](auto& p) { set_element<std::int8_t>(p, "/trials/estimator_status", {kDamagedTrial, 3}, 9); },
       "/trials/estimator_status[2, 3] = 9", Found::reading_the_trial},
      {"StatusNegative",
       [](auto& p) { set_element<std::int8_t>(p, "/trials/estimator_status", {kDamagedTrial, 0}, -7); },
       "/trials/estimator_status[2, 0] = -7", Found::reading_the_trial},
      {"TerminationNoCode",
       [](auto& p) { set_element<std::int8_t>(p, "/trials/estimator_termination", {kDamagedTrial, 5}, 8); },
       "/trials/estimator_termination[2, 5] = 8, but an estimator termination is -1 (trial not run) or one of the "
       "codes its attributes document, 0 to 7",
       Found::reading_the_trial},
      {"TerminationNegative",
       [](auto& p) { set_element<std::int8_t>(p, "/trials/estimator_termination", {kDamagedTrial, 0}, -2); },
       "/trials/estimator_termination[2, 0] = -2", Found::reading_the_trial},
      {"ProjectedUndocumentedBit",
       [](auto& p) { set_element<std::uint8_t>(p, "/trials/projected", {kDamagedTrial, 1, 2}, 16 | 1); },
       "/trials/projected[2, 1, 2] = 17", Found::reading_the_trial_only},
      {"ChunkThatDoesNotInflate", [](auto& p) { garble_chunk(p, "/trials/estimate", kDamagedTrial); },
       "HDF5: cannot read rows 2 to 2 of dataset /trials/estimate", Found::reading_the_trial},
      {"IterationsNegative",
       [](auto& p) { set_element<std::int32_t>(p, "/trials/estimator_iterations", {kDamagedTrial, 6}, -3); },
       "/trials/estimator_iterations[2, 6] = -3", Found::reading_the_trial_only},
      {"WaypointsToMinRangeBelowNever",
       [](auto& p) { set_element<std::int32_t>(p, "/trials/waypoints_to_min_range", {kDamagedTrial, 1}, -5); },
       "/trials/waypoints_to_min_range[2, 1] = -5, but a waypoint index is >= 0, or -1", Found::reading_the_trial},
  };
  return cases;
}

// A finished campaign of three trials, stored in full, with its /summary.
class CampaignFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->name()) + "_" + std::to_string(getpid());
    std::replace(name.begin(), name.end(), '/', '_');
    directory_ = fs::temp_directory_path() / ("uavgeo_corrupt_" + name);
    fs::remove_all(directory_);
    fs::create_directories(directory_);
    path_ = directory_ / "campaign.h5";
    const MissionConfig config = testing::small_mission_config();
    CampaignFile out =
        CampaignFile::create(path_, CampaignHeader::from_config(config, 5, kTrials, StoreMode::full), false);
    for (std::int64_t n = 0; n < kTrials; ++n) {
      TrialRecord record;
      testing::fill_synthetic_trial(config, TrialNoise(5, static_cast<std::uint64_t>(n)), record);
      out.write_trial(n, record);
    }
    out.write_statistics(compute_epoch_statistics(out));
    out.close();
  }
  void TearDown() override { fs::remove_all(directory_); }

  // The refusal of the damaged file, empty if it reads.
  std::string refusal() const {
    try {
      const CampaignFile file = CampaignFile::open(path_, false);
      TrialRecord record;
      file.read_trial(static_cast<std::int64_t>(kDamagedTrial), record);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return {};
  }

  testing::ProcessResult run(const std::string& command) const {
    return testing::run_process({UAVGEO_EXECUTABLE, command, path_.string()}, directory_);
  }

  fs::path directory_;
  fs::path path_;
};

class CorruptFile : public CampaignFixture, public ::testing::WithParamInterface<Corruption> {};

TEST_F(CampaignFixture, UndamagedFileIsReadAndSummarized) {
  EXPECT_EQ(refusal(), "");
  for (const char* command : {"summary", "compare"}) {
    const testing::ProcessResult result = run(command);
    EXPECT_EQ(result.exit_code, 0) << command << ": " << result.err;
  }
}

TEST_P(CorruptFile, IsRefusedNamingTheDataset) {
  const Corruption& corruption = GetParam();
  corruption.apply(path_);
  if (const char* seeds = std::getenv("UAVGEO_WRITE_FUZZ_SEEDS")) {
    fs::copy_file(path_, fs::path(seeds) / ("refused-" + std::string(corruption.name) + ".h5"),
                  fs::copy_options::overwrite_existing);
  }
  const std::string message = refusal();
  EXPECT_NE(message.find(path_.string()), std::string::npos) << message;
  EXPECT_NE(message.find(corruption.message), std::string::npos) << message;
  if (corruption.found == Found::at_open) {
    EXPECT_THROW(CampaignFile::open(path_, true), std::runtime_error);
  } else {
    EXPECT_NO_THROW(CampaignFile::open(path_, false));
  }
}

TEST_P(CorruptFile, SummaryAndCompareExitTwoNamingTheDataset) {
  const Corruption& corruption = GetParam();
  corruption.apply(path_);
  // `summary` reads no trial's own rows: the statistics are in /summary.
  if (corruption.found == Found::reading_the_trial_only) {
    // What reads the trial's every row refuses it.
    const testing::ProcessResult result = testing::run_process(
        {UAVGEO_EXECUTABLE, "replay", path_.string(), "--trial", std::to_string(kDamagedTrial)}, directory_);
    EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
    EXPECT_NE(result.err.find(corruption.message), std::string::npos) << result.err;
    return;
  }
  const std::vector<std::string> commands =
      corruption.found == Found::at_open ? std::vector<std::string>{"summary", "compare"}
                                         : std::vector<std::string>{"compare"};
  for (const std::string& command : commands) {
    SCOPED_TRACE(command);
    const testing::ProcessResult result = run(command);
    EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
    EXPECT_NE(result.err.find(corruption.message), std::string::npos) << result.err;
  }
}

// SPEC §17: one flipped bit, in a trial's chunk or in the metadata, is an
// error naming the file and the dataset — not a silent value. A bit in the
// middle of a deflated chunk often still inflates, to other numbers; the
// chunk's Fletcher-32 is what catches it.
TEST_F(CampaignFixture, AFlippedBitInAChunkIsAnErrorNamingTheDataset) {
  const auto [address, bytes] = chunk_location(path_, "/trials/estimate", kDamagedTrial);
  flip_bit(path_, address + bytes / 2, 3);
  const std::string message = refusal();
  EXPECT_NE(message.find(path_.string()), std::string::npos) << message;
  EXPECT_NE(message.find("/trials/estimate"), std::string::npos) << message;
  EXPECT_NE(message.find("rows 2 to 2"), std::string::npos) << message;
  for (const char* command : {"summary", "compare"}) {
    SCOPED_TRACE(command);
    const testing::ProcessResult result = run(command);
    EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
    EXPECT_NE(result.err.find(path_.string()), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("/trials/estimate"), std::string::npos) << result.err;
  }
}

TEST_F(CampaignFixture, AFlippedBitInTheMetadataIsAnErrorNamingTheDataset) {
  // Past the header's signature and version, into its messages.
  flip_bit(path_, header_address(path_, "/trials/estimate") + 24, 5);
  const std::string message = refusal();
  EXPECT_NE(message.find(path_.string()), std::string::npos) << message;
  EXPECT_NE(message.find("/trials/estimate"), std::string::npos) << message;
  // HDF5 1.10 leaks what it had read when H5Dopen2 meets a corrupt object
  // header, a defect of its own that fuzz/sanitizer_defaults.cpp suppresses
  // for the fuzzers and for this test; a sanitized summary would exit 1 for
  // that leak instead of 2 for the refusal, so its leak check is off.
  const char* const asan_options = std::getenv("ASAN_OPTIONS");
  const std::string saved = asan_options ? asan_options : "";
  ::setenv("ASAN_OPTIONS", (saved + ":detect_leaks=0").c_str(), 1);
  const testing::ProcessResult result = run("summary");
  ::setenv("ASAN_OPTIONS", saved.c_str(), 1);
  EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
  EXPECT_NE(result.err.find(path_.string()), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("/trials/estimate"), std::string::npos) << result.err;
}

// The chunks the writer filters by hand are those HDF5's own pipeline would
// store: read back through it, checksum verified, they give the record.
TEST_F(CampaignFixture, TrialChunksCarryHdf5sOwnFletcher32) {
  const RawFile file(path_);
  const hid_t set = H5Dopen2(file.id(), "/trials/estimate", H5P_DEFAULT);
  const hid_t properties = H5Dget_create_plist(set);
  ASSERT_EQ(H5Pget_nfilters(properties), 3);
  unsigned flags = 0;
  std::size_t values = 0;
  char name[64];
  unsigned config = 0;
  EXPECT_EQ(H5Pget_filter2(properties, 2, &flags, &values, nullptr, sizeof name, name, &config), H5Z_FILTER_FLETCHER32);
  EXPECT_EQ(H5Pget_filter2(properties, 0, &flags, &values, nullptr, sizeof name, name, &config), H5Z_FILTER_SHUFFLE);
  const MissionConfig mission = testing::small_mission_config();
  std::vector<double> stored(static_cast<std::size_t>(kTrials * mission.total_epochs() * 2));
  ASSERT_GE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, stored.data()), 0);
  // HDF5 filters the same values itself, with the same pipeline: its chunks
  // and the writer's inflate (zlib, as HDF5's filter does) to the same
  // shuffled bytes; the deflated bytes differ, the writer's being
  // libdeflate's. The writer's checksum is HDF5's Fletcher-32 of its
  // deflated bytes, in HDF5's byte order (which its reader would accept
  // either way round): that of a byte dataset holding them with only that filter.
  const fs::path own = directory_ / "hdf5s-own.h5";
  const hid_t own_file = H5Fcreate(own.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t space = H5Dget_space(set);
  const hid_t own_set =
      H5Dcreate2(own_file, "estimate", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, properties, H5P_DEFAULT);
  ASSERT_GE(H5Dwrite(own_set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, stored.data()), 0);
  for (hsize_t n = 0; n < static_cast<hsize_t>(kTrials); ++n) {
    const std::array<hsize_t, 3> offset{n, 0, 0};
    const auto raw_chunk = [&](hid_t dataset) {
      hsize_t bytes = 0;
      H5Dget_chunk_storage_size(dataset, offset.data(), &bytes);
      std::vector<unsigned char> chunk(static_cast<std::size_t>(bytes));
      std::uint32_t mask = 0;
      EXPECT_GE(H5Dread_chunk(dataset, H5P_DEFAULT, offset.data(), &mask, chunk.data()), 0);
      return chunk;
    };
    const std::size_t shuffled_bytes = static_cast<std::size_t>(mission.total_epochs()) * 2 * sizeof(double);
    const auto inflated = [&](const std::vector<unsigned char>& chunk) {
      std::vector<unsigned char> out(shuffled_bytes);
      uLongf size = static_cast<uLongf>(out.size());
      EXPECT_EQ(uncompress(out.data(), &size, chunk.data(), static_cast<uLong>(chunk.size() - 4)), Z_OK);
      EXPECT_EQ(size, out.size());
      return out;
    };
    const auto trailer = [](const std::vector<unsigned char>& chunk) {
      return std::vector<unsigned char>(chunk.end() - 4, chunk.end());
    };
    const auto hdf5s_checksum = [&](const std::vector<unsigned char>& chunk) {
      const hsize_t bytes = chunk.size() - 4;
      const hid_t checksummed = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(checksummed, 1, &bytes);
      H5Pset_fletcher32(checksummed);
      const hid_t byte_space = H5Screate_simple(1, &bytes, nullptr);
      const std::string name = "checksum-" + std::to_string(n);
      const hid_t payload =
          H5Dcreate2(own_file, name.c_str(), H5T_NATIVE_UCHAR, byte_space, H5P_DEFAULT, checksummed, H5P_DEFAULT);
      EXPECT_GE(H5Dwrite(payload, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, chunk.data()), 0);
      const hsize_t origin = 0;
      std::vector<unsigned char> stored_chunk(static_cast<std::size_t>(bytes) + 4);
      std::uint32_t mask = 0;
      EXPECT_GE(H5Dread_chunk(payload, H5P_DEFAULT, &origin, &mask, stored_chunk.data()), 0);
      H5Dclose(payload);
      H5Sclose(byte_space);
      H5Pclose(checksummed);
      return trailer(stored_chunk);
    };
    const std::vector<unsigned char> written = raw_chunk(set), hdf5s = raw_chunk(own_set);
    ASSERT_GT(written.size(), 4u);
    ASSERT_GT(hdf5s.size(), 4u);
    EXPECT_EQ(inflated(written), inflated(hdf5s)) << "trial " << n;
    EXPECT_EQ(trailer(written), hdf5s_checksum(written)) << "trial " << n;
  }
  H5Dclose(own_set);
  H5Sclose(space);
  H5Fclose(own_file);
  H5Pclose(properties);
  H5Dclose(set);
  for (std::int64_t n = 0; n < kTrials; ++n) {
    TrialRecord record;
    testing::fill_synthetic_trial(mission, TrialNoise(5, static_cast<std::uint64_t>(n)), record);
    for (std::size_t k = 0; k < record.estimates.size(); ++k) {
      const std::size_t at = (static_cast<std::size_t>(n) * record.estimates.size() + k) * 2;
      EXPECT_EQ(std::memcmp(&stored[at], record.estimates[k].data(), 2 * sizeof(double)), 0) << n << ", " << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Datasets, CorruptFile, ::testing::ValuesIn(corruptions()),
                         [](const ::testing::TestParamInfo<Corruption>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace uavgeo
