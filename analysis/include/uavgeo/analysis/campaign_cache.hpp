// The campaign files of `figures` and `study` (SPEC §10, §16), whose output
// folders cache what their inputs give: re-plotting is instant, and an
// interruption loses nothing.
#pragma once

#include "uavgeo/core/config.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/mpi_session.hpp"

namespace uavgeo {

// Runs `config` as a campaign into options.output, except that a finished
// file of the same campaign (config, seed, trials, store) is reused, an
// interrupted one finished and one of fewer trials grown (SPEC §8); a file
// or partial file of any other campaign (an older config or seed, more
// trials) is stale and replaced. Ignores
// options.resume and options.force. Every rank calls it.
CampaignResult run_cached_campaign(const MissionConfig& config, CampaignOptions options, const MpiSession& mpi);

}  // namespace uavgeo
