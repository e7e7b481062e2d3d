#include "uavgeo/montecarlo/merge.hpp"

#include <algorithm>
#include <cstdint>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <variant>

#include "uavgeo/core/mission.hpp"
#include "uavgeo/core/text.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"
#include "uavgeo/montecarlo/progress.hpp"

namespace uavgeo {
namespace {

struct ShardFile {
  std::filesystem::path path;
  CampaignFile file;
  TrialRange range;
};

// A refusal of the input: status 2, nothing written.
class Refusal : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string range_text(TrialRange range) {
  if (range.size() == 1) return "trial " + std::to_string(range.first);
  return "trials " + std::to_string(range.first) + " to " + std::to_string(range.end - 1);
}

// "shard.h5 (shard 1/4, trials 25 to 49)".
std::string described(const ShardFile& shard) {
  return shard.path.string() + " (shard " + shard.file.header().shard->text() + ", " + range_text(shard.range) + ")";
}

// The runs of consecutive trials in `trials` (ascending), at most a few named.
std::vector<TrialRange> runs_of(const std::vector<std::int64_t>& trials) {
  std::vector<TrialRange> runs;
  for (const std::int64_t n : trials) {
    if (!runs.empty() && runs.back().end == n) {
      ++runs.back().end;
    } else {
      runs.push_back({n, n + 1});
    }
  }
  return runs;
}

std::string runs_text(const std::vector<TrialRange>& runs) {
  constexpr std::size_t kNamed = 5;
  std::string text;
  for (std::size_t r = 0; r < runs.size() && r < kNamed; ++r) text += (r > 0 ? ", " : "") + range_text(runs[r]);
  if (runs.size() > kNamed) text += " and " + std::to_string(runs.size() - kNamed) + " more runs";
  return text;
}

ShardFile open_shard(const std::filesystem::path& path) {
  std::optional<CampaignFile> file;
  try {
    file = CampaignFile::open(path, false);
  } catch (const std::exception& e) {
    throw Refusal(e.what());
  }
  const CampaignHeader& header = file->header();
  if (!header.shard) {
    throw Refusal(path.string() +
                  " is not a shard: it was written without --shard (merge joins the files of campaign --shard I/N)");
  }
  if (header.format_version != kCampaignFormatVersion) {
    throw Refusal(path.string() + " is a shard of campaign format " + std::to_string(header.format_version) +
                  " (written by uavgeo " + header.version + "); this program merges format " +
                  std::to_string(kCampaignFormatVersion) + " shards: run that shard again");
  }
  ShardFile shard{.path = path, .file = std::move(*file), .range = header.trial_range()};
  std::vector<std::int64_t> missing;
  const std::vector<std::uint8_t> completed = shard.file.completed();
  for (std::int64_t n = shard.range.first; n < shard.range.end; ++n) {
    if (completed[static_cast<std::size_t>(n)] == 0) missing.push_back(n);
  }
  if (!missing.empty()) {
    throw Refusal(described(shard) + " is incomplete (interrupted): it lacks " + runs_text(runs_of(missing)) +
                  "; finish it with the campaign command that made it and --resume");
  }
  return shard;
}

// Every shard is of the first one's campaign and trial count.
void require_one_campaign(const std::vector<ShardFile>& shards) {
  const ShardFile& first = shards.front();
  for (const ShardFile& shard : shards) {
    if (std::string mismatch = campaign_mismatch(shard.file.header(), first.file.header()); !mismatch.empty()) {
      throw Refusal(shard.path.string() + " is not a shard of " + first.path.string() + "'s campaign: " + mismatch);
    }
    if (shard.file.header().trials != first.file.header().trials) {
      throw Refusal(shard.path.string() + " is a shard of a " + std::to_string(shard.file.header().trials) +
                    "-trial campaign, " + first.path.string() + " of a " +
                    std::to_string(first.file.header().trials) + "-trial one");
    }
  }
}

// In trial order, each shard's range beginning where the previous one's ends
// and the last ending at T.
void require_a_tiling(std::vector<ShardFile>& shards) {
  for (std::size_t a = 0; a < shards.size(); ++a) {
    for (std::size_t b = a + 1; b < shards.size(); ++b) {
      std::error_code ec;
      if (std::filesystem::equivalent(shards[a].path, shards[b].path, ec)) {
        const bool spelt_alike = shards[a].path == shards[b].path;
        throw Refusal(shards[b].path.string() + " is given twice" +
                      (spelt_alike ? std::string() : " (also as " + shards[a].path.string() + ")"));
      }
    }
  }
  std::ranges::sort(shards, {}, [](const ShardFile& shard) { return shard.range.first; });
  const std::int64_t trials = shards.front().file.header().trials;
  std::vector<TrialRange> gaps;
  std::int64_t covered = 0;
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const TrialRange range = shards[s].range;
    if (range.first < covered) {
      throw Refusal(described(shards[s - 1]) + " and " + described(shards[s]) + " overlap in " +
                    range_text(TrialRange{range.first, std::min(covered, range.end)}));
    }
    if (range.first > covered) gaps.push_back({covered, range.first});
    covered = range.end;
  }
  if (covered < trials) gaps.push_back({covered, trials});
  if (gaps.empty()) return;
  std::string text = "the shards leave " + runs_text(gaps) + " of the " + std::to_string(trials) +
                     "-trial campaign out: no file given holds them";
  // With one N throughout, the missing shards can be named.
  const std::int64_t count = shards.front().file.header().shard->count;
  if (std::ranges::all_of(shards, [count](const ShardFile& s) { return s.file.header().shard->count == count; })) {
    std::string missing;
    for (std::int64_t i = 0, s = 0; i < count; ++i) {
      if (s < static_cast<std::int64_t>(shards.size()) && shards[static_cast<std::size_t>(s)].file.header().shard->index == i) {
        ++s;
      } else {
        missing += (missing.empty() ? "" : ", ") + Shard{.index = i, .count = count}.text();
      }
    }
    text += " (missing: shard" + std::string(missing.find(',') == std::string::npos ? " " : "s ") + missing + ")";
  }
  throw Refusal(text);
}

CampaignResult outcome(CampaignStatus status, std::string message) {
  CampaignResult result;
  result.status = status;
  result.message = std::move(message);
  return result;
}

}  // namespace

