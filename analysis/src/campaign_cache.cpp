#include "uavgeo/analysis/campaign_cache.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"
#include "uavgeo/montecarlo/trial_worker.hpp"

namespace uavgeo {
namespace {

// The trial count of `path` when it holds `expected`'s campaign (config,
// seed, store; whole, not a shard), whatever its trial count; 0 otherwise.
std::int64_t trials_of_this_campaign(const std::filesystem::path& path, const CampaignHeader& expected) {
  std::error_code ec;
  // Another process's running campaign is not ours to judge: run_campaign
  // refuses it with who is writing it.
  if (!std::filesystem::exists(path, ec) || !campaign_in_use(path).empty()) return 0;
  try {
    const CampaignHeader stored = CampaignFile::open(path, false).header();
    if (campaign_mismatch(stored, expected).empty() && !stored.shard) return stored.trials;
  } catch (const std::exception&) {
    // Unreadable (e.g. killed mid-create): nothing in it can be resumed.
  }
  return 0;
}

// A partial file of another campaign, or of more trials than will run,
// cannot be resumed; it is stale and goes, as a stale final file does under
// --force. One of fewer trials is grown.
void discard_stale_partial(const std::filesystem::path& output, const CampaignHeader& expected) {
  const std::filesystem::path partial = partial_path(output);
  std::error_code ec;
  if (!std::filesystem::exists(partial, ec) || !campaign_in_use(partial).empty()) return;
  const std::int64_t trials = trials_of_this_campaign(partial, expected);
  if (trials == 0 || trials > expected.trials) std::filesystem::remove(partial, ec);
}

// How many trials the campaign runs to: those asked, or, when a file of
// this campaign holds more and `more` keeps it, that file's.
std::int64_t trials_to_run(const MissionConfig& config, const CampaignOptions& options, IfMoreTrials more) {
  const CampaignHeader expected = CampaignHeader::from_config(config, options.seed, options.trials, options.store);
  std::int64_t trials = options.trials;
  if (more == IfMoreTrials::keep) {
    const std::int64_t finished = trials_of_this_campaign(options.output, expected);
    const std::int64_t interrupted = trials_of_this_campaign(partial_path(options.output), expected);
    const std::int64_t held = std::max(finished, interrupted);
    if (held > trials && options.progress != nullptr) {
      std::fprintf(options.progress,
                   "uavgeo: %s holds %lld trials of this campaign: %s, reusing the first %lld of %lld\n",
                   options.output.string().c_str(), static_cast<long long>(held),
                   finished == held ? "kept as it is" : "finishing its interrupted run rather than discarding it",
                   static_cast<long long>(options.trials), static_cast<long long>(held));
    }
    trials = std::max(trials, held);
  }
  discard_stale_partial(options.output,
                        CampaignHeader::from_config(config, options.seed, trials, options.store));
  return trials;
}

}  // namespace

CampaignResult run_cached_campaign(const MissionConfig& config, CampaignOptions options, const MpiSession& mpi,
                                   IfMoreTrials more) {
  // Rank 0 judges the files; every rank must then run the same campaign.
  std::vector<std::byte> trials(sizeof(std::int64_t));
  if (mpi.is_root()) {
    const std::int64_t to_run = trials_to_run(config, options, more);
    std::memcpy(trials.data(), &to_run, sizeof to_run);
  }
  mpi.broadcast(trials);
  std::memcpy(&options.trials, trials.data(), sizeof options.trials);
  std::error_code ec;
  options.resume =
      std::filesystem::exists(options.output, ec) || std::filesystem::exists(partial_path(options.output), ec);
  options.force = true;
  return run_campaign(config, options, mission_trial_workers(config), mpi);
}

}  // namespace uavgeo
