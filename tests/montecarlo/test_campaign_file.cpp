// The campaign file layer: every dataset of SPEC §11 written and read back,
// fill values of trials not yet run, the store modes, resume checks, and the
// older formats (the statistics themselves: test_epoch_statistics.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "montecarlo/synthetic_campaign_test.hpp"
#include "support/run_process.hpp"
#include "support/test_files.hpp"
#include "uavgeo/analysis/campaign_report.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_datasets.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;

using CampaignFileTest = testing::SyntheticCampaignTest;
using testing::same_bytes;

// Every field of the record (kTrialFields), bit for bit, as the file stores it.
void expect_same_record(const TrialRecord& read, const TrialRecord& written) {
  std::vector<double> scratch_read, scratch_written;
  for (const TrialField& field : kTrialFields) {
    const std::span<const std::byte> a = field.row(read, scratch_read);
    const std::span<const std::byte> b = field.row(written, scratch_written);
    EXPECT_FALSE(b.empty()) << field.name << ": the synthetic trial leaves it empty";
    EXPECT_TRUE(std::ranges::equal(a, b)) << field.name;
  }
}

bool h5_has(const fs::path& path, const char* object) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const bool found = H5Lexists(file, "trials", H5P_DEFAULT) > 0 && H5Lexists(file, object, H5P_DEFAULT) > 0;
  H5Fclose(file);
  return found;
}

TEST_F(CampaignFileTest, HeaderFromConfigDescribesTheMission) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 42, 5, StoreMode::full);
  EXPECT_EQ(header.num_epochs(), 7);
  EXPECT_EQ(header.num_uavs, 3);
  EXPECT_EQ(header.repeats, 2);
  EXPECT_EQ(header.slots, (std::vector<SensorKind>{SensorKind::aoa, SensorKind::scan}));
  EXPECT_EQ(header.format_version, kCampaignFormatVersion);
  EXPECT_EQ(header.emitters.size(), 2u);
  EXPECT_EQ(header.threats.size(), 2u);
  EXPECT_EQ(header.config_yaml, to_yaml(config_));
  EXPECT_EQ(header.mission_name, "synthetic");
  // ISO 8601 UTC: 2024-05-01T12:34:56Z
  ASSERT_EQ(header.created.size(), 20u);
  EXPECT_EQ(header.created[10], 'T');
  EXPECT_EQ(header.created.back(), 'Z');
  EXPECT_FALSE(header.version.empty());
  EXPECT_FALSE(header.git_revision.empty());
}

TEST_F(CampaignFileTest, EveryDatasetRoundTrips) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 42, 5, StoreMode::full);
  {
    CampaignFile out = CampaignFile::create(file("c.h5"), header, false);
    for (std::int64_t n : {4, 0, 2}) out.write_trial(n, synthetic_trial(n));
    out.close();
  }
  const CampaignFile in = CampaignFile::open(file("c.h5"), false);
  const CampaignHeader& read = in.header();
  EXPECT_EQ(read.seed, header.seed);
  EXPECT_EQ(read.trials, header.trials);
  EXPECT_EQ(read.store, StoreMode::full);
  EXPECT_EQ(read.config_yaml, header.config_yaml);
  EXPECT_EQ(read.mission_name, header.mission_name);
  EXPECT_EQ(read.num_uavs, header.num_uavs);
  EXPECT_EQ(read.repeats, header.repeats);
  EXPECT_EQ(read.slots, header.slots);
  EXPECT_EQ(read.format_version, kCampaignFormatVersion);
  EXPECT_EQ(read.epochs.phase, header.epochs.phase);
  EXPECT_EQ(read.epochs.waypoint_in_phase, header.epochs.waypoint_in_phase);
  EXPECT_TRUE(same_bytes(read.epochs.time, header.epochs.time));
  EXPECT_TRUE(same_bytes(read.epochs.beta, header.epochs.beta));
  ASSERT_EQ(read.emitters.size(), header.emitters.size());
  for (std::size_t e = 0; e < read.emitters.size(); ++e) EXPECT_EQ(read.emitters[e], header.emitters[e]);
  ASSERT_EQ(read.threats.size(), header.threats.size());
  for (std::size_t t = 0; t < read.threats.size(); ++t) {
    EXPECT_EQ(read.threats[t].position, header.threats[t].position);
    EXPECT_EQ(read.threats[t].kappa, header.threats[t].kappa);
  }
  EXPECT_EQ(read.version, header.version);
  EXPECT_EQ(read.git_revision, header.git_revision);
  EXPECT_EQ(read.created, header.created);

  EXPECT_EQ(in.completed(), (std::vector<std::uint8_t>{1, 0, 1, 0, 1}));
  for (std::int64_t n : {0, 2, 4}) {
    SCOPED_TRACE(n);
    TrialRecord record;
    in.read_trial(n, record);
    expect_same_record(record, synthetic_trial(n));
  }
  // A trial never written reads as the fill values.
  TrialRecord missing;
  in.read_trial(1, missing);
  for (const Vec2& estimate : missing.estimates) EXPECT_TRUE(estimate.array().isNaN().all());
  for (const Mat2& covariance : missing.covariance) EXPECT_TRUE(covariance.array().isNaN().all());
  for (const Vec2& position : missing.uav_positions) EXPECT_TRUE(position.array().isNaN().all());
  for (std::int8_t status : missing.estimator_status) EXPECT_EQ(status, -1);
  for (std::int8_t termination : missing.estimator_termination) EXPECT_EQ(termination, -1);
  EXPECT_FALSE(in.statistics().has_value());
}

