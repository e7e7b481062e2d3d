// The per-trial rows of a campaign file (campaign_file.hpp): their datasets
// and attributes, encoding, writing and copying them, and reading them back,
// an older format's measurement slots remapped into the mission's and its
// mission metrics computed from its trajectories.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/planner.hpp"
#include "campaign_file_impl.hpp"
#include "chunk_filter.hpp"

namespace uavgeo {
using namespace campaign_io;
namespace {

h5::Handle create_trial_dataset(const h5::Handle& group, const TrialDatasetSpec& spec,
                                const std::vector<hsize_t>& dims) {
  return visit_element(spec.element, [&]<typename T>(T) {
    return h5::create_dataset<T>(group, std::string(spec.name).c_str(), dims, kTrialLayout, static_cast<T>(spec.fill));
  });
}

// CF's bit-field convention (flag_masks, flag_meanings), so that a netCDF
// reader decodes /trials/projected by itself; `flags` says it in words.
void write_planner_flag_attributes(const h5::Handle& projected) {
  std::vector<std::uint8_t> masks;
  std::string meanings;
  std::string description;
  for (const PlannerFlagInfo& info : kPlannerFlags) {
    masks.push_back(info.flag);
    if (!meanings.empty()) meanings += ' ';
    meanings += info.name;
    description += std::to_string(static_cast<int>(info.flag)) + " " + std::string(info.name) + ": " +
                   std::string(info.meaning) + "\n";
  }
  h5::write_array_attribute<std::uint8_t>(projected, "flag_masks", masks);
  h5::write_attribute(projected, "flag_meanings", meanings);
  h5::write_attribute(projected, "flags", description);
}

// Every code with its meaning (SPEC §11: values documented in the file),
// in words and as CF's flag_values and flag_meanings.
template <typename Enum, std::size_t kCount>
void write_code_attributes(const h5::Handle& dataset, const EnumNames<Enum, kCount>& names) {
  std::string codes;
  std::vector<std::int8_t> flag_values{-1};
  std::string flag_meanings = "not_run";
  for (const EnumName<Enum>& entry : names) {
    const std::string name(entry.name);
    const auto code = static_cast<std::int8_t>(entry.value);
    h5::write_scalar_attribute<std::int8_t>(dataset, name.c_str(), code);
    codes += std::to_string(code) + " " + name + ": " + std::string(entry.meaning) + "\n";
    flag_values.push_back(code);
    flag_meanings += " " + name;
  }
  codes += "-1 (fill value): trial not run yet\n";
  h5::write_attribute(dataset, "codes", codes);
  h5::write_array_attribute<std::int8_t>(dataset, "flag_values", flag_values);
  h5::write_attribute(dataset, "flag_meanings", flag_meanings);
}

}  // namespace

struct TrialEncoder::Impl {
  explicit Impl(const CampaignHeader& header) : filter(kDeflateLevel) {
    for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
      if (!is_stored(kTrialDatasets[d], header, kCampaignFormatVersion)) continue;
      stored.push_back(d);
      row_bytes.push_back(row_byte_count(kTrialDatasets[d], header));
    }
  }
  std::vector<std::size_t> stored;     // TrialFieldId of each chunk
  std::vector<std::size_t> row_bytes;  // expected size of each raw row
  TrialChunkFilter filter;
  std::vector<double> scratch;
};

TrialEncoder::TrialEncoder(const CampaignHeader& header) : impl_(std::make_unique<Impl>(header)) {}
TrialEncoder::TrialEncoder(TrialEncoder&&) noexcept = default;
TrialEncoder& TrialEncoder::operator=(TrialEncoder&&) noexcept = default;
TrialEncoder::~TrialEncoder() = default;

void TrialEncoder::encode(const TrialRecord& record, EncodedTrial& out) {
  Impl& e = *impl_;
  out.chunks.resize(e.stored.size());
  for (std::size_t c = 0; c < e.stored.size(); ++c) {
    const TrialDatasetSpec& spec = kTrialDatasets[e.stored[c]];
    const std::span<const std::byte> raw = spec.row(record, e.scratch);
    if (raw.size() != e.row_bytes[c]) {
      throw std::logic_error("trial record does not match the campaign's sizes (" + dataset_path(spec) + ")");
    }
    e.filter.encode(raw, size_of(spec.element), out.chunks[c]);
  }
}

