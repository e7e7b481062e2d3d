// One stored trial of a campaign file for a reader (`uavgeo replay --print`,
// issue 24): per epoch, where the mission was, what the estimator made of it,
// and how far that is from the truth against the CRLB. Analysis, not
// montecarlo: it reports errors against the true emitters.
#pragma once

#include <cstdint>
#include <ostream>

#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

// Trial `trial` (completed, as replay_trial requires) of `file`: a header
// line naming the columns, then one line per epoch k, columns aligned by
// spaces (none within a value): k, its phase and waypoint, the estimate p̂(k) (nan where none),
// |p̂(k) − p_e| for the true emitter p_e of k's phase, sqrt(trace CRLB(k)),
// and the estimator status's name. Throws as CampaignFile::read_trial does.
void print_trial_table(const CampaignFile& file, std::int64_t trial, std::ostream& out);

}  // namespace uavgeo
