// The campaign file of SPEC §11: provenance, the resolved config, the epoch
// schedule, the truth, one row per trial of every per-trial dataset, and the
// per-epoch statistics. The HDF5 handles stay inside (pimpl).
//
// Layout (N trials, K epochs, U UAVs, M measurements per waypoint, S sensor kinds, E emitters
// and phases, T threats); "full" marks datasets that only --store full keeps:
//   /                      attributes format="uavgeo-campaign", format_version=8, version,
//                          git_revision, created (ISO 8601 UTC), seed (uint64), noise (SPEC §15),
//                          trials (int64), store, command_line, overrides; a shard's file also
//                          shard_index, shard_count, shard_first_trial, shard_end_trial (int64, SPEC §17)
//   /trial, /epoch, ...    dimension scales without data (netCDF-4 dimensions), one per name of
//                          kTrialDimNames and kCampaignDimNames (src/campaign_file_layout.hpp)
//   /config                string, the resolved YAML of the mission
//   /epochs/phase          [K] int32          /epochs/waypoint_in_phase [K] int32
//   /epochs/time           [K] float64 s      /epochs/beta              [K] float64
//   /truth/emitters        [E,2] float64 m    /truth/threats            [T,3] float64 x, y, κ (m)
//   /trials/uav_positions  [N,K+1,U,2] float64 m (full)
//   /trials/estimate       [N,K,2] float64 m, NaN where no estimate
//   /trials/crlb           [N,K,2,2] float64 m²
//   /trials/covariance     [N,K,2,2] float64 m², the estimator's own covariance of p̂(k) (SPEC §16),
//                          NaN where no estimate or its FIM is singular
//   /trials/measurements   [N,K,M,U,S] float64, one slot per sensor kind present, attributes
//                          slots and slot_units (e.g. [aoa, tdoa], [rad, s]), and units only
//                          where every slot has the same (full)
//   /trials/projected      [N,K,U] uint8, PlannerFlag bits of UAV i's move planning from epoch k,
//                          attributes flag_masks, flag_meanings, flags (full)
//   /trials/estimator_status [N,K] int8, codes in its attributes
//   /trials/estimator_iterations [N,K] int32
//   /trials/min_threat_clearance [N,E,T] float64 m, per phase and threat (absent if T = 0)
//   /trials/min_uav_separation   [N,E] float64 m, +inf for one UAV
//   /trials/waypoints_to_min_range [N,E] int32, 0-based; -1 never (and trials not run)
//   /trials/final_gaps     [N,E,U] float64 degree, ascending
//   /trials/estimator_termination [N,K] int8, codes in its attributes (format 9)
//   /trials/completed      [N] uint8, 1 once every dataset of the trial is written
//   /summary/*             [K] per-epoch statistics (campaign_statistics.hpp), once all trials are done
// The per-trial and /summary datasets are the rows of kTrialDatasets and
// kSummaryDatasets (campaign_datasets.hpp).
// Every dataset has the attributes units and long_name and its dimension
// scales attached. Per-trial datasets are chunked one trial per chunk,
// shuffle+deflate compressed and Fletcher-32 checksummed; rows of trials not
// yet run read as the fill value (NaN, or 0).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/core/config.hpp"
#include "uavgeo/core/enum_names.hpp"
#include "uavgeo/core/mission.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"

namespace uavgeo {

inline constexpr std::string_view kCampaignFormat = "uavgeo-campaign";
// What each version added, and how the older ones are read: docs/file-format.md.
inline constexpr int kCampaignFormatVersion = 9;
// The first format whose trials drew SPEC §15's counter-based noise, the
// noise this program draws: trials of older files cannot be run again.
inline constexpr int kCounterNoiseFormatVersion = 5;

// --store: `full` keeps everything; `summary` drops the bulky trajectories,
// measurements and projections but keeps what the statistics and a resume
// need (estimates, CRLBs, covariances, estimator status and iterations,
// completion flags).
enum class StoreMode { full, summary };
inline constexpr EnumNames<StoreMode, 2> kStoreModeNames{{{StoreMode::full, "full"}, {StoreMode::summary, "summary"}}};
constexpr std::string_view to_string(StoreMode mode) { return name_of(kStoreModeNames, mode); }
constexpr std::optional<StoreMode> store_mode_from_string(std::string_view text) {
  return value_of(kStoreModeNames, text);
}

// `campaign --shard I/N` (SPEC §17): trials [⌊I·T/N⌋, ⌊(I+1)·T/N⌋) of a
// T-trial campaign. A shard's file is that campaign's file, all T rows, with
// only its range run and marked, so that `merge` copies each trial's chunks
// to the same row and a shard of another campaign is told apart by the same
// header comparison as a resume; it has no /summary, which is over all T.
struct Shard {
  std::int64_t index = 0;  // I, in [0, count)
  std::int64_t count = 1;  // N, in [1, T]: every shard runs a trial at least