// A growing campaign carries its trials into a file of more trials: the
// chunks are one trial each, whatever N is.
TEST_F(CampaignFileTest, CopyTrialCarriesTrialsIntoACampaignOfMoreTrials) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 42, 4, StoreMode::full);
  {
    CampaignFile out = CampaignFile::create(file("small.h5"), header, false);
    for (std::int64_t n : {0, 1, 3}) out.write_trial(n, synthetic_trial(n));
    out.close();
  }
  const CampaignFile small = CampaignFile::open(file("small.h5"), false);
  CampaignHeader grown_header = header;
  grown_header.trials = 9;
  {
    CampaignFile grown = CampaignFile::create(file("grown.h5"), grown_header, false);
    for (std::int64_t n = 0; n < grown_header.trials; ++n) {
      // Neither a trial never run there nor one beyond its trials is carried.
      EXPECT_EQ(grown.copy_trial(small, n), n == 0 || n == 1 || n == 3) << n;
    }
    CampaignHeader other = header;
    other.seed = 43;
    CampaignFile unrelated = CampaignFile::create(file("other.h5"), other, false);
    EXPECT_THROW(unrelated.copy_trial(small, 0), std::logic_error);
    grown.close();
  }
  const CampaignFile grown = CampaignFile::open(file("grown.h5"), false);
  EXPECT_EQ(grown.header().trials, 9);
  EXPECT_EQ(grown.completed(), (std::vector<std::uint8_t>{1, 1, 0, 1, 0, 0, 0, 0, 0}));
  for (std::int64_t n : {0, 1, 3}) {
    SCOPED_TRACE(n);
    TrialRecord record;
    grown.read_trial(n, record);
    expect_same_record(record, synthetic_trial(n));
  }
}

