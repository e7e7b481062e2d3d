// Rank 0's decision about the output before any trial runs: refused, already
// complete, resumed from OUT.partial, grown from a smaller OUT, or new.
#include <algorithm>
#include <array>
#include <exception>
#include <numeric>
#include <optional>
#include <system_error>
#include <utility>
#include <variant>

#include "uavgeo/core/text.hpp"

#include "campaign_steps.hpp"

namespace uavgeo {

// "25 trials", or "shard 1/4's 25 trials (25 to 49 of 100)".
std::string trials_text(const CampaignHeader& header) {
  const TrialRange range = header.trial_range();
  const std::string count = text::counted(range.size(), "trial");
  if (!header.shard) return count;
  return "shard " + header.shard->text() + "'s " + count + " (" + std::to_string(range.first) + " to " +
         std::to_string(range.end - 1) + " of " + std::to_string(header.trials) + ")";
}

namespace {

// The trials of `header`'s range (a shard's, else all) not yet completed.
std::vector<std::int64_t> missing_trials(const CampaignHeader& header, const std::vector<std::uint8_t>& completed) {
  std::vector<std::int64_t> missing;
  const TrialRange range = header.trial_range();
  for (std::int64_t n = range.first; n < range.end; ++n) {
    if (completed[static_cast<std::size_t>(n)] == 0) missing.push_back(n);
  }
  return missing;
}

// A shard's file is finished without /summary, which is the merged file's.
bool is_finished(const CampaignFile& file) {
  return (file.header().shard || file.statistics()) && missing_trials(file.header(), file.completed()).empty();
}

std::string shard_text(const CampaignHeader& header) {
  if (!header.shard) return "a whole campaign";
  return "shard " + header.shard->text() + " of a " + std::to_string(header.trials) + "-trial campaign";
}

// Why an existing file is not the output `expected` continues: another
// campaign, or another shard. A shard is one range of one trial count, so it
// is neither grown nor continued as another.
std::string output_mismatch(const CampaignHeader& stored, const CampaignHeader& expected) {
  if (std::string mismatch = campaign_mismatch(stored, expected); !mismatch.empty()) return mismatch;
  if (!stored.shard && !expected.shard) return {};
  if (stored.shard == expected.shard && stored.trials == expected.trials) return {};
  return "it is " + shard_text(stored) + ", not " + shard_text(expected);
}

// A resume never writes into the file that a stopped process left: killed in
// the middle of a flush, HDF5 1.10 (which keeps no journal) can leave a file
// that opens and reads but whose space allocation no longer matches its
// contents, so that the next write fails. The trials it marks completed are
// carried, chunks as stored, into a fresh file of `trials` trials (more when
// the campaign grows) that then takes the place of OUT.partial; a marked
// trial that cannot be read back is simply run again. A growth carries a
// finished OUT's trials the same way, and OUT stays as it was until the grown
// campaign is renamed over it.
CampaignFile carry_over(const CampaignFile& source, std::int64_t trials, const std::filesystem::path& partial) {
  std::filesystem::path fresh_path = partial;
  fresh_path += ".resuming";
  try {
    // The source's provenance (version, git revision, created) stays: its
    // trials were made then, and the rest are those that run would have made.
    CampaignHeader header = source.header();
    header.trials = trials;
    CampaignFile fresh = CampaignFile::create(fresh_path, header, true);
    const std::vector<std::uint8_t> completed = source.completed();
    for (std::size_t n = 0; n < completed.size(); ++n) {
      // One that cannot be read is left missing, to be run again.
      if (completed[n] != 0) fresh.copy_trial(source, static_cast<std::int64_t>(n));
    }
    fresh.close();
    std::filesystem::rename(fresh_path, partial);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(fresh_path, ec);
    throw;
  }
  return CampaignFile::open(partial, true);
}

// The output rules of montecarlo/README.md, one row per (--resume, --force).
// Before any row applies, a campaign that another process is writing, an
// output that is not a regular file and an output that is an input are
// refused whatever the flags say.
enum class IfFinalExists {
  refuse,
  replace,  // at the end, by the rename
  // When it is this campaign: "already complete", or grown when it has fewer
  // trials; when it is not:
  done_or_grow_else_refuse,
  done_or_grow_else_replace,
};
enum class IfPartialExists { refuse, discard, continue_it };
struct OutputRule {
  bool resume;
  bool force;
  IfFinalExists final_exists;
  IfPartialExists partial_exists;
};
constexpr std::array<OutputRule, 4> kOutputRules{{
    // --resume --force  OUT exists                                    OUT.partial exists
    {false, false, IfFinalExists::refuse, IfPartialExists::refuse},
    {false, true, IfFinalExists::replace, IfPartialExists::discard},
    {true, false, IfFinalExists::done_or_grow_else_refuse, IfPartialExists::continue_it},
    {true, true, IfFinalExists::done_or_grow_else_replace, IfPartialExists::continue_it},
}};

const OutputRule& output_rule(const CampaignOptions& options) {
  return *std::ranges::find_if(kOutputRules, [&](const OutputRule& rule) {
    return rule.resume == options.resume && rule.force == options.force;
  });
}
PreparedOutput refused(std::string error) {
  PreparedOutput out;
  out.plan.error = std::move(error);
  return out;
}

// A stored campaign is never cut down to fewer trials: that would discard
// trials, and the first n of them are already a campaign of n.
std::string more_trials_than_asked(std::int64_t stored, std::int64_t requested) {
  const std::string n = std::to_string(requested);
  return "it holds " + std::to_string(stored) + " trials, more than --trials " + n +
         ", and a campaign is never shrunk, which would discard trials (a fresh --trials " + n +
         " run with the same seed into another --out gives its first " + n + ", bit for bit)";
}

std::string growth_note(const std::filesystem::path& grown, std::int64_t from, std::int64_t to, std::size_t to_run) {
  return "growing " + grown.string() + " from " + std::to_string(from) + " to " + std::to_string(to) +
         " trials: " + std::to_string(to_run) + " to run";
}

// The row's rule for an existing OUT: an outcome (refused, or already
// complete), or going on; with OUT, opened, when it is this campaign with
// fewer trials, to be grown.
struct FinalVerdict {
  std::optional<PreparedOutput> decided;
  std::optional<CampaignFile> smaller;
};

FinalVerdict judge_final(const CampaignHeader& header, const OutputRule& rule, const std::filesystem::path& final_path) {
  FinalVerdict verdict;
  if (rule.final_exists == IfFinalExists::replace) return verdict;
  if (rule.final_exists == IfFinalExists::refuse) {
    verdict.decided = refused(final_path.string() +
                              " exists; --force replaces it, --resume finishes an interrupted campaign or grows one "
                              "of fewer trials");
    return verdict;
  }
  const auto not_this_campaign = [&](const std::string& why) {
    return final_path.string() + " exists and is not this campaign (" + why + "); --force replaces it";
  };
  std::string refusal;
  try {
    CampaignFile existing = CampaignFile::open(final_path, false);
    const std::int64_t stored_trials = existing.header().trials;
    if (std::string mismatch = output_mismatch(existing.header(), header); !mismatch.empty()) {
      refusal = not_this_campaign(mismatch);
    } else if (stored_trials < header.trials) {
      verdict.smaller = std::move(existing);
      return verdict;
    } else if (stored_trials > header.trials) {
      refusal = final_path.string() + " exists: " + more_trials_than_asked(stored_trials, header.trials) +
                "; --force replaces it";
    } else if (is_finished(existing)) {
      verdict.decided.emplace().plan.already_complete = 1;
      return verdict;
    } else {
      refusal = not_this_campaign("it is unfinished");
    }
  } catch (const std::exception& e) {
    refusal = not_this_campaign(e.what());
  }
  if (rule.final_exists == IfFinalExists::done_or_grow_else_refuse) verdict.decided = refused(std::move(refusal));
  return verdict;
}

// `source`'s completed trials, in a fresh OUT.partial of `header`'s trial
// count (no fewer than the source's), and the rest to run.
void carry_into(const CampaignFile& source, const CampaignHeader& header, const std::filesystem::path& partial,
                PreparedOutput& out) {
  out.file = carry_over(source, header.trials, partial);
  out.plan.missing = missing_trials(header, out.file->completed());
  const std::int64_t stored_trials = source.header().trials;
  if (stored_trials < header.trials) {
    out.note = growth_note(source.path(), stored_trials, header.trials, out.plan.missing.size());
  }
}

void resume_partial(const CampaignHeader& header, const std::filesystem::path& partial, PreparedOutput& out) {
  const std::string start_over = "; run without --resume and with --force to start over";
  try {
    // Read-only until it is replaced: a refused resume leaves the file untouched.
    const CampaignFile stopped = CampaignFile::open(partial, false);
    std::string mismatch = output_mismatch(stopped.header(), header);
    if (mismatch.empty() && stopped.header().trials > header.trials) {
      mismatch = more_trials_than_asked(stopped.header().trials, header.trials);
    }
    if (!mismatch.empty()) {
      out.plan.error = "cannot resume from " + partial.string() + ": " + mismatch + start_over;
      return;
    }
    carry_into(stopped, header, partial, out);
  } catch (const std::exception& e) {
    out.plan.error = "cannot resume from " + partial.string() + ": " + e.what() + start_over;
  }
}

void start_new(const CampaignHeader& header, const std::filesystem::path& partial, PreparedOutput& out) {
  try {
    out.file = CampaignFile::create(partial, header, true);
    // On disk at once: a process killed before its first periodic flush
    // would otherwise leave a file whose superblock was never written, which
    // no resume can open.
    out.file->flush();
  } catch (const std::exception& e) {
    out.file.reset();
    std::error_code ec;
    std::filesystem::remove(partial, ec);  // H5Fcreate may leave an empty file behind
    out.plan.error = "cannot create the output " + partial.string() + " (" + e.what() +
                "); check that its directory exists and is writable";
    return;
  }
  const TrialRange range = header.trial_range();
  out.plan.missing.resize(static_cast<std::size_t>(range.size()));
  std::iota(out.plan.missing.begin(), out.plan.missing.end(), range.first);
}

}  // namespace

PreparedOutput prepare_output(const CampaignHeader& header, const CampaignOptions& options) {
  const std::filesystem::path& final_path = options.output;
  const std::filesystem::path partial = partial_path(final_path);
  for (const std::filesystem::path& path : {final_path, partial}) {
    if (std::string why = unwritable_output(path, options.inputs); !why.empty()) return refused(std::move(why));
  }
  if (std::string why = exceeds_memory(header, options.threads); !why.empty()) return refused(std::move(why));
  std::variant<CampaignLock, std::string> lock = CampaignLock::acquire(final_path);
  if (auto* why = std::get_if<std::string>(&lock)) return refused(std::move(*why));

  const OutputRule& rule = output_rule(options);
  std::optional<CampaignFile> smaller;  // OUT, to be grown
  std::error_code ec;
  if (std::filesystem::exists(final_path, ec)) {
    FinalVerdict verdict = judge_final(header, rule, final_path);
    if (verdict.decided) return std::move(*verdict.decided);
    smaller = std::move(verdict.smaller);
  }
  PreparedOutput out;
  out.lock = std::move(std::get<CampaignLock>(lock));
  if (std::filesystem::exists(partial, ec)) {
    if (rule.partial_exists == IfPartialExists::refuse) {
      return refused("an interrupted campaign is in " + partial.string() +
                     "; --resume continues it, --force discards it and starts over");
    }
    if (rule.partial_exists == IfPartialExists::continue_it) {
      resume_partial(header, partial, out);
      // An interrupted growth goes on: OUT still holds what it grows.
      if (smaller && out.plan.error.empty()) {
        out.note = growth_note(final_path, smaller->header().trials, header.trials, out.plan.missing.size());
      }
      return out;
    }
  } else if (smaller) {
    try {
      carry_into(*smaller, header, partial, out);
    } catch (const std::exception& e) {
      out.plan.error = "cannot grow " + final_path.string() + " into " + partial.string() + ": " + e.what();
    }
    return out;
  } else if (options.resume) {
    out.note = "no partial campaign at " + partial.string() + " to resume; starting a new one";
  }
  start_new(header, partial, out);
  return out;
}

}  // namespace uavgeo