  std::int64_t first_trial(std::int64_t trials) const { return index * trials / count; }
  std::int64_t end_trial(std::int64_t trials) const { return (index + 1) * trials / count; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
  // A shard of a `trials`-trial campaign: 0 <= I < N <= T.
  bool fits(std::int64_t trials) const { return index >= 0 && index < count && count <= trials; }
  bool operator==(const Shard&) const = default;
  // "I/N" exactly (no sign, no spaces), with 0 <= I < N; nullopt otherwise.
  static std::optional<Shard> parse(std::string_view text);
};

// Trials [first, end) of a campaign file: the ones it runs and holds.
struct TrialRange {
  std::int64_t first = 0;
  std::int64_t end = 0;
  std::int64_t size() const { return end - first; }
};

// Everything in a campaign file except the per-trial rows.
struct CampaignHeader {
  int format_version = kCampaignFormatVersion;  // of the file read; a new one is in the current format
  std::uint64_t seed = 0;
  std::int64_t trials = 0;  // N >= 1
  StoreMode store = StoreMode::full;
  std::string config_yaml;  // /config
  std::string mission_name;
  int num_uavs = 0;  // U
  int repeats = 1;   // M
  // S measurement slots of a trial record and of /trials/measurements: the
  // kinds some UAV carries, in list order (formats 1 and 2 stored [aoa, scan]
  // whatever the mission carried, and are read into these).
  std::vector<SensorKind> slots;
  EpochSchedule epochs;
  std::vector<Vec2> emitters;  // true emitter positions, m: for analysis only
  std::vector<ThreatConfig> threats;
  std::string version;       // program version that created the file
  std::string git_revision;  // of the source it was built from
  std::string created;       // ISO 8601 UTC, when the campaign started
  std::optional<Shard> shard;  // set in a shard's file; `trials` is then the whole campaign's T
  // How the file was made (SPEC §17): the command's arguments, shell-quoted,
  // and its --set overrides as given, one per line; empty where unknown
  // (files of format 6 and older, files written by a library caller).
  std::string command_line;
  std::string overrides;

  int num_epochs() const { return epochs.num_epochs(); }
  TrialSizes trial_sizes() const {
    return {num_epochs(),
            num_uavs,
            repeats,
            static_cast<std::int64_t>(slots.size()),
            static_cast<std::int64_t>(emitters.size()),
            static_cast<std::int64_t>(threats.size())};
  }
  // The shard's trials, else all of them.
  TrialRange trial_range() const {
    if (!shard) return {0, trials};
    return {shard->first_trial(trials), shard->end_trial(trials)};
  }

  // The header of a new campaign of `config`, stamped with this build and now.
  static CampaignHeader from_config(const MissionConfig& config, std::uint64_t seed, std::int64_t trials,
                                    StoreMode store);
};

// One trial's rows of the per-trial datasets, already filtered as the file
// stores them (shuffle + deflate + Fletcher-32, one chunk per dataset). Encoding is most of
// the cost of writing, so the threads (and MPI ranks) that ran the trials do
// it in parallel and the single writer only writes the chunks.
struct EncodedTrial {
  std::vector<std::vector<std::byte>> chunks;  // one per stored dataset, in file order
};

class TrialEncoder {
 public:
  // Encodes for a file of `header`'s sizes and store mode.
  explicit TrialEncoder(const CampaignHeader& header);
  TrialEncoder(TrialEncoder&&) noexcept;
  TrialEncoder& operator=(TrialEncoder&&) noexcept;
  ~TrialEncoder();

