// What the parts of CampaignFile (campaign_file*.cpp) share: the file's
// dimensions and chunk layout, the shapes of its per-trial datasets, and the
// text of its refusals.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/montecarlo/campaign_datasets.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "h5.hpp"

namespace uavgeo::campaign_io {

inline hsize_t to_hsize(std::int64_t value) { return static_cast<hsize_t>(value); }

template <typename T>
std::span<const T> as_span(const std::vector<T>& values) {
  return {values.data(), values.size()};
}
inline std::span<double> as_doubles(std::vector<Vec2>& values) {
  return {values.empty() ? nullptr : values.front().data(), 2 * values.size()};
}

// Per-trial rows are small (tens of kB): level 1 deflate gets most of the
// gain of higher levels at a fraction of the time.
inline constexpr int kDeflateLevel = 1;
inline constexpr h5::Layout kTrialLayout{.chunk_by_row = true, .deflate_level = kDeflateLevel, .checksum = true};

// Calls f(T{}) for the C++ type of an element type.
template <typename F>
decltype(auto) visit_element(ElementType element, F&& f) {
  switch (element) {
    case ElementType::float64:
      return f(double{});
    case ElementType::int8:
      return f(std::int8_t{});
    case ElementType::int32:
      return f(std::int32_t{});
    case ElementType::uint8:
      return f(std::uint8_t{});
  }
  throw std::logic_error("unknown element type");
}

constexpr bool datasets_follow_fields() {
  for (std::size_t d = 0; d < kTrialFieldCount; ++d)
    if (kTrialDatasets[d].name != kTrialFields[d].name) return false;
  return true;
}
static_assert(datasets_follow_fields());

// The file's dimensions besides the record's (kTrialDimNames), by their
// SPEC §17 names; the meaning is each dimension scale's long_name.
enum class CampaignDim : std::uint8_t { trial, emitter, column, bound };
inline constexpr EnumNames<CampaignDim, 4> kCampaignDimNames{{
    {CampaignDim::trial, "trial", "trial index n; its noise is a function of (seed, n) alone"},
    {CampaignDim::emitter, "emitter", "emitter index, in config order: phase e measures emitter e"},
    {CampaignDim::column, "column", "column of /truth/threats: x, y, kappa"},
    {CampaignDim::bound, "bound", "end of a band: 0 low, 1 high"},
}};
constexpr bool dimension_names_are_distinct() {
  for (const auto& campaign : kCampaignDimNames)
    for (const auto& trial : kTrialDimNames)
      if (campaign.name == trial.name) return false;
  return names_are_distinct(kCampaignDimNames);
}
static_assert(dimension_names_are_distinct());

constexpr std::string_view dim(TrialDim d) { return to_string(d); }
constexpr std::string_view dim(CampaignDim d) { return name_of(kCampaignDimNames, d); }

// A mission without threats has no /trials/min_threat_clearance: HDF5
// cannot chunk an empty row, and a row of nothing has nothing to keep.
inline bool is_stored(const TrialDatasetSpec& spec, const CampaignHeader& header, int format_version) {
  return (header.store == StoreMode::full || !spec.full_only) && format_version >= spec.first_format &&
         spec.row_values(header.trial_sizes()) > 0;
}

inline std::string dataset_path(const TrialDatasetSpec& spec) {
  std::string path = "/trials/";
  path += spec.name;
  return path;
}

// Format 3 stores one measurement slot per kind present (SPEC §13); 1 and 2
// stored [aoa, scan] whatever the mission carried.
inline constexpr std::array kPartOneSlots{SensorKind::aoa, SensorKind::scan};

// The slot names of SPEC §13, in slot order, and their units.
std::vector<std::string> slot_names(std::span<const SensorKind> slots);
std::vector<std::string> slot_units(std::span<const SensorKind> slots);
// The units attribute of /trials/measurements: its slots' unit where they
// share one. Slots of different units have none, because no one UDUNITS
// string says "rad, s" (CF); the attribute slot_units gives each slot's.
std::optional<std::string> measurement_units(std::span<const SensorKind> slots);

// The shape of `spec`'s dataset in a file of `header`'s campaign whose
// /trials/measurements has `stored_slots` slots (the header's in the
// current format), trial first.
std::vector<hsize_t> trial_dims(const TrialDatasetSpec& spec, const CampaignHeader& header, std::size_t stored_slots);
inline std::vector<hsize_t> trial_dims(const TrialDatasetSpec& spec, const CampaignHeader& header) {
  return trial_dims(spec, header, header.slots.size());
}

inline std::size_t row_byte_count(const TrialDatasetSpec& spec, const CampaignHeader& header) {
  return spec.row_bytes(header.trial_sizes());
}

// The refusals of a file this version cannot read. Every value of a file
// that indexes a table (a phase, a status code, a flag) or sizes one (a
// shape, a count) is checked against what it indexes before anything is
// looked up with it: a flipped bit must give a refusal naming the file and
// the dataset, never a read past an array. The refusals are
// std::runtime_error, which the commands turn into status 2.
[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& what);

std::string number_text(double value);  // %.10g
std::string point_text(std::initializer_list<double> coordinates);  // "(x, y)"
std::string list_text(const std::vector<std::string>& items);       // "[a, b]"
std::string list_text(std::span<const hsize_t> values);             // "1, 2"
std::string shape_text(std::span<const hsize_t> dims);              // "[1, 2]"

// The index in a per-trial dataset of element `offset` of trial `trial`'s
// row (shaped `row_dims`, row-major).
std::vector<hsize_t> element_index(std::span<const hsize_t> row_dims, std::int64_t trial, hsize_t offset);

// Refuses the first value of trial `trial`'s row of `spec` (shaped `row_dims`)
// that is not `valid`, naming its index in the dataset.
template <typename T, typename Valid>
void check_row(const std::filesystem::path& path, const TrialDatasetSpec& spec, const std::vector<hsize_t>& row_dims,
               std::int64_t trial, std::span<const T> row, Valid valid, std::string_view rule) {
  const auto bad = std::find_if_not(row.begin(), row.end(), valid);
  if (bad == row.end()) return;
  const std::vector<hsize_t> index = element_index(row_dims, trial, static_cast<hsize_t>(bad - row.begin()));
  refuse(path, dataset_path(spec) + "[" + list_text(index) + "] = " +
                   std::to_string(static_cast<long long>(*bad)) + ", but " + std::string(rule));
}

// The rule of /trials/estimator_status, and whether a code keeps it.
const std::string& status_rule();
bool is_status_code(std::int8_t code);
// The same for /trials/estimator_termination.
const std::string& termination_rule();
bool is_termination_code(std::int8_t code);

}  // namespace uavgeo::campaign_io