TEST_F(CampaignFileTest, CrlbIsStoredRowMajor) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 1, 1, StoreMode::full);
  TrialRecord record = synthetic_trial(0);
  record.crlb[0] << 1.0, 2.0, 3.0, 4.0;  // not symmetric, to see the order
  {
    CampaignFile out = CampaignFile::create(file("c.h5"), header, false);
    out.write_trial(0, record);
    out.close();
  }
  const hid_t h5file = H5Fopen(file("c.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dataset = H5Dopen2(h5file, "/trials/crlb", H5P_DEFAULT);
  std::vector<double> values(static_cast<std::size_t>(4 * header.num_epochs()));
  H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(dataset);
  H5Fclose(h5file);
  EXPECT_EQ((std::vector<double>(values.begin(), values.begin() + 4)), (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
}

TEST_F(CampaignFileTest, EstimatorStatusCodesAreDocumentedInTheFile) {
  CampaignFile::create(file("c.h5"), CampaignHeader::from_config(config_, 1, 1, StoreMode::full), false).close();
  const hid_t h5file = H5Fopen(file("c.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dataset = H5Dopen2(h5file, "/trials/estimator_status", H5P_DEFAULT);
  for (EstimatorStatus status : {EstimatorStatus::converged, EstimatorStatus::insufficient_data,
                                 EstimatorStatus::singular_geometry, EstimatorStatus::solver_failure,
                                 EstimatorStatus::not_converged}) {
    const std::string name(to_string(status));
    SCOPED_TRACE(name);
    const hid_t attribute = H5Aopen(dataset, name.c_str(), H5P_DEFAULT);
    ASSERT_GE(attribute, 0);
    std::int8_t code = -1;
    H5Aread(attribute, H5T_NATIVE_INT8, &code);
    H5Aclose(attribute);
    EXPECT_EQ(code, static_cast<std::int8_t>(status));
  }
  H5Dclose(dataset);
  H5Fclose(h5file);
}

// Every termination code by name, as its status's are, in both store modes.
TEST_F(CampaignFileTest, EstimatorTerminationCodesAreDocumentedInTheFile) {
  for (const StoreMode store : {StoreMode::full, StoreMode::summary}) {
    SCOPED_TRACE(to_string(store));
    CampaignFile::create(file("t.h5"), CampaignHeader::from_config(config_, 1, 1, store), true).close();
    const hid_t h5file = H5Fopen(file("t.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t dataset = H5Dopen2(h5file, "/trials/estimator_termination", H5P_DEFAULT);
    ASSERT_GE(dataset, 0);
    for (const EstimatorTermination termination : kEstimatorTerminations) {
      const std::string name(to_string(termination));
      SCOPED_TRACE(name);
      const hid_t attribute = H5Aopen(dataset, name.c_str(), H5P_DEFAULT);
      ASSERT_GE(attribute, 0);
      std::int8_t code = -1;
      H5Aread(attribute, H5T_NATIVE_INT8, &code);
      H5Aclose(attribute);
      EXPECT_EQ(code, static_cast<std::int8_t>(termination));
    }
    const hid_t codes = H5Aopen(dataset, "codes", H5P_DEFAULT);
    EXPECT_GE(codes, 0);
    H5Aclose(codes);
    H5Dclose(dataset);
    H5Fclose(h5file);
  }
}

TEST_F(CampaignFileTest, SummaryStoreDropsTrajectoriesAndMeasurements) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, 2, StoreMode::summary);
  {
    CampaignFile out = CampaignFile::create(file("s.h5"), header, false);
    out.write_trial(1, synthetic_trial(1));
    out.close();
  }
  // The trajectories, measurements and projections go; the estimates, the
  // CRLBs, the covariances (NEES needs them) and the mission metrics stay.
  for (const TrialDatasetSpec& spec : kTrialDatasets) {
    const std::string path = "/trials/" + std::string(spec.name);
    EXPECT_EQ(h5_has(file("s.h5"), path.c_str()), !spec.full_only) << path;
  }
  const CampaignFile in = CampaignFile::open(file("s.h5"), false);
  EXPECT_TRUE(in.has_mission_metrics());
  EXPECT_EQ(in.header().store, StoreMode::summary);
  TrialRecord record;
  in.read_trial(1, record);
  const TrialRecord written = synthetic_trial(1);
  EXPECT_TRUE(same_bytes(record.estimates, written.estimates));
  EXPECT_TRUE(same_bytes(record.crlb, written.crlb));
  EXPECT_TRUE(same_bytes(record.covariance, written.covariance));
  EXPECT_EQ(record.estimator_status, written.estimator_status);
  EXPECT_EQ(record.estimator_termination, written.estimator_termination);
  for (const Vec2& position : record.uav_positions) EXPECT_TRUE(position.array().isNaN().all());
  // The metrics are the full trial's, not recomputed from the NaN positions.
  EXPECT_TRUE(same_bytes(record.min_threat_clearance, written.min_threat_clearance));
  EXPECT_TRUE(same_bytes(record.min_uav_separation, written.min_uav_separation));
  EXPECT_EQ(record.waypoints_to_min_range, written.waypoints_to_min_range);
  EXPECT_TRUE(same_bytes(record.final_gaps, written.final_gaps));
  EXPECT_TRUE(std::ranges::all_of(record.min_uav_separation, [](double d) { return std::isfinite(d); }));
  TrialRecord metrics;
  in.read_mission_metrics(1, metrics);
  EXPECT_TRUE(same_bytes(metrics.min_uav_separation, written.min_uav_separation));
  EXPECT_TRUE(same_bytes(metrics.final_gaps, written.final_gaps));
}

TEST_F(CampaignFileTest, MissionWithoutThreatsStoresAnEmptyTable) {
  config_.threats.clear();
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, 1, StoreMode::full);
  {
    CampaignFile out = CampaignFile::create(file("t.h5"), header, false);
    out.write_trial(0, synthetic_trial(0));
    out.close();
  }
  const CampaignFile in = CampaignFile::open(file("t.h5"), false);
  EXPECT_TRUE(in.header().threats.empty());
  // HDF5 cannot chunk a row of no threats: the dataset is absent, the others kept.
  EXPECT_FALSE(h5_has(file("t.h5"), "/trials/min_threat_clearance"));
  EXPECT_TRUE(h5_has(file("t.h5"), "/trials/min_uav_separation"));
  TrialRecord record;
  in.read_trial(0, record);
  EXPECT_TRUE(record.min_threat_clearance.empty());
  EXPECT_TRUE(same_bytes(record.final_gaps, synthetic_trial(0).final_gaps));
}

TEST_F(CampaignFileTest, CreateRefusesAnExistingFileUnlessOverwriting) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, 1, StoreMode::full);
  CampaignFile::create(file("e.h5"), header, false).close();
  EXPECT_THROW(CampaignFile::create(file("e.h5"), header, false), std::runtime_error);
  EXPECT_NO_THROW(CampaignFile::create(file("e.h5"), header, true).close());
}

TEST_F(CampaignFileTest, OpenRejectsFilesThatAreNotCampaigns) {
  std::ofstream(file("text.h5")) << "not HDF5\n";
  EXPECT_THROW(CampaignFile::open(file("text.h5"), false), std::runtime_error);
  const hid_t other = H5Fcreate(file("other.h5").c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(other);
  try {
    CampaignFile::open(file("other.h5"), false);
    FAIL() << "opened an HDF5 file that is no campaign";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a uavgeo campaign"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CampaignFile::open(file("absent.h5"), false), std::runtime_error);
}

TEST_F(CampaignFileTest, ResumeMismatchNamesWhatDiffers) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, 10, StoreMode::full);
  EXPECT_EQ(resume_mismatch(header, header), "");
  CampaignHeader other = header;
  other.seed = 4;
  EXPECT_NE(resume_mismatch(header, other).find("--seed 3"), std::string::npos);
  other = header;
  other.trials = 11;
  EXPECT_NE(resume_mismatch(header, other).find("--trials 10"), std::string::npos);
  other = header;
  other.store = StoreMode::summary;
  EXPECT_NE(resume_mismatch(header, other).find("--store full"), std::string::npos);
  MissionConfig changed = config_;
  changed.planner.beta_max = 7.5;
  other = CampaignHeader::from_config(changed, 3, 10, StoreMode::full);
  const std::string message = resume_mismatch(header, other);
  EXPECT_NE(message.find("different configuration"), std::string::npos) << message;
  EXPECT_NE(message.find("7.5"), std::string::npos) << message;
  // The creation time is no part of the identity of a campaign.
  other = header;
  other.created = "2000-01-01T00:00:00Z";
  EXPECT_EQ(resume_mismatch(header, other), "");
  // Nor is the trial count, when a campaign grows; the rest is.
  other = header;
  other.trials = 11;
  EXPECT_EQ(campaign_mismatch(header, other), "");
  other.seed = 4;
  EXPECT_NE(campaign_mismatch(header, other).find("--seed 3"), std::string::npos);
  other = CampaignHeader::from_config(changed, 3, 11, StoreMode::full);
  EXPECT_NE(campaign_mismatch(header, other).find("different configuration"), std::string::npos);
}


// The per-trial and /summary datasets format `version` added, by path.
std::vector<std::string> datasets_added_in(int version) {
  std::vector<std::string> paths;
  for (const TrialDatasetSpec& spec : kTrialDatasets)
    if (spec.first_format == version) paths.push_back("/trials/" + std::string(spec.name));
  for (const SummaryDataset& spec : kSummaryDatasets)
    if (spec.first_format == version) paths.push_back("/summary/" + std::string(spec.name));
  return paths;
}

TEST_F(CampaignFileTest, FormatVersion1FilesWithoutTheCrlbCountAreRead) {
  ASSERT_EQ(datasets_added_in(2), std::vector<std::string>{"/summary/trials_with_crlb"});
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, 4, StoreMode::summary);
  // A finished file without /summary/trials_with_crlb, claiming `version`. Its
  // summary store has no /trials/measurements, the one dataset whose layout
  // version 3 changed, so it is laid out as every version wrote it.
  const auto without_crlb_count = [&](const std::string& name, std::int32_t version) {
    CampaignFile out = CampaignFile::create(file(name), header, false);
    for (std::int64_t n = 0; n < 4; ++n) out.write_trial(n, synthetic_trial(n));
    out.write_statistics(compute_epoch_statistics(out));
    out.close();
    const hid_t h5file = H5Fopen(file(name).c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    for (const std::string& dataset : datasets_added_in(2))
      EXPECT_GE(H5Ldelete(h5file, dataset.c_str(), H5P_DEFAULT), 0) << dataset;
    const hid_t attribute = H5Aopen(h5file, "format_version", H5P_DEFAULT);
    EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_INT32, &version), 0);
    H5Aclose(attribute);
    H5Fclose(h5file);
    return file(name);
  };
  // As version 1 wrote it, before the dataset: its one count covered both.
  const std::optional<EpochStatistics> stored = CampaignFile::open(without_crlb_count("older.h5", 1), false).statistics();
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->trials_with_crlb, stored->trials_with_estimate);
  // Since version 2 the dataset is part of the format: a file without it is damaged.
  EXPECT_THROW(CampaignFile::open(without_crlb_count("version2.h5", 2), false).statistics(), std::runtime_error);
  EXPECT_THROW(CampaignFile::open(without_crlb_count("current.h5", kCampaignFormatVersion), false).statistics(),
               std::runtime_error);
}

