// /summary of a campaign file (campaign_file.hpp): the per-epoch statistics,
// written and read as kSummaryDatasets (campaign_datasets.hpp) lays them out.
#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavgeo/core/text.hpp"

#include "campaign_file_impl.hpp"

namespace uavgeo {
using namespace campaign_io;
namespace {

const SummaryDataset& summary_dataset(std::string_view name) {
  return *std::ranges::find(kSummaryDatasets, name, &SummaryDataset::name);
}

constexpr bool summary_references_are_counts() {
  for (const SummaryDataset& dataset : kSummaryDatasets) {
    for (const std::string_view other : {dataset.at_most, dataset.older_files_read_as}) {
      if (other.empty()) continue;
      const auto* it = std::ranges::find(kSummaryDatasets, other, &SummaryDataset::name);
      if (it == kSummaryDatasets.end() || it->values != SummaryValues::count ||
          it->first_format > dataset.first_format)
        return false;
    }
    const bool has_statistic = dataset.statistic != nullptr;
    if (has_statistic != (dataset.values == SummaryValues::statistic) || has_statistic == (dataset.count != nullptr))
      return false;
  }
  return true;
}
static_assert(summary_references_are_counts());

std::string summary_path(std::string_view name) {
  std::string path = "/summary/";
  path += name;
  return path;
}

}  // namespace

void CampaignFile::Impl::write_statistics(const EpochStatistics& statistics) {
  const std::array<hsize_t, 1> dims{to_hsize(epochs())};
  h5::Handle group = h5::create_group(file, "summary");
  h5::write_attribute(group, "trials_counted",
                      "mse, mse_stderr, rmse: the completed trials with a finite estimate at epoch k "
                      "(trials_with_estimate); crlb_trace, efficiency: those of them with a finite CRLB too "
                      "(trials_with_crlb)");
  for (const SummaryDataset& spec : kSummaryDatasets) {
    const std::string name(spec.name);
    switch (spec.values) {
      case SummaryValues::statistic:
        describe(h5::write_dataset<double>(group, name.c_str(), dims, as_span(statistics.*spec.statistic)),
                 {dim(TrialDim::epoch)}, spec.units, spec.long_name);
        break;
      case SummaryValues::count:
        describe(h5::write_dataset<std::int64_t>(group, name.c_str(), dims, as_span(statistics.*spec.count)),
                 {dim(TrialDim::epoch)}, spec.units, spec.long_name);
        break;
      case SummaryValues::band: {
        // For readers without chi-squared quantiles (the plots).
        std::vector<double> band;
        for (const std::int64_t n : statistics.*spec.count) {
          const NeesBand b = nees_band(n);
          band.insert(band.end(), {b.low, b.high});
        }
        const std::array<hsize_t, 2> band_dims{to_hsize(epochs()), 2};
        h5::Handle dataset = h5::write_dataset<double>(group, name.c_str(), band_dims, as_span(band));
        h5::write_attribute(dataset, "columns", "low, high");
        describe(dataset, {dim(TrialDim::epoch), dim(CampaignDim::bound)}, spec.units, spec.long_name);
        break;
      }
    }
  }
}

std::optional<EpochStatistics> CampaignFile::Impl::read_statistics() const {
  if (!h5::exists(file, "summary")) return std::nullopt;
  const h5::Handle group = h5::open_group(file, "summary");
  const std::vector<hsize_t> epoch_dims{to_hsize(epochs())};
  const auto read = [&]<typename T>(const std::string& name, std::vector<T>& values) {
    std::vector<hsize_t> dims;
    values = h5::read_dataset<T>(group, name.c_str(), &dims);
    if (dims != epoch_dims) {
      refuse(path, summary_path(name) + " has shape " + shape_text(dims) + ", but K = " + std::to_string(epochs()) +
                       " makes it " + shape_text(epoch_dims));
    }
  };
  EpochStatistics statistics;
  for (const SummaryDataset& spec : kSummaryDatasets) {
    const std::string name(spec.name);
    if (format_version < spec.first_format) {
      // An older file's count of the same trials, or nothing (a file of
      // format 5 or older has no NEES).
      if (!spec.older_files_read_as.empty()) {
        statistics.*spec.count = statistics.*summary_dataset(spec.older_files_read_as).count;
      }
      continue;
    }
    if (spec.values == SummaryValues::statistic) {
      read(name, statistics.*spec.statistic);
    } else if (spec.values == SummaryValues::count) {
      std::vector<std::int64_t>& counts = statistics.*spec.count;
      read(name, counts);
      for (std::size_t k = 0; k < counts.size(); ++k) {
        if (counts[k] < 0 || counts[k] > header.trials) {
          refuse(path, summary_path(name) + "[" + std::to_string(k) + "] = " + std::to_string(counts[k]) +
                           ", but the file has " + text::counted(static_cast<std::size_t>(header.trials), "trial"));
        }
      }
    }
  }
  // A subset's count is at most the count of what it is a subset of.
  for (const SummaryDataset& spec : kSummaryDatasets) {
    if (spec.at_most.empty()) continue;
    const std::vector<std::int64_t>& subset = statistics.*spec.count;
    const std::vector<std::int64_t>& whole = statistics.*summary_dataset(spec.at_most).count;
    for (std::size_t k = 0; k < subset.size(); ++k) {
      if (subset[k] > whole[k]) {
        refuse(path, summary_path(spec.name) + "[" + std::to_string(k) + "] = " + std::to_string(subset[k]) +
                         ", more than " + summary_path(spec.at_most) + "[" + std::to_string(k) +
                         "] = " + std::to_string(whole[k]));
      }
    }
  }
  return statistics;
}

void CampaignFile::write_statistics(const EpochStatistics& statistics) {
  if (!impl_->writable) throw std::logic_error("CampaignFile::write_statistics on a read-only file");
  impl_->write_statistics(statistics);
}

std::optional<EpochStatistics> CampaignFile::statistics() const { return impl_->read_statistics(); }

}  // namespace uavgeo
