// `uavgeo merge OUT SHARD…` (SPEC §17): joins the files of `campaign --shard
// I/N` into the file a single run of all T trials writes. Trial n depends
// only on (seed, n) and a shard's file keeps it in row n (campaign_file.hpp,
// Shard), so each trial's compressed chunks are copied as they are to the
// same row (CampaignFile::copy_trial), and /summary is computed from the
// trials in trial order by the campaign's own code: the datasets, /summary
// included, equal a single run's bit for bit.
//
// Refused before anything is written (status 2), naming the files: a file
// that is no shard, or a shard of another campaign (format version, seed,
// store, config, trial count), an incomplete (interrupted) shard, two shards
// that overlap or the same file twice, trials that no shard covers (listed),
// an existing OUT unless `force`, and OUT being one of the shards. Shards of
// different N are joined when their ranges tile the trials (a slow shard
// re-run as two of 2N, say). OUT is written as OUT.partial and renamed, under
// OUT's campaign lock; a failure or a stop removes OUT.partial.
#pragma once

#include <cstdio>
#include <filesystem>
#include <vector>

#include "uavgeo/core/stop.hpp"
#include "uavgeo/montecarlo/campaign.hpp"

namespace uavgeo {

struct MergeOptions {
  std::filesystem::path output;
  std::vector<std::filesystem::path> shards;  // in any order
  // Replace an existing OUT (and an OUT.partial a killed run left).
  bool force = false;
  // OUT's root attribute command_line (SPEC §17): how the merged file was
  // made. Its overrides are the shards', whose configs are one.
  std::string command_line;
  std::FILE* progress = nullptr;  // progress and the closing line; null for none
  // Stops between two trials; the result is then `interrupted` and nothing is left.
  StopToken stop;
};

// status: completed, bad_input (the refusals above; also a shard whose
// trials do not read back), interrupted or runtime_failure; trials_done is T
// when completed.
CampaignResult merge_shards(const MergeOptions& options);

}  // namespace uavgeo
