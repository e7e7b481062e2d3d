// Replaying one trial of a campaign file (SPEC §11, §17): run it again from
// the stored config and seed, or re-estimate it from its stored measurements
// and UAV positions, and compare the result with what the file stores, bit
// for bit. A trial depends only on (config, seed, n), so any difference is a
// damaged file or a program that no longer computes what wrote it.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

enum class ReplayMode {
  // The whole mission from TrialNoise(seed, n): every stored dataset compared.
  rerun,
  // The estimator alone, on the stored measurements at the stored positions
  // (a --store full file): the datasets computed from them compared.
  re_estimate,
};

struct ReplayOptions {
  // 0 <= trial < N, a completed trial of the file.
  std::int64_t trial = 0;
  ReplayMode mode = ReplayMode::rerun;
};

struct ReplayResult {
  std::vector<std::string> compared;  // the datasets compared, in file order
  // What re-estimation takes from the file, and so does not check: its
  // inputs, and the planner's flags. Empty for a re-run.
  std::vector<std::string> taken;
  TrialComparison comparison;

  bool equal() const { return !comparison.first; }
};

// Replays trial `options.trial` of `file` and compares it with the stored
// rows (TrialComparison's `a` the stored, `b` the replayed). Throws
// std::runtime_error, naming the file and what is missing, when the trial
// cannot be replayed: no such trial, a trial not completed, a re-run of a
// file older than kCounterNoiseFormatVersion, re-estimation from a
// --store summary file; and as CampaignFile::read_trial does for a damaged
// row.
ReplayResult replay_trial(const CampaignFile& file, const ReplayOptions& options);

// The verdict for a reader: equal, or the first difference with the stored
// and the replayed value, every dataset that differs, and which program
// wrote the file when it is not this one.
void print_replay_report(const CampaignFile& file, const ReplayOptions& options, const ReplayResult& result,
                         std::ostream& out);

}  // namespace uavgeo
