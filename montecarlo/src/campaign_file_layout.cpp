#include "campaign_file_layout.hpp"

#include <functional>

#include "uavgeo/core/estimator.hpp"
#include "uavgeo/core/text.hpp"

namespace uavgeo::campaign_io {

std::vector<std::string> slot_names(std::span<const SensorKind> slots) {
  std::vector<std::string> names;
  for (const SensorKind kind : slots) names.emplace_back(info(kind).name);
  return names;
}

std::vector<std::string> slot_units(std::span<const SensorKind> slots) {
  std::vector<std::string> units;
  for (const SensorKind kind : slots) units.emplace_back(info(kind).slot_unit);
  return units;
}

std::optional<std::string> measurement_units(std::span<const SensorKind> slots) {
  std::vector<std::string> units = slot_units(slots);
  if (units.empty()) return "1";
  if (std::ranges::adjacent_find(units, std::not_equal_to<>()) != units.end()) return std::nullopt;
  return units[0];
}

std::vector<hsize_t> trial_dims(const TrialDatasetSpec& spec, const CampaignHeader& header, std::size_t stored_slots) {
  TrialSizes sizes = header.trial_sizes();
  sizes.slots = static_cast<std::int64_t>(stored_slots);
  std::vector<hsize_t> dims{to_hsize(header.trials)};
  for (const TrialDim row_dim : spec.row_dims()) dims.push_back(to_hsize(sizes.extent(row_dim)));
  return dims;
}

void refuse(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what);
}

std::string number_text(double value) { return text::significant(value, 10); }

std::string point_text(std::initializer_list<double> coordinates) {
  std::string out = "(";
  out += text::join(coordinates, ", ", number_text);
  out += ")";
  return out;
}

std::string list_text(const std::vector<std::string>& items) {
  std::string out = "[";
  out += text::join(items);
  out += "]";
  return out;
}

std::string list_text(std::span<const hsize_t> values) {
  return text::join(values, ", ", [](hsize_t value) { return std::to_string(value); });
}

std::string shape_text(std::span<const hsize_t> dims) {
  std::string text = "[";
  text += list_text(dims);
  text += "]";
  return text;
}

std::vector<hsize_t> element_index(std::span<const hsize_t> row_dims, std::int64_t trial, hsize_t offset) {
  std::vector<hsize_t> index(row_dims.size() + 1);
  index[0] = to_hsize(trial);
  for (std::size_t d = row_dims.size(); d-- > 0;) {
    index[d + 1] = offset % row_dims[d];
    offset /= row_dims[d];
  }
  return index;
}

namespace {

// -1 (trial not run) or a code of `values`, which follow their codes from 0.
template <typename Enum, std::size_t kCount>
bool is_code_of(const std::array<Enum, kCount>& values, std::int8_t code) {
  return code == -1 || std::ranges::any_of(values, [code](Enum value) { return static_cast<std::int8_t>(value) == code; });
}
template <typename Enum, std::size_t kCount>
std::string code_rule(std::string_view what, const std::array<Enum, kCount>& values) {
  return std::string(what) + " is -1 (trial not run) or one of the codes its attributes document, 0 to " +
         std::to_string(static_cast<int>(values.back()));
}

}  // namespace

const std::string& status_rule() {
  static const std::string rule = code_rule("an estimator status", kEstimatorStatuses);
  return rule;
}

bool is_status_code(std::int8_t code) { return is_code_of(kEstimatorStatuses, code); }

const std::string& termination_rule() {
  static const std::string rule = code_rule("an estimator termination", kEstimatorTerminations);
  return rule;
}

bool is_termination_code(std::int8_t code) { return is_code_of(kEstimatorTerminations, code); }

}  // namespace uavgeo::campaign_io

namespace uavgeo {

std::vector<std::string> stored_trial_datasets(const CampaignHeader& header) {
  std::vector<std::string> paths;
  for (const TrialDatasetSpec& spec : kTrialDatasets)
    if (campaign_io::is_stored(spec, header, header.format_version)) paths.push_back(campaign_io::dataset_path(spec));
  return paths;
}

}  // namespace uavgeo
