// A campaign file's life (campaign_file.hpp): created or opened, flushed,
// closed or abandoned. Its parts: campaign_file_header.cpp (the header),
// campaign_file_checks.cpp (what open() checks), campaign_file_trials.cpp
// (the per-trial rows), campaign_file_summary.cpp (/summary) and
// campaign_file_compare.cpp (replay's comparison of two trials).
#include <memory>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "uavgeo/montecarlo/campaign_lock.hpp"
#include "campaign_file_impl.hpp"

namespace uavgeo {
using namespace campaign_io;

CampaignFile::CampaignFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CampaignFile::CampaignFile(CampaignFile&&) noexcept = default;
CampaignFile& CampaignFile::operator=(CampaignFile&&) noexcept = default;
CampaignFile::~CampaignFile() = default;

CampaignFile CampaignFile::create(const std::filesystem::path& path, const CampaignHeader& header, bool overwrite) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->header = header;
  impl->writable = true;
  impl->file = h5::create_file(path, overwrite);
  impl->write_header();
  impl->create_trial_datasets();
  return CampaignFile(std::move(impl));
}

CampaignFile CampaignFile::open(const std::filesystem::path& path, bool writable) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path.string() + ": no such file");
  // Before HDF5, whose own lock would only say "unable to lock file".
  if (std::string writer = campaign_in_use(path); !writer.empty()) throw std::runtime_error(writer);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->writable = writable;
  impl->file = h5::open_file(path, writable);
  try {
    impl->read_header();
    impl->check_header();
    impl->open_trial_datasets();
    impl->read_statistics();
  } catch (const h5::H5Error& error) {
    throw std::runtime_error(path.string() + " is not a readable campaign file (" + error.what() + ")");
  }
  return CampaignFile(std::move(impl));
}

const CampaignHeader& CampaignFile::header() const { return impl_->header; }
const std::filesystem::path& CampaignFile::path() const { return impl_->path; }

// Between flushes HDF5 writes chunks and, whenever its caches evict them,
// metadata in any order, so a mark written with its trial could reach the disk
// before the index that finds the trial's chunks; a killed process would then
// leave a file claiming a trial it cannot read back, and a resume would skip
// it. Hence two steps: the rows and their metadata go to disk first, the marks
// after them, as bytes rewritten in place. Killed at any moment, the file
// marks only trials that are wholly in it.
void CampaignFile::flush() {
  Impl& f = *impl_;
  h5::flush(f.file);
  if (f.unmarked.empty()) return;
  const std::uint8_t done = 1;
  for (const std::int64_t trial : f.unmarked)
    h5::write_rows<std::uint8_t>(f.completed, to_hsize(trial), 1, std::span<const std::uint8_t>(&done, 1));
  f.unmarked.clear();
  h5::flush(f.file);
}

void CampaignFile::close() {
  Impl& f = *impl_;
  if (f.writable) flush();
  for (h5::Handle& dataset : f.datasets) dataset.close("close a dataset of " + f.path.string());
  f.completed.close("close a dataset of " + f.path.string());
  f.trials_group.close("close a group of " + f.path.string());
  f.file.close("close " + f.path.string());
}

void CampaignFile::abandon() noexcept {
  Impl& f = *impl_;
  for (h5::Handle& dataset : f.datasets) dataset.abandon();
  f.completed.abandon();
  f.trials_group.abandon();
  f.file.abandon();
}

}  // namespace uavgeo