void CampaignFile::Impl::create_trial_datasets() {
  trials_group = h5::create_group(file, "trials");
  h5::write_scalar_attribute<std::int32_t>(trials_group, "uavs", header.num_uavs);
  h5::write_scalar_attribute<std::int32_t>(trials_group, "measurements_per_waypoint", header.repeats);
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (is_stored(kTrialDatasets[d], header, kCampaignFormatVersion)) {
      datasets[d] = create_trial_dataset(trials_group, kTrialDatasets[d], trial_dims(kTrialDatasets[d], header));
    }
  }
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (!datasets[d]) continue;
    const TrialDatasetSpec& spec = kTrialDatasets[d];
    std::vector<std::string_view> dims{dim(CampaignDim::trial)};
    for (const TrialDim row_dim : spec.row_dims()) dims.push_back(dim(row_dim));
    const std::optional<std::string> units =
        d == kMeasurements ? measurement_units(header.slots) : std::string(spec.units);
    describe(datasets[d], dims, units, spec.long_name);
  }
  if (full()) {
    h5::write_string_list_attribute(datasets[kMeasurements], "slots", slot_names(header.slots));
    h5::write_string_list_attribute(datasets[kMeasurements], "slot_units", slot_units(header.slots));
  }
  write_code_attributes(datasets[kEstimatorStatus], kEstimatorStatusNames);
  write_code_attributes(datasets[kEstimatorTermination], kEstimatorTerminationNames);
  if (full()) write_planner_flag_attributes(datasets[kProjected]);
  // One byte per trial: contiguous, so that checking progress reads one block,
  // and written out now, so that marking trials later rewrites bytes in place
  // and never has to allocate (see flush()).
  const std::array<hsize_t, 1> trials{to_hsize(header.trials)};
  completed = h5::create_dataset<std::uint8_t>(trials_group, "completed", trials, h5::Layout{}, 0);
  h5::write_all<std::uint8_t>(completed, std::vector<std::uint8_t>(static_cast<std::size_t>(header.trials), 0));
  describe(completed, {dim(CampaignDim::trial)}, "1", "1 once every dataset of trial n is written, 0 before");
}

void CampaignFile::write_trial(std::int64_t trial, const EncodedTrial& encoded) {
  Impl& f = *impl_;
  if (!f.writable) throw std::logic_error("CampaignFile::write_trial on a read-only file");
  if (trial < 0 || trial >= f.header.trials) throw std::logic_error("CampaignFile::write_trial: no such trial");
  std::size_t chunk = 0;
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (!f.datasets[d]) continue;
    if (chunk == encoded.chunks.size()) throw std::logic_error("CampaignFile::write_trial: too few chunks");
    h5::write_chunk(f.datasets[d], to_hsize(trial), encoded.chunks[chunk++]);
  }
  if (chunk != encoded.chunks.size()) throw std::logic_error("CampaignFile::write_trial: too many chunks");
  f.unmarked.push_back(trial);
}

bool CampaignFile::copy_trial(const CampaignFile& from, std::int64_t trial) {
  Impl& f = *impl_;
  if (!f.writable) throw std::logic_error("CampaignFile::copy_trial on a read-only file");
  if (!campaign_mismatch(from.header(), f.header).empty()) throw std::logic_error("CampaignFile::copy_trial: another campaign");
  if (trial >= from.header().trials) return false;
  EncodedTrial& copied = f.encoded;
  copied.chunks.clear();
  try {
    for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
      if (!f.datasets[d]) continue;
      copied.chunks.emplace_back();
      if (!h5::read_chunk(from.impl_->datasets[d], to_hsize(trial), copied.chunks.back())) return false;
    }
  } catch (const h5::H5Error&) {
    return false;  // unreadable there
  }
  write_trial(trial, copied);
  return true;
}

void CampaignFile::write_trial(std::int64_t trial, const TrialRecord& record) {
  Impl& f = *impl_;
  if (!f.encoder) f.encoder.emplace(f.header);
  f.encoder->encode(record, f.encoded);
  write_trial(trial, f.encoded);
}

std::vector<std::uint8_t> CampaignFile::completed() const {
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(impl_->header.trials));
  h5::read_all<std::uint8_t>(impl_->completed, flags);
  for (const std::int64_t trial : impl_->unmarked) flags[static_cast<std::size_t>(trial)] = 1;
  return flags;
}