// ---------------------------------------------------------------------------
// Format 3 (SPEC §11, §13): one measurement slot per sensor kind present,
// named by the attributes `slots` and `slot_units` of /trials/measurements.

// Every UAV of the synthetic mission carries `kinds`.
MissionConfig with_sensors(MissionConfig config, SensorSet kinds) {
  for (UavConfig& uav : config.uavs) uav.sensors = kinds;
  return config;
}

// A list attribute of fixed-length strings, read with the HDF5 C API as any
// reader of the file would.
std::vector<std::string> read_string_list(const fs::path& path, const char* object, const char* name) {
  const hid_t h5file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t holder = H5Oopen(h5file, object, H5P_DEFAULT);
  const hid_t attribute = H5Aopen(holder, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attribute);
  const hid_t space = H5Aget_space(attribute);
  EXPECT_EQ(H5Tget_class(type), H5T_STRING);
  EXPECT_EQ(H5Sget_simple_extent_ndims(space), 1);
  const std::size_t width = H5Tget_size(type);
  const auto count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
  EXPECT_EQ(H5Tget_cset(type), H5T_CSET_UTF8);
  std::string packed(width * count, '\0');
  EXPECT_GE(H5Aread(attribute, type, packed.data()), 0);
  H5Sclose(space);
  H5Tclose(type);
  H5Aclose(attribute);
  H5Oclose(holder);
  H5Fclose(h5file);
  std::vector<std::string> values;
  for (std::size_t i = 0; i < count; ++i) {
    const std::string item = packed.substr(i * width, width);
    values.push_back(item.substr(0, item.find('\0')));
  }
  return values;
}

// Replaces (or, with no values, deletes) a list attribute of
// /trials/measurements, with the string type uavgeo writes (UTF-8, padded).
void rewrite_slot_attribute(const fs::path& path, const char* name, const std::vector<std::string>& values) {
  const hid_t h5file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t dataset = H5Dopen2(h5file, "/trials/measurements", H5P_DEFAULT);
  EXPECT_GE(H5Adelete(dataset, name), 0);
  if (!values.empty()) {
    std::size_t width = 1;
    for (const std::string& value : values) width = std::max(width, value.size());
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, width);
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    H5Tset_cset(type, H5T_CSET_UTF8);
    const hsize_t count = values.size();
    const hid_t space = H5Screate_simple(1, &count, nullptr);
    const hid_t attribute = H5Acreate2(dataset, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    std::string packed(values.size() * width, '\0');
    for (std::size_t i = 0; i < values.size(); ++i) values[i].copy(packed.data() + i * width, width);
    EXPECT_GE(H5Awrite(attribute, type, packed.data()), 0);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Tclose(type);
  }
  H5Dclose(dataset);
  H5Fclose(h5file);
}

std::vector<hsize_t> dataset_shape(const fs::path& path, const char* name) {
  const hid_t h5file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dataset = H5Dopen2(h5file, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(dataset);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(dataset);
  H5Fclose(h5file);
  return dims;
}

// Rewrites a full-store file as format 2 wrote it: /trials/measurements
// [N,K,M,U,2] with the slots [aoa, scan] implied (no slot attributes), NaN
// where the mission has no such kind, one chunk per trial, and
// format_version 2. `records[n]` is trial n's record where written, else empty.
void rewrite_as_format_2(const fs::path& path, const CampaignHeader& header, const std::vector<TrialRecord>& records) {
  const auto epochs = static_cast<hsize_t>(header.num_epochs());
  const auto repeats = static_cast<hsize_t>(header.repeats);
  const auto uavs = static_cast<hsize_t>(header.num_uavs);
  const std::array<SensorKind, 2> old_slots{SensorKind::aoa, SensorKind::scan};
  const hid_t h5file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(H5Ldelete(h5file, "/trials/measurements", H5P_DEFAULT), 0);
  const std::array<hsize_t, 5> dims{static_cast<hsize_t>(header.trials), epochs, repeats, uavs, 2};
  const std::array<hsize_t, 5> chunk{1, epochs, repeats, uavs, 2};
  const hid_t space = H5Screate_simple(5, dims.data(), nullptr);
  const hid_t properties = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(properties, 5, chunk.data());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  H5Pset_fill_value(properties, H5T_NATIVE_DOUBLE, &nan);
  const hid_t dataset =
      H5Dcreate2(h5file, "/trials/measurements", H5T_IEEE_F64LE, space, H5P_DEFAULT, properties, H5P_DEFAULT);
  EXPECT_GE(dataset, 0);
  const std::size_t cells = epochs * repeats * uavs;
  const std::size_t slots = header.slots.size();
  for (std::size_t n = 0; n < records.size(); ++n) {
    if (records[n].measurements.empty()) continue;
    std::vector<double> row(2 * cells, nan);
    for (std::size_t cell = 0; cell < cells; ++cell) {
      for (std::size_t s = 0; s < slots; ++s) {
        const auto old = static_cast<std::size_t>(std::ranges::find(old_slots, header.slots[s]) - old_slots.begin());
        if (old < old_slots.size()) row[2 * cell + old] = records[n].measurements[cell * slots + s];
      }
    }
    const std::array<hsize_t, 5> start{n, 0, 0, 0, 0};
    const hid_t file_space = H5Dget_space(dataset);
    H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, chunk.data(), nullptr);
    const hid_t memory_space = H5Screate_simple(5, chunk.data(), nullptr);
    EXPECT_GE(H5Dwrite(dataset, H5T_NATIVE_DOUBLE, memory_space, file_space, H5P_DEFAULT, row.data()), 0);
    H5Sclose(memory_space);
    H5Sclose(file_space);
  }
  H5Dclose(dataset);
  H5Pclose(properties);
  H5Sclose(space);
  const hid_t attribute = H5Aopen(h5file, "format_version", H5P_DEFAULT);
  const std::int32_t version = 2;
  EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_INT32, &version), 0);
  H5Aclose(attribute);
  H5Fclose(h5file);
}

