// CampaignFile's state, shared by its parts: the header
// (campaign_file_header.cpp), the open-time checks (campaign_file_checks.cpp),
// the trial rows (campaign_file_trials.cpp) and /summary
// (campaign_file_summary.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "uavgeo/core/mission_metrics.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "campaign_file_layout.hpp"
#include "h5.hpp"

namespace uavgeo {

struct CampaignFile::Impl {
  std::filesystem::path path;
  CampaignHeader header;
  int format_version = kCampaignFormatVersion;  // of the file as read: older ones lack datasets
  bool writable = false;
  h5::Handle file;
  h5::Handle trials_group;
  std::array<h5::Handle, kTrialFieldCount> datasets;  // by TrialFieldId; empty where not stored
  h5::Handle completed;
  // Written but not yet marked in /trials/completed: see flush().
  std::vector<std::int64_t> unmarked;
  std::optional<TrialEncoder> encoder;  // for write_trial(TrialRecord)
  EncodedTrial encoded;
  // Set where read_trial() computes the mission metrics from the positions.
  std::optional<MissionGeometry> geometry;

  bool full() const { return header.store == StoreMode::full; }
  std::int64_t epochs() const { return header.num_epochs(); }

  // The dimension scales by name, at the root (netCDF-4: visible to every group).
  std::vector<std::pair<std::string_view, h5::Handle>> dimensions;

  void write_header();
  void create_dimensions();
  // units (none for a quantity of no one unit) and long_name (netCDF-4,
  // CF), and the dimension scales of its axes.
  void describe(const h5::Handle& dataset, const std::vector<std::string_view>& dims,
                const std::optional<std::string_view>& units, std::string_view long_name);
  void create_trial_datasets();
  // The measurement slots /trials/measurements has: the header's, or [aoa,
  // scan] in formats 1 and 2.
  std::vector<SensorKind> stored_slots() const {
    if (format_version >= 3) return header.slots;
    return {campaign_io::kPartOneSlots.begin(), campaign_io::kPartOneSlots.end()};
  }

  void read_header();
  void read_shard();
  void check_header();
  void open_trial_datasets();
  void check_slot_attributes(const h5::Handle& measurements) const;
  void read_measurements(hsize_t row, std::vector<double>& out) const;
  // Trial `trial`'s row of dataset `d` into `record` (sized already); the
  // fill value where the file lacks the dataset.
  void read_row(TrialFieldId d, std::int64_t trial, TrialRecord& record) const;
  // Computes an older file's mission metrics from the positions read, or
  // checks a newer file's.
  void finish_mission_metrics(std::int64_t trial, TrialRecord& record) const;
  // Rows [first, first + count) of a [N,K,2,2] dataset, [count·K] matrices.
  void read_matrices(TrialFieldId dataset, std::int64_t first, std::int64_t count, std::vector<Mat2>& out) const;
  // Rows first … first + count − 1 of an int8 code dataset, each checked
  // against `valid`; a dataset newer than the file reads as -1, not run.
  void read_codes(TrialFieldId dataset, std::int64_t first, std::int64_t count, std::vector<std::int8_t>& out,
                  bool (*valid)(std::int8_t), const std::string& rule) const;
  void write_statistics(const EpochStatistics& statistics);
  std::optional<EpochStatistics> read_statistics() const;
};

}  // namespace uavgeo