namespace {

// HDF5's failures while reading rows (a chunk that does not inflate, say)
// name the dataset; this names the file too.
template <typename Read>
void read_rows_of(const std::filesystem::path& path, Read read) {
  try {
    read();
  } catch (const h5::H5Error& error) {
    refuse(path, error.what());
  }
}

// Rows first … first + count − 1 of a per-trial dataset into `out`. A block
// that fails to read is read again row by row, so that the refusal names the
// trial whose chunk is damaged rather than the block.
template <typename T>
void read_trial_rows(const std::filesystem::path& path, const h5::Handle& dataset, std::int64_t first,
                     std::int64_t count, std::span<T> out) {
  try {
    h5::read_rows<T>(dataset, to_hsize(first), to_hsize(count), out);
    return;
  } catch (const h5::H5Error&) {
    if (count == 1) read_rows_of(path, [&] { h5::read_rows<T>(dataset, to_hsize(first), 1, out); });
  }
  const std::size_t row = out.size() / static_cast<std::size_t>(count);
  for (std::int64_t j = 0; j < count; ++j) {
    read_rows_of(path, [&] {
      h5::read_rows<T>(dataset, to_hsize(first + j), 1, out.subspan(static_cast<std::size_t>(j) * row, row));
    });
  }
}

}  // namespace

// One trial's measurements in the header's slots. An older file's [aoa,
// scan] row is read whole and its slots picked out: check_header() made sure
// the mission's kinds are among them.
void CampaignFile::Impl::read_measurements(hsize_t row, std::vector<double>& out) const {
  const std::vector<SensorKind> stored = stored_slots();
  const std::vector<SensorKind>& wanted = header.slots;
  if (stored == wanted) {
    h5::read_rows<double>(datasets[kMeasurements], row, 1, std::span<double>(out));
    return;
  }
  std::vector<double> raw(out.size() / std::max<std::size_t>(wanted.size(), 1) * stored.size());
  h5::read_rows<double>(datasets[kMeasurements], row, 1, std::span<double>(raw));
  std::vector<std::size_t> source;
  for (const SensorKind kind : wanted)
    source.push_back(static_cast<std::size_t>(std::ranges::find(stored, kind) - stored.begin()));
  for (std::size_t value = 0, cell = 0; value < out.size(); ++cell) {
    for (const std::size_t from : source) out[value++] = raw[cell * stored.size() + from];
  }
}

void CampaignFile::read_trial(std::int64_t trial, TrialRecord& record) const {
  const Impl& f = *impl_;
  const hsize_t row = to_hsize(trial);
  const TrialSizes sizes = f.header.trial_sizes();
  record.resize(sizes);
  for (std::size_t d = 0; d < kTrialFieldCount; ++d) {
    if (d == kMeasurements && f.datasets[d]) {
      read_rows_of(f.path, [&] { f.read_measurements(row, record.measurements); });
      continue;
    }
    f.read_row(static_cast<TrialFieldId>(d), trial, record);
  }
  // Per-trial data, so checked here rather than over every trial at open.
  const auto check = [&](TrialFieldId d, const auto& values, auto valid, std::string_view rule) {
    const std::vector<hsize_t> dims = trial_dims(kTrialDatasets[d], f.header);
    check_row(f.path, kTrialDatasets[d], std::vector<hsize_t>(dims.begin() + 1, dims.end()), trial,
              std::span(values), valid, rule);
  };
  check(kEstimatorStatus, record.estimator_status, is_status_code, status_rule());
  check(kEstimatorTermination, record.estimator_termination, is_termination_code, termination_rule());
  check(kEstimatorIterations, record.estimator_iterations, [](std::int32_t n) { return n >= 0; },
        "an iteration count is >= 0");
  // Formats 1–3 stored eq. (17)'s flag alone, which is bit 1 of format 4's.
  const std::uint8_t known_bits = f.format_version >= 4 ? kPlannerFlagMask : std::uint8_t{kFlagMinRange};
  static const std::string flag_rule = "a flag sets only the bits its attribute flag_masks documents";
  if (f.full()) {
    check(kProjected, record.projected, [known_bits](std::uint8_t flag) { return (flag & ~known_bits) == 0; },
          f.format_version >= 4 ? flag_rule : std::string("a flag of campaign format 1 to 3 is 0 or 1"));
  }
  f.finish_mission_metrics(trial, record);
}

