#include "uavgeo/montecarlo/campaign.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <system_error>
#include <utility>
#include <variant>

#include <omp.h>
#include <unistd.h>

#include "uavgeo/core/random.hpp"
#include "uavgeo/montecarlo/campaign_statistics.hpp"
#include "uavgeo/montecarlo/campaign_lock.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"
#include "uavgeo/montecarlo/progress.hpp"
#include "trial_codec.hpp"

namespace uavgeo {
namespace {

using Clock = std::chrono::steady_clock;

// MPI rounds aim at this many seconds of work, so that rank 0 writes (and
// flushes) the other ranks' trials every few seconds and a signal stops every
// rank within about one round.
constexpr double kRoundSeconds = 2.0;
// Bound on one rank's share of a round, so that a gathered message stays
// small (counted uncompressed, an upper bound of what travels).
constexpr std::size_t kMaxRoundBytesPerRank = std::size_t{256} << 20;

std::size_t record_bytes(const CampaignHeader& header) {
  return static_cast<std::size_t>(trial_record_bytes(header.trial_sizes()));
}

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

// "25 trials", or "shard 1/4's 25 trials (25 to 49 of 100)".
std::string trials_text(const CampaignHeader& header) {
  const TrialRange range = header.trial_range();
  const std::string count = std::to_string(range.size()) + " trial" + (range.size() == 1 ? "" : "s");
  if (!header.shard) return count;
  return "shard " + header.shard->text() + "'s " + count + " (" + std::to_string(range.first) + " to " +
         std::to_string(range.end - 1) + " of " + std::to_string(header.trials) + ")";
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

std::string_view file_kind(std::filesystem::file_type type) {
  switch (type) {
    case std::filesystem::file_type::directory:
      return "a directory";
    case std::filesystem::file_type::fifo:
      return "a FIFO";
    case std::filesystem::file_type::character:
      return "a character device";
    case std::filesystem::file_type::block:
      return "a block device";
    case std::filesystem::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

}  // namespace

std::string unwritable_output(const std::filesystem::path& path, std::span<const std::filesystem::path> inputs) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return {};
  if (!std::filesystem::is_regular_file(status)) {
    return path.string() + " is " + std::string(file_kind(status.type())) +
           "; --out takes the name of a regular file, and " + path.string() + " is not replaced, even with --force";
  }
  for (const std::filesystem::path& input : inputs) {
    if (std::filesystem::equivalent(input, path, ec)) {
      return path.string() + " is the input " + input.string() + "; writing it would overwrite it: choose another output";
    }
  }
  return {};
}

namespace {

// Memory the writing process needs whatever the trials do: HDF5 keeps the
// chunk index of every trial in its metadata cache until the file is closed
// (the writer's cache never evicts, h5.cpp), and each thread holds one
// record, its encoding and its encoder's scratch. The index measured 2.7 kB
// per trial with --store full and 1.5 kB with summary (peak RSS at 2k to 40k
// trials, the same at 6 and 100 epochs: one chunk per trial and dataset),
// rounded up.
constexpr std::size_t kIndexBytesPerTrial = 4096;

std::size_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return std::numeric_limits<std::size_t>::max();
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(page_size);
}

std::string gigabytes(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f GB", bytes / 1e9);
  return text;
}

std::string exceeds_memory(const CampaignHeader& header, int requested_threads) {
  // Chunks of trials outside a shard's range are never allocated.
  const std::int64_t trials = header.trial_range().size();
  const auto threads = std::min<std::int64_t>(requested_threads, trials);
  const double index = static_cast<double>(trials) * static_cast<double>(kIndexBytesPerTrial);
  const double buffers = 3.0 * static_cast<double>(threads) * static_cast<double>(record_bytes(header));
  const auto available = static_cast<double>(physical_memory_bytes());
  if (index + buffers <= available) return {};
  return "a campaign of " + std::to_string(trials) + " trials with " + std::to_string(threads) +
         " threads needs about " + gigabytes(index + buffers) + " of memory (the file's index, about " +
         std::to_string(kIndexBytesPerTrial) + " bytes per trial, and " + gigabytes(buffers) +
         " of trial buffers), more than this machine's " + gigabytes(available) +
         ": run fewer trials per file or fewer threads";
}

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

// ---------------------------------------------------------------------------
// The MPI messages. Each lists its fields once (trial_codec.hpp).

// A rank's end of a round, to rank 0: why it stopped, if it did, and its
// encoded trials (a ByteWriter stream of (trial, EncodedTrial)).
struct RoundReport {
  std::int32_t stop_reason = 0;
  std::string failure;
  std::vector<std::byte> trials;
  template <typename Self>
  static auto fields(Self& m) {
    return std::tie(m.stop_reason, m.failure, m.trials);
  }
};

// How one round ended, as rank 0 announces it to every rank.
struct RoundOutcome {
  std::int32_t stop_reason = 0;
  std::string failure;
  std::uint64_t next_share = 0;  // trials per rank in the next round
  template <typename Self>
  static auto fields(Self& m) {
    return std::tie(m.stop_reason, m.failure, m.next_share);
  }
};

// Rank 0's CampaignResult, to every rank, so that all ranks exit alike.
struct ResultLayout {
  template <typename Self>
  static auto fields(Self& m) {
    return std::tie(m.status, m.signal, m.trials_done, m.message);
  }
};

// Rank 0's `message` on every rank.
template <typename Message, typename Layout = Message>
Message broadcast_message(const MpiSession& mpi, const Message& message) {
  std::vector<std::byte> bytes;
  if (mpi.is_root()) bytes = encode_message<Message, Layout>(message);
  mpi.broadcast(bytes);
  return decode_message<Message, Layout>(bytes);
}

// Per thread one worker, record, encoder and encoded trial: no state shared
// between trials.
class ThreadPool {
 public:
  ThreadPool(int threads, const TrialWorkerFactory& make_worker, const CampaignHeader& header)
      : records_(static_cast<std::size_t>(threads)), encoded_(static_cast<std::size_t>(threads)), seed_(header.seed) {
    for (int t = 0; t < threads; ++t) {
      workers_.push_back(make_worker());
      encoders_.emplace_back(header);
    }
  }

  int threads() const { return static_cast<int>(workers_.size()); }

  // Runs and encodes `trials` with dynamic scheduling; `deliver(trial,
  // encoded)` sees each completed trial, one call at a time. Once `stop` is
  // requested the running trials end at their next epoch and are dropped,
  // and no trial starts; nor after a failure, the first of which is rethrown.
  void run(std::span<const std::int64_t> trials, StopToken stop,
           const std::function<void(std::int64_t, const EncodedTrial&)>& deliver) {
    std::atomic<bool> failed{false};
    std::exception_ptr first_failure;
    const auto count = static_cast<std::int64_t>(trials.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads())
    for (std::int64_t i = 0; i < count; ++i) {
      if (failed.load(std::memory_order_relaxed) || stop.stop_requested()) continue;
      const auto thread = static_cast<std::size_t>(omp_get_thread_num());
      const std::int64_t trial = trials[static_cast<std::size_t>(i)];
      EncodedTrial& encoded = encoded_[thread];
      std::exception_ptr failure;
      bool completed = false;
      try {
        const TrialNoise noise(seed_, static_cast<std::uint64_t>(trial));
        completed = workers_[thread]->run(noise, records_[thread], stop);
        if (completed) encoders_[thread].encode(records_[thread], encoded);
      } catch (...) {
        failure = std::current_exception();
      }
      if (!completed && !failure) continue;
      // HDF5 (serial build) and the progress stream are used by one thread at a time.
#pragma omp critical(uavgeo_campaign_delivery)
      {
        if (!failure) {
          try {
            deliver(trial, encoded);
          } catch (...) {
            failure = std::current_exception();
          }
        }
        if (failure && !first_failure) first_failure = failure;
      }
      if (failure) failed.store(true, std::memory_order_relaxed);
    }
    if (first_failure) std::rethrow_exception(first_failure);
  }

 private:
  std::vector<std::unique_ptr<TrialWorker>> workers_;
  std::vector<TrialRecord> records_;
  std::vector<TrialEncoder> encoders_;
  std::vector<EncodedTrial> encoded_;
  std::uint64_t seed_;
};

// Rank 0's side of the file: writes trials, keeps count, flushes on time.
class Writer {
 public:
  Writer(CampaignFile& file, ProgressReporter& progress, double flush_interval_s, std::int64_t done)
      : file_(file), progress_(progress), flush_interval_(flush_interval_s), done_(done), last_flush_(Clock::now()) {}

  void write(std::int64_t trial, const EncodedTrial& encoded) {
    try {
      file_.write_trial(trial, encoded);
      ++done_;
      flush_if_due();
    } catch (...) {
      file_failed_ = true;
      throw;
    }
    progress_.update(done_);
  }
  std::int64_t done() const { return done_; }
  // A write or flush failed: the file is only as good as its last flush.
  bool file_failed() const { return file_failed_; }

 private:
  void flush_if_due() {
    if (std::chrono::duration<double>(Clock::now() - last_flush_).count() >= flush_interval_) {
      file_.flush();
      last_flush_ = Clock::now();
    }
  }

  CampaignFile& file_;
  ProgressReporter& progress_;
  double flush_interval_;
  std::int64_t done_;
  Clock::time_point last_flush_;
  bool file_failed_ = false;
};

// Rank 0 gathers every rank's report of the round and writes their trials;
// its verdict (first stop, first failure) is meaningful on rank 0 only.
RoundOutcome collect_round(const MpiSession& mpi, const RoundReport& own, Writer* writer) {
  const std::vector<std::vector<std::byte>> gathered = mpi.gather(encode_message(own));
  RoundOutcome decided;
  decided.stop_reason = own.stop_reason;
  decided.failure = own.failure;
  EncodedTrial incoming;
  for (std::size_t r = 1; r < gathered.size(); ++r) {
    try {
      const auto report = decode_message<RoundReport>(gathered[r]);
      if (decided.stop_reason == 0) decided.stop_reason = report.stop_reason;
      if (decided.failure.empty() && !report.failure.empty()) {
        decided.failure = "rank " + std::to_string(r) + ": " + report.failure;
      }
      for (ByteReader trials(report.trials); !trials.done();) {
        const std::int64_t trial = trials.get(incoming);
        writer->write(trial, incoming);
      }
    } catch (const std::exception& e) {
      if (decided.failure.empty()) decided.failure = e.what();
    }
  }
  return decided;
}

// Rank 0 closes the file: with the statistics, renamed to the final name,
// when every trial is in; as it is otherwise, with what is kept and how to go
// on. A partial file that holds no completed trial at all is removed: it
// keeps nothing, and it would only make the next run ask for --force.
CampaignResult finish_on_root(const CampaignOptions& options, CampaignFile& file, const Writer& writer,
                              ProgressReporter& progress, const RoundOutcome& outcome, const std::string& run_detail) {
  CampaignResult result;
  const std::int64_t done = writer.done();
  result.signal = outcome.stop_reason;
  result.trials_done = done;
  const std::filesystem::path partial = partial_path(options.output);
  std::string cause = outcome.failure;
  std::string kept = "the " + std::to_string(done) + " completed trials are kept in " + partial.string();
  std::string next = "run the same command with --resume once the cause is fixed";
  try {
    if (writer.file_failed()) {
      result.status = CampaignStatus::runtime_failure;
      file.abandon();
      kept = "the trials completed by its last flush are kept in " + partial.string();
    } else if (!outcome.failure.empty()) {
      result.status = CampaignStatus::runtime_failure;
      file.close();
    } else if (outcome.stop_reason != 0) {
      file.close();
      result.status = CampaignStatus::interrupted;
      progress.finish("interrupted", run_detail);
      cause = "interrupted by " + signal_name(outcome.stop_reason);
      kept = std::to_string(done) + " of " + trials_text(file.header()) + " are kept in " + partial.string();
      next = "run the same command with --resume to finish the campaign";
    } else {
      // A partial file already has them when only the rename failed last
      // time (a read-only directory); they are a function of the trials.
      // A shard's are the merged file's (SPEC §17).
      const std::optional<Shard> shard = file.header().shard;
      if (!shard && !file.statistics()) file.write_statistics(compute_epoch_statistics(file));
      // (issue 24) Every solve failed: the campaign completes with nothing to show, so it says why.
      if (const std::optional<EpochStatistics> statistics = shard ? std::nullopt : file.statistics();
          statistics && std::ranges::all_of(statistics->trials_with_estimate, [](std::int64_t n) { return n == 0; })) {
        result.message =
            "warning: every solve failed" + termination_breakdown(count_terminations(file)) +
            ", so no trial has an estimate at any epoch and the file holds no error "
            "statistics; make estimator.search_region hold every emitter (uavgeo validate warns when one lies "
            "outside it) and check that the UAVs' sensors can localize them";
      }
      file.close();
      std::filesystem::rename(partial, options.output);
      result.status = CampaignStatus::completed;
      progress.finish("campaign", run_detail + ", wrote " + options.output.string() +
                                      (shard ? " (" + trials_text(file.header()) + "; uavgeo merge joins the shards)" : ""));
      return result;
    }
  } catch (const std::exception& e) {
    result.status = CampaignStatus::runtime_failure;
    // A failed write (a full disk, the file-size limit) usually makes the
    // close fail too: the first failure is the cause, and the file on disk
    // is that of the last flush, which marks only trials it holds whole.
    cause = cause.empty() ? std::string("finishing the campaign failed: ") + e.what()
                          : cause + "; closing it failed as well (" + e.what() + ")";
    kept = "the trials completed by the last flush are kept in " + partial.string();
  }
  if (done == 0) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    result.message = cause + "; no trial had completed, so nothing was kept";
  } else {
    result.message = cause + ": " + kept + "; " + next;
  }
  return result;
}

CampaignResult bad_input(std::string message) {
  CampaignResult result;
  result.status = CampaignStatus::bad_input;
  result.message = std::move(message);
  return result;
}

}  // namespace

std::string CampaignOptions::validate() const {
  if (trials < 1 || trials > kMaxTrials) {
    return "--trials must be from 1 to " + std::to_string(kMaxTrials) + " (got " + std::to_string(trials) + ")";
  }
  if (threads < 1 || threads > kMaxThreads) {
    return "--threads must be from 1 to " + std::to_string(kMaxThreads) + " (got " + std::to_string(threads) + ")";
  }
  if (shard && !shard->fits(trials)) {
    return "--shard " + shard->text() + ": a shard I/N has 0 <= I < N, and N at most --trials " +
           std::to_string(trials) + " (a shard of no trials would only make an empty file)";
  }
  if (output.empty()) return "--out needs a file name";
  if (!(flush_interval_s > 0.0) || !std::isfinite(flush_interval_s)) {
    return "--flush-interval must be a positive, finite number of seconds";
  }
  return {};
}

std::filesystem::path partial_path(const std::filesystem::path& output) {
  std::filesystem::path partial = output;
  partial += ".partial";
  return partial;
}

int default_thread_count() { return omp_get_max_threads(); }

int exit_status(const CampaignResult& result) {
  switch (result.status) {
    case CampaignStatus::completed:
      return 0;
    case CampaignStatus::interrupted:
      return 128 + result.signal;
    case CampaignStatus::bad_input:
      return 2;
    case CampaignStatus::runtime_failure:
      return 1;
  }
  return 1;
}

CampaignResult run_campaign(const MissionConfig& config, const CampaignOptions& options,
                            const TrialWorkerFactory& workers, const MpiSession& mpi) {
  if (std::string problem = options.validate(); !problem.empty()) return bad_input(std::move(problem));
  if (!mpi.configuration_error().empty()) return bad_input(mpi.configuration_error());
  CampaignHeader header = CampaignHeader::from_config(config, options.seed, options.trials, options.store);
  header.command_line = options.command_line;
  header.overrides = options.overrides;
  header.shard = options.shard;
  const std::int64_t to_hold = header.trial_range().size();

  PreparedOutput prepared;
  if (mpi.is_root()) prepared = prepare_output(header, options);
  const Plan plan = broadcast_message(mpi, prepared.plan);
  if (!plan.error.empty()) return bad_input(plan.error);
  if (plan.already_complete != 0) {
    CampaignResult result;
    result.status = CampaignStatus::completed;
    result.trials_done = to_hold;
    result.message = options.output.string() + " is already complete; nothing to do";
    return result;
  }
  std::FILE* const notes = mpi.is_root() ? options.progress : nullptr;
  if (notes != nullptr && !prepared.note.empty()) std::fprintf(notes, "%s\n", prepared.note.c_str());

  const auto ranks = static_cast<std::size_t>(mpi.size());
  const auto rank = static_cast<std::size_t>(mpi.rank());
  // Threads beyond the trials there are to run would only sit idle, each
  // holding a mission's buffers.
  const std::size_t trials_per_rank = (plan.missing.size() + ranks - 1) / ranks;
  const int threads = static_cast<int>(std::clamp<std::size_t>(trials_per_rank, 1, static_cast<std::size_t>(options.threads)));
  if (notes != nullptr && threads < options.threads) {
    std::fprintf(notes, "using %d thread%s, one per trial to run (--threads %d)\n", threads, threads == 1 ? "" : "s",
                 options.threads);
  }

  const std::int64_t already_done = to_hold - static_cast<std::int64_t>(plan.missing.size());
  if (notes != nullptr) {
    std::fprintf(notes, "running %zu of %s on %d thread%s x %zu rank%s into %s\n", plan.missing.size(),
                 trials_text(header).c_str(), threads, threads == 1 ? "" : "s", ranks, ranks == 1 ? "" : "s",
                 partial_path(options.output).c_str());
  }
  ProgressReporter progress(notes, to_hold, already_done);
  std::optional<Writer> writer;
  if (mpi.is_root()) writer.emplace(*prepared.file, progress, options.flush_interval_s, already_done);
  ThreadPool pool(threads, workers, header);

  const std::size_t max_share = std::max<std::size_t>(
      static_cast<std::size_t>(pool.threads()), kMaxRoundBytesPerRank / std::max<std::size_t>(1, record_bytes(header)));
  RoundOutcome outcome;
  outcome.next_share = ranks == 1 ? plan.missing.size() : 2 * static_cast<std::size_t>(pool.threads());
  std::vector<std::int64_t> share;
  RoundReport report;
  for (std::size_t next = 0; next < plan.missing.size() && outcome.stop_reason == 0 && outcome.failure.empty();) {
    const std::size_t round_size = std::min(plan.missing.size() - next, ranks * outcome.next_share);
    share.clear();
    for (std::size_t j = rank; j < round_size; j += ranks) share.push_back(plan.missing[next + j]);
    next += round_size;

    const Clock::time_point round_start = Clock::now();
    report.trials.clear();
    report.failure.clear();
    ByteWriter box(report.trials);
    try {
      pool.run(share, options.stop, [&](std::int64_t trial, const EncodedTrial& encoded) {
        if (writer) {
          writer->write(trial, encoded);
        } else {
          box.put(trial, encoded);
        }
      });
    } catch (const std::exception& e) {
      report.failure = e.what();
    }
    report.stop_reason = options.stop.reason();
    if (ranks == 1) {
      outcome.stop_reason = report.stop_reason;
      outcome.failure = report.failure;
      continue;
    }
    const double round_seconds = std::chrono::duration<double>(Clock::now() - round_start).count();
    RoundOutcome decided = collect_round(mpi, report, writer ? &*writer : nullptr);
    // Size the next round from this one's pace on rank 0.
    const double per_second = round_seconds > 0.0 ? static_cast<double>(share.size()) / round_seconds : 0.0;
    decided.next_share = std::clamp<std::size_t>(static_cast<std::size_t>(per_second * kRoundSeconds),
                                                 static_cast<std::size_t>(pool.threads()), max_share);
    outcome = broadcast_message(mpi, decided);
  }

  CampaignResult root;
  if (mpi.is_root()) {
    const std::string run_detail = ", " + std::to_string(pool.threads()) + " thread" +
                                   (pool.threads() == 1 ? "" : "s") + " x " + std::to_string(ranks) + " rank" +
                                   (ranks == 1 ? "" : "s");
    root = finish_on_root(options, *prepared.file, *writer, progress, outcome, run_detail);
  }
  CampaignResult result = broadcast_message<CampaignResult, ResultLayout>(mpi, root);
  result.trials_run = result.trials_done - already_done;
  result.wall_seconds = progress.elapsed_seconds();
  return result;
}

}  // namespace uavgeo