// A scalar fixed-length string attribute, or a 1-D numeric one, read with
// the HDF5 C API as any reader of the file would.
std::string read_text_attribute(const fs::path& path, const char* object, const char* name) {
  const hid_t h5file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t attribute = H5Aopen_by_name(h5file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attribute);
  std::string text(H5Tget_size(type), '\0');
  EXPECT_GE(H5Aread(attribute, type, text.data()), 0);
  H5Tclose(type);
  H5Aclose(attribute);
  H5Fclose(h5file);
  return text.substr(0, text.find('\0'));
}

std::vector<std::uint8_t> read_byte_attribute(const fs::path& path, const char* object, const char* name) {
  const hid_t h5file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t attribute = H5Aopen_by_name(h5file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t space = H5Aget_space(attribute);
  std::vector<std::uint8_t> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  EXPECT_GE(H5Aread(attribute, H5T_NATIVE_UINT8, values.data()), 0);
  H5Sclose(space);
  H5Aclose(attribute);
  H5Fclose(h5file);
  return values;
}

void set_format_version(const fs::path& path, std::int32_t version) {
  const hid_t h5file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t attribute = H5Aopen(h5file, "format_version", H5P_DEFAULT);
  EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_INT32, &version), 0);
  H5Aclose(attribute);
  H5Fclose(h5file);
}

// Format 4 (SPEC §14): /trials/projected is a bit field that CF's
// flag_masks/flag_meanings decode; format 5 (SPEC §15) names its noise. A
// file of formats 1 to 3 stored 0 or 1, so a larger value there is damage.
TEST_F(CampaignFileTest, PlannerFlagsAndTheNoiseAreDocumentedInTheFile) {
  const CampaignHeader header = CampaignHeader::from_config(config_, 42, 1, StoreMode::full);
  TrialRecord written = synthetic_trial(0);
  written.projected[0] = kFlagSeparation | kFlagTurnLimit;
  written.projected[1] = kFlagMinRange | kFlagSeparation | kFlagRelaxed;
  {
    CampaignFile out = CampaignFile::create(file("flags.h5"), header, false);
    out.write_trial(0, written);
    out.close();
  }
  EXPECT_EQ(read_byte_attribute(file("flags.h5"), "/trials/projected", "flag_masks"),
            (std::vector<std::uint8_t>{1, 2, 4, 8}));
  EXPECT_EQ(read_text_attribute(file("flags.h5"), "/trials/projected", "flag_meanings"),
            "min_range separation turn_limit relaxed");
  EXPECT_EQ(read_text_attribute(file("flags.h5"), "/", "noise"), kNoiseDescription);
  TrialRecord read;
  CampaignFile::open(file("flags.h5"), false).read_trial(0, read);
  EXPECT_EQ(read.projected, written.projected);

  set_format_version(file("flags.h5"), 3);
  try {
    CampaignFile::open(file("flags.h5"), false).read_trial(0, read);
    ADD_FAILURE() << "a format-3 flag of 6 was read";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/trials/projected[0, 0, 0] = 6"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("a flag of campaign format 1 to 3 is 0 or 1"), std::string::npos)
        << error.what();
  }
}

// Format 6 (SPEC §16) added /trials/covariance and /summary's NEES. A file
// of format 5 is read with its covariance NaN: NEES against the estimator's
// own covariance is then "n/a", NEES against the CRLB is still there. A file
// that claims format 6 without them is damaged.
TEST_F(CampaignFileTest, FormatVersion5FilesWithoutCovarianceAreRead) {
  constexpr std::int64_t kTrials = 6;
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, kTrials, StoreMode::summary);
  const auto as_format_5 = [&](const std::string& name, std::int32_t version) {
    CampaignFile out = CampaignFile::create(file(name), header, false);
    for (std::int64_t n = 0; n < kTrials; ++n) out.write_trial(n, synthetic_trial(n));
    out.write_statistics(compute_epoch_statistics(out));
    out.close();
    const hid_t h5file = H5Fopen(file(name).c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const std::vector<std::string> added = datasets_added_in(6);
    EXPECT_NE(std::ranges::find(added, "/trials/covariance"), added.end());
    for (const std::string& dataset : added) EXPECT_GE(H5Ldelete(h5file, dataset.c_str(), H5P_DEFAULT), 0) << dataset;
    H5Fclose(h5file);
    set_format_version(file(name), version);
    return file(name);
  };
  const CampaignFile old = CampaignFile::open(as_format_5("five.h5", 5), false);
  EXPECT_EQ(old.header().format_version, 5);
  TrialRecord record;
  old.read_trial(2, record);
  for (const Mat2& covariance : record.covariance) EXPECT_TRUE(covariance.array().isNaN().all());
  EXPECT_TRUE(same_bytes(record.crlb, synthetic_trial(2).crlb));
  const std::optional<EpochStatistics> stored = old.statistics();
  ASSERT_TRUE(stored.has_value());
  EXPECT_TRUE(stored->nees.empty());
  EXPECT_TRUE(stored->trials_with_nees.empty());
  EXPECT_EQ(stored->mse.size(), static_cast<std::size_t>(header.num_epochs()));

  const std::vector<PhaseConfidence> phases = phase_confidence(old);
  ASSERT_EQ(phases.size(), 2u);
  for (const PhaseConfidence& phase : phases) {
    EXPECT_TRUE(std::isnan(phase.nees.value));
    EXPECT_EQ(phase.trials_with_nees, 0);
    EXPECT_TRUE(std::isfinite(phase.nees_crlb.value));
    EXPECT_EQ(phase.trials_with_nees_crlb, kTrials);
  }
  std::ostringstream report;
  print_campaign_report(old, phases, report);
  EXPECT_NE(report.str().find("NEES n/a (own covariance), "), std::string::npos) << report.str();
  EXPECT_NE(report.str().find(" (CRLB); 95 % band for 6 trials ["), std::string::npos) << report.str();

  try {
    CampaignFile::open(as_format_5("six.h5", kCampaignFormatVersion), false);
    ADD_FAILURE() << "a format-6 file without /trials/covariance was read";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/trials/covariance"), std::string::npos) << error.what();
  }
}