void CampaignFile::read_mission_metrics(std::int64_t trial, TrialRecord& record) const {
  const Impl& f = *impl_;
  record.resize(f.header.trial_sizes());
  if (f.geometry) f.read_row(kUavPositions, trial, record);
  for (const TrialFieldId d : {kMinThreatClearance, kMinUavSeparation, kWaypointsToMinRange, kFinalGaps})
    f.read_row(d, trial, record);
  f.finish_mission_metrics(trial, record);
}

void CampaignFile::Impl::read_row(TrialFieldId d, std::int64_t trial, TrialRecord& record) const {
  const TrialDatasetSpec& spec = kTrialDatasets[d];
  visit_element(spec.element, [&]<typename T>(T) {
    // A dataset the store mode dropped, or newer than the file, reads as
    // rows not yet run do.
    std::vector<T> values(static_cast<std::size_t>(spec.row_values(header.trial_sizes())), static_cast<T>(spec.fill));
    if (datasets[d]) read_trial_rows<T>(path, datasets[d], trial, 1, std::span<T>(values));
    spec.assign(record, std::as_bytes(std::span<const T>(values)));
  });
}

void CampaignFile::Impl::finish_mission_metrics(std::int64_t trial, TrialRecord& record) const {
  if (geometry) {
    record_mission_metrics(*geometry, record);
  } else if (datasets[kWaypointsToMinRange]) {
    const std::vector<hsize_t> dims = trial_dims(kTrialDatasets[kWaypointsToMinRange], header);
    check_row(path, kTrialDatasets[kWaypointsToMinRange], std::vector<hsize_t>(dims.begin() + 1, dims.end()), trial,
              std::span<const std::int32_t>(record.waypoints_to_min_range),
              [](std::int32_t w) { return w >= kNeverReachedMinRange; },
              "a waypoint index is >= 0, or -1 where the UAVs never reach d_min");
  }
}

bool CampaignFile::has_mission_metrics() const {
  return impl_->geometry.has_value() || impl_->datasets[kMinUavSeparation];
}

void CampaignFile::read_estimates(std::int64_t first, std::int64_t count, std::vector<Vec2>& estimates) const {
  estimates.resize(static_cast<std::size_t>(count * impl_->epochs()));
  read_trial_rows<double>(impl_->path, impl_->datasets[kEstimate], first, count, as_doubles(estimates));
}

void CampaignFile::Impl::read_codes(TrialFieldId dataset, std::int64_t first, std::int64_t count,
                                    std::vector<std::int8_t>& out, bool (*valid)(std::int8_t),
                                    const std::string& rule) const {
  const auto row = static_cast<std::size_t>(epochs());
  out.assign(static_cast<std::size_t>(count) * row, -1);
  if (!datasets[dataset]) return;
  read_trial_rows<std::int8_t>(path, datasets[dataset], first, count, std::span<std::int8_t>(out));
  const std::vector<hsize_t> row_dims{to_hsize(epochs())};
  for (std::int64_t j = 0; j < count; ++j) {
    check_row(path, kTrialDatasets[dataset], row_dims, first + j,
              std::span<const std::int8_t>(out).subspan(static_cast<std::size_t>(j) * row, row), valid, rule);
  }
}

void CampaignFile::read_statuses(std::int64_t first, std::int64_t count, std::vector<std::int8_t>& statuses) const {
  impl_->read_codes(kEstimatorStatus, first, count, statuses, is_status_code, status_rule());
}

void CampaignFile::read_terminations(std::int64_t first, std::int64_t count,
                                     std::vector<std::int8_t>& terminations) const {
  impl_->read_codes(kEstimatorTermination, first, count, terminations, is_termination_code, termination_rule());
}

void CampaignFile::Impl::read_matrices(TrialFieldId dataset, std::int64_t first, std::int64_t count,
                                       std::vector<Mat2>& out) const {
  std::vector<double> values(static_cast<std::size_t>(4 * count * epochs()), kNaN);
  // A dataset newer than the file's format reads as NaN, as rows not yet run do.
  if (datasets[dataset]) read_trial_rows<double>(path, datasets[dataset], first, count, std::span<double>(values));
  matrices_from_row_major(values, out);
}

void CampaignFile::read_crlbs(std::int64_t first, std::int64_t count, std::vector<Mat2>& crlbs) const {
  impl_->read_matrices(kCrlb, first, count, crlbs);
}

void CampaignFile::read_covariances(std::int64_t first, std::int64_t count, std::vector<Mat2>& covariances) const {
  impl_->read_matrices(kCovariance, first, count, covariances);
}

}  // namespace uavgeo
