// The checks before a campaign starts: of its options, of its output's kind
// and of the machine's memory; and the results' exit statuses.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string_view>
#include <system_error>

#include <omp.h>
#include <unistd.h>

#include "uavgeo/core/trial_record.hpp"
#include "uavgeo/core/text.hpp"
#include "campaign_steps.hpp"

namespace uavgeo {
namespace {

std::string_view file_kind(std::filesystem::file_type type) {
  switch (type) {
    case std::filesystem::file_type::directory:
      return "a directory";
    case std::filesystem::file_type::fifo:
      return "a FIFO";
    case std::filesystem::file_type::character:
      return "a character device";
    case std::filesystem::file_type::block:
      return "a block device";
    case std::filesystem::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

// Memory the writing process needs whatever the trials do: HDF5 keeps the
// chunk index of every trial in its metadata cache until the file is closed
// (the writer's cache never evicts, h5.cpp), and each thread holds one
// record, its encoding and its encoder's scratch. The index measured 2.7 kB
// per trial with --store full and 1.5 kB with summary (peak RSS at 2k to 40k
// trials, the same at 6 and 100 epochs: one chunk per trial and dataset),
// rounded up.
constexpr std::size_t kIndexBytesPerTrial = 4096;

std::size_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return std::numeric_limits<std::size_t>::max();
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(page_size);
}

std::string gigabytes(double bytes) { return text::fixed(bytes / 1e9, 1) + " GB"; }

}  // namespace

std::size_t record_bytes(const CampaignHeader& header) {
  return static_cast<std::size_t>(trial_record_bytes(header.trial_sizes()));
}

std::string exceeds_memory(const CampaignHeader& header, int requested_threads) {
  // Chunks of trials outside a shard's range are never allocated.
  const std::int64_t trials = header.trial_range().size();
  const auto threads = std::min<std::int64_t>(requested_threads, trials);
  const double index = static_cast<double>(trials) * static_cast<double>(kIndexBytesPerTrial);
  const double buffers = 3.0 * static_cast<double>(threads) * static_cast<double>(record_bytes(header));
  const auto available = static_cast<double>(physical_memory_bytes());
  if (index + buffers <= available) return {};
  return "a campaign of " + std::to_string(trials) + " trials with " + std::to_string(threads) +
         " threads needs about " + gigabytes(index + buffers) + " of memory (the file's index, about " +
         std::to_string(kIndexBytesPerTrial) + " bytes per trial, and " + gigabytes(buffers) +
         " of trial buffers), more than this machine's " + gigabytes(available) +
         ": run fewer trials per file or fewer threads";
}

std::string unwritable_output(const std::filesystem::path& path, std::span<const std::filesystem::path> inputs) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return {};
  if (!std::filesystem::is_regular_file(status)) {
    return path.string() + " is " + std::string(file_kind(status.type())) +
           "; --out takes the name of a regular file, and " + path.string() + " is not replaced, even with --force";
  }
  for (const std::filesystem::path& input : inputs) {
    if (std::filesystem::equivalent(input, path, ec)) {
      return path.string() + " is the input " + input.string() + "; writing it would overwrite it: choose another output";
    }
  }
  return {};
}

std::string CampaignOptions::validate() const {
  if (trials < 1 || trials > kMaxTrials) {
    return "--trials must be from 1 to " + std::to_string(kMaxTrials) + " (got " + std::to_string(trials) + ")";
  }
  if (threads < 1 || threads > kMaxThreads) {
    return "--threads must be from 1 to " + std::to_string(kMaxThreads) + " (got " + std::to_string(threads) + ")";
  }
  if (shard && !shard->fits(trials)) {
    return "--shard " + shard->text() + ": a shard I/N has 0 <= I < N, and N at most --trials " +
           std::to_string(trials) + " (a shard of no trials would only make an empty file)";
  }
  if (output.empty()) return "--out needs a file name";
  if (!(flush_interval_s > 0.0) || !std::isfinite(flush_interval_s)) {
    return "--flush-interval must be a positive, finite number of seconds";
  }
  return {};
}

std::filesystem::path partial_path(const std::filesystem::path& output) {
  std::filesystem::path partial = output;
  partial += ".partial";
  return partial;
}

int default_thread_count() { return omp_get_max_threads(); }

int exit_status(const CampaignResult& result) {
  switch (result.status) {
    case CampaignStatus::completed:
      return 0;
    case CampaignStatus::interrupted:
      return 128 + result.signal;
    case CampaignStatus::bad_input:
      return 2;
    case CampaignStatus::runtime_failure:
      return 1;
  }
  return 1;
}

}  // namespace uavgeo