CampaignResult merge_shards(const MergeOptions& options) {
  if (options.output.empty()) return outcome(CampaignStatus::bad_input, "merge needs an output file name");
  if (options.shards.empty()) return outcome(CampaignStatus::bad_input, "merge needs at least one shard");
  const std::filesystem::path partial = partial_path(options.output);
  for (const std::filesystem::path& path : {options.output, partial}) {
    if (std::string why = unwritable_output(path, options.shards); !why.empty()) {
      return outcome(CampaignStatus::bad_input, std::move(why));
    }
  }
  std::error_code ec;
  if (!options.force && std::filesystem::exists(options.output, ec)) {
    return outcome(CampaignStatus::bad_input, options.output.string() + " exists; --force replaces it");
  }
  std::variant<CampaignLock, std::string> lock = CampaignLock::acquire(options.output);
  if (auto* why = std::get_if<std::string>(&lock)) return outcome(CampaignStatus::bad_input, std::move(*why));
  if (!options.force && std::filesystem::exists(partial, ec)) {
    return outcome(CampaignStatus::bad_input, partial.string() +
                                                  " exists (an interrupted campaign or merge); --force replaces it");
  }

  std::vector<ShardFile> shards;
  try {
    for (const std::filesystem::path& path : options.shards) shards.push_back(open_shard(path));
    require_one_campaign(shards);
    require_a_tiling(shards);
  } catch (const Refusal& refusal) {
    return outcome(CampaignStatus::bad_input, refusal.what());
  }

  CampaignHeader header = shards.front().file.header();
  header.shard.reset();
  header.command_line = options.command_line;
  ProgressReporter progress(options.progress, header.trials, 0);
  CampaignResult result;
  try {
    CampaignFile merged = CampaignFile::create(partial, header, true);
    TrialRecord record;
    std::int64_t done = 0;
    for (const ShardFile& shard : shards) {
      for (std::int64_t n = shard.range.first; n < shard.range.end; ++n) {
        if (options.stop.stop_requested()) {
          merged.close();
          std::filesystem::remove(partial);
          result.status = CampaignStatus::interrupted;
          result.signal = options.stop.reason();
          result.message = "interrupted by " + signal_name(result.signal) + ": nothing was written (" +
                           partial.string() + " removed); run the merge again";
          return result;
        }
        // Every dataset of the trial read, so that a damaged shard is refused
        // here rather than copied; the copy itself does not decode.
        try {
          shard.file.read_trial(n, record);
        } catch (const std::exception& e) {
          throw Refusal(e.what());
        }
        if (!merged.copy_trial(shard.file, n)) {
          throw Refusal(shard.path.string() + ": trial " + std::to_string(n) + " is marked completed but cannot be read");
        }
        progress.update(++done);
      }
    }
    merged.write_statistics(compute_epoch_statistics(merged));
    merged.close();
    std::filesystem::rename(partial, options.output);
  } catch (const Refusal& refusal) {
    std::filesystem::remove(partial, ec);
    return outcome(CampaignStatus::bad_input, refusal.what());
  } catch (const std::exception& e) {
    std::filesystem::remove(partial, ec);
    return outcome(CampaignStatus::runtime_failure, std::string("merging into ") + partial.string() +
                                                        " failed (" + e.what() + "); nothing was kept");
  }
  progress.finish("merge", ", " + text::counted(shards.size(), "shard") + " into " + options.output.string());
  result.status = CampaignStatus::completed;
  result.trials_done = header.trials;
  result.trials_run = header.trials;
  result.wall_seconds = progress.elapsed_seconds();
  return result;
}

}  // namespace uavgeo