// Format 8 stored no terminations: its rows read -1 (not run), the summary
// breaks solver_failure down by nothing, and its statuses are counted as
// before. A file that claims format 9 without them is damaged.
TEST_F(CampaignFileTest, FormatVersion8FilesWithoutTerminationsAreRead) {
  // Enough trials that each phase has solver failures (a synthetic trial's
  // first epoch of a phase fails one time in six).
  constexpr std::int64_t kTrials = 40;
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, kTrials, StoreMode::summary);
  const auto write = [&](const std::string& name) {
    CampaignFile out = CampaignFile::create(file(name), header, false);
    for (std::int64_t n = 0; n < kTrials; ++n) out.write_trial(n, synthetic_trial(n));
    out.write_statistics(compute_epoch_statistics(out));
    out.close();
    return file(name);
  };
  const auto as_format_8 = [&](const std::string& name, std::int32_t version) {
    write(name);
    const hid_t h5file = H5Fopen(file(name).c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_EQ(datasets_added_in(9), std::vector<std::string>{"/trials/estimator_termination"});
    for (const std::string& dataset : datasets_added_in(9))
      EXPECT_GE(H5Ldelete(h5file, dataset.c_str(), H5P_DEFAULT), 0) << dataset;
    H5Fclose(h5file);
    set_format_version(file(name), version);
    return file(name);
  };
  const CampaignFile current = CampaignFile::open(write("nine.h5"), false);
  const CampaignFile old = CampaignFile::open(as_format_8("eight.h5", 8), false);
  EXPECT_EQ(old.header().format_version, 8);
  TrialRecord record;
  old.read_trial(2, record);
  EXPECT_TRUE(std::ranges::all_of(record.estimator_termination, [](std::int8_t code) { return code == -1; }));
  EXPECT_EQ(record.estimator_status, synthetic_trial(2).estimator_status);
  std::vector<std::int8_t> terminations;
  old.read_terminations(0, kTrials, terminations);
  EXPECT_EQ(terminations, std::vector<std::int8_t>(static_cast<std::size_t>(kTrials * header.num_epochs()), -1));
  EXPECT_EQ(count_terminations(old), TerminationCounts{});

  const std::vector<PhaseConfidence> old_phases = phase_confidence(old);
  const std::vector<PhaseConfidence> phases = phase_confidence(current);
  ASSERT_EQ(old_phases.size(), phases.size());
  for (std::size_t p = 0; p < phases.size(); ++p) {
    EXPECT_EQ(old_phases[p].statuses.solves, phases[p].statuses.solves);
    EXPECT_EQ(old_phases[p].statuses.failure_terminations, TerminationCounts{});
    const std::int64_t failures =
        phases[p].statuses.solves[static_cast<std::size_t>(EstimatorStatus::solver_failure)];
    ASSERT_GT(failures, 0) << "the synthetic trials have solver failures to break down";
    std::int64_t broken_down = 0;
    for (const std::int64_t count : phases[p].statuses.failure_terminations) broken_down += count;
    EXPECT_EQ(broken_down, failures);
  }
  std::ostringstream old_report;
  print_campaign_report(old, old_phases, old_report);
  std::ostringstream report;
  print_campaign_report(current, phases, report);
  for (const PhaseConfidence& phase : phases) {
    const std::string failures =
        "solver_failure " + std::to_string(phase.statuses.solves[static_cast<std::size_t>(EstimatorStatus::solver_failure)]);
    const std::size_t at = old_report.str().find(failures);
    ASSERT_NE(at, std::string::npos) << old_report.str();
    EXPECT_TRUE(old_report.str().compare(at + failures.size(), 2, ", ") == 0 ||
                old_report.str().compare(at + failures.size(), 2, "; ") == 0)
        << old_report.str();
    const std::string breakdown = termination_breakdown(phase.statuses.failure_terminations);
    EXPECT_FALSE(breakdown.empty());
    EXPECT_NE(report.str().find(failures + breakdown), std::string::npos) << report.str();
  }
  for (const EstimatorTermination failure : {EstimatorTermination::no_fixed_point_in_region,
                                             EstimatorTermination::minimum_on_region_edge})
    EXPECT_EQ(old_report.str().find(to_string(failure)), std::string::npos) << old_report.str();

  try {
    CampaignFile::open(as_format_8("nine-without.h5", kCampaignFormatVersion), false);
    ADD_FAILURE() << "a format-9 file without /trials/estimator_termination was read";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/trials/estimator_termination"), std::string::npos) << error.what();
  }
}

TEST_F(CampaignFileTest, AllFourKindsRoundTripInTheirSlots) {
  config_ = with_sensors(config_, SensorSet{SensorKind::aoa, SensorKind::scan, SensorKind::tdoa, SensorKind::fdoa});
  const CampaignHeader header = CampaignHeader::from_config(config_, 42, 3, StoreMode::full);
  const std::vector<SensorKind> kinds{SensorKind::aoa, SensorKind::scan, SensorKind::tdoa, SensorKind::fdoa};
  EXPECT_EQ(header.slots, kinds);
  {
    CampaignFile out = CampaignFile::create(file("four.h5"), header, false);
    for (std::int64_t n : {0, 2}) out.write_trial(n, synthetic_trial(n));
    out.close();
  }
  EXPECT_EQ(read_string_list(file("four.h5"), "/trials/measurements", "slots"),
            (std::vector<std::string>{"aoa", "scan", "tdoa", "fdoa"}));
  EXPECT_EQ(read_string_list(file("four.h5"), "/trials/measurements", "slot_units"),
            (std::vector<std::string>{"rad", "rad", "s", "Hz"}));
  EXPECT_EQ(dataset_shape(file("four.h5"), "/trials/measurements"), (std::vector<hsize_t>{3, 7, 2, 3, 4}));
  const CampaignFile in = CampaignFile::open(file("four.h5"), false);
  EXPECT_EQ(in.header().format_version, kCampaignFormatVersion);
  EXPECT_EQ(in.header().slots, kinds);
  for (std::int64_t n : {0, 2}) {
    SCOPED_TRACE(n);
    const TrialRecord written = synthetic_trial(n);
    ASSERT_EQ(written.measurements.size(), 7u * 2u * 3u * 4u);
    TrialRecord record;
    in.read_trial(n, record);
    EXPECT_TRUE(same_bytes(record.measurements, written.measurements));
    EXPECT_TRUE(same_bytes(record.uav_positions, written.uav_positions));
    EXPECT_TRUE(same_bytes(record.estimates, written.estimates));
    EXPECT_EQ(record.estimator_status, written.estimator_status);
  }
}

