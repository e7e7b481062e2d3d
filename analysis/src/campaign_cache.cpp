#include "uavgeo/analysis/campaign_cache.hpp"

#include <filesystem>
#include <system_error>

#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"
#include "uavgeo/montecarlo/trial_worker.hpp"

namespace uavgeo {
namespace {

// A partial file of another campaign, or of more trials, cannot be resumed;
// it is stale and goes, as a stale final file does under --force. One of
// fewer trials is grown.
void discard_stale_partial(const std::filesystem::path& output, const CampaignHeader& expected) {
  const std::filesystem::path partial = partial_path(output);
  std::error_code ec;
  // Another process's running campaign is not ours to judge: run_campaign
  // refuses it with who is writing it.
  if (!std::filesystem::exists(partial, ec) || !campaign_in_use(partial).empty()) return;
  bool stale = true;
  try {
    const CampaignHeader stored = CampaignFile::open(partial, false).header();
    stale = !campaign_mismatch(stored, expected).empty() || stored.trials > expected.trials;
  } catch (const std::exception&) {
    // Unreadable (e.g. killed mid-create): nothing in it can be resumed.
  }
  if (stale) std::filesystem::remove(partial, ec);
}

}  // namespace

CampaignResult run_cached_campaign(const MissionConfig& config, CampaignOptions options, const MpiSession& mpi) {
  if (mpi.is_root()) {
    discard_stale_partial(options.output,
                          CampaignHeader::from_config(config, options.seed, options.trials, options.store));
  }
  std::error_code ec;
  options.resume =
      std::filesystem::exists(options.output, ec) || std::filesystem::exists(partial_path(options.output), ec);
  options.force = true;
  return run_campaign(config, options, mission_trial_workers(config), mpi);
}

}  // namespace uavgeo
