// The steps of run_campaign (campaign.cpp) that come before any trial runs:
// the checks of the options and of the machine's memory
// (campaign_checks.cpp), and rank 0's decision about the output, resumed,
// grown or new (campaign_output.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"

namespace uavgeo {

// Uncompressed bytes of one trial of `header`'s campaign.
std::size_t record_bytes(const CampaignHeader& header);

// Why `header`'s campaign on `requested_threads` threads would not fit in
// this machine's memory; empty when it fits.
std::string exceeds_memory(const CampaignHeader& header, int requested_threads);

// "25 trials", or "shard 1/4's 25 trials (25 to 49 of 100)".
std::string trials_text(const CampaignHeader& header);

// Rank 0's decision about the output (an error, a finished campaign, or the
// trials still to run), sent to every rank as it is.
struct Plan {
  std::string error;
  std::uint8_t already_complete = 0;
  std::vector<std::int64_t> missing;
  template <typename Self>
  static auto fields(Self& m) {
    return std::tie(m.error, m.already_complete, m.missing);
  }
};

// The plan and what stays on rank 0: the lock and the open partial file.
struct PreparedOutput {
  Plan plan;
  std::string note;  // said on the progress stream before starting
  std::optional<CampaignLock> lock;
  std::optional<CampaignFile> file;
};

// The plan for `header`'s campaign into options.output, by the output rules
// of montecarlo/README.md; the lock, when taken, holds until it is dropped.
PreparedOutput prepare_output(const CampaignHeader& header, const CampaignOptions& options);

}  // namespace uavgeo