TEST_F(CampaignFileTest, TdoaWithAoaStoresTwoSlotsInListOrder) {
  // Listed tdoa first on a UAV: the slots still follow the kind list.
  config_ = with_sensors(config_, SensorSet{SensorKind::tdoa, SensorKind::aoa});
  const CampaignHeader header = CampaignHeader::from_config(config_, 5, 2, StoreMode::full);
  CampaignFile out = CampaignFile::create(file("at.h5"), header, false);
  out.write_trial(1, synthetic_trial(1));
  out.close();
  EXPECT_EQ(read_string_list(file("at.h5"), "/trials/measurements", "slots"),
            (std::vector<std::string>{"aoa", "tdoa"}));
  EXPECT_EQ(read_string_list(file("at.h5"), "/trials/measurements", "slot_units"),
            (std::vector<std::string>{"rad", "s"}));
  EXPECT_EQ(dataset_shape(file("at.h5"), "/trials/measurements"), (std::vector<hsize_t>{2, 7, 2, 3, 2}));
  TrialRecord record;
  CampaignFile::open(file("at.h5"), false).read_trial(1, record);
  EXPECT_TRUE(same_bytes(record.measurements, synthetic_trial(1).measurements));
}

TEST_F(CampaignFileTest, FormatVersion2FullStoreIsReadIntoTheMissionsSlots) {
  config_ = with_sensors(config_, SensorSet{SensorKind::scan});
  const CampaignHeader header = CampaignHeader::from_config(config_, 9, 4, StoreMode::full);
  ASSERT_EQ(header.slots, std::vector<SensorKind>{SensorKind::scan});
  std::vector<TrialRecord> records(4);
  {
    CampaignFile out = CampaignFile::create(file("v2.h5"), header, false);
    for (std::int64_t n : {0, 3}) {
      records[static_cast<std::size_t>(n)] = synthetic_trial(n);
      out.write_trial(n, records[static_cast<std::size_t>(n)]);
    }
    out.close();
  }
  rewrite_as_format_2(file("v2.h5"), header, records);
  ASSERT_EQ(dataset_shape(file("v2.h5"), "/trials/measurements"), (std::vector<hsize_t>{4, 7, 2, 3, 2}));

  const CampaignFile in = CampaignFile::open(file("v2.h5"), false);
  EXPECT_EQ(in.header().format_version, 2);
  EXPECT_EQ(in.header().slots, std::vector<SensorKind>{SensorKind::scan});
  EXPECT_EQ(in.completed(), (std::vector<std::uint8_t>{1, 0, 0, 1}));
  for (std::int64_t n : {0, 3}) {
    SCOPED_TRACE(n);
    const TrialRecord& written = records[static_cast<std::size_t>(n)];
    TrialRecord record;
    in.read_trial(n, record);
    // One slot per UAV and measurement, the scan value of the [aoa, scan] row.
    ASSERT_EQ(record.measurements.size(), 7u * 2u * 3u);
    EXPECT_TRUE(same_bytes(record.measurements, written.measurements));
    EXPECT_TRUE(same_bytes(record.uav_positions, written.uav_positions));
    EXPECT_TRUE(same_bytes(record.estimates, written.estimates));
  }
  TrialRecord missing;
  in.read_trial(1, missing);
  for (const double value : missing.measurements) EXPECT_TRUE(std::isnan(value));

  // A kind that format 2 could not store is refused, not read as NaN.
  const MissionConfig tdoa = with_sensors(testing::small_mission_config(), SensorSet{SensorKind::aoa, SensorKind::tdoa});
  const CampaignHeader tdoa_header = CampaignHeader::from_config(tdoa, 9, 1, StoreMode::full);
  CampaignFile::create(file("v2-tdoa.h5"), tdoa_header, false).close();
  rewrite_as_format_2(file("v2-tdoa.h5"), tdoa_header, {});
  try {
    CampaignFile::open(file("v2-tdoa.h5"), false);
    FAIL() << "read TDOA measurements from a format 2 file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("tdoa sensors, which campaign format 2 cannot store"), std::string::npos)
        << e.what();
  }
}

