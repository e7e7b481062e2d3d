// The campaign files of `figures` and `study` (SPEC §10, §16), whose output
// folders cache what their inputs give: re-plotting is instant, and an
// interruption loses nothing.
#pragma once

#include "uavgeo/core/config.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"

namespace uavgeo {

// What a file of the same campaign with more trials than asked is to the cache.
enum class IfMoreTrials {
  replace,  // stale: replaced by one of the trials asked (figures, which draws whole files)
  // Kept as it is (a partial one finished to its own count), and reported
  // on options.progress: its first N trials are exactly the N-trial
  // campaign (trial n's noise depends on (seed, n) only), which a study
  // reads with phase_confidence's trial limit.
  keep,
};

// Runs `config` as a campaign into options.output, except that a finished
// file of the same campaign (config, seed, trials, store) is reused, an
// interrupted one finished and one of fewer trials grown (SPEC §8); one of
// more trials is as `more` says; a file or partial file of any other
// campaign (an older config or seed) is stale and replaced. Ignores
// options.resume and options.force. Every rank calls it.
CampaignResult run_cached_campaign(const MissionConfig& config, CampaignOptions options, const MpiSession& mpi,
                                   IfMoreTrials more = IfMoreTrials::replace);

}  // namespace uavgeo
