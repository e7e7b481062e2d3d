// Replay's comparison of two trial records (campaign_file.hpp,
// compare_trial_rows): element by element and bit for bit, as the file
// would store them, naming the first difference by its dimensions.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "uavgeo/core/text.hpp"

#include "campaign_file_layout.hpp"

namespace uavgeo {
using namespace campaign_io;

namespace {

// One element of a per-trial row, in full precision. Two doubles that print
// alike (NaNs of other payloads) are told apart by their bits.
std::string element_text(ElementType element, const std::byte* at, const std::byte* other) {
  if (element != ElementType::float64) {
    return visit_element(element, [at]<typename T>(T) {
      T value;
      std::memcpy(&value, at, sizeof value);
      return std::to_string(static_cast<long long>(value));
    });
  }
  const auto text = [](const std::byte* bytes) {
    double value;
    std::memcpy(&value, bytes, sizeof value);
    return text::significant(value, 17);
  };
  std::string value = text(at);
  if (value != text(other)) return value;
  std::uint64_t bits;
  std::memcpy(&bits, at, sizeof bits);
  std::array<char, 32> hex{};
  std::snprintf(hex.data(), hex.size(), " (bits 0x%016llx)", static_cast<unsigned long long>(bits));
  return value + hex.data();
}

// "trial 3, epoch 17, x": an element's index by the names of its dimensions;
// a 2×2 matrix's element reads "xy".
std::string element_words(const TrialDatasetSpec& spec, const CampaignHeader& header, std::span<const hsize_t> index) {
  constexpr std::array<const char*, 2> kAxes{"x", "y"};
  std::string words = "trial ";
  words += std::to_string(index[0]);
  for (std::size_t d = 1; d < index.size(); ++d) {
    const TrialDim dim = spec.dims[d - 1];
    const hsize_t at = index[d];
    if (dim == TrialDim::axis) {
      words += ", ";
      words += kAxes.at(at);
    } else if (dim == TrialDim::axis_col) {
      words += kAxes.at(at);
    } else if (dim == TrialDim::slot) {
      words += ", ";
      words += info(header.slots.at(at)).name;
    } else if (dim == TrialDim::position_epoch) {
      words += ", s(";
      words += std::to_string(at);
      words += ')';
    } else {
      words += ", ";
      words += to_string(dim);
      words += ' ';
      words += std::to_string(at);
    }
  }
  return words;
}

// The epoch a difference at `index` of `spec` first shows in: its epoch, or
// for a metric of a phase, s(last + 1) of the phase, the last position it
// is computed from, so that a changed position, not the metric it carries
// on into, is the cause reported.
hsize_t difference_epoch(const CampaignHeader& header, const TrialDatasetSpec& spec, std::span<const hsize_t> index) {
  if (spec.dims[0] != TrialDim::phase) return index[1];
  const auto phase = static_cast<std::int32_t>(index[1]);
  return static_cast<hsize_t>(std::ranges::count_if(header.epochs.phase, [phase](std::int32_t p) { return p <= phase; }));
}
hsize_t difference_epoch(const CampaignHeader& header, const TrialDifference& difference) {
  const auto spec = std::ranges::find(kTrialDatasets, difference.dataset, dataset_path);
  const std::vector<hsize_t> index(difference.index.begin(), difference.index.end());
  return difference_epoch(header, *spec, index);
}

}  // namespace

TrialComparison compare_trial_rows(const CampaignHeader& header, std::int64_t trial, const TrialRecord& a,
                                   const TrialRecord& b, std::span<const std::string> datasets) {
  for (const std::string& path : datasets) {
    const auto names = [&](const TrialDatasetSpec& spec) { return path == dataset_path(spec); };
    if (std::ranges::none_of(kTrialDatasets, names)) {
      throw std::invalid_argument("compare_trial_rows: " + path + " is no per-trial dataset");
    }
  }
  TrialComparison comparison;
  std::vector<double> scratch_a, scratch_b;
  for (const TrialDatasetSpec& spec : kTrialDatasets) {
    const std::string path = dataset_path(spec);
    if (std::ranges::find(datasets, path) == datasets.end()) continue;
    const std::span<const std::byte> row_a = spec.row(a, scratch_a);
    const std::span<const std::byte> row_b = spec.row(b, scratch_b);
    const std::size_t bytes = row_byte_count(spec, header);
    if (row_a.size() != bytes || row_b.size() != bytes) {
      throw std::logic_error("compare_trial_rows: a trial record does not match the campaign's sizes (" + path + ")");
    }
    const std::size_t size = size_of(spec.element);
    std::size_t at = 0;
    while (at < bytes && std::memcmp(row_a.data() + at, row_b.data() + at, size) == 0) at += size;
    if (at == bytes) continue;
    comparison.differing.push_back(path);
    const std::vector<hsize_t> dims = trial_dims(spec, header);
    const std::vector<hsize_t> index =
        element_index(std::span<const hsize_t>(dims).subspan(1), trial, static_cast<hsize_t>(at / size));
    if (comparison.first && difference_epoch(header, *comparison.first) <= difference_epoch(header, spec, index)) {
      continue;
    }
    comparison.first = TrialDifference{.dataset = path,
                                       .index = std::vector<std::uint64_t>(index.begin(), index.end()),
                                       .element = element_words(spec, header, index),
                                       .a_value = element_text(spec.element, row_a.data() + at, row_b.data() + at),
                                       .b_value = element_text(spec.element, row_b.data() + at, row_a.data() + at)};
  }
  return comparison;
}

}  // namespace uavgeo