TEST_F(CampaignFileTest, Version3SlotAttributesMustNameTheMissionsKinds) {
  config_ = with_sensors(config_, SensorSet{SensorKind::aoa, SensorKind::tdoa});
  const CampaignHeader header = CampaignHeader::from_config(config_, 5, 2, StoreMode::full);
  const auto fresh = [&](const std::string& name) {
    CampaignFile out = CampaignFile::create(file(name), header, false);
    out.write_trial(0, synthetic_trial(0));
    out.close();
    return file(name);
  };
  const auto refusal = [](const fs::path& path) {
    try {
      CampaignFile::open(path, false);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("opened");
  };
  const fs::path swapped = fresh("swapped.h5");
  rewrite_slot_attribute(swapped, "slots", {"tdoa", "aoa"});
  std::string message = refusal(swapped);
  EXPECT_NE(message.find("the attribute slots of /trials/measurements = [tdoa, aoa]"), std::string::npos) << message;
  EXPECT_NE(message.find("[aoa, tdoa]"), std::string::npos) << message;

  const fs::path missing = fresh("missing.h5");
  rewrite_slot_attribute(missing, "slots", {});
  message = refusal(missing);
  EXPECT_NE(message.find("/trials/measurements"), std::string::npos) << message;
  EXPECT_NE(message.find("slots"), std::string::npos) << message;

  const fs::path units = fresh("units.h5");
  rewrite_slot_attribute(units, "slot_units", {"deg", "s"});
  message = refusal(units);
  EXPECT_NE(message.find("/trials/measurements"), std::string::npos) << message;
  EXPECT_NE(message.find("slot_units"), std::string::npos) << message;

  // The untouched file opens.
  EXPECT_EQ(refusal(fresh("sound.h5")), "opened");
}

TEST_F(CampaignFileTest, ResumeOrGrowthOfAnOlderFormatIsRefused) {
  config_ = with_sensors(config_, SensorSet{SensorKind::scan});
  constexpr std::uint64_t kSeed = 9;
  constexpr std::int64_t kTrials = 4;
  const CampaignHeader header = CampaignHeader::from_config(config_, kSeed, kTrials, StoreMode::full);
  // An interrupted campaign of format 2: OUT.partial with two trials.
  const fs::path output = file("old.h5");
  const fs::path partial = partial_path(output);
  std::vector<TrialRecord> records(kTrials);
  {
    CampaignFile out = CampaignFile::create(partial, header, false);
    for (std::int64_t n : {0, 1}) {
      records[static_cast<std::size_t>(n)] = synthetic_trial(n);
      out.write_trial(n, records[static_cast<std::size_t>(n)]);
    }
    out.close();
  }
  rewrite_as_format_2(partial, header, records);

  const std::string mismatch = resume_mismatch(CampaignFile::open(partial, false).header(), header);
  EXPECT_NE(mismatch.find("campaign format 2"), std::string::npos) << mismatch;
  EXPECT_NE(mismatch.find("only format " + std::to_string(kCampaignFormatVersion)), std::string::npos) << mismatch;

  const auto size = fs::file_size(partial);
  const auto written = fs::last_write_time(partial);
  CampaignOptions options;
  options.seed = kSeed;
  options.trials = kTrials;
  options.output = output;
  options.resume = true;
  const MpiSession mpi;
  const CampaignResult result = run_campaign(config_, options, testing::synthetic_workers(config_), mpi);
  EXPECT_EQ(result.status, CampaignStatus::bad_input);
  EXPECT_NE(result.message.find("cannot resume from"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("campaign format 2"), std::string::npos) << result.message;
  // Refused before any work: the old file is as it was, and no output appeared.
  EXPECT_EQ(fs::file_size(partial), size);
  EXPECT_EQ(fs::last_write_time(partial), written);
  EXPECT_FALSE(fs::exists(output));
  EXPECT_EQ(CampaignFile::open(partial, false).completed(), (std::vector<std::uint8_t>{1, 1, 0, 0}));

  // Nor is it grown, from the partial file or as OUT: its trials would be
  // mixed with new ones of another layout.
  const std::string bytes = testing::read_text(partial);
  options.trials = kTrials + 2;
  const CampaignResult from_partial = run_campaign(config_, options, testing::synthetic_workers(config_), mpi);
  EXPECT_EQ(from_partial.status, CampaignStatus::bad_input);
  EXPECT_NE(from_partial.message.find("campaign format 2"), std::string::npos) << from_partial.message;
  EXPECT_EQ(testing::read_text(partial), bytes);
  EXPECT_EQ(fs::last_write_time(partial), written);
  fs::rename(partial, output);
  const CampaignResult from_final = run_campaign(config_, options, testing::synthetic_workers(config_), mpi);
  EXPECT_EQ(from_final.status, CampaignStatus::bad_input);
  EXPECT_NE(from_final.message.find("campaign format 2"), std::string::npos) << from_final.message;
  EXPECT_EQ(testing::read_text(output), bytes);
  EXPECT_EQ(fs::last_write_time(output), written);
  EXPECT_FALSE(fs::exists(partial));
}

// Every dataset of kSummaryDatasets is written with the table's units and
// long_name, and reads back bit for bit (a band as nees_band of its count);
// /summary holds nothing else.
TEST_F(CampaignFileTest, EverySummaryDatasetRoundTripsWithItsAttributes) {
  constexpr std::int64_t kTrials = 6;
  const CampaignHeader header = CampaignHeader::from_config(config_, 3, kTrials, StoreMode::summary);
  EpochStatistics written;
  {
    CampaignFile out = CampaignFile::create(file("summary.h5"), header, false);
    for (std::int64_t n = 0; n < kTrials; ++n) out.write_trial(n, synthetic_trial(n));
    written = compute_epoch_statistics(out);
    out.write_statistics(written);
    out.close();
  }
  const std::optional<EpochStatistics> read = CampaignFile::open(file("summary.h5"), false).statistics();
  ASSERT_TRUE(read.has_value());
  const hid_t h5file = H5Fopen(file("summary.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  H5G_info_t group{};
  EXPECT_GE(H5Gget_info_by_name(h5file, "/summary", &group, H5P_DEFAULT), 0);
  EXPECT_EQ(group.nlinks, kSummaryDatasets.size());
  for (const SummaryDataset& spec : kSummaryDatasets) {
    const std::string path = "/summary/" + std::string(spec.name);
    SCOPED_TRACE(path);
    EXPECT_EQ(read_text_attribute(file("summary.h5"), path.c_str(), "units"), spec.units);
    EXPECT_EQ(read_text_attribute(file("summary.h5"), path.c_str(), "long_name"), spec.long_name);
    if (spec.values == SummaryValues::statistic) {
      EXPECT_FALSE((written.*spec.statistic).empty());
      EXPECT_TRUE(same_bytes((*read).*spec.statistic, written.*spec.statistic));
    } else if (spec.values == SummaryValues::count) {
      EXPECT_FALSE((written.*spec.count).empty());
      EXPECT_EQ((*read).*spec.count, written.*spec.count);
    } else {
      std::vector<double> expected;
      for (const std::int64_t n : written.*spec.count) {
        const NeesBand band = nees_band(n);
        expected.insert(expected.end(), {band.low, band.high});
      }
      EXPECT_EQ(dataset_shape(file("summary.h5"), path.c_str()),
                (std::vector<hsize_t>{static_cast<hsize_t>(header.num_epochs()), 2}));
      std::vector<double> stored(expected.size());
      const hid_t dataset = H5Dopen2(h5file, path.c_str(), H5P_DEFAULT);
      EXPECT_GE(H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, stored.data()), 0);
      H5Dclose(dataset);
      EXPECT_TRUE(same_bytes(stored, expected));
    }
  }
  H5Fclose(h5file);
}

}  // namespace
}  // namespace uavgeo