  // `out` keeps its buffers from call to call. Throws std::logic_error if the
  // record's sizes are not the header's.
  void encode(const TrialRecord& record, EncodedTrial& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Why an existing file's trials are not those of `expected`'s campaign, the
// trial count aside; empty when trial n of the one is trial n of the other,
// so that a campaign can be grown (SPEC §8). Compares the format version,
// seed, store mode and resolved config.
std::string campaign_mismatch(const CampaignHeader& stored, const CampaignHeader& expected);
// Why an existing file cannot continue `expected`; empty when it can: what
// campaign_mismatch compares, and the trial count.
std::string resume_mismatch(const CampaignHeader& stored, const CampaignHeader& expected);

// The per-trial datasets `header`'s store mode keeps, in file order, by path
// ("/trials/uav_positions", ...).
std::vector<std::string> stored_trial_datasets(const CampaignHeader& header);

// Where two records of one campaign differ, as its file would store them.
struct TrialDifference {
  std::string dataset;               // its path, e.g. "/trials/estimate"
  std::vector<std::uint64_t> index;  // of the element in the dataset, trial first
  std::string element;               // the index in words, e.g. "trial 3, epoch 17, x"
  std::string a_value;               // the two values, in full precision
  std::string b_value;
};

struct TrialComparison {
  // The difference of the earliest epoch (s(k) counting as epoch k), the
  // first in file order among those of that epoch: in a re-run the cause,
  // where later datasets and epochs only carry it on. None when equal.
  std::optional<TrialDifference> first;
  std::vector<std::string> differing;  // every dataset compared that differs, in file order
};

// Compares records `a` and `b` of trial `trial` (of `header`'s sizes) in each
// of `datasets` (paths as stored_trial_datasets gives them), element by
// element and bit for bit, so that a NaN equals a NaN of the same bits and
// nothing else, and 0 differs from -0. Every dataset of the table is
// compared the same way: one added to the file is compared once named.
// Throws std::invalid_argument for a path that is no per-trial dataset and
// std::logic_error for a record of other sizes.
TrialComparison compare_trial_rows(const CampaignHeader& header, std::int64_t trial, const TrialRecord& a,
                                   const TrialRecord& b, std::span<const std::string> datasets);

class CampaignFile {
 public:
  // Creates `path` (failing if it exists unless `overwrite`) and writes the header.
  static CampaignFile create(const std::filesystem::path& path, const CampaignHeader& header, bool overwrite);
  // Opens an existing campaign file; throws std::runtime_error with a message
  // naming the file and the dataset when it is not one this version can read:
  // besides HDF5's own structure, every shape against N, K, U, M, E, T and the
  // others, every index against what it indexes (/epochs/phase against the
  // emitters, in the order of SPEC §7), the epoch schedule, the truth, the
  // completion flags, /summary, and /config against all of them.
  static CampaignFile open(const std::filesystem::path& path, bool writable);

  CampaignFile(CampaignFile&&) noexcept;
  CampaignFile& operator=(CampaignFile&&) noexcept;
  ~CampaignFile();

  const CampaignHeader& header() const;
  const std::filesystem::path& path() const;

  // Stores trial `trial`'s rows; /trials/completed marks it at the next
  // flush() or close(), once they are on disk (completed() counts it at once).
  // Not thread-safe: one writer at a time.
  void write_trial(std::int64_t trial, const EncodedTrial& encoded);
  // Encodes and stores a record (whose sizes must match the header).
  void write_trial(std::int64_t trial, const TrialRecord& record);
  // Stores trial `trial` of `from` (a file of the same campaign, of any
  // trial count: the chunks are one trial each) as it is there, compressed
  // chunks and all; false, with nothing stored, when `from` does not hold
  // all of it.
  bool copy_trial(const CampaignFile& from, std::int64_t trial);
  // Writes /summary; once per file.
  void write_statistics(const EpochStatistics& statistics);
  // Pushes everything written so far to disk (H5Fflush), then marks the
  // trials written since the last flush completed and pushes again.
  void flush();
  // Flushes, then closes the file, reporting errors the destructor would swallow.
  void close();
  // After a failed write (a full disk, the file-size limit): lets go of the
  // file without flushing or closing it, because closing would flush
  // metadata that points at data the disk refused over the consistent state
  // of the last flush. HDF5's exit-time cleanup is off (h5.cpp), so the disk
  // keeps that state, and a resume carries its marked trials over. The
  // object is unusable afterwards.
  void abandon() noexcept;

  std::vector<std::uint8_t> completed() const;  // [N]
  // Reads trial `trial`'s row of every stored dataset into `record`; datasets
  // the store mode dropped read as NaN (positions, measurements) or 0. Throws
  // std::runtime_error, naming the dataset and element, on a status code that
  // is none, a flag that is not 0 or 1, or a negative iteration count.
  void read_trial(std::int64_t trial, TrialRecord& record) const;
  // Rows [first, first + count) of /trials/estimate ([count·K]), /trials/crlb
  // and /trials/covariance ([count·K], each row-major 2×2 read into a Mat2;
  // all NaN from a file of format 5 or older, which has no covariance).
  void read_estimates(std::int64_t first, std::int64_t count, std::vector<Vec2>& estimates) const;
  void read_crlbs(std::int64_t first, std::int64_t count, std::vector<Mat2>& crlbs) const;
  void read_covariances(std::int64_t first, std::int64_t count, std::vector<Mat2>& covariances) const;
  // [count·K] EstimatorStatus codes, -1 for trials not run; each row checked
  // against the documented codes (status 2 naming the element otherwise).
  void read_statuses(std::int64_t first, std::int64_t count, std::vector<std::int8_t>& statuses) const;
  // [count·K] EstimatorTermination codes, checked the same way; all -1 for
  // a file older than format 9, which has none.
  void read_terminations(std::int64_t first, std::int64_t count, std::vector<std::int8_t>& terminations) const;
  // /summary, if the campaign has finished. A file without
  // /summary/trials_with_crlb (written before it was added) gives
  // trials_with_crlb = trials_with_estimate, which is what its statistics
  // counted; one of format 5 or older, without NEES, gives empty NEES series.
  std::optional<EpochStatistics> statistics() const;
  // Whether read_trial() gives the mission metrics (min_threat_clearance,
  // ..., final_gaps): stored since format 8, computed from the positions of
  // an older --store full file; an older --store summary file has neither
  // (its rows read NaN and -1).
  bool has_mission_metrics() const;
  // Only the mission metrics of trial `trial` (and the positions they come
  // from, in an older file): what read_trial() gives of them, cheaply.
  void read_mission_metrics(std::int64_t trial, TrialRecord& record) const;

 private:
  struct Impl;
  explicit CampaignFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavgeo
